# Offline identification from candump logs: synthetic logs written by the test, and a real
# recording (decompressed by tests/nmea2000) when xz is there.
add_executable(usv_fw_identify_test identify_log_test.cpp identify_manoeuvre_test.cpp)
target_link_libraries(usv_fw_identify_test PRIVATE usv_firmware usv_nmea2000 usv_warnings
                                                   GTest::gtest_main)
if(TARGET usv_real_n2k_data)
  add_dependencies(usv_fw_identify_test usv_real_n2k_data)
  target_compile_definitions(usv_fw_identify_test PRIVATE
    "USV_REAL_N2K_DIR=\"${CMAKE_BINARY_DIR}/tests/nmea2000/real-n2k\"")
endif()
gtest_discover_tests(usv_fw_identify_test PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
usv_unity_build(usv_fw_identify_test)

# The command line: usv-autopilot --identify on the real recording without a speed refuses
# with the reason and exit status 1 (0: a [vessel] table, 2: an unreadable file). The
# fit itself runs in every build, the cross build under qemu included (usv_fw_identify_test).
if(TARGET usv_real_n2k_data AND TARGET usv-autopilot AND NOT CMAKE_CROSSCOMPILING)
  add_test(NAME fw_identify_cli_real_log
           COMMAND sh -c "\"$0\" --identify \"$1\"; echo \"exit=$?\""
                   $<TARGET_FILE:usv-autopilot>
                   "${CMAKE_BINARY_DIR}/tests/nmea2000/real-n2k/canboat-ydnu02-raymarine-ev1.candump.log")
  set_tests_properties(fw_identify_cli_real_log PROPERTIES LABELS unit TIMEOUT 60
                       PASS_REGULAR_EXPRESSION "identify: no speed.*exit=1")
  add_test(NAME fw_identify_cli_missing_log
           COMMAND sh -c "\"$0\" --identify /nonexistent/log; echo \"exit=$?\""
                   $<TARGET_FILE:usv-autopilot>)
  set_tests_properties(fw_identify_cli_missing_log PROPERTIES LABELS unit TIMEOUT 60
                       PASS_REGULAR_EXPRESSION "exit=2")
endif()
