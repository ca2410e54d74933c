// ObstacleTracks through its own API: placement from range and bearing, the controller's
// list (mission first, then detections, carried forward on their velocity), expiry, a full
// table.
#include "usv/fw/obstacles.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "usv/control/angles.hpp"

namespace usv::fw::test::obstacles_test {
namespace {

constexpr double kPi = control::kPi;

TEST(ObstacleTracks, DetectionPlacedFromRangeAndTrueBearing) {
  BoardConfig b;
  MissionConfig m;
  ObstacleTracks t(b, m);
  FirmwareDiagnostics d;
  n2k::ObstacleDetection o;
  o.obstacle_id = 7;
  o.range_m = 10;
  o.bearing_rad = kPi / 2;  // east
  o.radius_m = 2;
  t.detected(o, 1.0, 2.0, 1000000, d);
  control::NavInput nav;
  ASSERT_EQ(t.fill(1000000, 0, nav), 1);
  EXPECT_NEAR(static_cast<double>(nav.obstacles[0].x_m), 11.0, 1e-12);
  EXPECT_NEAR(static_cast<double>(nav.obstacles[0].y_m), 2.0, 1e-12);
  EXPECT_EQ(static_cast<double>(nav.obstacles[0].radius_m), 2.0);
  EXPECT_EQ(nav.obstacles[0].id, 256u + 7u);
  EXPECT_EQ(static_cast<double>(nav.obstacles[0].lambda0), b.perception_safety_factor);
  EXPECT_EQ(nav.obstacle_count, 1);
}

TEST(ObstacleTracks, MissionFirstThenDetectionsMovedToNow) {
  BoardConfig b;
  MissionConfig m;
  m.obstacle_count = 1;
  m.obstacles[0].x_m = 5;
  m.obstacles[0].y_m = 6;
  m.obstacles[0].diameter_m = 4;
  m.obstacles[0].vx_mps = 1;
  m.obstacles[0].safety_factor = 3;
  m.obstacles[0].eta = 7;
  ObstacleTracks t(b, m);
  FirmwareDiagnostics d;
  n2k::ObstacleDetection o;
  o.obstacle_id = 1;
  o.range_m = 10;
  o.bearing_rad = 0;  // north
  o.radius_m = 1;
  t.detected(o, 0, 0, 2000000, d);
  n2k::ObstacleVelocity v;
  v.obstacle_id = 1;
  v.velocity_north_mps = -0.5;
  t.velocity(v);
  control::NavInput nav;
  ASSERT_EQ(t.fill(2500000, 500000, nav), 2);
  // The mission's: 2 s since start at 1 m/s east; radius half the diameter.
  EXPECT_NEAR(static_cast<double>(nav.obstacles[0].x_m), 7.0, 1e-12);
  EXPECT_EQ(static_cast<double>(nav.obstacles[0].radius_m), 2.0);
  EXPECT_EQ(nav.obstacles[0].id, 0u);
  EXPECT_EQ(static_cast<double>(nav.obstacles[0].lambda0), 3.0);
  // The detection: 0.5 s since reception at 0.5 m/s south.
  EXPECT_NEAR(static_cast<double>(nav.obstacles[1].y_m), 9.75, 1e-12);
  EXPECT_EQ(nav.obstacles[1].id, 257u);
}

TEST(ObstacleTracks, ExpiredAfterTheTimeout) {
  BoardConfig b;
  MissionConfig m;
  ObstacleTracks t(b, m);
  FirmwareDiagnostics d;
  n2k::ObstacleDetection o;
  o.range_m = 5;
  t.detected(o, 0, 0, 1000000, d);
  control::NavInput nav;
  t.expire(1000000 + b.obstacle_timeout_us);
  EXPECT_EQ(t.fill(1000000 + b.obstacle_timeout_us, 0, nav), 1);
  t.expire(1000001 + b.obstacle_timeout_us);
  EXPECT_EQ(t.fill(1000001 + b.obstacle_timeout_us, 0, nav), 0);
}

TEST(ObstacleTracks, FullTableDropsAndCounts) {
  BoardConfig b;
  MissionConfig m;
  ObstacleTracks t(b, m);
  FirmwareDiagnostics d;
  n2k::ObstacleDetection o;
  o.range_m = 5;
  for (std::size_t i = 0; i < kMaxObstacles + 2; ++i) {
    o.obstacle_id = static_cast<std::uint8_t>(i);
    t.detected(o, 0, 0, 1000000, d);
  }
  EXPECT_EQ(d.obstacles_dropped_full, 2u);
  control::NavInput nav;
  EXPECT_EQ(t.fill(1000000, 0, nav), static_cast<int>(kMaxObstacles));
  // A known id is updated in place, not dropped.
  o.obstacle_id = 3;
  o.range_m = 8;
  t.detected(o, 0, 0, 1080000, d);
  EXPECT_EQ(d.obstacles_dropped_full, 2u);
}

}  // namespace
}  // namespace usv::fw::test::obstacles_test
