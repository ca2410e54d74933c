#!/usr/bin/env bash
# The demo: usv-autopilot and usv-sim as two processes over a real kernel vcan, on the
# paper's scenario 2 (one obstacle on the path), in lock-step.
#
#   ./scripts/demo.sh [SCENARIO.toml]      outputs in ${USV_DEMO_OUT:-./demo-out}
#   USV_DEMO_BUILD_DIR=build/x ./scripts/demo.sh   reuse an existing build, skip building
#
# Steps: install what is missing for the demo (scripts/install-deps.sh --demo), configure
# the host-release preset and build only the two programs the demo runs (usv-autopilot,
# usv-sim; ./scripts/test.sh later builds the rest in the same tree), bring up vcan0
# through scripts/vcan-run (natively when the kernel has vcan, else in a QEMU guest), run
# usv-sim there, which spawns usv-autopilot on vcan0 and drives it tick by tick; then
# draw the plot on the host and print where it and the metrics are.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"
scenario=${1:-$root/sim_host/scenarios/paper-2-single-obstacle.toml}
out=${USV_DEMO_OUT:-$root/demo-out}
build=${USV_DEMO_BUILD_DIR:-$root/build/host-release}

step() { printf '\n== %s\n' "$*"; }

step "1/4 dependencies"
"$root/scripts/install-deps.sh" --demo

step "2/4 build usv-autopilot and usv-sim (host-release)"
# Meanwhile the vcan guest's kernel is downloaded (once, about 70 MB; nothing where the
# kernel has vcan itself): the network works while the compiler does.
prep_log=$(mktemp "${TMPDIR:-/tmp}/usv-demo-vcan.XXXXXX")
"$root/scripts/vcan-run" --prepare >"$prep_log" 2>&1 &
prep_pid=$!
if [[ -z ${USV_DEMO_BUILD_DIR:-} ]]; then  # set it to reuse an existing build instead
  cmake --preset host-release >/dev/null
  cmake --build --preset host-release -j"$(nproc)" --target usv-autopilot usv-sim
fi
# A failed preparation is not fatal here: the run below tries again and says why.
wait "$prep_pid" || cat "$prep_log" >&2
rm -f "$prep_log"
for exe in "$build/firmware/usv-autopilot" "$build/sim_host/usv-sim"; do
  [[ -x $exe ]] || { echo "demo: $exe was not built" >&2; exit 1; }
done

step "3/4 usv-autopilot + usv-sim over a real vcan0 ($(basename "$scenario" .toml))"
rm -rf "$out"
mkdir -p "$out"
echo "demo: starting the vcan (a QEMU guest takes a few seconds to boot on a kernel without CAN)"
start=$(date +%s)
rc=0
"$root/scripts/vcan-run" --rw "$out" -- \
  "$build/sim_host/usv-sim" run "$scenario" --out "$out" --can vcan0 \
  --autopilot "$build/firmware/usv-autopilot" \
  --board "$root/boards/host-sim/board.toml" --progress \
  --tick-timeout-ms 10000 --startup-timeout-ms 60000 --no-plot || rc=$?
# The plot is drawn here on the host: in a QEMU guest (software emulation) Python and
# matplotlib take minutes to start, more on a first run that builds matplotlib's font cache.
if [[ -f $out/trajectory.csv ]]; then
  /usr/bin/python3 "$root/sim_host/tools/plot_run.py" "$out" "$scenario" >/dev/null \
    || echo "demo: no plot.png (needs /usr/bin/python3 with matplotlib)" >&2
fi
elapsed=$(( $(date +%s) - start ))

step "4/4 results (${elapsed} s)"
if [[ ! -f $out/metrics.json ]]; then
  echo "demo: no metrics.json (usv-sim exit status $rc); autopilot log:" >&2
  tail -n 20 "$out/autopilot.log" 2>/dev/null >&2 || true
  exit 1
fi
/usr/bin/python3 - "$out/metrics.json" <<'PY'
import json, sys
m = json.load(open(sys.argv[1]))
def f(k, unit="", fmt="{:.2f}"):
    v = m.get(k)
    return "n/a" if v is None else (fmt.format(v) + unit if isinstance(v, (int, float)) and not isinstance(v, bool) else str(v))
print(f"  scenario            {m['scenario']}  (bus: {m['bus']}, plant: {m['plant']})")
print(f"  collided            {m['collided']}")
print(f"  min clearance       {f('min_clearance_m', ' m')}  (vessel centre to obstacle edge)")
print(f"  goal reached        {m['goal_reached']} at {f('time_to_goal_s', ' s', '{:.1f}')}")
print(f"  cross-track error   max {f('max_abs_xte_m', ' m')}, rms {f('rms_xte_m', ' m')}, final {f('final_xte_m', ' m')}")
print(f"  rudder              max {f('max_abs_rudder_deg', ' deg', '{:.1f}')}, saturated {100*m['rudder_saturation_fraction']:.1f} % of ticks, "
      f"{f('rudder_reversals_per_min', '/min', '{:.0f}')} reversals")
print(f"  lock-step timeouts  {m['lockstep_timeouts']}, alarms seen {m['alarm_flags_seen']}")
PY
echo
echo "  plot      $out/plot.png"
echo "  metrics   $out/metrics.json"
echo "  trajectory $out/trajectory.csv   bus log $out/candump.log (candump -L, canplayer can replay it)"
echo "  autopilot log $out/autopilot.log"
exit "$rc"
