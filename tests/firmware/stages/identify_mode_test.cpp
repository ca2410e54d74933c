// IdentifyMode through its own API: the clearance against hand-computed margins, the
// IDENTIFY conditions from the inputs, a refusal counted by its reason, a manoeuvre started
// by entering the mode and cancelled (reported: log line and 65405) by leaving it, every
// counter in the diagnostics as soon as it changes. The zig-zag itself:
// tests/firmware/identify/identify_manoeuvre_test.cpp.
#include "usv/fw/identify_mode.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "capture_logger.hpp"
#include "stage_fixtures.hpp"
#include "usv/n2k/can_id.hpp"
#include "usv/n2k/pgns.hpp"

namespace usv::fw::test::identify_mode_test {
namespace {

struct Rig : PublisherRig {
  Lines lines;
  SensorInputs in{board, claims};
  IdentifyMode id{board, pub, diag, lines};
  void take(SensorRole r, const hal::CanFrame& f, std::uint64_t t) {
    in.take(r, f, 10, t, true, diag, log);
  }
  hal::CanFrame rudder_frame(double rad) {
    n2k::Rudder m;
    m.instance = board.rudder_instance;
    m.position_rad = rad;
    return frame_of(m, 10);
  }
};

control::Obstacle obstacle(double x, double y, double radius, double lambda0) {
  control::Obstacle o;
  o.x_m = static_cast<control::Scalar>(x);
  o.y_m = static_cast<control::Scalar>(y);
  o.radius_m = static_cast<control::Scalar>(radius);
  o.lambda0 = static_cast<control::Scalar>(lambda0);
  return o;
}

TEST(IdentifyMode, ClearanceIsTheSmallestMarginOverTheObstacles) {
  Rig r;
  r.board.identify_clearance_m = 20.0;
  control::NavInput nav;
  EXPECT_EQ(r.id.clearance_m(nav, 0.0, 0.0), 1.0e300);  // open water
  // 50 m to the centre, 45 m to the edge; the safety distance is the larger of 2 x 5 m and
  // the board's 20 m: 25 m to spare.
  nav.obstacles[0] = obstacle(30.0, 40.0, 5.0, 2.0);
  nav.obstacle_count = 1;
  EXPECT_NEAR(r.id.clearance_m(nav, 0.0, 0.0), 25.0, 1e-4);
  // From (10, 0): 20 m to the centre of a 4 m buoy with lambda0 8 (32 m): 16 - 32 = -16.
  nav.obstacles[1] = obstacle(10.0, 20.0, 4.0, 8.0);
  nav.obstacle_count = 2;
  EXPECT_NEAR(r.id.clearance_m(nav, 10.0, 0.0), -16.0, 1e-4);
  // Entries past obstacle_count are not obstacles.
  nav.obstacle_count = 1;
  EXPECT_NEAR(r.id.clearance_m(nav, 10.0, 0.0), std::hypot(20.0, 40.0) - 5.0 - 20.0, 1e-4);
}

TEST(IdentifyMode, ConditionsFromTheInputs) {
  Rig r;
  r.board.identify_min_speed_mps = 1.0;
  const std::uint64_t t = 10000000;
  r.take(SensorRole::kHeading, heading_frame(0.7, 10), t);
  r.take(SensorRole::kCogSog, cog_sog_frame(0.7, 1.5, 10), t);
  EngageConditions c;
  EXPECT_DOUBLE_EQ(r.id.conditions(t, r.in, 5.0, 0, c), 0.7);  // the present heading
  EXPECT_FALSE(c.rudder_feedback_ok);                          // none yet
  EXPECT_TRUE(c.speed_ok);
  EXPECT_TRUE(c.open_water);
  EXPECT_TRUE(c.no_alarm);
  r.take(SensorRole::kRudder, r.rudder_frame(0.0), t);
  r.take(SensorRole::kCogSog, cog_sog_frame(0.7, 0.9, 10), t);  // below the minimum
  (void)r.id.conditions(t, r.in, -0.1, 1u << 3, c);
  EXPECT_TRUE(c.rudder_feedback_ok);
  EXPECT_FALSE(c.speed_ok);
  EXPECT_FALSE(c.open_water);
  EXPECT_FALSE(c.no_alarm);
  // A fast enough speed that has gone stale is no speed.
  r.take(SensorRole::kCogSog, cog_sog_frame(0.7, 1.5, 10), t);
  (void)r.id.conditions(t + r.board.speed_timeout_us + 1, r.in, 5.0, 0, c);
  EXPECT_FALSE(c.speed_ok);
}

TEST(IdentifyMode, RefusalsCountedByTheirReason) {
  Rig r;
  const auto refuse = [&r](ModeReason why) {
    r.id.commanded(ModeChange{Mode::kHeadingHold, Mode::kHeadingHold, why}, 1000000, 0.0);
  };
  refuse(ModeReason::kRefusedTooSlow);
  refuse(ModeReason::kRefusedTooSlow);
  refuse(ModeReason::kRefusedNotOpenWater);
  refuse(ModeReason::kRefusedNoPosition);  // not one of IDENTIFY's own: "other"
  EXPECT_EQ(r.diag.identify_refused_too_slow, 2u);
  EXPECT_EQ(r.diag.identify_refused_not_open_water, 1u);
  EXPECT_EQ(r.diag.identify_refused_other, 1u);
  EXPECT_EQ(r.diag.identify_refused_no_heading, 0u);
  EXPECT_EQ(r.diag.identify_started, 0u);
  EXPECT_FALSE(r.id.manoeuvre().running());
}

TEST(IdentifyMode, EnteringStartsLeavingCancelsAndReports) {
  Rig r;
  (void)r.claims.start(0);  // the address ours after the hold-off: 65405 goes out
  const std::uint64_t t = 1000000;
  r.id.commanded(ModeChange{Mode::kHeadingHold, Mode::kIdentify, ModeReason::kCommand}, t, 0.4);
  EXPECT_TRUE(r.id.manoeuvre().running());
  EXPECT_DOUBLE_EQ(r.id.manoeuvre().start_heading_rad(), 0.4);
  EXPECT_EQ(r.diag.identify_started, 1u);  // at once, not at the next tick
  r.id.left(t + 80000);
  EXPECT_FALSE(r.id.manoeuvre().running());
  EXPECT_EQ(r.diag.identify_cancelled, 1u);
  ASSERT_FALSE(r.lines.lines.empty());
  EXPECT_NE(r.lines.lines.back().find("identify aborted: cancelled"), std::string::npos)
      << r.lines.lines.back();
  int results = 0;
  hal::CanFrame f;
  while (r.peer.receive(f) == hal::CanStatus::kOk) {
    results += n2k::parse_id(f.id).pgn == n2k::pgn::kPropIdentifyResult ? 1 : 0;
  }
  EXPECT_EQ(results, 2);  // its two pages
  // Leaving again (no manoeuvre running) reports nothing more.
  const std::size_t n = r.lines.lines.size();
  r.id.left(t + 160000);
  EXPECT_EQ(r.lines.lines.size(), n);
  EXPECT_EQ(r.diag.identify_cancelled, 1u);
}

TEST(IdentifyMode, AStepOnLostSensorsEndsAndReports) {
  Rig r;
  const std::uint64_t t = 1000000;
  r.id.commanded(ModeChange{Mode::kHeadingHold, Mode::kIdentify, ModeReason::kCommand}, t, 0.0);
  const IdentifyStep s = r.id.step(t + 80000, r.in, 0, 1.0e300);  // nothing fresh
  EXPECT_TRUE(s.ended);
  EXPECT_EQ(r.id.manoeuvre().result().outcome, IdentifyOutcome::kSensorLost);
  EXPECT_EQ(r.diag.identify_aborted_sensor_lost, 1u);
  ASSERT_FALSE(r.lines.lines.empty());
  EXPECT_NE(r.lines.lines.back().find("identify aborted: sensor-lost"), std::string::npos)
      << r.lines.lines.back();
}

}  // namespace
}  // namespace usv::fw::test::identify_mode_test
