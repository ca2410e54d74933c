# Tests of the NMEA 2000 message layer (label unit). reference_decoder.hpp is the
# independent field reader the codec is cross-checked against.
add_executable(usv_n2k_test
  can_id_test.cpp
  golden_test.cpp
  roundtrip_test.cpp
  fast_packet_test.cpp
  proprietary_test.cpp
  candump_test.cpp
  no_alloc_test.cpp)
target_link_libraries(usv_n2k_test PRIVATE usv_nmea2000 usv_nmea2000_io usv_test_alloc_counter
                                           usv_warnings GTest::gtest_main)
gtest_discover_tests(usv_n2k_test PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
