# Tests of sim_host/: plant against closed forms, RK4 order, scenario validation (unit);
# every shipped scenario in lock-step over the loopback bus (closedloop); the paper
# scenarios host-in-the-loop over a real vcan (vcan).
add_executable(usv_sim_unit_test
  plant_test.cpp
  scenario_test.cpp
  world_test.cpp
  metrics_test.cpp)
target_link_libraries(usv_sim_unit_test PRIVATE usv_sim usv_warnings GTest::gtest_main)
target_compile_definitions(usv_sim_unit_test PRIVATE
  USV_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/sim_host/scenarios")
gtest_discover_tests(usv_sim_unit_test PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
