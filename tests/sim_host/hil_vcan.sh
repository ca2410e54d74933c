#!/bin/sh
# Host-in-the-loop run of one scenario, executed INSIDE scripts/vcan-run (a real kernel
# vcan0): usv-autopilot and usv-sim as two processes over vcan0 in lock-step (in a COLREG
# scenario the other vessels reach the autopilot only as AIS frames on vcan0), then the
# same scenario over the in-process loopback, then the judgement of the vcan run plus
# row-by-row equality of the two trajectories.
#   hil_vcan.sh USV_SIM USV_AUTOPILOT JUDGE BOARD SCENARIO OUTDIR [colreg]
# JUDGE is usv_sim_check_run (the independent path checks), or with `colreg`
# usv_sim_colreg_test (the encounter's rules), each called the way it takes its arguments.
set -eu
sim=$1 ap=$2 judge=$3 board=$4 scenario=$5 out=$6 mode=${7:-}
name=$(basename "$scenario" .toml)
mkdir -p "$out/vcan/$name" "$out/loopback/$name"
echo "hil: $name over vcan0 (usv-autopilot spawned by usv-sim)"
rc=0
"$sim" run "$scenario" --out "$out/vcan/$name" --can vcan0 --autopilot "$ap" --board "$board" \
  --tick-timeout-ms 10000 --startup-timeout-ms 60000 --no-plot || rc=$?
if [ "$rc" -ne 0 ]; then
  echo "hil: usv-sim over vcan0 exited $rc; autopilot log:"
  tail -n 30 "$out/vcan/$name/autopilot.log" || true
  exit 1
fi
if [ "$mode" = colreg ]; then
  grep "colreg\|ais target" "$out/vcan/$name/autopilot.log" | head -n 20 || true
fi
echo "hil: $name over the loopback bus"
"$sim" run "$scenario" --out "$out/loopback/$name" --loopback --board "$board" --no-plot
if [ "$mode" = colreg ]; then
  "$judge" "$name" --outputs "$out/vcan/$name" --same-as "$out/loopback/$name"
else
  "$judge" "$scenario" "$out/vcan/$name" --same-as "$out/loopback/$name"
fi
