#!/bin/sh
# usv-sim on a bad scenario file: exit status 2, a message naming the file, line and key,
# and no outputs written. cli_bad_scenario.sh USV_SIM BAD.toml OUTDIR
sim=$1 bad=$2 out=$3
rm -rf "$out"
msg=$("$sim" run "$bad" --out "$out" --loopback --no-plot 2>&1)
rc=$?
echo "$msg"
[ "$rc" -eq 2 ] || { echo "FAIL: exit status $rc, expected 2"; exit 1; }
echo "$msg" | grep -q "bad-fault-kind.toml:17: fault\[0\].kind: unknown fault kind \"gremlins\"" ||
  { echo "FAIL: message does not name file:line: key"; exit 1; }
[ ! -e "$out/trajectory.csv" ] || { echo "FAIL: outputs written for a bad scenario"; exit 1; }
echo PASS
