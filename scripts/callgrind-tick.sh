#!/usr/bin/env bash
# Instruction count of one whole autopilot tick (valgrind --tool=callgrind), host build:
# Autopilot::run_tick inclusive (drain and decode the frame set, trust and freshness,
# guidance, risk, MPC, encode and send): the first tick, and the mean and maximum of the
# next N - 1 ticks of the tick bench's rig
# (usv_fw_tick_bench --ticks), at the firmware default horizons and at Np = Nc = 10, with
# 2 and 16 obstacles, and at the default horizons with 16 obstacles and the AIS target
# table full (64 class A targets, 16 chosen and their encounters decided every tick).
# Then the size of the aarch64 usv-autopilot if that build exists (valgrind does not run
# the aarch64 binary under qemu-user, so its count is not taken).
#
# Usage: scripts/callgrind-tick.sh [build_dir] [ticks]
#   build_dir  default build/host-release; must hold usv_fw_tick_bench (Release)
#   ticks      default 200 (>= 2)
#   AARCH64_BUILD=build/aarch64 (default) for the size.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${1:-build/host-release}
TICKS=${2:-200}
((TICKS >= 2)) || { echo "callgrind-tick: ticks must be >= 2"; exit 2; }
AARCH64_BUILD=${AARCH64_BUILD:-build/aarch64}
command -v valgrind >/dev/null || { echo "callgrind-tick: valgrind not installed"; exit 1; }
command -v callgrind_annotate >/dev/null || { echo "callgrind-tick: callgrind_annotate missing"; exit 1; }
EXE=$(find "$BUILD" -name usv_fw_tick_bench -type f -perm -u+x 2>/dev/null | head -1 || true)
[[ -x ${EXE:-} ]] || { echo "callgrind-tick: usv_fw_tick_bench not found under $BUILD (build that target)"; exit 1; }
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT
echo "callgrind-tick: $EXE, $TICKS ticks per case, load $(cut -d' ' -f1-3 /proc/loadavg)"
# "default": no --np/--nc, so the bench uses fw::ControllerConfig's default horizons.
# --toggle-collect counts only instructions executed inside run_tick (and what it calls);
# the bench dumps a profile after every tick (--dump-per-tick=1, a callgrind client
# request), so dump k holds tick k alone. The first tick (engage to TRACK, cold solve) is
# reported apart from the mean and maximum of ticks 2..N.
for c in "default 2" "default 16" "10 2" "10 16" "default 16 64"; do
  set -- $c
  args=(--ticks="$TICKS" --obst="$2" --dump-per-tick=1)
  [[ $1 == default ]] || args+=(--np="$1" --nc="$1")
  [[ -z ${3:-} ]] || args+=(--ais="$3")
  d=$OUT/case.$1.$2.${3:-0}
  mkdir -p "$d"
  valgrind --tool=callgrind --callgrind-out-file="$d/cg" \
    --toggle-collect='usv::fw::Autopilot::run_tick*' "$EXE" "${args[@]}" >"$OUT/out" \
    2>"$OUT/log" || { cat "$OUT/out" "$OUT/log"; exit 1; }
  info=$(cat "$OUT/out")
  label=$(sed -E 's/.*(Np=[0-9]+ Nc=[0-9]+ obstacles=[0-9]+ ais_targets=[0-9]+).*/\1/' "$OUT/out")
  stats=$(for ((k = 1; k <= TICKS; k++)); do
      awk '/^totals:/{print $2; exit}' "$d/cg.$k" 2>/dev/null || true
    done | awk 'NR == 1 { first = $1; next }
                { sum += $1; n++; if ($1 > max) max = $1 }
                END { if (n > 0) printf "%d %d %d %d", first, sum / n, max, n + 1 }')
  if [[ -n $stats ]]; then
    read -r first mean max counted <<<"$stats"
    echo "$label: $mean instructions per tick (Ir, mean of ticks 2..$counted), max $max, first tick $first ($info)"
  else
    echo "$label: no count (no per-tick dumps: was usv_fw_tick_bench built with <valgrind/callgrind.h>?) ($info)"
  fi
done
AP=$AARCH64_BUILD/firmware/usv-autopilot
if [[ -x $AP ]] && command -v aarch64-linux-gnu-size >/dev/null; then
  echo "aarch64 usv-autopilot ($AP), aarch64-linux-gnu-size:"
  aarch64-linux-gnu-size "$AP"
else
  echo "aarch64 usv-autopilot: $AP not built (cmake --preset aarch64), size not reported"
fi
