# Unit tests of the autopilot's stages, each through its own API (no Autopilot, no bus).
add_executable(usv_fw_stages_test
  bus_date_test.cpp
  command_guard_test.cpp
  frame_router_test.cpp
  heading_reference_test.cpp
  identify_mode_test.cpp
  lockstep_bus_test.cpp
  magnetic_variation_test.cpp
  nav_estimate_test.cpp
  obstacles_test.cpp
  plausibility_test.cpp
  publisher_test.cpp
  receive_filters_test.cpp
  requests_test.cpp
  rudder_order_test.cpp
  scan_report_test.cpp
  source_disagreement_test.cpp
  steering_rejoin_test.cpp
  sensor_inputs_test.cpp
  supervisor_test.cpp
  traffic_obstacles_test.cpp
  traffic_watch_test.cpp
  variation_role_test.cpp)
target_link_libraries(usv_fw_stages_test PRIVATE usv_firmware usv_hal usv_nmea2000 usv_warnings
                                                 GTest::gtest_main)
gtest_discover_tests(usv_fw_stages_test PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)

# The real recordings, decompressed by tests/nmea2000 (when xz is there).
if(TARGET usv_real_n2k_data)
  add_dependencies(usv_fw_stages_test usv_real_n2k_data)
  target_compile_definitions(usv_fw_stages_test
                             PRIVATE "USV_REAL_N2K_DIR=\"${CMAKE_BINARY_DIR}/tests/nmea2000/real-n2k\"")
endif()

# The AIS target table (its own executable: it links the allocation counter).
add_executable(usv_fw_ais_test ais_targets_test.cpp)
target_link_libraries(usv_fw_ais_test PRIVATE usv_firmware usv_test_alloc_counter usv_warnings
                                              GTest::gtest_main)
gtest_discover_tests(usv_fw_ais_test PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
# ... and fed with the AIS messages of a real recording (decompressed by tests/nmea2000),
# directly and through the frame dispatch and the traffic stage.
if(TARGET usv_real_n2k_data)
  target_sources(usv_fw_ais_test PRIVATE ais_targets_real_test.cpp traffic_real_test.cpp)
  add_dependencies(usv_fw_ais_test usv_real_n2k_data)
  target_link_libraries(usv_fw_ais_test PRIVATE usv_nmea2000_io usv_test_canboat_fixture)
  target_compile_definitions(usv_fw_ais_test PRIVATE
    "USV_REAL_N2K_DIR=\"${CMAKE_BINARY_DIR}/tests/nmea2000/real-n2k\"")
endif()

# Each file's fixtures (a Rig of its own in most) are in a namespace named after the file,
# so that a batch of the unity build never sees two of them in one scope.
usv_unity_build(usv_fw_stages_test usv_fw_ais_test)
