// The ranked AIS targets as the controller's moving obstacles (ObstacleTracks::fill with the
// traffic stage): a vessel we give way to is its safety domain at its dead-reckoned position
// and velocity, with the COLREG side as the side hint; a vessel we stand on for, or act for
// as the stand-on vessel, is left out until inside its domain (then, acting, to starboard,
// never to port for a vessel on our port side); one
// with no risk of collision only inside its domain; the mission's obstacles and the
// detections keep their slots first.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>

#include "../autopilot/ais_frames.hpp"
#include "usv/control/angles.hpp"
#include "usv/control/cpa.hpp"
#include "usv/fw/obstacles.hpp"
#include "usv/fw/traffic.hpp"

namespace usv::fw::test::traffic_obstacles_test {
namespace {

constexpr double kDeg = control::kPi / 180.0;
constexpr std::uint8_t kAisAddress = 60;

class Quiet final : public Logger {
 public:
  void line(const char*) noexcept override {}
};

struct Rig {
  Rig() {
    EXPECT_EQ(control::make_datum(52.0 * kDeg, 5.0 * kDeg, 0.0, datum),
              control::GeodesyStatus::kOk);
    traffic.set_datum(datum);
    own.valid = true;
    own.vy_mps = 2.0;  // north at 2 m/s from the origin
  }
  // A class A report of a vessel at local (x, y) on `course_deg` at `speed`, received now.
  void report(std::uint32_t mmsi, double x, double y, double course_deg, double speed) {
    control::GeodeticPoint g;
    ASSERT_EQ(control::local_to_geodetic(datum, x, y, g), control::GeodesyStatus::kOk);
    AisReport r;
    r.mmsi = mmsi;
    r.lat_deg = control::rad_to_deg(g.lat_rad);
    r.lon_deg = control::rad_to_deg(g.lon_rad);
    r.cog_rad = course_deg * kDeg;
    r.sog_mps = speed;
    r.heading_rad = course_deg * kDeg;
    for (const auto& f : class_a_frames(r, kAisAddress, seq)) traffic.frame(f, now_us, diag);
    seq = static_cast<std::uint8_t>((seq + 1) & 7);
  }
  int fill() {
    traffic.tick(now_us, own, 0.0, log);
    return obstacles.fill(now_us, 0, nav, &traffic);
  }
  BoardConfig board;
  MissionConfig mission;
  ObstacleTracks obstacles{board, mission};
  Traffic traffic;
  control::GeodeticDatum datum;
  OwnShip own;
  FirmwareDiagnostics diag;
  Quiet log;
  control::NavInput nav;
  std::uint64_t now_us = 10'000'000;
  std::uint8_t seq = 0;
};

TEST(TrafficObstacles, HeadOnVesselIsItsDomainWithTheStarboardHint) {
  Rig r;
  r.report(257000001, 0.0, 300.0, 180.0, 2.0);
  r.now_us += 1'000'000;  // dead-reckoned 1 s to the tick
  ASSERT_EQ(r.fill(), 1);
  ASSERT_EQ(r.traffic.decision(0).encounter, control::Encounter::kHeadOn);
  const control::Obstacle& o = r.nav.obstacles[0];
  EXPECT_EQ(o.id, 0x8000'0000u | 257000001u);
  EXPECT_NEAR(static_cast<double>(o.x_m), 0.0, 0.05);
  EXPECT_NEAR(static_cast<double>(o.y_m), 298.0, 0.05);
  EXPECT_NEAR(static_cast<double>(o.vx_mps), 0.0, 1e-3);
  EXPECT_NEAR(static_cast<double>(o.vy_mps), -2.0, 1e-3);
  // The default size (15 m x 5 m, no static data yet), the clearance and the speed margin.
  const double domain = 20.0 + std::hypot(15.0, 5.0) + 2.0 * 3.0;
  EXPECT_NEAR(static_cast<double>(o.radius_m), domain, 1e-3);
  EXPECT_NEAR(static_cast<double>(o.lambda0), ObstacleTracks::kAisLambda0, 1e-6);
  EXPECT_EQ(o.side_hint, +1);
  EXPECT_EQ(control::validate(o), control::ObstacleStatus::kOk);
  EXPECT_EQ(r.nav.obstacle_count, 1);
}

TEST(TrafficObstacles, StandOnVesselLeftOutUntilWeMustActThenStarboard) {
  // Crossing from our port side, on a collision course 75 s out: we stand on.
  Rig far;
  far.report(257000002, -150.0, 150.0, 90.0, 2.0);
  EXPECT_EQ(far.fill(), 0);
  ASSERT_EQ(far.traffic.count(), 1u);
  EXPECT_EQ(far.traffic.decision(0).encounter, control::Encounter::kCrossingStandOn);
  EXPECT_EQ(far.traffic.decision(0).role, control::ColregRole::kStandOn);
  // The same vessel 12.5 s out, not having given way: we act, to starboard.
  Rig near;
  near.report(257000002, -25.0, 25.0, 90.0, 2.0);
  ASSERT_EQ(near.fill(), 1);
  EXPECT_EQ(near.traffic.decision(0).role, control::ColregRole::kStandOnActing);
  EXPECT_EQ(near.nav.obstacles[0].side_hint, +1);
}

TEST(TrafficObstacles, StandOnActionLeavesTheVesselOutUntilInsideItsDomain) {
  // Crossing from port 20 s out (56.6 m, outside its 41.8 m domain), not having given way:
  // we act, and the avoidance leg's course does it; the MPC does not also repel from it.
  Rig acting;
  acting.report(257000004, -40.0, 40.0, 90.0, 2.0);
  EXPECT_EQ(acting.fill(), 0);
  ASSERT_EQ(acting.traffic.count(), 1u);
  EXPECT_EQ(acting.traffic.decision(0).role, control::ColregRole::kStandOnActing);
  EXPECT_GT(static_cast<double>(acting.traffic.target(0).cpa.range_m),
            acting.traffic.target(0).domain_radius_m);
  // Inside its domain it repels, with the starboard hint.
  acting.now_us += 9'000'000;  // both dead-reckoned 9 s: 31 m apart
  acting.own.y_m = 18.0;
  ASSERT_EQ(acting.fill(), 1);
  EXPECT_LT(static_cast<double>(acting.traffic.target(0).cpa.range_m),
            acting.traffic.target(0).domain_radius_m);
  EXPECT_EQ(acting.nav.obstacles[0].side_hint, +1);
}

TEST(TrafficObstacles, NoRiskVesselOnlyInsideItsDomainWithNoHint) {
  Rig opening;
  opening.report(257000003, 30.0, 0.0, 90.0, 2.0);  // abeam, 30 m, moving away
  ASSERT_EQ(opening.fill(), 1);
  EXPECT_EQ(opening.traffic.decision(0).encounter, control::Encounter::kNone);
  EXPECT_EQ(opening.nav.obstacles[0].side_hint, 0);
  Rig away;
  away.report(257000003, 200.0, 0.0, 90.0, 2.0);
  EXPECT_EQ(away.fill(), 0);
  EXPECT_EQ(away.traffic.count(), 1u);
}

TEST(TrafficObstacles, MissionObstaclesKeepTheirSlotsAndHintsAreReset) {
  Rig r;
  r.report(257000001, 0.0, 300.0, 180.0, 2.0);
  ASSERT_EQ(r.fill(), 1);
  EXPECT_EQ(r.nav.obstacles[0].side_hint, +1);
  // A mission with the controller's every slot: the vessel gets none, and the slot it had
  // carries no stale hint.
  r.mission.obstacle_count = static_cast<std::size_t>(control::kMaxObstacles);
  for (std::size_t i = 0; i < r.mission.obstacle_count; ++i) {
    r.mission.obstacles[i].x_m = 100.0 + 10.0 * static_cast<double>(i);
    r.mission.obstacles[i].diameter_m = 2.0;
    r.mission.obstacles[i].safety_factor = 5.0;
    r.mission.obstacles[i].eta = 10.0;
  }
  ASSERT_EQ(r.fill(), control::kMaxObstacles);
  for (const control::Obstacle& o : r.nav.obstacles) {
    EXPECT_LT(o.id, 0x8000'0000u);
    EXPECT_EQ(o.side_hint, 0);
  }
}

}  // namespace
}  // namespace usv::fw::test::traffic_obstacles_test
