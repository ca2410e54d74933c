// Steering's rejoin course (rejoin_course_rad) against what rejoin() then steers: the COLREG
// release is judged on it, so it must be the course of the line the controller is given,
// from the same position, without changing anything itself. The reference course is
// computed here from the route's geometry (the point kRejoinAheadFactor x the cross-track
// distance ahead on the leg left), not by Steering.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>

#include "stage_fixtures.hpp"
#include "usv/control/angles.hpp"
#include "usv/fw/steering.hpp"

namespace usv::fw::test {
namespace {

constexpr double kDeg = control::kPi / 180.0;

struct SteeringRig {
  SteeringRig() {
    mission.waypoints[0] = {0.0, 0.0};
    mission.waypoints[1] = {0.0, 200.0};
    mission.waypoint_count = 2;
    board.vessel_K_per_s = 0.6463;  // the simulator board's hull (boards/host-sim)
    board.vessel_T_s = 1.0674;
    board.nominal_speed_mps = 2.0;
    board.rudder_limit_rad = 30.0 * kDeg;
    board.rudder_rate_limit_radps = 40.0 * kDeg;
    char why[160];
    EXPECT_EQ(make_steering(board, mission, s, why, sizeof why), SteeringInitStatus::kOk) << why;
  }
  const SteerOutput& step(double x, double y, double heading_rad, double speed = 1.0) {
    control::NavInput nav;
    nav.x_m = static_cast<control::Scalar>(x);
    nav.y_m = static_cast<control::Scalar>(y);
    nav.heading_rad = static_cast<control::Scalar>(heading_rad);
    nav.speed_mps = static_cast<control::Scalar>(speed);
    return s->step(nav);
  }
  BoardConfig board = two_source_board();
  MissionConfig mission;
  std::unique_ptr<Steering> s;
};

double angle_between(double a, double b) { return std::fabs(control::wrap_pi(a - b)); }

TEST(SteeringRejoin, TheRejoinCourseIsTheCourseOfTheLineThenSteered) {
  SteeringRig r;
  ASSERT_TRUE(r.s);
  ASSERT_TRUE(r.s->rejoin(0.0, 0.0));  // the route
  (void)r.step(0.0, 0.0, 0.0);
  EXPECT_NEAR(r.s->rejoin_course_rad(0.0, 10.0), 0.0, 1e-12);  // on the route: its leg's
  // Giving way on 80 deg, then 30 m east of the route at y = 40.
  ASSERT_TRUE(r.s->avoid(0.0, 10.0, 80.0 * kDeg));
  for (int i = 0; i < 20; ++i) (void)r.step(30.0, 40.0, 80.0 * kDeg);
  // The point 2 x 30 m ahead on the leg: (0, 100); from (30, 40), 333.4 deg.
  const double expected = control::wrap_two_pi(std::atan2(-30.0, 60.0));
  const double c = r.s->rejoin_course_rad(30.0, 40.0);
  EXPECT_NEAR(c, expected, 1e-9);
  EXPECT_DOUBLE_EQ(r.s->rejoin_course_rad(30.0, 40.0), c);  // asking changes nothing
  ASSERT_TRUE(r.s->rejoin(30.0, 40.0));
  // The line the controller steers, in the turn onto it (it follows the vessel) and after.
  const SteerOutput& o = r.step(30.0, 40.0, 80.0 * kDeg);
  EXPECT_LT(angle_between(static_cast<double>(o.track.path_angle_rad), c), 1e-5);
  // On the rejoin leg: the line chosen, not a new one from wherever the vessel is now.
  EXPECT_LT(angle_between(r.s->rejoin_course_rad(25.0, 45.0), c), 1e-12);
  const SteerOutput& o2 = r.step(25.0, 45.0, c);  // the turn ends: aimed again from here
  const double reaimed = control::wrap_two_pi(std::atan2(0.0 - 25.0, 100.0 - 45.0));
  EXPECT_LT(angle_between(static_cast<double>(o2.track.path_angle_rad), reaimed), 1e-5);
  EXPECT_LT(angle_between(r.s->rejoin_course_rad(25.0, 45.0), reaimed), 1e-12);
  // Within the capture distance: the route's leg again, as rejoin() then follows it.
  EXPECT_NEAR(r.s->rejoin_course_rad(0.5, 60.0), 0.0, 1e-12);
  ASSERT_TRUE(r.s->rejoin(0.5, 60.0));
  const SteerOutput& o3 = r.step(0.5, 60.0, 0.0);
  EXPECT_LT(angle_between(static_cast<double>(o3.track.path_angle_rad), 0.0), 1e-5);
  // Holding a heading: no route path, none.
  ASSERT_TRUE(r.s->hold_heading(0.5, 60.0, 1.0));
  EXPECT_TRUE(std::isnan(r.s->rejoin_course_rad(0.5, 60.0)));
}

}  // namespace
}  // namespace usv::fw::test
