# Tests mirror the sources: tests/<layer>/ for each layer, tests/bench/ for benches.
# Labels: unit (fast, no OS resources), vcan (needs a real kernel vcan: run through
# scripts/vcan-run), closedloop (simulation-level), bench (benchmarks, smoke-run only).

# Header-only helpers shared by test files (support/*.hpp): one copy, so that the unity
# builds (cmake/Unity.cmake) never see two files define the same helper.
include_directories(support)

# Heap-allocation counter linked into the no-allocation tests.
add_library(usv_test_alloc_counter STATIC support/alloc_counter.cpp)
target_include_directories(usv_test_alloc_counter PUBLIC support)
if(NOT USV_SANITIZE)
  target_compile_definitions(usv_test_alloc_counter PRIVATE USV_ALLOC_HOOK_MALLOC)
endif()

# The reader of the canboat fixtures (tests/data/real-n2k), shared by the real-bus tests.
add_library(usv_test_canboat_fixture STATIC support/canboat_fixture.cpp)
target_include_directories(usv_test_canboat_fixture PUBLIC support)
target_link_libraries(usv_test_canboat_fixture PRIVATE usv_warnings)

# What scripts/test.sh's host-release stage builds: the executables of the tests labelled
# vcan or bench, the only ones that stage runs (every unit and closed-loop test runs under
# the sanitizers in host-asan and at -O2 on the board's build in aarch64; building them a
# third time here bought nothing). Each place that adds a vcan or bench test names its
# executables with usv_release_stage_needs(); one it forgets fails that stage with
# "Could not find executable".
add_custom_target(usv_release_stage)
function(usv_release_stage_needs)
  add_dependencies(usv_release_stage ${ARGN})
endfunction()

# Runner that executes a command against a real kernel vcan (native or QEMU guest).
set(USV_VCAN_RUN "${PROJECT_SOURCE_DIR}/scripts/vcan-run" CACHE INTERNAL "")

# The precompiled headers the tests reuse (cmake/Pch.cmake): one holder per kind of test.
include(Pch)
if(NOT CMAKE_DISABLE_PRECOMPILE_HEADERS)
  set(_usv_pch_std <algorithm> <array> <cmath> <cstdint> <cstdio> <cstring> <fstream> <map>
                   <memory> <random> <set> <sstream> <string> <vector>)
  usv_pch_holder(usv_pch_gtest LINK GTest::gtest usv_warnings
                 HEADERS <gtest/gtest.h> ${_usv_pch_std})
  usv_pch_holder(usv_pch_control LINK usv_control GTest::gtest usv_warnings
                 HEADERS <gtest/gtest.h> ${_usv_pch_std} <Eigen/Dense>
                         <usv/control/horizons.hpp> <usv/control/track_controller.hpp>)
  if(TARGET usv_firmware)
    usv_pch_holder(usv_pch_firmware
                   LINK usv_firmware usv_hal usv_nmea2000 GTest::gtest usv_warnings
                   HEADERS <gtest/gtest.h> ${_usv_pch_std} <usv/fw/runners.hpp>
                           <usv/fw/replay.hpp> <usv/hal/loopback_bus.hpp>
                           <usv/hal/manual_clock.hpp> <usv/n2k/candump_log.hpp>
                           <usv/n2k/fast_packet.hpp> <usv/n2k/messages.hpp>
                           <usv/n2k/proprietary.hpp>)
  endif()
endif()

set(USV_TEST_SUBDIRS control geomag hal nmea2000 firmware sim_host bench fuzz)
if(USV_ONLY_CONTROL)
  set(USV_TEST_SUBDIRS control geomag)
endif()
foreach(sub ${USV_TEST_SUBDIRS})
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt")
    add_subdirectory(${sub})
  endif()
endforeach()

usv_pch_apply_to_tests("${CMAKE_CURRENT_SOURCE_DIR}" usv_pch_firmware usv_pch_control usv_pch_gtest)
