#!/bin/sh
# Host-in-the-loop run of one scenario, executed INSIDE scripts/vcan-run (a real kernel
# vcan): usv-autopilot and usv-sim as two processes over the vcan in lock-step (in a COLREG
# scenario the other vessels reach the autopilot only as AIS frames on the vcan), then the
# same scenario over the in-process loopback, then the judgement of the vcan run plus
# row-by-row equality of the two trajectories.
#   hil_vcan.sh USV_SIM USV_AUTOPILOT JUDGE BOARD SCENARIO OUTDIR [colreg]
# JUDGE is usv_sim_check_run (the independent path checks), or with `colreg`
# usv_sim_colreg_test (the encounter's rules), each called the way it takes its arguments.
# The interface is $USV_HIL_CAN (default vcan0).
#
# Several scenarios in one guest boot (a boot costs seconds of emulated CPU, the ctest
# label vcan runs many such scenarios), each with its own result:
#   hil_vcan.sh --guest VCAN_RUN LIST OUTDIR   on the host: clears OUTDIR/results, runs
#       the batch below in one scripts/vcan-run guest and prints every scenario's verdict.
#       Exits 0 when each scenario left a result (passed or not), else non-zero: the
#       verdicts belong to the per-scenario checks below.
#   hil_vcan.sh --batch LIST OUTDIR            inside the guest: each line of LIST (tab-
#       separated: NAME, then the arguments of the one-scenario form) runs as above with
#       its output in OUTDIR/results/NAME.log and its exit status in NAME.rc, one after
#       the other. USV_HIL_JOBS=2 runs two at once, each on its own vcan (vcan0, vcan1),
#       at most one per CPU; not the default: in one run of 9 (load 12) the autopilot's
#       first mode report crossed the vcan one tick earlier than over the loopback
#       (colreg-overtaking, the trajectory's mode column at t = 0.48 s). The cause, found
#       later: a tick that took the starved guest over 80 ms counted as an overrun, whose
#       alarm sent a status frame early; the lock-step runner no longer counts overruns
#       (test LockstepRunner.*). Two at a time has not been measured since.
#   hil_vcan.sh --result OUTDIR NAME           prints NAME's log and exits with its status
#       (1 with a message if the batch left no result for NAME).
set -eu

case ${1:-} in
--guest)
  vcan_run=$2 list=$3 out=$4
  rm -rf "$out/results"
  mkdir -p "$out/results"
  rc=0
  "$vcan_run" --rw "$out" -- /bin/sh "$0" --batch "$list" "$out" || rc=$?
  missing=0
  while IFS='	' read -r name rest; do
    [ -n "$name" ] || continue
    if [ -s "$out/results/$name.rc" ]; then
      r=$(cat "$out/results/$name.rc")
      t=$(cat "$out/results/$name.secs" 2>/dev/null || echo '?')
      if [ "$r" = 0 ]; then verdict=passed; else verdict="FAILED (exit $r)"; fi
      echo "hil: $name $verdict in $t s"
    else
      echo "hil: $name has no result (the guest run did not finish it)"
      missing=1
    fi
  done <"$list"
  if [ "$rc" -ne 0 ]; then
    echo "hil: the guest run exited $rc"
    exit "$rc"
  fi
  exit "$missing"
  ;;
--batch)
  list=$2 out=$3
  jobs=${USV_HIL_JOBS:-1}
  cpus=$(nproc 2>/dev/null || echo 1)
  [ "$jobs" -le "$cpus" ] || jobs=$cpus
  [ "$jobs" -le 2 ] || jobs=2  # one vcan each: vcan0 and vcan1
  [ "$jobs" -ge 1 ] || jobs=1
  mkdir -p "$out/results"
  # Each worker takes the next scenario nobody has claimed (mkdir is atomic), so a long
  # scenario does not hold back the others behind it.
  worker() {
    while IFS='	' read -r name sim ap judge board scenario sout mode; do
      [ -n "$name" ] || continue
      mkdir "$out/results/$name.claim" 2>/dev/null || continue
      start=$(date +%s)
      r=0
      USV_HIL_CAN=$1 /bin/sh "$0" "$sim" "$ap" "$judge" "$board" "$scenario" "$sout" ${mode:+"$mode"} \
        >"$out/results/$name.log" 2>&1 </dev/null || r=$?
      echo $(($(date +%s) - start)) >"$out/results/$name.secs"
      echo "$r" >"$out/results/$name.rc"
      echo "hil: $name exit $r on $1 ($(cat "$out/results/$name.secs") s)"
    done <"$list"
  }
  i=0
  while [ "$i" -lt "$jobs" ]; do
    worker "vcan$i" &
    i=$((i + 1))
  done
  wait
  exit 0
  ;;
--result)
  out=$2 name=$3
  if [ ! -s "$out/results/$name.rc" ]; then
    echo "hil: no result for $name in $out/results: its guest run (sim_hil_vcan.guest) failed or did not reach it"
    exit 1
  fi
  cat "$out/results/$name.log"
  r=$(cat "$out/results/$name.rc")
  if [ "$r" != 0 ]; then
    echo "hil: $name FAILED (exit $r)"
    exit 1
  fi
  exit 0
  ;;
esac

sim=$1 ap=$2 judge=$3 board=$4 scenario=$5 out=$6 mode=${7:-}
can=${USV_HIL_CAN:-vcan0}
name=$(basename "$scenario" .toml)
mkdir -p "$out/vcan/$name" "$out/loopback/$name"
echo "hil: $name over $can (usv-autopilot spawned by usv-sim)"
rc=0
"$sim" run "$scenario" --out "$out/vcan/$name" --can "$can" --autopilot "$ap" --board "$board" \
  --tick-timeout-ms 10000 --startup-timeout-ms 60000 --no-plot || rc=$?
if [ "$rc" -ne 0 ]; then
  echo "hil: usv-sim over $can exited $rc; autopilot log:"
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
