# Cross toolchain for the SL-20Y controller board (embedded Linux, aarch64).
# Debian: apt-get install g++-aarch64-linux-gnu ; run tests with
#   qemu-aarch64-static -L /usr/aarch64-linux-gnu <binary>
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)
set(CMAKE_FIND_ROOT_PATH /usr/aarch64-linux-gnu)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
set(CMAKE_CROSSCOMPILING_EMULATOR qemu-aarch64-static -L /usr/aarch64-linux-gnu)
# Every a*b+c rounded twice, as written, as on the x86-64 host (SSE2 has no fused
# multiply-add): GCC fuses them on aarch64 by default (-ffp-contract=off stops it), and
# Eigen's NEON packets call the fused intrinsic whenever __ARM_FEATURE_FMA is defined
# (undefined here, they multiply and add). Fused, results differ in the last bits and,
# over a closed-loop run, the rudder orders; unfused, the board's build sends the host's
# golden runs' frames byte for byte (tests/sim_host), so what the host tests is what the
# board runs. Eigen's matrix-matrix kernel still fuses (inline assembly): it runs in
# configuration, not in the tick.
set(CMAKE_C_FLAGS_INIT "-ffp-contract=off")
set(CMAKE_CXX_FLAGS_INIT "-ffp-contract=off -U__ARM_FEATURE_FMA")
