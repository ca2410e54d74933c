# Offline identification from candump logs: synthetic logs written by the test, and a real
# recording (decompressed by tests/nmea2000) when xz is there.
add_executable(usv_fw_identify_test identify_log_test.cpp)
target_link_libraries(usv_fw_identify_test PRIVATE usv_firmware usv_nmea2000 usv_warnings
                                                   GTest::gtest_main)
if(TARGET usv_real_n2k_data)
  add_dependencies(usv_fw_identify_test usv_real_n2k_data)
  target_compile_definitions(usv_fw_identify_test PRIVATE
    "USV_REAL_N2K_DIR=\"${CMAKE_BINARY_DIR}/tests/nmea2000/real-n2k\"")
endif()
gtest_discover_tests(usv_fw_identify_test PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
