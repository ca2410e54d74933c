#!/usr/bin/env bash
# Instructions per call of the risk rollout (RiskModel<60>::compute, valgrind
# --tool=callgrind): no obstacle, 8 and 16 obstacles out of reach of the horizon, 8 and 16
# engaged beside the predicted path (tests/bench/risk_cost.cpp), each the mean of 40 calls
# after a first one; then the cost of one more obstacle of each kind, (16 - 8) / 8, and what
# the first one costs beyond that (the out-of-reach case's gaps for the summary).
# Usage: scripts/callgrind-risk.sh [build_dir]   (default build/host-release)
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${1:-build/host-release}
command -v valgrind >/dev/null || { echo "callgrind-risk: valgrind not installed"; exit 1; }
EXE=$(find "$BUILD" -name risk_cost -type f -perm -u+x | head -1)
[[ -x ${EXE:-} ]] || { echo "callgrind-risk: risk_cost not found under $BUILD (build the risk_cost target)"; exit 1; }
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT
per_call() {  # case n -> instructions per call
  valgrind --tool=callgrind --collect-atstart=no --toggle-collect='*compute_one*' \
    --callgrind-out-file="$OUT/cg.$1.$2" "$EXE" "$1" "$2" >"$OUT/out.$1.$2" 2>"$OUT/log.$1.$2" \
    || { cat "$OUT/log.$1.$2" "$OUT/out.$1.$2"; exit 1; }
  local f
  f=$(ls "$OUT"/cg."$1"."$2".* | head -1)
  awk '/^(summary|totals):/ { print int($2 / 40); exit }' "$f"
}
i0=$(per_call out 0)
o8=$(per_call out 8)
o16=$(per_call out 16)
e8=$(per_call engaged 8)
e16=$(per_call engaged 16)
echo "risk rollout, 60 steps, instructions per call: none $i0; out of reach 8: $o8, 16: $o16; engaged 8: $e8, 16: $e16"
echo "  per obstacle out of reach $(( (o16 - o8) / 8 )), the first beyond that $(( o8 - i0 - (o16 - o8) ))"
echo "  per obstacle engaged $(( (e16 - e8) / 8 )) ($(( (e16 - e8) / 8 / 60 )) a step over the 60 steps)"
