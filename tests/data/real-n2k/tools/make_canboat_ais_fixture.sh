#!/bin/sh
# Regenerates canboat-ais-decoded.txt.xz, canboat's decode of every AIS message (129038,
# 129039, 129794, 129809, 129810) in the recordings, the same way make_canboat_fixture.sh
# makes the fixture of the single-frame PGNs. Run once by hand (CI never runs it).
#   CANBOAT=/path/to/built/canboat/rel/linux-x86_64 CANBOAT_COMMIT=<sha> \
#     tools/make_canboat_ais_fixture.sh
set -eu
here=$(cd "$(dirname "$0")/.." && pwd)
: "${CANBOAT:?set CANBOAT to the directory holding analyzer and candump2analyzer}"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for f in "$here"/*.candump.log.xz; do
  n=$(basename "$f" .candump.log.xz)
  # One PLAIN line per candump line, its timestamp column replaced by the line number: a
  # reassembled message then names the line of its last frame.
  xz -dc "$f" | "$CANBOAT/candump2analyzer" 2>/dev/null |
    awk -F, -v OFS=, '{ $1 = "L" NR; print }' |
    grep -E '^[^,]*,[0-9],(129038|129039|129794|129809|129810),' > "$tmp/$n.plain" || true
  [ -s "$tmp/$n.plain" ] || { rm -f "$tmp/$n.plain"; continue; }
  "$CANBOAT/analyzer" -json -empty -nv -si -format PLAIN < "$tmp/$n.plain" > "$tmp/$n.json"
done
python3 "$here/tools/canboat_ais_json_to_fixture.py" \
  "$("$CANBOAT/analyzer" -version) commit ${CANBOAT_COMMIT:-unknown}" "$tmp" |
  xz -9e > "$here/canboat-ais-decoded.txt.xz"
