#!/usr/bin/env bash
# The peer measurement of docs/control.md ("Against DAQP"): DAQP (Arnstrom, Bemporad and
# Axehill, a dual active-set QP solver; MIT licence) against this repository's solver on
# the bench_mpc state sets, same QPs, round robin. Not part of the build or of CI: DAQP is
# not a Debian package and its sources are not in this repository.
#
#   DAQP_DIR=/path/to/daqp tests/bench/peers/daqp/build.sh [OUT_DIR]
#   OUT_DIR/harness time 15                  # all sets, 15 rounds (BM_WorstState's method)
#   OUT_DIR/harness cg daqp|ours SET RATE PAIR   # one solve per state, for callgrind
#
# DAQP_DIR holds DAQP's include/ and src/ (git clone https://github.com/darnstrom/daqp;
# measured at commit 63002e06a3ad04f41af3c03eba0e20201666e2d5). Flags: host-release's.
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
REPO=$(cd "$HERE/../../../.." && pwd)
: "${DAQP_DIR:?set DAQP_DIR to a DAQP checkout (include/ and src/)}"
OUT=${1:-$REPO/build/daqp-peer}
mkdir -p "$OUT/obj"
INC="-I$DAQP_DIR/include -I$DAQP_DIR/include/daqp"
for f in "$DAQP_DIR"/src/*.c; do
  nice gcc -O3 -DNDEBUG $INC -c "$f" -o "$OUT/obj/daqp_$(basename "$f" .c).o"
done
nice gcc -O3 -DNDEBUG $INC -I"$HERE" -c "$HERE/daqp_glue.c" -o "$OUT/obj/glue.o"
CXXF="-O3 -DNDEBUG -std=c++17 -DEIGEN_MPL2_ONLY -I$REPO/tests/bench -I$REPO/tests/control \
  -I$REPO/control/include -isystem /usr/include/eigen3 -I$HERE"
for f in "$REPO"/control/src/*.cpp; do
  nice g++ $CXXF -c "$f" -o "$OUT/obj/ctl_$(basename "$f" .cpp).o"
done
nice g++ $CXXF -c "$HERE/harness.cpp" -o "$OUT/obj/harness.o"
nice g++ -o "$OUT/harness" "$OUT"/obj/*.o -lm
echo "built $OUT/harness"
