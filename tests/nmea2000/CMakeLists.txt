# Tests of the NMEA 2000 message layer (label unit). reference_decoder.hpp is the
# independent field reader the codec is cross-checked against.
add_executable(usv_n2k_test
  can_id_test.cpp
  golden_test.cpp
  roundtrip_test.cpp
  fast_packet_test.cpp
  proprietary_test.cpp
  candump_test.cpp
  magnetic_variation_test.cpp
  product_info_test.cpp
  no_alloc_test.cpp
  ais_test.cpp
  fields_test.cpp)
# fields_test.cpp reads the codecs' private bit-field helpers.
target_include_directories(usv_n2k_test PRIVATE ${PROJECT_SOURCE_DIR}/hal/nmea2000/src)
target_link_libraries(usv_n2k_test PRIVATE usv_nmea2000 usv_nmea2000_io usv_test_alloc_counter
                                           usv_warnings GTest::gtest_main)
gtest_discover_tests(usv_n2k_test PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)

# 129283 as canboat's analyzer decoded the autopilot's frames (tests/data/canboat-xte).
add_executable(usv_n2k_xte_canboat_test xte_canboat_test.cpp)
target_compile_definitions(
  usv_n2k_xte_canboat_test
  PRIVATE "USV_CANBOAT_XTE_FILE=\"${PROJECT_SOURCE_DIR}/tests/data/canboat-xte/cross-current-129283.txt\"")
target_link_libraries(usv_n2k_xte_canboat_test PRIVATE usv_nmea2000 usv_warnings GTest::gtest_main)
gtest_discover_tests(usv_n2k_xte_canboat_test PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)

# The decoders, the fast-packet assembler and the candump parser are fuzzed by the
# libFuzzer targets of tests/fuzz (scripts/fuzz.sh, the CI stage "fuzz"); their corpora
# are replayed by every build's ctest (fuzz_corpus_*).

# Recordings of real buses (tests/data/real-n2k, xz-compressed in the tree) against the
# canboat analyzer's decode of them. Decompressed into the build tree with xz (in every
# Debian base install); without xz the test reports itself skipped with the reason.
set(_real_src "${PROJECT_SOURCE_DIR}/tests/data/real-n2k")
set(_real_dir "${CMAKE_CURRENT_BINARY_DIR}/real-n2k")
find_program(USV_XZ NAMES xz)
if(USV_XZ)
  file(GLOB _real_xz CONFIGURE_DEPENDS "${_real_src}/*.xz")
  set(_real_out "")
  foreach(_xz ${_real_xz})
    get_filename_component(_name "${_xz}" NAME)
    string(REGEX REPLACE "\\.xz$" "" _name "${_name}")
    add_custom_command(
      OUTPUT "${_real_dir}/${_name}"
      COMMAND "${CMAKE_COMMAND}" -E make_directory "${_real_dir}"
      COMMAND sh -c "\"$0\" -dc \"$1\" > \"$2\"" "${USV_XZ}" "${_xz}" "${_real_dir}/${_name}"
      DEPENDS "${_xz}"
      COMMENT "Decompressing ${_name}"
      VERBATIM)
    list(APPEND _real_out "${_real_dir}/${_name}")
  endforeach()
  add_custom_target(usv_real_n2k_data DEPENDS ${_real_out})
  add_executable(usv_n2k_real_bus_test real_bus_test.cpp product_info_real_test.cpp ais_real_test.cpp)
  add_dependencies(usv_n2k_real_bus_test usv_real_n2k_data)
  target_compile_definitions(usv_n2k_real_bus_test PRIVATE "USV_REAL_N2K_DIR=\"${_real_dir}\"")
  target_link_libraries(usv_n2k_real_bus_test PRIVATE usv_nmea2000 usv_nmea2000_io usv_warnings
                                                      usv_test_canboat_fixture GTest::gtest_main)
  gtest_discover_tests(usv_n2k_real_bus_test PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
else()
  add_test(NAME n2k_real_bus COMMAND "${CMAKE_COMMAND}" -E echo
                                     "n2k_real_bus SKIPPED: xz not found (apt-get install xz-utils)")
  set_tests_properties(n2k_real_bus PROPERTIES LABELS unit SKIP_REGULAR_EXPRESSION "SKIPPED")
endif()

usv_unity_build(usv_n2k_test)
if(TARGET usv_n2k_real_bus_test)
  usv_unity_build(usv_n2k_real_bus_test)
endif()
