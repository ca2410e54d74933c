#!/usr/bin/env bash
# The start-up bit-rate check of the real usv-autopilot (firmware/src/main.cpp) against
# a real kernel: the board file's can.bitrate versus the interface's bit timing.
#
# usage: bitrate_startup_test.sh host|vcan|realcan AUTOPILOT BOARD MISSION
#   host  this machine's kernel (no CAN needed): a non-CAN interface (lo) is refused with
#         exit 1; a missing interface keeps the behaviour it had before the check
#   vcan  inside scripts/vcan-run: vcan0 gives exactly one "bitrate not available on
#         vcan0 (virtual)" warning and the autopilot runs; a down vcan1 the same, and it
#         keeps running (the loop's existing down handling)
#   realcan  a guest with a real CAN controller as can0 (QEMU's emulated Kvaser PCI board,
#         kvaser_pci/sja1000 driver; USV_VCAN_CAN_BOARD=kvaser_pci scripts/vcan-run): no bit
#         rate set -> warning and runs; brought up at 500000 while running -> kept down,
#         nothing transmitted, one log line; back at 250000 -> transmits; started at
#         500000 against can.bitrate 250000 -> refused with exit 1 before anything is
#         sent; 250000 -> confirmed and runs
set -u
mode=$1 ap=$2 board=$3 mission=$4
fails=0
out=$(mktemp)
trap 'rm -f "$out"' EXIT
fail() { echo "FAIL: $*"; sed 's/^/  | /' "$out"; fails=$((fails + 1)); }
has() { grep -qF -- "$1" "$out"; }
count() { grep -cF -- "$1" "$out"; }

# Runs the autopilot on $1 for $2 seconds, then SIGTERM; status in $rc, stderr in $out.
run_for() {
  "$ap" --board "$board" --mission "$mission" --can "$1" 2>"$out" &
  local pid=$!
  sleep "$2"
  if kill -0 "$pid" 2>/dev/null; then
    kill -TERM "$pid"
    wait "$pid"
    rc=$?
    alive=1
  else
    wait "$pid"
    rc=$?
    alive=0
  fi
}

case $mode in
  host)
    "$ap" --board "$board" --mission "$mission" --can lo 2>"$out"
    rc=$?
    [[ $rc == 1 ]] || fail "lo: exit $rc, expected 1"
    has "refusing to start: lo is not a CAN interface (link type 772" || fail "lo: message"
    "$ap" --board "$board" --mission "$mission" --can usvnosuch0 2>"$out"
    rc=$?
    [[ $rc == 1 ]] || fail "usvnosuch0: exit $rc, expected 1"
    has "cannot open CAN interface usvnosuch0" || fail "usvnosuch0: open's message"
    has "bitrate" && fail "usvnosuch0: the bit-rate check must leave a missing interface to open"
    ;;
  vcan)
    run_for vcan0 3
    ((alive)) || fail "vcan0: autopilot exited early (status $rc)"
    [[ $rc == 0 ]] || fail "vcan0: exit $rc after SIGTERM, expected 0"
    n=$(count "warning: bitrate not available on vcan0 (virtual)")
    [[ $n == 1 ]] || fail "vcan0: $n virtual-bitrate warnings, expected 1"
    has "running on vcan0" || fail "vcan0: not running"
    ip link set dev vcan1 down
    run_for vcan1 3
    ip link set dev vcan1 up
    ((alive)) || fail "vcan1 down: autopilot exited (status $rc), expected it to keep ticking"
    has "warning: bitrate not available on vcan1 (virtual)" || fail "vcan1 down: warning"
    has "running on vcan1" || fail "vcan1 down: not running"
    ;;
  realcan)
    ip link set dev can0 down 2>/dev/null
    if ! ip link show dev can0 >/dev/null 2>&1; then
      echo "FAIL: no can0 (a real CAN controller is needed for this mode)"
      exit 1
    fi
    # Started on a down can0 with no bit rate: warning, runs. Brought up at 500000 while
    # running: the bus must stay down (nothing transmitted), said once on the log; then
    # at 250000: traffic resumes.
    tx() { cat /sys/class/net/can0/statistics/tx_packets; }
    "$ap" --board "$board" --mission "$mission" --can can0 2>"$out" &
    pid=$!
    sleep 3
    ip link set dev can0 type can bitrate 500000 && ip link set dev can0 up
    tx0=$(tx)
    sleep 3
    tx1=$(tx)
    kill -0 "$pid" 2>/dev/null || fail "can0 up at 500000: autopilot exited"
    [[ $tx1 == "$tx0" ]] || fail "can0 up at 500000: $((tx1 - tx0)) frames transmitted, expected 0"
    ip link set dev can0 down && ip link set dev can0 type can bitrate 250000 &&
      ip link set dev can0 up
    sleep 3
    tx2=$(tx)
    ((tx2 > tx1 + 10)) || fail "can0 back at 250000: only $((tx2 - tx1)) frames transmitted"
    kill -TERM "$pid"
    wait "$pid"
    rc=$?
    [[ $rc == 0 ]] || fail "can0 run: exit $rc after SIGTERM"
    has 'warning: can0 (down, kind "can") reports no bit timing' || fail "can0 not set: warning"
    n=$(count "can0 came back at 500000 bit/s but can.bitrate is 250000: kept down")
    [[ $n == 1 ]] || fail "can0 up at 500000: $n refusal lines, expected 1"
    grep -qE "bitrate_refusals=[1-9]" "$out" || fail "can0 run: no bitrate_refusals in the stop line"
    echo "realcan: tx at 500000: $((tx1 - tx0)) frames; at 250000: $((tx2 - tx1)) frames"
    ip link set dev can0 down && ip link set dev can0 type can bitrate 500000 &&
      ip link set dev can0 up
    "$ap" --board "$board" --mission "$mission" --can can0 2>"$out"
    rc=$?
    [[ $rc == 1 ]] || fail "can0 at 500000: exit $rc, expected 1"
    has "refusing to start: can0 runs at 500000 bit/s (up), but can.bitrate in $board is 250000" ||
      fail "can0 at 500000: message"
    has "running on" && fail "can0 at 500000: must not run"
    ip link set dev can0 down && ip link set dev can0 type can bitrate 250000 &&
      ip link set dev can0 up
    run_for can0 3
    ((alive)) || fail "can0 at 250000: autopilot exited (status $rc)"
    has "can0: bitrate 250000 bit/s (up), as can.bitrate in $board" || fail "can0 at 250000: line"
    has "running on can0" || fail "can0 at 250000: not running"
    ;;
  *) echo "usage: $0 host|vcan|realcan AUTOPILOT BOARD MISSION"; exit 2 ;;
esac
((fails == 0)) && echo "bitrate start-up ($mode): all checks passed"
exit $((fails != 0))
