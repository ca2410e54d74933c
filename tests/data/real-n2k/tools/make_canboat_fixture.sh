#!/bin/sh
# Regenerates one of the canboat fixtures from the recordings with canboat's own tools. Run
# by hand (CI never runs it): a fixture is an independent decoder's reading of the frames,
# kept as data so that no canboat code enters this project.
#   CANBOAT=/path/to/built/canboat/rel/linux-x86_64 CANBOAT_COMMIT=<sha> \
#     tools/make_canboat_fixture.sh KIND
# KIND: frames  -> canboat-decoded.txt.xz (127245, 127250, 127251, 127258, 129025, 129026)
#       ais     -> canboat-ais-decoded.txt.xz (129038, 129039, 129794, 129809, 129810)
#       product -> canboat-product-decoded.txt.xz (126996, 126998)
# canboat is built with its own Makefile: `make -C analyzer && make -C candump2analyzer`.
set -eu
here=$(cd "$(dirname "$0")/.." && pwd)
: "${CANBOAT:?set CANBOAT to the directory holding analyzer and candump2analyzer}"
case ${1:-} in
  frames) pgns='127245|127250|127251|127258|129025|129026'; out=canboat-decoded.txt.xz ;;
  ais) pgns='129038|129039|129794|129809|129810'; out=canboat-ais-decoded.txt.xz ;;
  product) pgns='126996|126998'; out=canboat-product-decoded.txt.xz ;;
  *) echo "usage: make_canboat_fixture.sh frames|ais|product" >&2; exit 2 ;;
esac
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for f in "$here"/*.candump.log.xz; do
  n=$(basename "$f" .candump.log.xz)
  # candump2analyzer turns each candump line into one PLAIN line; its timestamp column is
  # replaced by the candump line number, so each decoded message names its input line (a
  # reassembled fast packet, the line of its last frame).
  xz -dc "$f" | "$CANBOAT/candump2analyzer" 2>/dev/null |
    awk -F, -v OFS=, '{ $1 = "L" NR; print }' |
    grep -E "^[^,]*,[0-9],($pgns)," > "$tmp/$n.plain" || true
  # A recording without any of these PGNs adds nothing to the fixture.
  [ -s "$tmp/$n.plain" ] || { rm -f "$tmp/$n.plain"; continue; }
  "$CANBOAT/analyzer" -json -empty -nv -si -format PLAIN < "$tmp/$n.plain" > "$tmp/$n.json"
done
python3 "$here/tools/canboat_json_to_fixture.py" "$1" \
  "$("$CANBOAT/analyzer" -version) commit ${CANBOAT_COMMIT:-unknown}" "$tmp" |
  xz -9e > "$here/$out"
