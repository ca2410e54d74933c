# HAL tests. Two behavioural suites, every backend through them: can_bus_contract.hpp
# (loopback, SocketCAN) and can_filter_contract.hpp (loopback, SocketCAN, the replay's bus):
#   usv_hal_unit_tests            loopback + filter set + clocks + SocketCAN open errors +
#                                 bit-rate parser, label unit
#   usv_hal_replay_filter_tests   the filter contract on the replay's bus, label unit
#   usv_hal_vcan_tests            SocketCAN on a real kernel vcan via scripts/vcan-run, label vcan
add_executable(usv_hal_unit_tests
  can_filter_set_test.cpp
  clock_test.cpp
  loopback_test.cpp
  loopback_contract_test.cpp
  socketcan_open_test.cpp
  can_bitrate_test.cpp)
target_link_libraries(usv_hal_unit_tests PRIVATE
  usv_hal usv_hal_socketcan usv_test_alloc_counter GTest::gtest_main Threads::Threads
  usv_warnings)
gtest_discover_tests(usv_hal_unit_tests PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)

# The replay's bus lives in the firmware (it reads a log, not a device), but it answers
# to the same filter contract as the HAL's backends.
if(TARGET usv_firmware)
  add_executable(usv_hal_replay_filter_tests replay_filter_contract_test.cpp)
  target_link_libraries(usv_hal_replay_filter_tests PRIVATE usv_firmware GTest::gtest_main
                                                            usv_warnings)
  gtest_discover_tests(usv_hal_replay_filter_tests PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
endif()

# The real-vcan suite needs a kernel with vcan (natively or in the QEMU guest that
# scripts/vcan-run boots); the cross build cannot run x86 QEMU guests of its binaries.
if(NOT CMAKE_CROSSCOMPILING AND USV_BUILD_VCAN_TESTS)
  add_executable(usv_hal_vcan_tests socketcan_contract_test.cpp socketcan_test.cpp
    can_bitrate_vcan_test.cpp)
  target_link_libraries(usv_hal_vcan_tests PRIVATE
    usv_hal usv_hal_socketcan usv_test_alloc_counter GTest::gtest_main usv_warnings)
  add_test(NAME hal.socketcan.vcan COMMAND ${USV_VCAN_RUN} -- $<TARGET_FILE:usv_hal_vcan_tests>)
  # The guest limit sits below ctest's, so a hung guest reports itself.
  set_tests_properties(hal.socketcan.vcan PROPERTIES
    LABELS vcan TIMEOUT 600 ENVIRONMENT "USV_VCAN_TIMEOUT_S=540")
  usv_release_stage_needs(usv_hal_vcan_tests)
endif()

# What the kernel reports for an interface's bit rate (by hand, or on a real controller).
if(USV_BUILD_DEV_TOOLS)
  add_executable(usv-can-bitrate-probe can_bitrate_probe.cpp)
  target_link_libraries(usv-can-bitrate-probe PRIVATE usv_hal_socketcan usv_warnings)
endif()

# The start-up bit-rate check of the real usv-autopilot (can.bitrate against the kernel's
# bit timing): on this kernel (label unit: a non-CAN and a missing interface) and on a
# real kernel vcan (label vcan). The script runs the binary directly, so not in cross builds.
if(TARGET usv-autopilot AND NOT CMAKE_CROSSCOMPILING)
  set(USV_BITRATE_TEST ${CMAKE_CURRENT_SOURCE_DIR}/bitrate_startup_test.sh)
  set(USV_BITRATE_FILES ${PROJECT_SOURCE_DIR}/boards/host-sim/board.toml
                        ${PROJECT_SOURCE_DIR}/boards/host-sim/mission.toml)
  add_test(NAME hal.bitrate.startup
           COMMAND ${USV_BITRATE_TEST} host $<TARGET_FILE:usv-autopilot> ${USV_BITRATE_FILES})
  set_tests_properties(hal.bitrate.startup PROPERTIES LABELS unit TIMEOUT 60)
  if(USV_BUILD_VCAN_TESTS)
  add_test(NAME hal.bitrate.startup.vcan
           COMMAND ${USV_VCAN_RUN} -- ${USV_BITRATE_TEST} vcan $<TARGET_FILE:usv-autopilot>
                   ${USV_BITRATE_FILES})
  set_tests_properties(hal.bitrate.startup.vcan PROPERTIES
    LABELS vcan TIMEOUT 600 ENVIRONMENT "USV_VCAN_TIMEOUT_S=540")
  # A real controller as can0 (QEMU's emulated Kvaser PCI board): wrong bit rate refused at
  # start-up and kept down on return to service. Native vcan mode has no such board: 77.
  add_test(NAME hal.bitrate.startup.realcan
           COMMAND ${USV_VCAN_RUN} -- ${USV_BITRATE_TEST} realcan $<TARGET_FILE:usv-autopilot>
                   ${USV_BITRATE_FILES})
  set_tests_properties(hal.bitrate.startup.realcan PROPERTIES
    LABELS vcan TIMEOUT 600 SKIP_RETURN_CODE 77
    ENVIRONMENT "USV_VCAN_TIMEOUT_S=540;USV_VCAN_CAN_BOARD=kvaser_pci")
  usv_release_stage_needs(usv-autopilot)
  endif()  # USV_BUILD_VCAN_TESTS
endif()

usv_unity_build(usv_hal_unit_tests)
