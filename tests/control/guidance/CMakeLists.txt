# Tests of guidance, geodesy, risk, current estimate and TrackController (guidance helper).
#   usv_guidance_test      unit;control       geometry, fields, side rule, observer, geodesy,
#                                              the turn-back hold on the rudder order
#   usv_track_ctrl_test    unit;control       TrackController contract: statuses, no heap,
#                                              risk reaching the rudder
#   usv_heading_filter_test unit;control      HeadingFilter: discretisation, recursion and
#                                              Riccati vs references, NaN, gates, no heap,
#                                              noisy closed loop
#   usv_closed_loop_test   closedloop;control paper scenarios 1-3 and the extra cases on an
#                                              RK4 Nomoto plant at 1, 2 and 4 m/s
include(GoogleTest)

add_executable(usv_guidance_test
  geodesy_test.cpp guidance_test.cpp risk_test.cpp current_test.cpp rudder_hold_test.cpp)
target_link_libraries(usv_guidance_test PRIVATE usv_control usv_warnings GTest::gtest_main)
target_compile_definitions(usv_guidance_test PRIVATE USV_ROUNDS_AS_WRITTEN=${USV_ROUNDS_AS_WRITTEN})
gtest_discover_tests(usv_guidance_test PROPERTIES LABELS "unit;control" DISCOVERY_TIMEOUT 120)
usv_unity_build(usv_guidance_test)

if(EXISTS "${PROJECT_SOURCE_DIR}/control/include/usv/control/mpc.hpp"
   AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/closed_loop_test.cpp")
  add_executable(usv_track_ctrl_test track_controller_test.cpp)
  target_link_libraries(usv_track_ctrl_test PRIVATE usv_control usv_warnings
                        usv_test_alloc_counter GTest::gtest_main)
  # GCC 12 for aarch64 reports a negative subscript into the speed table through an inlined
  # accessor (-Warray-bounds) on a path where the index is clamped: a false positive in
  # this test's code only; the controller's own headers keep the warning.
  set_property(SOURCE track_controller_test.cpp APPEND PROPERTY COMPILE_OPTIONS
               -Wno-array-bounds)
  gtest_discover_tests(usv_track_ctrl_test PROPERTIES LABELS "unit;control" DISCOVERY_TIMEOUT 120)

  add_executable(usv_heading_filter_test heading_filter_test.cpp)
  target_link_libraries(usv_heading_filter_test PRIVATE usv_control usv_warnings
                        usv_test_alloc_counter GTest::gtest_main)
  gtest_discover_tests(usv_heading_filter_test PROPERTIES LABELS "unit;control"
                       DISCOVERY_TIMEOUT 120)

  add_executable(usv_closed_loop_test closed_loop_test.cpp)
  target_link_libraries(usv_closed_loop_test PRIVATE usv_control usv_warnings GTest::gtest_main)
  gtest_discover_tests(usv_closed_loop_test PROPERTIES LABELS "closedloop;control"
                       DISCOVERY_TIMEOUT 120)
endif()

# The metrics sweep behind the default horizons (run by hand; not a test).
if(USV_BUILD_DEV_TOOLS AND EXISTS "${PROJECT_SOURCE_DIR}/control/include/usv/control/mpc.hpp")
  add_executable(usv_closed_loop_sweep closed_loop_sweep.cpp)
  target_link_libraries(usv_closed_loop_sweep PRIVATE usv_control usv_warnings)
endif()
