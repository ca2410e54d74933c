#!/bin/sh
# Regenerates canboat-decoded.txt.xz from the recordings with canboat's own tools. Run once
# by hand (CI never runs it): the fixture is an independent decoder's reading of the frames,
# kept as data so that no canboat code enters this project.
#   CANBOAT=/path/to/built/canboat/rel/linux-x86_64 CANBOAT_COMMIT=<sha> \
#     tools/make_canboat_fixture.sh
# canboat is built with its own Makefile: `make -C analyzer && make -C candump2analyzer`.
set -eu
here=$(cd "$(dirname "$0")/.." && pwd)
: "${CANBOAT:?set CANBOAT to the directory holding analyzer and candump2analyzer}"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for f in "$here"/*.candump.log.xz; do
  n=$(basename "$f" .candump.log.xz)
  # candump2analyzer turns each candump line into one PLAIN line; its timestamp column is
  # replaced by the candump line number so each decoded message names its input line.
  xz -dc "$f" | "$CANBOAT/candump2analyzer" 2>/dev/null |
    awk -F, -v OFS=, '{ $1 = "L" NR; print }' |
    grep -E '^[^,]*,[0-9],(127245|127250|127251|127258|129025|129026),' > "$tmp/$n.plain"
  "$CANBOAT/analyzer" -json -empty -nv -si -format PLAIN < "$tmp/$n.plain" > "$tmp/$n.json"
done
python3 "$here/tools/canboat_json_to_fixture.py" \
  "$("$CANBOAT/analyzer" -version) commit ${CANBOAT_COMMIT:-unknown}" "$tmp" |
  xz -9e > "$here/canboat-decoded.txt.xz"
