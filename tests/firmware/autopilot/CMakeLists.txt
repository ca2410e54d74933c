# Autopilot unit tests over a LoopbackBus with a ManualClock and a scripted peer (a small
# Nomoto vessel and its sensors on the other side of the bus).
get_filename_component(USV_FW_SRC_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/../../.." ABSOLUTE)

add_executable(usv_autopilot_test
  autopilot_test.cpp
  bus_scan_test.cpp
  failsafe_test.cpp
  outputs_test.cpp
  product_info_test.cpp
  replay_test.cpp
  sensor_noise_test.cpp)
target_link_libraries(usv_autopilot_test PRIVATE usv_firmware usv_hal usv_nmea2000
                                                 usv_warnings GTest::gtest_main)
target_compile_definitions(usv_autopilot_test PRIVATE USV_SOURCE_DIR="${USV_FW_SRC_ROOT}"
                                                   USV_EXPECTED_VERSION="${PROJECT_VERSION}")
gtest_discover_tests(usv_autopilot_test PROPERTIES LABELS unit DISCOVERY_TIMEOUT 120)

# Zero heap allocations over >= 1,000 real run_tick calls: its own binary, because the
# counter replaces the global allocator.
add_executable(usv_autopilot_noalloc_test noalloc_test.cpp)
target_link_libraries(usv_autopilot_noalloc_test PRIVATE usv_firmware usv_hal usv_nmea2000
                                                         usv_test_alloc_counter usv_warnings
                                                         GTest::gtest_main)
target_compile_definitions(usv_autopilot_noalloc_test PRIVATE USV_SOURCE_DIR="${USV_FW_SRC_ROOT}")
gtest_discover_tests(usv_autopilot_noalloc_test PROPERTIES LABELS unit DISCOVERY_TIMEOUT 120)
