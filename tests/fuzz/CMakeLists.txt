# Hostile input: the parsers under libFuzzer, and the firmware under a million random
# frames (docs/fuzzing.md).
#
# USV_FUZZ=ON (configure preset `fuzz`, clang only; scripts/fuzz.sh builds target usv_fuzz
# and runs each usv_fuzz_<name> for a bounded time): one libFuzzer executable per parser.
# Every other build compiles the same targets with replay_main.cpp instead of libFuzzer
# and replays the seed corpus (corpus/<name>/) and the committed crash inputs
# (regressions/<name>/) as the test fuzz_corpus_<name>.
get_filename_component(USV_FUZZ_SRC_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/../.." ABSOLUTE)

set(USV_FUZZ_NAMES candump n2k_decode fast_packet board mission scenario)
set(USV_FUZZ_LIBS_candump usv_nmea2000_io)
set(USV_FUZZ_LIBS_n2k_decode usv_nmea2000)
set(USV_FUZZ_LIBS_fast_packet usv_nmea2000)
if(USV_FUZZ)
  # The loaders alone, from their own sources: they use only control/'s headers, and
  # linking usv_fw_config / usv_sim would compile all of control/ (the MPC instances take
  # minutes under the fuzzer's instrumentation) and, for usv_sim, the firmware.
  add_library(usv_fuzz_headers INTERFACE)
  target_include_directories(usv_fuzz_headers INTERFACE "${USV_FUZZ_SRC_ROOT}/control/include")
  target_link_libraries(usv_fuzz_headers INTERFACE usv_eigen)
  file(GLOB _config_sources CONFIGURE_DEPENDS "${USV_FUZZ_SRC_ROOT}/firmware/config/src/*.cpp")
  add_library(usv_fuzz_config_loader STATIC ${_config_sources})
  target_include_directories(usv_fuzz_config_loader
                             PUBLIC "${USV_FUZZ_SRC_ROOT}/firmware/config/include")
  target_link_libraries(usv_fuzz_config_loader PUBLIC usv_fuzz_headers
                                               PRIVATE usv_tomlpp usv_warnings)
  set(USV_FUZZ_LIBS_board usv_fuzz_config_loader)
  set(USV_FUZZ_LIBS_mission usv_fuzz_config_loader)
else()
  # The config headers include control/'s tuning constants; usv_fw_config links it privately.
  set(USV_FUZZ_LIBS_board usv_fw_config usv_control)
  set(USV_FUZZ_LIBS_mission usv_fw_config usv_control)
endif()
if(USV_FUZZ OR NOT TARGET usv_sim)
  add_library(usv_fuzz_scenario_loader STATIC "${USV_FUZZ_SRC_ROOT}/sim_host/src/scenario.cpp")
  target_include_directories(usv_fuzz_scenario_loader
                             PUBLIC "${USV_FUZZ_SRC_ROOT}/sim_host/include")
  # The scenario loader reads its file through the firmware's bounded reader.
  if(USV_FUZZ)
    target_link_libraries(usv_fuzz_scenario_loader PUBLIC usv_fuzz_headers
                                                          usv_fuzz_config_loader)
  else()
    target_link_libraries(usv_fuzz_scenario_loader PUBLIC usv_control usv_fw_config)
  endif()
  target_link_libraries(usv_fuzz_scenario_loader PRIVATE usv_tomlpp usv_warnings)
  set(USV_FUZZ_LIBS_scenario usv_fuzz_scenario_loader)
else()
  set(USV_FUZZ_LIBS_scenario usv_sim)
endif()

if(USV_FUZZ)
  add_custom_target(usv_fuzz)
endif()
foreach(name ${USV_FUZZ_NAMES})
  set(_inputs "${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name}")
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name}")
    list(APPEND _inputs "${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name}")
  endif()
  if(USV_FUZZ)
    add_executable(usv_fuzz_${name} fuzz_${name}.cpp)
    target_link_options(usv_fuzz_${name} PRIVATE -fsanitize=fuzzer)
    target_link_libraries(usv_fuzz_${name} PRIVATE ${USV_FUZZ_LIBS_${name}} usv_warnings)
    add_dependencies(usv_fuzz usv_fuzz_${name})
    add_test(NAME fuzz_corpus_${name} COMMAND usv_fuzz_${name} -runs=0 ${_inputs})
  else()
    add_executable(usv_fuzz_replay_${name} fuzz_${name}.cpp replay_main.cpp)
    target_link_libraries(usv_fuzz_replay_${name} PRIVATE ${USV_FUZZ_LIBS_${name}} usv_warnings)
    usv_unity_build(usv_fuzz_replay_${name})
    add_test(NAME fuzz_corpus_${name} COMMAND usv_fuzz_replay_${name} ${_inputs})
  endif()
  set_tests_properties(fuzz_corpus_${name} PROPERTIES LABELS unit TIMEOUT 300)
endforeach()

# A million random frames through the firmware (the autopilot tests' harness): about 0.6 s
# of CPU in release, 2 s under ASan. Fewer under qemu (cross builds), where a frame costs
# ten times more or worse; the seed and the count can be changed at run time
# (USV_RANDOM_FRAMES_SEED, USV_RANDOM_FRAMES).
if(NOT USV_FUZZ AND TARGET usv_firmware)
  set(_frames 1000000)
  if(CMAKE_CROSSCOMPILING)
    set(_frames 200000)
  endif()
  add_executable(usv_random_frames_test random_frames_test.cpp)
  target_include_directories(usv_random_frames_test PRIVATE
                             "${CMAKE_CURRENT_SOURCE_DIR}/../firmware/autopilot")
  target_link_libraries(usv_random_frames_test PRIVATE usv_firmware usv_hal usv_nmea2000
                                                       usv_warnings GTest::gtest_main)
  target_compile_definitions(usv_random_frames_test PRIVATE USV_SOURCE_DIR="${USV_FUZZ_SRC_ROOT}")
  add_test(NAME random_frames_firmware COMMAND usv_random_frames_test)
  set_tests_properties(random_frames_firmware PROPERTIES LABELS unit TIMEOUT 600
                       ENVIRONMENT "USV_RANDOM_FRAMES=${_frames};USV_RANDOM_FRAMES_SEED=1")
endif()
