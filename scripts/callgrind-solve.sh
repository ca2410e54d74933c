#!/usr/bin/env bash
# Instruction count of one constrained solve (valgrind --tool=callgrind), per horizon pair.
# Builds bench_mpc's sibling tool usv-mpc in a Release tree if needed, then runs one solve of
# a state with many active bounds under callgrind and prints the instructions spent inside
# MpcWorkspace<..>::solve (inclusive; Mpc::solve forwards to it and is inlined into its
# caller, so a toggle on Mpc::solve counts nothing), which is what the controller pays per
# tick.
# Usage: scripts/callgrind-solve.sh [build_dir]   (default build/host-release)
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${1:-build/host-release}
command -v valgrind >/dev/null || { echo "callgrind-solve: valgrind not installed"; exit 1; }
EXE=$BUILD/control/tools/usv-mpc
[[ -x $EXE ]] || EXE=$(find "$BUILD" -name usv-mpc -type f -perm -u+x | head -1)
[[ -x ${EXE:-} ]] || { echo "callgrind-solve: usv-mpc not found under $BUILD (build the usv-mpc target)"; exit 1; }
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT
for pair in "10 10" "20 20" "60 10" "80 10"; do
  set -- $pair
  valgrind --tool=callgrind --callgrind-out-file="$OUT/cg.$1.$2" --toggle-collect='usv::control::MpcWorkspace<*>::solve(*' \
    "$EXE" --Np "$1" --Nc "$2" --state 0.2,0.8,12,1 --rate-limit-degps 30 --u-prev-deg 10 \
    --risk 0.5 >/dev/null 2>"$OUT/log.$1.$2" || { cat "$OUT/log.$1.$2"; exit 1; }
  ir=$(awk '/^summary:/ { print $2; exit }' "$OUT/cg.$1.$2")
  [[ -n $ir && $ir != 0 ]] || { echo "callgrind-solve: nothing counted for Np=$1 Nc=$2 (the toggle matched no call)"; exit 1; }
  echo "Np=$1 Nc=$2: ${ir:-?} instructions in one solve (Ir, callgrind, rate + amplitude bounds)"
done
