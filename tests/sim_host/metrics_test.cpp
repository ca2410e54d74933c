// Path geometry and metrics on synthetic trajectories with known answers.
#include "usv/sim/metrics.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "usv/sim/path.hpp"

namespace usv::sim {
namespace {

TEST(Path, SignedCrossTrackErrorAndCourse) {
  const std::vector<Waypoint> r = {{0, 0}, {0, 100}, {100, 100}};
  PathError e = path_error(r, 2.0, 50.0);  // east of a northbound leg = starboard
  EXPECT_NEAR(e.xte_m, 2.0, 1e-12);
  EXPECT_NEAR(e.course_rad, 0.0, 1e-12);
  e = path_error(r, 50.0, 97.0);  // south of an eastbound leg = starboard
  EXPECT_NEAR(e.xte_m, 3.0, 1e-12);
  EXPECT_NEAR(e.course_rad, 3.14159265358979 / 2, 1e-12);
  EXPECT_NEAR(e.along_m, 150.0, 1e-9);
  e = path_error(r, -1.0, 10.0);
  EXPECT_NEAR(e.xte_m, -1.0, 1e-12);
}

TEST(Metrics, KnownValues) {
  Scenario sc;
  sc.route.waypoints = {{0, 0}, {0, 100}};
  sc.obstacles.push_back(ObstacleSpec{0.0, 50.0, 4.0, 5.0, 1.0, 0.001, 0.0, 0.0});
  std::vector<TrajectoryRow> rows;
  // 100 s north along x = 3 sin(...) with a rudder square wave of period 20 s at +-30 deg.
  for (int i = 0; i <= 1000; ++i) {
    TrajectoryRow r;
    r.t_s = i * 0.1;
    r.y_m = r.t_s;  // 1 m/s
    r.x_m = (r.y_m > 40 && r.y_m < 60) ? 3.0 : 0.0;
    r.xte_m = r.x_m;
    r.rudder_deg = (static_cast<int>(r.t_s / 10.0) % 2 == 0) ? 30.0 : -30.0;
    rows.push_back(r);
  }
  const Metrics m = compute_metrics(sc, rows, 1e9, FirmwareFigures{});
  EXPECT_NEAR(m.min_clearance_m, 1.0, 1e-9);  // 3 m abeam of a 2 m-radius obstacle
  EXPECT_FALSE(m.collided);
  EXPECT_NEAR(m.max_abs_xte_m, 3.0, 1e-12);
  EXPECT_TRUE(m.goal_reached);
  EXPECT_NEAR(m.time_to_goal_s, 97.0, 1e-9);
  EXPECT_NEAR(m.rudder_saturation_fraction, 1.0, 1e-12);
  EXPECT_NEAR(m.rudder_reversals_per_min, 9.0 / (100.0 / 60.0), 1e-9);
  EXPECT_NEAR(m.xte_after_obstacles_max_m, 0.0, 1e-12);  // beyond y = 70 the path is held
  const Metrics hit = compute_metrics(sc, rows, 0.1, FirmwareFigures{});
  EXPECT_TRUE(hit.collided);
}

}  // namespace
}  // namespace usv::sim
