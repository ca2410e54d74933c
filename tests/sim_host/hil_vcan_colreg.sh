#!/bin/sh
# Host-in-the-loop run of one COLREG scenario, executed INSIDE scripts/vcan-run (a real
# kernel vcan0): usv-autopilot and usv-sim as two processes over vcan0 in lock-step, the
# other vessels reaching the autopilot as AIS frames on vcan0; then the same scenario over
# the in-process loopback; then colreg_test's judgement of the vcan run (the rules of the
# encounter) and row-by-row equality of the two trajectories.
#   hil_vcan_colreg.sh USV_SIM USV_AUTOPILOT COLREG_TEST BOARD SCENARIO OUTDIR
set -eu
sim=$1 ap=$2 judge=$3 board=$4 scenario=$5 out=$6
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
grep "colreg\|ais target" "$out/vcan/$name/autopilot.log" | head -n 20 || true
echo "hil: $name over the loopback bus"
"$sim" run "$scenario" --out "$out/loopback/$name" --loopback --board "$board" --no-plot
"$judge" "$name" --outputs "$out/vcan/$name" --same-as "$out/loopback/$name"
