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

if(USV_FW_AVAILABLE AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/autopilot/CMakeLists.txt")
  add_subdirectory(autopilot)
endif()
