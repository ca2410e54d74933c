#!/bin/sh
# Regenerates cross-current-129283.txt: the 129283 frames the autopilot sent in the
# cross-current scenario's lock-step run, as canboat's analyzer decodes them, with the
# simulated boat's true east position at each. Run once by hand (CI never runs it), after
# `ctest --preset host-release -R sim_closedloop.cross-current` has written the run:
#   CANBOAT=/path/to/canboat/rel/linux-x86_64 tests/data/canboat-xte/make_fixture.sh build/host-release
set -eu
here=$(cd "$(dirname "$0")" && pwd)
: "${CANBOAT:?set CANBOAT to the directory holding analyzer and candump2analyzer}"
run="${1:?build directory}/tests/sim_host/out/closedloop/cross-current"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
grep ' 0DF903' "$run/candump.log" | sed 's/ sim0 / can0 /' > "$tmp/xte.candump"
"$CANBOAT/candump2analyzer" < "$tmp/xte.candump" 2>/dev/null |
  "$CANBOAT/analyzer" -json -empty -nv -si -format PLAIN 2>/dev/null > "$tmp/xte.json"
python3 - "$tmp/xte.candump" "$tmp/xte.json" "$run/trajectory.csv" "$("$CANBOAT/analyzer" -version)" \
  > "$here/cross-current-129283.txt" <<'PY'
import bisect, csv, json, sys
frames = [l.split() for l in open(sys.argv[1])]
msgs = [json.loads(l) for l in open(sys.argv[2]) if '"pgn"' in l]
assert len(frames) == len(msgs)
rows = list(csv.DictReader(open(sys.argv[3])))
ts = [float(r["t_s"]) for r in rows]
print("# 129283 Cross Track Error as the autopilot sent it in the cross-current scenario,")
print("# decoded by canboat's analyzer %s (see README.md):" % sys.argv[4])
print("#   time_s frame canboat_XTE_m canboat_XTE_mode canboat_navigation_terminated plant_x_m")
for (t, _, fr), m in zip(frames, msgs):
    tt = float(t.strip("()"))
    i = bisect.bisect_right(ts, tt + 1e-9) - 1
    f = m["fields"]
    print("%.3f %s %s %s %s %.4f" % (tt, fr, f.get("XTE", "-"), f["XTE mode"]["name"],
                                      f["Navigation Terminated"]["name"], float(rows[i]["x_m"])))
PY
