# Tests of firmware/: unit (modes, failsafes, trust, outputs, replay, zero heap over the
# real run_tick), vcan (the real usv-autopilot against a scripted peer), bench.
if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/config/CMakeLists.txt")
  add_subdirectory(config)
endif()

if(NOT TARGET usv_fw_core)
  return()
endif()
file(GLOB USV_FW_CORE_TESTS CONFIGURE_DEPENDS core/*_test.cpp)
if(USV_FW_CORE_TESTS)
add_executable(usv_fw_core_test ${USV_FW_CORE_TESTS})
target_link_libraries(usv_fw_core_test PRIVATE usv_fw_core usv_warnings GTest::gtest_main)
gtest_discover_tests(usv_fw_core_test PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
endif()

if(TARGET usv_firmware)
  add_subdirectory(autopilot)
  add_subdirectory(stages)
  add_subdirectory(identify)
  add_subdirectory(reliability)
  if(TARGET usv-autopilot AND TARGET usv_hal_socketcan AND NOT CMAKE_CROSSCOMPILING
     AND USV_BUILD_VCAN_TESTS)
    add_subdirectory(vcan)
  endif()
  if(USV_BUILD_BENCH AND TARGET benchmark::benchmark AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt")
    add_subdirectory(bench)
  endif()
endif()
