# Tests of firmware/config (board and mission files). Added by tests/firmware/CMakeLists.txt.
add_executable(usv_fw_config_test board_config_test.cpp mission_config_test.cpp bounded_file_test.cpp
                                  hostile_files_test.cpp traffic_config_test.cpp)
target_link_libraries(usv_fw_config_test PRIVATE usv_fw_config usv_control usv_warnings
                                                 GTest::gtest_main)
target_include_directories(usv_fw_config_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
usv_unity_build(usv_fw_config_test)
# The shipped boards/ and sim_host/scenarios/ files are read from the source tree.
get_filename_component(USV_FW_CONFIG_SRC_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/../../.." ABSOLUTE)
target_compile_definitions(usv_fw_config_test PRIVATE USV_SOURCE_DIR="${USV_FW_CONFIG_SRC_ROOT}")
if(CMAKE_CROSSCOMPILING)
  # Under qemu-user one process start costs ~0.5 s: run the 170 cases as one ctest test
  # (~7 s) instead of 170 emulator launches (~90 s).
  add_test(NAME usv_fw_config_test COMMAND usv_fw_config_test)
  set_tests_properties(usv_fw_config_test PROPERTIES LABELS unit TIMEOUT 300)
else()
  gtest_discover_tests(usv_fw_config_test PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
endif()

# The real executable refuses a bad file: non-zero exit, the key and range on stderr, and
# (checked by the script) nothing else started. Only where fwloop's usv-autopilot exists.
if(TARGET usv-autopilot)
  foreach(case board_range board_missing mission_range mission_unknown missing_file board_not_a_file
               board_directory mission_unstable good_files)
    add_test(NAME fw_config_cli_${case}
             COMMAND ${CMAKE_COMMAND}
                     -DEXE=$<TARGET_FILE:usv-autopilot>
                     "-DEMULATOR=${CMAKE_CROSSCOMPILING_EMULATOR}"
                     -DSRC=${USV_FW_CONFIG_SRC_ROOT}
                     -DWORK=${CMAKE_CURRENT_BINARY_DIR}/cli_${case}
                     -DCASE=${case}
                     -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_bad_file.cmake)
    set_tests_properties(fw_config_cli_${case} PROPERTIES LABELS unit TIMEOUT 60)
  endforeach()
endif()
