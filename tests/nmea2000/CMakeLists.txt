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
  ais_test.cpp)
target_link_libraries(usv_n2k_test PRIVATE usv_nmea2000 usv_nmea2000_io usv_test_alloc_counter
                                           usv_warnings GTest::gtest_main)
gtest_discover_tests(usv_n2k_test PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)

# libFuzzer run (~15 s) of the decoders and the candump parser, compiled with clang++
# whatever the project compiler is (libFuzzer needs clang). Host builds only; when clang
# or its fuzzer runtime is missing the test still exists and reports itself skipped with
# the reason, so it never passes silently.
if(NOT CMAKE_CROSSCOMPILING)
  find_program(USV_CLANGXX NAMES clang++-14 clang++)
  set(_fuzz_ok FALSE)
  set(_fuzz_why "clang++ not found (apt-get install clang-14 libclang-rt-14-dev)")
  if(USV_CLANGXX)
    set(_probe_dir "${CMAKE_CURRENT_BINARY_DIR}/fuzz_probe")
    file(MAKE_DIRECTORY "${_probe_dir}")
    file(WRITE "${_probe_dir}/probe.cpp"
         "#include <cstddef>\n#include <cstdint>\n"
         "extern \"C\" int LLVMFuzzerTestOneInput(const std::uint8_t*, std::size_t) { return 0; }\n")
    execute_process(
      COMMAND "${USV_CLANGXX}" -fsanitize=fuzzer,address,undefined "${_probe_dir}/probe.cpp"
              -o "${_probe_dir}/probe"
      RESULT_VARIABLE _probe_rc OUTPUT_QUIET ERROR_QUIET)
    if(_probe_rc EQUAL 0)
      set(_fuzz_ok TRUE)
    else()
      set(_fuzz_why "${USV_CLANGXX} cannot link -fsanitize=fuzzer (install libclang-rt-14-dev)")
    endif()
  endif()

  if(_fuzz_ok)
    set(_n2k_root "${PROJECT_SOURCE_DIR}/hal/nmea2000")
    if(NOT EXISTS "${_n2k_root}")
      get_filename_component(_n2k_root "${CMAKE_CURRENT_SOURCE_DIR}/../../hal/nmea2000" ABSOLUTE)
    endif()
    file(GLOB _n2k_sources CONFIGURE_DEPENDS "${_n2k_root}/src/*.cpp")
    list(FILTER _n2k_sources EXCLUDE REGEX "candump_reader\\.cpp$")
    get_target_property(_hal_inc usv_hal_api INTERFACE_INCLUDE_DIRECTORIES)
    set(_fuzz_bin "${CMAKE_CURRENT_BINARY_DIR}/usv_n2k_fuzz")
    add_custom_command(
      OUTPUT "${_fuzz_bin}"
      COMMAND "${USV_CLANGXX}" -std=c++17 -O1 -g -fsanitize=fuzzer,address,undefined
              -Wall -Wextra -Wconversion -Wshadow -Wold-style-cast
              "-I${_n2k_root}/include" "-I${_hal_inc}"
              ${_n2k_sources} "${CMAKE_CURRENT_SOURCE_DIR}/fuzz_n2k.cpp" -o "${_fuzz_bin}"
      DEPENDS ${_n2k_sources} "${CMAKE_CURRENT_SOURCE_DIR}/fuzz_n2k.cpp"
      COMMENT "Building the NMEA 2000 libFuzzer target with ${USV_CLANGXX}"
      VERBATIM)
    add_custom_target(usv_n2k_fuzz ALL DEPENDS "${_fuzz_bin}")
    # Seed corpus in the build tree (libFuzzer adds to it): candump lines ('!' = odd first
    # byte selects the line parser) with the golden frames, so the run starts deep.
    set(_corpus "${CMAKE_CURRENT_BINARY_DIR}/fuzz_corpus")
    file(MAKE_DIRECTORY "${_corpus}")
    set(_seed_index 0)
    foreach(_seed
        "(1700000000.010000) can0 09F11223#01AE1EFF7FFF7FFD"
        "(1700000000.020000) can0 09F11323#01006A1800FFFFFF"
        "(1.000000) vcan0 123#"
        "(1700000000.030000) can0 09F10523#001500053FD1065C"
        "(0.000001) slcan0 18EAFF23#00EE00")
      file(WRITE "${_corpus}/seed${_seed_index}" "!${_seed}")
      math(EXPR _seed_index "${_seed_index} + 1")
    endforeach()
    add_test(NAME n2k_fuzz
             COMMAND "${_fuzz_bin}" -max_total_time=15 -seed=1 -rss_limit_mb=2048
                     -print_final_stats=1 "${_corpus}")
    set_tests_properties(n2k_fuzz PROPERTIES LABELS unit TIMEOUT 120)
  else()
    add_test(NAME n2k_fuzz
             COMMAND "${CMAKE_COMMAND}" -E echo "n2k_fuzz SKIPPED: ${_fuzz_why}")
    set_tests_properties(n2k_fuzz PROPERTIES LABELS unit SKIP_REGULAR_EXPRESSION "SKIPPED")
    message(STATUS "n2k fuzz test: ${_fuzz_why}")
  endif()
endif()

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
                                                      GTest::gtest_main)
  gtest_discover_tests(usv_n2k_real_bus_test PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
else()
  add_test(NAME n2k_real_bus COMMAND "${CMAKE_COMMAND}" -E echo
                                     "n2k_real_bus SKIPPED: xz not found (apt-get install xz-utils)")
  set_tests_properties(n2k_real_bus PROPERTIES LABELS unit SKIP_REGULAR_EXPRESSION "SKIPPED")
endif()
