# Unit tests of the autopilot's stages, each through its own API (no Autopilot, no bus).
add_executable(usv_fw_stages_test
  command_guard_test.cpp
  lockstep_bus_test.cpp
  magnetic_variation_test.cpp
  nav_estimate_test.cpp
  obstacles_test.cpp
  plausibility_test.cpp
  publisher_test.cpp
  requests_test.cpp
  sensor_inputs_test.cpp
  supervisor_test.cpp)
target_link_libraries(usv_fw_stages_test PRIVATE usv_firmware usv_hal usv_nmea2000 usv_warnings
                                                 GTest::gtest_main)
gtest_discover_tests(usv_fw_stages_test PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)

