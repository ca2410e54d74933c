#!/usr/bin/env bash
# Instruction counts per state (valgrind --tool=callgrind): each of the 1000 states of a
# bench_mpc set solved cold (the closed-loop sequence: tick by tick, warm-started), one
# callgrind dump per solve, summarised as median / p99 / max, plus the slowest states
# (index, instructions, active-set changes, method).
# Usage: scripts/callgrind-states.sh [build_dir] [PAIR] [METHOD]
#   defaults: build/host-release, 20/20, auto; sets: mix with rate bound, mix amplitude
#   only, saturated amplitude only, closed-loop sequence with rate bound (bench_mpc's sets
#   1/1, 1/0, 0/0, 2/1).
# Takes about a minute per set.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${1:-build/host-release}
PAIR=${2:-20/20}
METHOD=${3:-auto}
command -v valgrind >/dev/null || { echo "callgrind-states: valgrind not installed"; exit 1; }
EXE=$(find "$BUILD" -name solve_states -type f -perm -u+x | head -1)
[[ -x ${EXE:-} ]] || { echo "callgrind-states: solve_states not found under $BUILD (build the solve_states target)"; exit 1; }
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT
for sr in "1 1 mix, rate bound" "1 0 mix, amplitude only" "0 0 saturated, amplitude only" \
  "2 1 closed-loop sequence (warm), rate bound"; do
  read -r set rate label <<<"$sr"
  D=$OUT/$set$rate
  mkdir -p "$D"
  valgrind --tool=callgrind --collect-atstart=no --toggle-collect='*solve_one*' \
    --callgrind-out-file="$D/cg" "$EXE" "$set" "$rate" "$METHOD" "$PAIR" >"$D/states.txt" \
    2>"$D/log" || { cat "$D/log"; exit 1; }
  python3 - "$D" "$PAIR $METHOD, $label" <<'PY'
import glob, sys
d, label = sys.argv[1], sys.argv[2]
ir = {}
for f in glob.glob(d + "/cg.*"):
    n = int(f.rsplit(".", 1)[1])
    for line in open(f):
        if line.startswith("summary:") or line.startswith("totals:"):
            ir[n] = int(line.split()[1])
            break
meta = [l.split() for l in open(d + "/states.txt")]
n = len(meta)
# Dump k (1-based) follows solve k-1; a final dump at exit, if any, is past the end.
vals = [ir.get(k + 1) for k in range(n)]
if n == 0 or any(v is None for v in vals):
    sys.exit(f"callgrind-states: {label}: {n} states but dumps missing")
bad = [m[0] for m in meta if m[4] != "1"]
if bad:
    sys.exit(f"callgrind-states: {label}: uncertified solves at states {' '.join(bad)}")
order = sorted(range(n), key=lambda i: vals[i])
med, p99, mx = vals[order[n // 2]], vals[order[(n * 99) // 100]], vals[order[-1]]
print(f"{label}: median {med/1e3:.1f} k / p99 {p99/1e3:.1f} k / max {mx/1e3:.1f} k instructions per solve")
print("  slowest (state: instructions, changes, method):",
      ", ".join(f"{i}: {vals[i]/1e3:.1f} k, {meta[i][1]}, {meta[i][3]}" for i in reversed(order[-5:])))
PY
done
