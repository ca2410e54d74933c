#!/usr/bin/env bash
# Installs the Debian 12 packages this project needs, only those missing.
# Idempotent; uses apt-get as root or through sudo.
# Usage: scripts/install-deps.sh [--demo]
#   (default)  everything ./scripts/test.sh needs
#   --demo     only what ./scripts/demo.sh needs: the host build of usv-autopilot and
#              usv-sim, the QEMU guest for the vcan, the plot (about a third of the
#              download: no cross compilers, no clang, no valgrind, no lintian)
# Why each package:
#   cmake ninja-build g++     build (the presets use Ninja: one graph of every object, so
#                             both cores stay busy across targets; make for the by-hand
#                             scripts that configure without a preset)
#   libeigen3-dev             fixed-size linear algebra in control/
#   libtomlplusplus-dev       board/mission/scenario files: a maintained TOML 1.0 parser
#                             beats a hand-written one (used header-only, no exceptions)
#   libgtest-dev libgmock-dev googletest   unit tests (source also used for the aarch64
#                             build); the host presets' configure step looks for them
#   libbenchmark-dev          benches (also looked for by the host presets' configure)
#   qemu-system-x86 busybox-static cpio kmod   real kernel vcan in a QEMU guest
#   iproute2                  ip link (vcan set-up, natively or in the guest)
#   python3-matplotlib        the simulator's plot.png
#   -- test.sh only --
#   can-utils                 candump/cansend in the vcan tests
#   g++-aarch64-linux-gnu qemu-user-static   SL-20Y cross build and its tests under qemu
#   gcc-arm-none-eabi libstdc++-arm-none-eabi-newlib   bare-metal Cortex-M4F build of control/
#   valgrind                  instruction counts (callgrind)
#   clang clang-format clang-tidy libclang-rt-14-dev   fuzzer and static checks
#   help2man lintian          the .deb's manual pages (from --help) and Debian's checker
#   xz-utils                  the real-bus recordings in tests/data are xz-compressed
set -euo pipefail
want=(cmake ninja-build g++ make libeigen3-dev libtomlplusplus-dev libgtest-dev libgmock-dev googletest
      libbenchmark-dev qemu-system-x86 busybox-static cpio kmod iproute2 python3-matplotlib)
case ${1:-} in
  --demo) ;;
  "") want+=(can-utils g++-aarch64-linux-gnu qemu-user-static gcc-arm-none-eabi
             libstdc++-arm-none-eabi-newlib valgrind clang clang-format clang-tidy
             libclang-rt-14-dev help2man lintian xz-utils) ;;
  *) echo "usage: scripts/install-deps.sh [--demo]" >&2; exit 2 ;;
esac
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
