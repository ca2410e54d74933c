#!/bin/sh
# usv-sim refuses bad arguments and files with exit status 2 and a message naming the
# option or file and what is accepted, and exits 5 (documented) from a run that ends
# without reaching its goal.  cli_hostile_args.sh USV_SIM SCENARIO.toml OUTDIR
sim=$1 scenario=$2 out=$3
rm -rf "$out"
mkdir -p "$out"
fail=0
# expect RC TEXT -- ARGS...: the exit status and a line of stderr/stdout.
expect() {
  want_rc=$1 want=$2
  shift 3
  msg=$("$sim" "$@" 2>&1)
  rc=$?
  if [ "$rc" -ne "$want_rc" ]; then
    echo "FAIL: usv-sim $*: exit $rc, expected $want_rc: $msg"
    fail=1
  elif ! printf '%s\n' "$msg" | grep -qF -- "$want"; then
    echo "FAIL: usv-sim $*: output lacks \"$want\": $msg"
    fail=1
  else
    echo "ok: usv-sim $* -> $rc"
  fi
}
run="run $scenario --out $out/run --loopback --no-plot"
expect 2 "--seed abc: not an integer (accepted: an integer from 0 to 4294967295)" -- $run --seed abc
expect 2 "--seed -5: out of range" -- $run --seed -5
expect 2 "--seed 7x: not an integer" -- $run --seed 7x
expect 2 "--tick-timeout-ms -1: out of range (accepted: an integer from 1 to 3600000)" -- \
  $run --tick-timeout-ms -1
expect 2 "--startup-timeout-ms 1e3: not an integer" -- $run --startup-timeout-ms 1e3
expect 2 "--step-us 0: out of range" -- $run --step-us 0
expect 2 "--seeds 0-2000000000: too many seeds (accepted: A-B with A <= B and at most 10000 seeds)" \
  -- sweep "$scenario" --out "$out/sweep" --seeds 0-2000000000 --jobs 1
expect 2 "--seeds x: not an integer" -- sweep "$scenario" --out "$out/sweep" --seeds 1,x
expect 2 "--jobs 0: out of range" -- sweep "$scenario" --out "$out/sweep" --jobs 0
[ ! -e "$out/sweep/case-0" ] || { echo "FAIL: a refused sweep wrote cases"; fail=1; }
expect 2 "/dev/zero: is a character device (a scenario file must be a regular file)" -- \
  run /dev/zero --out "$out/run" --loopback --no-plot
expect 2 "/dev/zero: is a character device (a scenario file must be a regular file)" -- \
  sweep /dev/zero --out "$out/sweep" --jobs 1
sed 's/^seed = .*/seed = 1.5/' "$scenario" > "$out/fractional-seed.toml"
expect 2 "fractional-seed.toml:" -- check "$out/fractional-seed.toml"
# A run too short to reach the goal: exit 5, no time to goal printed.
sed 's/^duration_s = .*/duration_s = 3.0/' "$scenario" > "$out/short.toml"
expect 5 "goal-not-reached  goal=no t=-" -- run "$out/short.toml" --out "$out/short" --loopback --no-plot
# Control: the scenario itself reaches its goal and exits 0.
expect 0 "goal=yes t=" -- $run
[ "$fail" -eq 0 ] && echo PASS
exit "$fail"
