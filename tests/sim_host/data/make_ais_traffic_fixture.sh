#!/bin/sh
# Regenerates ais-traffic.candump.log (the AIS frames usv-sim's transponder sends in the
# ais-traffic.toml scenario) and ais-traffic-canboat.txt (canboat's decode of them, one
# line per message, in the format of tests/data/real-n2k/canboat-ais-decoded.txt, and last
# a line "claim <Key>=<value>..." of its decode of the transponder's address claim). Run once
# by hand after a deliberate change of the AIS encoders (CI never runs it; the test then
# regenerates the frames and compares them with this record):
#   CANBOAT=/path/to/canboat/rel/linux-x86_64 CANBOAT_COMMIT=<sha> \
#     tests/sim_host/data/make_ais_traffic_fixture.sh build/host-release/sim_host/usv-sim
set -eu
here=$(cd "$(dirname "$0")" && pwd)
sim=${1:?usage: make_ais_traffic_fixture.sh PATH/TO/usv-sim}
: "${CANBOAT:?set CANBOAT to the directory holding analyzer and candump2analyzer}"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# Exit 5 (the short route's goal is not reached) is expected: only the frames matter.
"$sim" run "$here/ais-traffic.toml" --out "$tmp" --loopback --no-plot > /dev/null || [ $? -eq 5 ]
# The transponder's frames (source 60, the five AIS PGNs) with the simulated time stamps.
grep -E '^\([0-9.]+\) [^ ]+ [0-9A-F]{2}(F80E|F80F|FB02|FB11|FB12)3C#' "$tmp/candump.log" \
  > "$here/ais-traffic.candump.log"
# Its address claim (60928 from 60), the first one.
grep -m1 -E '^\([0-9.]+\) [^ ]+ 18EEFF3C#' "$tmp/candump.log" > "$tmp/claim.log"
mkdir "$tmp/c"
"$CANBOAT/candump2analyzer" < "$here/ais-traffic.candump.log" 2>/dev/null |
  awk -F, -v OFS=, '{ $1 = "L" NR; print }' > "$tmp/c/ais-traffic.plain"
"$CANBOAT/analyzer" -json -empty -nv -si -format PLAIN < "$tmp/c/ais-traffic.plain" \
  > "$tmp/c/ais-traffic.json"
python3 "$here/../../data/real-n2k/tools/canboat_ais_json_to_fixture.py" \
  "$("$CANBOAT/analyzer" -version) commit ${CANBOAT_COMMIT:-unknown}" "$tmp/c" \
  > "$here/ais-traffic-canboat.txt"
"$CANBOAT/candump2analyzer" < "$tmp/claim.log" 2>/dev/null |
  "$CANBOAT/analyzer" -json -nv -si -format PLAIN 2>/dev/null | python3 -c '
import json, sys
for line in sys.stdin:
    m = json.loads(line)
    if m.get("pgn") != 60928:
        continue
    f = m["fields"]
    def v(k):
        x = f.get(k)
        return x["value"] if isinstance(x, dict) else x
    print("claim source=%d UniqueNumber=%s DeviceFunction=%s DeviceClass=%s IndustryGroup=%s "
          "Arbitraryaddresscapable=%s" % (m["src"], v("Unique Number"), v("Device Function"),
          v("Device Class"), v("Industry Group"), v("Arbitrary address capable")))
    print("# canboat names them: %s / %s" % (f["Device Function"]["name"], f["Device Class"]["name"]))
' >> "$here/ais-traffic-canboat.txt"
