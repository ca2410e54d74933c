#!/usr/bin/env bash
# Tick-start jitter of the autopilot's real-time loop over a 60 s run (for the README).
# Runs usv-fw-jitter (the real run_realtime + Autopilot in HEADING_HOLD on CLOCK_MONOTONIC,
# sensors played over an in-process loopback bus) from a Release build and prints the
# lateness percentiles, overruns, skipped ticks and the worst compute time.
#
# Usage: scripts/measure-jitter.sh [SECONDS] [RT_PRIORITY]   (default 60 s, priority 0)
#   BUILD_DIR=build/host-release (default) is configured/built when the tool is missing.
# A priority > 0 asks for mlockall + SCHED_FIFO (needs root or CAP_SYS_NICE/CAP_IPC_LOCK);
# without the permission the tool warns once and runs with normal scheduling.
set -euo pipefail
cd "$(dirname "$0")/.."
SECONDS_RUN=${1:-60}
PRIO=${2:-0}
BUILD_DIR=${BUILD_DIR:-build/host-release}
TOOL=$(find "$BUILD_DIR" -name usv-fw-jitter -type f -perm -u+x 2>/dev/null | head -1 || true)
if [[ -z $TOOL ]]; then
  if [[ ! -f $BUILD_DIR/CMakeCache.txt ]]; then
    cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release >/dev/null
  fi
  cmake --build "$BUILD_DIR" --target usv-fw-jitter -j"$(nproc)" >/dev/null
  TOOL=$(find "$BUILD_DIR" -name usv-fw-jitter -type f -perm -u+x | head -1)
fi
echo "measure-jitter: $TOOL, ${SECONDS_RUN} s, priority $PRIO, $(nproc) CPUs, load $(cut -d' ' -f1-3 /proc/loadavg)"
"$TOOL" "$SECONDS_RUN" "$PRIO"
