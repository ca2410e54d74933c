// Closed loop at control level: TrackController on an RK4 Nomoto plant (perfect sensors,
// exact position, rate-limited servo) in the paper's scenarios 1-3 (paper-notes table,
// angles converted with compass_from_paper_rad) and the extra cases, at 1, 2 and 4 m/s.
#include <gtest/gtest.h>

#include <cstdio>

#include "closed_loop_harness.hpp"

namespace {
using namespace usv::control;
using namespace usv::control::test;

const double kRate = deg2rad(40.0);

void expect_common(const Metrics& m, const char* what) {
  EXPECT_GE(m.not_ok, 0) << what;                         // configured and a path set
  EXPECT_LE(m.max_cmd_rate_radps, kRate + 1e-6) << what;  // the QP's rate bound
  EXPECT_LE(m.max_rudder_rate_radps, kRate + 1e-6) << what;
  EXPECT_EQ(m.fallbacks, 0) << what;
  EXPECT_EQ(m.uncertified, 0) << what;
  EXPECT_LT(m.saturation_pct, 25.0) << what;
  EXPECT_LT(m.reversals_per_min, 10.0) << what;  // no limit cycle
}

template <int Np, int Nc>
void check_obstacle_case(const Scenario& sc, double v, int expected_side) {
  const Metrics m = run_closed_loop<Np, Nc>(sc, default_config(v));
  char what[128];
  std::snprintf(what, sizeof what, "%s Np=%d Nc=%d v=%.0f", sc.name, Np, Nc, v);
  print_metrics(stdout, what, m);
  expect_common(m, what);
  EXPECT_GE(m.min_clearance_m, 1.0) << what;
  EXPECT_LT(m.final_abs_xte_m, 0.5) << what;  // back on the path
  EXPECT_TRUE(m.arrived) << what;
  if (expected_side != 0) {
    EXPECT_EQ(m.first_sigma_sign, expected_side) << what;
  }
}

class Speeds : public ::testing::TestWithParam<double> {};

TEST_P(Speeds, Scenario1ReachesTheTarget) {
  const double v = GetParam();
  const Metrics m = run_closed_loop<60, 10>(scenario1(v), default_config(v));
  print_metrics(stdout, "scenario1", m);
  expect_common(m, "scenario1");
  ASSERT_TRUE(m.arrived);
  EXPECT_LE(m.arrival_distance_m, 2.0 + 0.1);  // arrival radius (one tick of travel slack)
  EXPECT_LT(m.final_abs_xte_m, 0.5);
}

TEST_P(Speeds, Scenario2PassesTheObstacleToStarboardAndReturns) {
  check_obstacle_case<60, 10>(scenario2(GetParam()), GetParam(), +1);
}

TEST_P(Speeds, Scenario3PassesBothObstaclesAndReturns) {
  check_obstacle_case<60, 10>(scenario3(GetParam()), GetParam(), +1);
}

TEST_P(Speeds, Scenarios2And3WithTheLongerHorizon) {
  check_obstacle_case<80, 10>(scenario2(GetParam()), GetParam(), +1);
  check_obstacle_case<80, 10>(scenario3(GetParam()), GetParam(), +1);
}

TEST_P(Speeds, OnPathObstacleDeadlockIsResolvedToStarboard) {
  check_obstacle_case<60, 10>(scenario_on_path(GetParam()), GetParam(), +1);
}

TEST_P(Speeds, MovingCrossingObstacleIsAvoided) {
  check_obstacle_case<60, 10>(scenario_crossing(GetParam()), GetParam(), 0);
}

TEST_P(Speeds, CrossCurrentLeavesNoSteadyOffset) {
  const double v = GetParam();
  Scenario sc = scenario_cross_current(v, 0.4);
  sc.stop_on_arrival = false;
  const Metrics m = run_closed_loop<60, 10>(sc, default_config(v));
  print_metrics(stdout, "cross-current", m);
  expect_common(m, "cross-current");
  EXPECT_LT(m.final_abs_xte_m, 0.05);
  EXPECT_NEAR(m.final_drift_mps, -0.4, 0.02);  // pushes north = to port of an eastbound track
}

TEST_P(Speeds, HeadingHoldLineCompensatesTheCurrentToo) {
  const double v = GetParam();
  const Metrics m =
      run_closed_loop<60, 10>(scenario_heading_hold_current(v, 0.3), default_config(v));
  print_metrics(stdout, "heading-hold-current", m);
  expect_common(m, "heading-hold-current");
  EXPECT_LT(m.final_abs_xte_m, 0.05);
  EXPECT_NEAR(m.final_drift_mps, -0.3, 0.02);
}

INSTANTIATE_TEST_SUITE_P(OneTwoFour, Speeds, ::testing::Values(1.0, 2.0, 4.0));

TEST(ClosedLoop, ThePapersOutputSelectionCollides) {
  // Paper-notes item 1, reproduced: with y = [r, psi_bar, e] (T = 0) the obstacle has no
  // effect on the rudder and the vessel tracks straight through it.
  TrackControllerConfig c = default_config(2.0);
  c.output = OutputSelection::kPaperRUpsiE;
  const Metrics m = run_closed_loop<60, 10>(scenario2(2.0), c);
  print_metrics(stdout, "paper-output scenario2", m);
  EXPECT_LT(m.min_clearance_m, 0.0);
}

}  // namespace
