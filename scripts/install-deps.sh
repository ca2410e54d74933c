#!/usr/bin/env bash
# Installs the Debian 12 packages this project needs, only those missing.
# Idempotent; uses apt-get as root or through sudo. Why each package:
#   cmake g++ make            build
#   libeigen3-dev             fixed-size linear algebra in control/
#   libgtest-dev libgmock-dev googletest   unit tests (source also used for the aarch64 build)
#   libbenchmark-dev          benches
#   libtomlplusplus-dev       board/mission/scenario files: a maintained TOML 1.0 parser
#                             beats a hand-written one (used header-only, no exceptions)
#   g++-aarch64-linux-gnu qemu-user-static   SL-20Y cross build and its tests under qemu
#   gcc-arm-none-eabi libstdc++-arm-none-eabi-newlib   bare-metal Cortex-M4F build of control/
#   qemu-system-x86 busybox-static cpio kmod can-utils   real kernel vcan in a QEMU guest
#   iproute2                  ip link (vcan set-up, natively or in the guest)
#   python3-matplotlib        the simulator's plot.png
#   valgrind                  instruction counts (callgrind)
#   clang clang-format clang-tidy libclang-rt-14-dev   fuzzer and static checks
set -euo pipefail
want=(cmake g++ make libeigen3-dev libgtest-dev libgmock-dev googletest libbenchmark-dev
      libtomlplusplus-dev g++-aarch64-linux-gnu qemu-user-static gcc-arm-none-eabi
      libstdc++-arm-none-eabi-newlib qemu-system-x86 busybox-static cpio kmod can-utils
      iproute2 python3-matplotlib valgrind clang clang-format clang-tidy libclang-rt-14-dev)
missing=()
for p in "${want[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]} == 0)); then
  echo "install-deps: all ${#want[@]} packages present"
  exit 0
fi
echo "install-deps: installing ${missing[*]}"
SUDO=""
if [[ $(id -u) -ne 0 ]]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
