cmake_minimum_required(VERSION 3.25)
project(usv_autopilot VERSION 0.1.0 LANGUAGES CXX C)

# Layering (enforced by target_link_libraries, see docs/architecture.md):
#   control   -> Eigen only (no I/O, no OS, no heap)
#   hal       -> OS (SocketCAN backend) ; hal/nmea2000 -> nothing (pure codec)
#   firmware  -> control, hal, nmea2000
#   sim_host  -> hal, nmea2000 (and the firmware library for in-process runs)
#   nothing depends on sim_host
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(USV_BUILD_TESTS "Build unit and integration tests" ON)
option(USV_BUILD_BENCH "Build Google Benchmark benches (host only)" ON)
option(USV_BUILD_SIM "Build the host-side vessel simulator" ON)
option(USV_SCALAR_FLOAT "Build control/ with float instead of double" OFF)
option(USV_ONLY_CONTROL "Configure only control/ and its tests (float and bare-metal checks)" OFF)
option(USV_WERROR "Treat warnings as errors" ON)
option(USV_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
# The libFuzzer targets of tests/fuzz (clang only: configure preset `fuzz`). Every target is
# instrumented for coverage, ASan and UBSan, so the fuzzer sees into the parsers' libraries.
option(USV_FUZZ "Build the libFuzzer targets (clang; instruments every target)" OFF)
# Off in presets whose ctest filter drops label vcan anyway (host-asan): skips building
# binaries only the vcan tests run, and the by-hand tools under tests/ (no test runs them).
option(USV_BUILD_VCAN_TESTS "Build and register the real-vcan tests (label vcan)" ON)
option(USV_BUILD_DEV_TOOLS "Build the by-hand tools under tests/ (closed-loop sweep, bit-rate probe)" ON)

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(Warnings)
include(Dependencies)
include(Unity)

if(USV_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

if(USV_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "USV_FUZZ needs clang (libFuzzer): cmake --preset fuzz")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

if(CMAKE_CROSSCOMPILING)
  set(USV_BUILD_BENCH OFF)
endif()

# Whether this build rounds every a*b+c twice, as written: x86-64 without FMA (the host
# presets), or a target compiled with -ffp-contract=off (the SL-20Y's toolchain). Where it
# does, two forms of one computation give the same bits and the golden trajectories apply;
# the tests that compare bit for bit read it (USV_ROUNDS_AS_WRITTEN).
if((CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64" AND NOT CMAKE_CXX_FLAGS MATCHES "-march|-mfma")
   OR CMAKE_CXX_FLAGS MATCHES "-ffp-contract=off")
  set(USV_ROUNDS_AS_WRITTEN 1)
else()
  set(USV_ROUNDS_AS_WRITTEN 0)
endif()

add_subdirectory(control)
if(NOT USV_ONLY_CONTROL)
add_subdirectory(hal)
if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/hal/nmea2000/CMakeLists.txt")
  add_subdirectory(hal/nmea2000)
endif()
if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/firmware/CMakeLists.txt")
  add_subdirectory(firmware)
endif()
if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/boards/CMakeLists.txt")
  add_subdirectory(boards)
endif()
if(USV_BUILD_SIM AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/sim_host/CMakeLists.txt")
  add_subdirectory(sim_host)
endif()
endif()  # NOT USV_ONLY_CONTROL

if(USV_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

include(Packaging)
