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

# Sensor plausibility on the hostile-input reproductions (tests/data/reliability, xz in the
# tree, decompressed into the build tree; without xz the test reports itself skipped).
set(_nav_rel_src "${PROJECT_SOURCE_DIR}/tests/data/reliability")
set(_nav_rel_dir "${CMAKE_CURRENT_BINARY_DIR}/reliability")
find_program(USV_XZ NAMES xz)
if(USV_XZ)
  set(_nav_rel_out "")
  foreach(_name gps_one_glitch_5km.log gps_glitch_then_standby_track.log heading_flip180.log)
    add_custom_command(
      OUTPUT "${_nav_rel_dir}/${_name}"
      COMMAND "${CMAKE_COMMAND}" -E make_directory "${_nav_rel_dir}"
      COMMAND sh -c "\"$0\" -dc \"$1\" > \"$2\"" "${USV_XZ}" "${_nav_rel_src}/${_name}.xz"
              "${_nav_rel_dir}/${_name}"
      DEPENDS "${_nav_rel_src}/${_name}.xz"
      COMMENT "Decompressing ${_name}"
      VERBATIM)
    list(APPEND _nav_rel_out "${_nav_rel_dir}/${_name}")
  endforeach()
  add_custom_target(usv_nav_reliability_data DEPENDS ${_nav_rel_out})
  add_executable(usv_nav_replay_test nav_replay_test.cpp)
  add_dependencies(usv_nav_replay_test usv_nav_reliability_data)
  target_link_libraries(usv_nav_replay_test PRIVATE usv_firmware usv_hal usv_nmea2000
                                                    usv_warnings GTest::gtest_main)
  target_compile_definitions(usv_nav_replay_test PRIVATE USV_SOURCE_DIR="${USV_FW_SRC_ROOT}"
                                                     USV_RELIABILITY_DIR="${_nav_rel_dir}")
  gtest_discover_tests(usv_nav_replay_test PROPERTIES LABELS unit DISCOVERY_TIMEOUT 120)
else()
  add_test(NAME nav_replay COMMAND "${CMAKE_COMMAND}" -E echo
                                   "nav_replay SKIPPED: xz not found (apt-get install xz-utils)")
  set_tests_properties(nav_replay PROPERTIES LABELS unit SKIP_REGULAR_EXPRESSION "SKIPPED")
endif()

# Replay of the hostile logs in tests/data/reliability/ (decompressed at build time).
find_program(USV_XZ_RELIABILITY NAMES xz)
if(USV_XZ_RELIABILITY)
  set(_rel_src "${USV_FW_SRC_ROOT}/tests/data/reliability")
  set(_rel_dir "${CMAKE_CURRENT_BINARY_DIR}/reliability")
  set(_rel_out "")
  foreach(_name hidden_frame_in_comment.log noengage.log epoch_gap.log future_timestamp.log
                far_fix.log near_fix.log)
    add_custom_command(
      OUTPUT "${_rel_dir}/${_name}"
      COMMAND "${CMAKE_COMMAND}" -E make_directory "${_rel_dir}"
      COMMAND sh -c "\"$0\" -dc \"$1\" > \"$2\"" "${USV_XZ_RELIABILITY}" "${_rel_src}/${_name}.xz"
              "${_rel_dir}/${_name}"
      DEPENDS "${_rel_src}/${_name}.xz"
      COMMENT "Decompressing ${_name}"
      VERBATIM)
    list(APPEND _rel_out "${_rel_dir}/${_name}")
  endforeach()
  add_custom_target(usv_reliability_data DEPENDS ${_rel_out})
  add_executable(usv_replay_hostile_test replay_hostile_test.cpp)
  add_dependencies(usv_replay_hostile_test usv_reliability_data)
  target_link_libraries(usv_replay_hostile_test PRIVATE usv_firmware usv_hal usv_nmea2000
                                                        usv_warnings GTest::gtest_main)
  target_compile_definitions(usv_replay_hostile_test PRIVATE USV_SOURCE_DIR="${USV_FW_SRC_ROOT}"
                                                         USV_RELIABILITY_DIR="${_rel_dir}")
  gtest_discover_tests(usv_replay_hostile_test PROPERTIES LABELS unit DISCOVERY_TIMEOUT 120)
else()
  add_test(NAME replay_hostile COMMAND "${CMAKE_COMMAND}" -E echo
                                       "replay_hostile SKIPPED: xz not found (apt-get install xz-utils)")
  set_tests_properties(replay_hostile PROPERTIES LABELS unit SKIP_REGULAR_EXPRESSION "SKIPPED")
endif()
