#!/usr/bin/env bash
# Compiles control/ (every control/src/*.cpp plus control/tools/cortex_m4_probe.cpp, which
# instantiates the default Mpc in float) for a bare-metal Cortex-M4F and prints the object
# sizes. Links the probe with newlib-nano stubs to prove nothing needs an OS, and fails if
# control/'s objects reference malloc/free/operator new or exceptions.
# Usage: scripts/build-cortex-m4.sh [out_dir]   (default build/cortex-m4). Exit 0 on success.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
OUT=${1:-$ROOT/build/cortex-m4}
CXX=${ARM_CXX:-arm-none-eabi-g++}
SIZE=${ARM_SIZE:-arm-none-eabi-size}
NM=${ARM_NM:-arm-none-eabi-nm}
command -v "$CXX" >/dev/null || { echo "build-cortex-m4: $CXX not found (apt-get install gcc-arm-none-eabi libstdc++-arm-none-eabi-newlib)"; exit 1; }
EIGEN=${EIGEN_DIR:-/usr/include/eigen3}
[[ -f $EIGEN/Eigen/Core ]] || { echo "build-cortex-m4: Eigen not found in $EIGEN"; exit 1; }
mkdir -p "$OUT/include"
# Only Eigen from the host include tree (never -I/usr/include: host libc headers).
ln -sfn "$EIGEN/Eigen" "$OUT/include/Eigen"
FLAGS=(-std=c++17 -mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard -fno-exceptions
       -fno-rtti -Os -ffunction-sections -fdata-sections -DUSV_SCALAR_FLOAT=1 -DEIGEN_MPL2_ONLY
       -DEIGEN_NO_DEBUG -DNDEBUG -Wall -Wextra -Wconversion -Wdouble-promotion -Werror
       -isystem "$OUT/include" -I"$ROOT/control/include")
# JOBS compiles at a time (default: every core); each one's messages go to its own log,
# printed when it fails, so parallel output never interleaves.
JOBS=${JOBS:-$(nproc)}
objs=()
pids=()
srcs=()
for src in "$ROOT"/control/src/*.cpp "$ROOT/control/tools/cortex_m4_probe.cpp"; do
  obj="$OUT/$(basename "${src%.cpp}").o"
  echo "build-cortex-m4: $CXX -c $(realpath --relative-to="$ROOT" "$src")"
  while (($(jobs -rp | wc -l) >= JOBS)); do wait -n || true; done
  "$CXX" "${FLAGS[@]}" -c "$src" -o "$obj" >"$obj.log" 2>&1 &
  pids+=($!)
  srcs+=("$src")
  objs+=("$obj")
done
failed=0
for i in "${!pids[@]}"; do
  if ! wait "${pids[$i]}"; then
    echo "build-cortex-m4: compiling $(realpath --relative-to="$ROOT" "${srcs[$i]}") failed:"
    cat "${objs[$i]}.log"
    failed=1
  fi
done
((failed == 0)) || exit 1
echo "=== object sizes (arm-none-eabi-size, float, -Os) ==="
"$SIZE" -t "${objs[@]}"
# Link with the probe's entry points kept and everything else garbage-collected.
"$CXX" "${FLAGS[@]}" --specs=nano.specs --specs=nosys.specs -Wl,--gc-sections \
  -Wl,--undefined=usv_probe_configure -Wl,--undefined=usv_probe_tick -Wl,-e,usv_probe_tick \
  -nostartfiles "${objs[@]}" -o "$OUT/probe.elf" -lm
echo "=== linked probe (text includes libm/libgcc pieces it needs) ==="
"$SIZE" "$OUT/probe.elf"
# The check is on what control/ references (newlib's own startup may define malloc).
# free() alone may be referenced by the destructor of Eigen's stack-buffer handler; with
# no allocation function referenced it can never run.
if "$NM" -u "${objs[@]}" | grep -E ' U (malloc|calloc|realloc|_Znwj|_Znaj|_ZnwjSt11align_val_t|__cxa_throw|__cxa_allocate_exception|_ZN5Eigen8internal14aligned_mallocEj)$'; then
  echo "build-cortex-m4: control/ references heap or exception symbols"; exit 1
fi
echo "build-cortex-m4: ok (control/ references no heap and no exceptions)"
