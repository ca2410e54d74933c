# Autopilot unit tests over a LoopbackBus with a ManualClock and a scripted peer (a small
# Nomoto vessel and its sensors on the other side of the bus).
get_filename_component(USV_FW_SRC_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/../../.." ABSOLUTE)

add_executable(usv_autopilot_test
  autopilot_test.cpp
  bus_scan_test.cpp
  failsafe_test.cpp
  identify_test.cpp
  outputs_test.cpp
  product_info_test.cpp
  replay_test.cpp
  sensor_noise_test.cpp
  traffic_test.cpp
  colreg_test.cpp
  lockstep_runner_test.cpp)
target_link_libraries(usv_autopilot_test PRIVATE usv_firmware usv_hal usv_nmea2000
                                                 usv_warnings GTest::gtest_main)
target_compile_definitions(usv_autopilot_test PRIVATE USV_SOURCE_DIR="${USV_FW_SRC_ROOT}"
                                                   USV_EXPECTED_VERSION="${PROJECT_VERSION}")
gtest_discover_tests(usv_autopilot_test PROPERTIES LABELS unit DISCOVERY_TIMEOUT 120)
usv_unity_build(usv_autopilot_test)

# --replay --engage on a real recording (tests/data/real-n2k, decompressed by tests/nmea2000).
if(TARGET usv_real_n2k_data)
  add_executable(usv_replay_engage_test replay_engage_test.cpp)
  add_dependencies(usv_replay_engage_test usv_real_n2k_data)
  target_link_libraries(usv_replay_engage_test PRIVATE usv_firmware usv_hal usv_nmea2000
                                                       usv_warnings GTest::gtest_main)
  target_compile_definitions(
    usv_replay_engage_test PRIVATE USV_SOURCE_DIR="${USV_FW_SRC_ROOT}"
                                   "USV_REAL_N2K_DIR=\"${CMAKE_BINARY_DIR}/tests/nmea2000/real-n2k\"")
  gtest_discover_tests(usv_replay_engage_test PROPERTIES LABELS unit DISCOVERY_TIMEOUT 120)
  # --scan's product information against canboat's decode of the recordings' 126996/126998.
  add_executable(usv_bus_scan_real_test bus_scan_real_test.cpp)
  add_dependencies(usv_bus_scan_real_test usv_real_n2k_data)
  target_link_libraries(usv_bus_scan_real_test PRIVATE usv_firmware usv_hal usv_nmea2000 usv_nmea2000_io
                                                       usv_test_canboat_fixture usv_warnings
                                                       GTest::gtest_main)
  target_compile_definitions(
    usv_bus_scan_real_test
    PRIVATE "USV_REAL_N2K_DIR=\"${CMAKE_BINARY_DIR}/tests/nmea2000/real-n2k\"")
  gtest_discover_tests(usv_bus_scan_real_test PROPERTIES LABELS unit DISCOVERY_TIMEOUT 120)
endif()

# Zero heap allocations over >= 1,000 real run_tick calls: its own binary, because the
# counter replaces the global allocator.
add_executable(usv_autopilot_noalloc_test noalloc_test.cpp)
target_link_libraries(usv_autopilot_noalloc_test PRIVATE usv_firmware usv_hal usv_nmea2000
                                                         usv_test_alloc_counter usv_warnings
                                                         GTest::gtest_main)
target_compile_definitions(usv_autopilot_noalloc_test PRIVATE USV_SOURCE_DIR="${USV_FW_SRC_ROOT}")
gtest_discover_tests(usv_autopilot_noalloc_test PROPERTIES LABELS unit DISCOVERY_TIMEOUT 120)

# The identified [vessel] table handed over by the tick and written after it (allocation
# counter: its own binary).
add_executable(usv_identify_file_test identify_file_test.cpp)
target_link_libraries(usv_identify_file_test PRIVATE usv_firmware usv_hal usv_nmea2000
                                                     usv_test_alloc_counter usv_warnings
                                                     GTest::gtest_main)
target_compile_definitions(usv_identify_file_test PRIVATE USV_SOURCE_DIR="${USV_FW_SRC_ROOT}")
gtest_discover_tests(usv_identify_file_test PROPERTIES LABELS unit DISCOVERY_TIMEOUT 120)

# Tests replaying the hostile-input reproductions of tests/data/reliability (xz in the tree,
# decompressed into the build tree; without xz the test reports itself skipped). One
# decompression rule per log, shared by the tests that use it.
find_program(USV_XZ NAMES xz)
set(_rel_src "${PROJECT_SOURCE_DIR}/tests/data/reliability")
set(_rel_dir "${CMAKE_CURRENT_BINARY_DIR}/reliability")
# usv_reliability_replay_test(TARGET SOURCE SKIP_NAME LOG...)
function(usv_reliability_replay_test target source skip_name)
  if(NOT USV_XZ)
    add_test(NAME ${skip_name} COMMAND "${CMAKE_COMMAND}" -E echo
                                       "${skip_name} SKIPPED: xz not found (apt-get install xz-utils)")
    set_tests_properties(${skip_name} PROPERTIES LABELS unit SKIP_REGULAR_EXPRESSION "SKIPPED")
    return()
  endif()
  set(outs "")
  foreach(name ${ARGN})
    add_custom_command(
      OUTPUT "${_rel_dir}/${name}"
      COMMAND "${CMAKE_COMMAND}" -E make_directory "${_rel_dir}"
      COMMAND sh -c "\"$0\" -dc \"$1\" > \"$2\"" "${USV_XZ}" "${_rel_src}/${name}.xz"
              "${_rel_dir}/${name}"
      DEPENDS "${_rel_src}/${name}.xz"
      COMMENT "Decompressing ${name}"
      VERBATIM)
    list(APPEND outs "${_rel_dir}/${name}")
  endforeach()
  add_custom_target(${target}_data DEPENDS ${outs})
  add_executable(${target} ${source})
  add_dependencies(${target} ${target}_data)
  target_link_libraries(${target} PRIVATE usv_firmware usv_hal usv_nmea2000 usv_warnings
                                          GTest::gtest_main)
  target_compile_definitions(${target} PRIVATE USV_SOURCE_DIR="${USV_FW_SRC_ROOT}"
                                               USV_RELIABILITY_DIR="${_rel_dir}")
  gtest_discover_tests(${target} PROPERTIES LABELS unit DISCOVERY_TIMEOUT 120)
endfunction()

# Sensor plausibility.
usv_reliability_replay_test(usv_nav_replay_test nav_replay_test.cpp nav_replay
  gps_one_glitch_5km.log gps_glitch_then_standby_track.log heading_flip180.log)
# Line reading and replay time.
usv_reliability_replay_test(usv_replay_hostile_test replay_hostile_test.cpp replay_hostile
  hidden_frame_in_comment.log noengage.log epoch_gap.log future_timestamp.log far_fix.log
  near_fix.log)
