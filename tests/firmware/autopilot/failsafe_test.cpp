// Failsafes and alarms (docs/firmware.md) through the real Autopilot.
#include <cmath>
#include <random>

#include "harness.hpp"

namespace usv::fw::test {
namespace {

using n2k::AutopilotCommandKind;

void engage_heading_hold(Harness& h, double deg) {
  h.run(3);
  h.command(AutopilotCommandKind::kHeadingHold, control::deg_to_rad(deg));
  h.run(1);
  ASSERT_EQ(h.ap->mode(), Mode::kHeadingHold);
}

TEST(Failsafe, HeadingStopsFailsafeWithinTimeoutThenRecovers) {
  Harness h;
  engage_heading_hold(h, 80.0);  // 35 deg turn: the rudder is well off centre
  h.run(8);
  ASSERT_GT(std::fabs(h.rudder_orders.back().rad), 0.05);
  // The last heading was sent at the start of the previous tick, one period before now.
  const std::uint64_t last_heading_us = h.clock.now_us() - 80000u;
  h.send_heading = false;
  std::uint64_t raised_us = 0;
  for (int i = 0; i < 30 && raised_us == 0; ++i) {
    h.tick();
    if (h.ap->alarms().active(Alarm::kHeadingLost)) raised_us = h.clock.now_us();
  }
  ASSERT_NE(raised_us, 0u) << "no heading alarm";
  const std::uint64_t age = raised_us - last_heading_us;
  EXPECT_GT(age, h.board->heading_timeout_us);
  EXPECT_LE(age, h.board->heading_timeout_us + 80000u) << "alarm later than one tick past timeout";
  EXPECT_EQ(h.ap->diagnostics().heading_failsafe_entries, 1u);
  EXPECT_TRUE(h.log.contains("alarm heading-lost RAISED"));
  // Safe action "centre": the order goes to 0 at the rate limit, monotonically.
  const double step = h.board->rudder_rate_limit_radps * 0.08 + 1e-4;
  double prev = std::fabs(h.rudder_orders.back().rad);
  for (int i = 0; i < 15; ++i) {
    h.tick();
    const double now = std::fabs(h.rudder_orders.back().rad);
    EXPECT_LE(now, prev + 1e-12);
    EXPECT_LE(prev - now, step);
    prev = now;
  }
  EXPECT_EQ(h.rudder_orders.back().rad, 0.0);
  EXPECT_EQ(h.ap->mode(), Mode::kHeadingHold);  // the mode is kept for recovery
  const auto calls = h.ap->diagnostics().controller_calls;
  // Data back: alarm cleared in the next tick, steering again.
  h.send_heading = true;
  h.tick();
  EXPECT_FALSE(h.ap->alarms().active(Alarm::kHeadingLost));
  EXPECT_TRUE(h.log.contains("alarm heading-lost cleared"));
  h.run(200);
  EXPECT_GT(h.ap->diagnostics().controller_calls, calls + 150);
  EXPECT_NEAR(control::rad_to_deg(control::wrap_pi(h.heading_rad - control::deg_to_rad(80.0))), 0.0,
              3.0);
}

TEST(Failsafe, HoldActionKeepsTheLastCommand) {
  Harness h(false);
  h.board->heading_loss_action = HeadingLossAction::kHold;
  h.init();
  engage_heading_hold(h, 80.0);
  h.run(8);
  h.send_rate = false;
  h.run(10);
  ASSERT_TRUE(h.ap->alarms().active(Alarm::kRateLost));
  const double held = h.rudder_orders.back().rad;
  EXPECT_NE(held, 0.0);
  h.run(10);
  EXPECT_EQ(h.rudder_orders.back().rad, held);
}

TEST(Failsafe, PositionStaleDeadReckonsThenFallsBackToHeadingHold) {
  Harness h;
  h.x_m = 52.0;  // past the mission's obstacle, 2.8 m off the route
  h.y_m = 48.0;
  h.run(3);
  h.command(AutopilotCommandKind::kTrack);
  h.run(50);
  ASSERT_EQ(h.ap->mode(), Mode::kTrack);
  h.send_position = false;
  const std::uint64_t lost_us = h.clock.now_us();
  bool dr_seen = false;
  double worst_dr_error = 0;
  while (h.ap->mode() == Mode::kTrack && h.clock.now_us() - lost_us < 20000000) {
    h.tick();
    if (h.ap->alarms().active(Alarm::kPositionLost)) {
      dr_seen = true;
      // Dead reckoning on heading and speed from the last fix: close to the truth here.
      worst_dr_error = std::max(
          worst_dr_error, std::hypot(h.ap->last_tick().x_m - h.x_m, h.ap->last_tick().y_m - h.y_m));
    }
  }
  EXPECT_TRUE(dr_seen);
  EXPECT_LT(worst_dr_error, 1.0);
  ASSERT_EQ(h.ap->mode(), Mode::kHeadingHold);
  const std::uint64_t after = h.clock.now_us() - lost_us;
  const std::uint64_t expect = h.board->position_timeout_us + h.board->dead_reckoning_limit_us;
  EXPECT_GE(after, expect);
  EXPECT_LE(after, expect + 2 * 80000u);
  EXPECT_TRUE(h.ap->alarms().active(Alarm::kPositionFallback));
  EXPECT_EQ(h.ap->diagnostics().position_fallbacks, 1u);
  EXPECT_TRUE(h.log.contains("TRACK -> HEADING_HOLD (position-lost"));
  // Holds the route's course (045).
  h.run(100);
  EXPECT_NEAR(control::rad_to_deg(control::wrap_pi(h.heading_rad - control::deg_to_rad(45.0))), 0.0,
              6.0);
  // Fix returns: the fallback alarm clears, the mode stays until the operator resumes.
  h.send_position = true;
  h.run(2);
  EXPECT_FALSE(h.ap->alarms().active(Alarm::kPositionFallback));
  EXPECT_EQ(h.ap->mode(), Mode::kHeadingHold);
  h.command(AutopilotCommandKind::kResume);
  h.run(1);
  EXPECT_EQ(h.ap->mode(), Mode::kTrack);
}

TEST(Failsafe, RudderJamAlarm) {
  Harness h;
  h.rudder_jammed = true;  // the nozzle stays at 0 whatever is ordered
  engage_heading_hold(h, 120.0);
  std::uint64_t first_error_us = 0, raised_us = 0;
  for (int i = 0; i < 100 && raised_us == 0; ++i) {
    h.tick();
    if (first_error_us == 0 &&
        std::fabs(h.ap->last_rudder_command_rad()) > h.board->rudder_jam_error_rad) {
      first_error_us = h.clock.now_us();
    }
    if (h.ap->alarms().active(Alarm::kRudderJam)) raised_us = h.clock.now_us();
  }
  ASSERT_NE(raised_us, 0u);
  EXPECT_GE(raised_us - first_error_us, h.board->rudder_jam_time_us);
  EXPECT_LE(raised_us - first_error_us, h.board->rudder_jam_time_us + 2 * 80000u);
  EXPECT_EQ(h.ap->diagnostics().jam_alarms, 1u);
  // A working rudder never raises it.
  Harness ok;
  engage_heading_hold(ok, 120.0);
  ok.run(200);
  EXPECT_EQ(ok.ap->diagnostics().jam_alarms, 0u);
}

TEST(Failsafe, OffTrackAndOffHeadingAlarms) {
  Harness h;
  h.x_m = -10.0;  // 14 m to port of the track: beyond the 10 m limit
  h.y_m = 10.0;
  h.run(3);
  h.command(AutopilotCommandKind::kTrack);
  h.run(1);
  EXPECT_TRUE(h.ap->alarms().active(Alarm::kOffTrack));
  EXPECT_EQ(h.ap->diagnostics().off_track_alarms, 1u);
  // 127237 reports it too.
  h.run(3);
  ASSERT_FALSE(h.heading_track.empty());
  EXPECT_EQ(h.heading_track.back().off_track_limit_exceeded, std::optional<bool>(true));
  // Converges: cleared below 80 % of the limit.
  for (int i = 0; i < 400 && h.ap->alarms().active(Alarm::kOffTrack); ++i) h.tick();
  EXPECT_FALSE(h.ap->alarms().active(Alarm::kOffTrack));
  EXPECT_LT(std::fabs((h.x_m - h.y_m) / std::sqrt(2.0)), 8.0 + 0.5);

  Harness g;
  engage_heading_hold(g, 45.0 + 90.0);  // 90 deg off: beyond the 30 deg limit
  EXPECT_TRUE(g.ap->alarms().active(Alarm::kOffHeading));
  g.run(300);
  EXPECT_FALSE(g.ap->alarms().active(Alarm::kOffHeading));
  EXPECT_GE(g.ap->diagnostics().off_heading_alarms, 1u);
}

// Nothing a sender can put on the bus makes the rudder order non-finite, exceed the limit
// or move faster than the rate limit: extreme but valid values, error sentinels, random
// bytes from trusted addresses, and values jumping every tick.
TEST(Failsafe, GarbageAndExtremeInputsNeverReachTheRudder) {
  Harness h;
  h.run(3);
  h.command(AutopilotCommandKind::kTrack);
  h.run(1);
  std::mt19937 rng(42);
  std::uniform_int_distribution<int> byte(0, 255);
  const std::uint8_t trusted[] = {
      h.board->sources.heading.address[0], h.board->sources.position.address[0],
      h.board->sources.rudder.address[0], h.board->sources.perception.address[0]};
  const n2k::Pgn pgns[] = {
      n2k::pgn::kVesselHeading,       n2k::pgn::kRateOfTurn, n2k::pgn::kPositionRapid,
      n2k::pgn::kCogSogRapid,         n2k::pgn::kRudder,     n2k::pgn::kPropObstacle,
      n2k::pgn::kPropObstacleVelocity};
  for (int i = 0; i < 400; ++i) {
    for (int k = 0; k < 6; ++k) {
      hal::CanFrame f;
      n2k::CanId id;
      id.priority = 2;
      id.pgn = pgns[static_cast<std::size_t>(byte(rng)) % 7];
      id.source = trusted[static_cast<std::size_t>(byte(rng)) % 4];
      ASSERT_EQ(n2k::compose_id(id, f.id), n2k::IdStatus::kOk);
      f.len = static_cast<std::uint8_t>(byte(rng) % 9);
      for (auto& b : f.data) b = static_cast<std::uint8_t>(byte(rng));
      h.send_frame(f);
    }
    if (i % 7 == 0) {
      h.r_radps = (i % 2 ? 1 : -1) * 3.1;  // extreme yaw rate, still a valid value
      h.heading_rad = control::wrap_two_pi(h.heading_rad + 2.5);
    }
    h.tick();
  }
  const double lim = h.board->rudder_limit_rad + 1e-4;  // 127245 resolution
  const double step = h.board->rudder_rate_limit_radps * 0.08 + 2e-4;
  ASSERT_EQ(h.rudder_orders.size(), static_cast<std::size_t>(h.ticks - Harness::kHoldOffTicks));
  for (std::size_t i = 0; i < h.rudder_orders.size(); ++i) {
    ASSERT_TRUE(std::isfinite(h.rudder_orders[i].rad));
    ASSERT_LE(std::fabs(h.rudder_orders[i].rad), lim);
    if (i > 0) {
      ASSERT_LE(std::fabs(h.rudder_orders[i].rad - h.rudder_orders[i - 1].rad), step);
    }
  }
  EXPECT_GT(h.ap->diagnostics().frames_rejected, 100u);
}

TEST(Failsafe, BusDownKeepsTickingAlarmsAndRecovers) {
  Harness h;
  engage_heading_hold(h, 60.0);
  h.run(5);
  const auto claims = h.claims;
  h.net.set_down(true);
  for (int i = 0; i < 20; ++i) {
    h.send_heading = h.send_rate = h.send_position = h.send_speed = h.send_rudder = false;
    h.tick();
  }
  EXPECT_TRUE(h.ap->alarms().active(Alarm::kBusFault));
  EXPECT_EQ(h.ap->diagnostics().bus_fault_entries, 1u);
  EXPECT_GT(h.ap->diagnostics().tx_failed, 15u);
  h.net.set_down(false);
  h.send_heading = h.send_rate = h.send_position = h.send_speed = h.send_rudder = true;
  const std::size_t at_return = h.rudder_orders.size();
  h.run(3);
  EXPECT_FALSE(h.ap->alarms().active(Alarm::kBusFault));
  EXPECT_EQ(h.ap->diagnostics().bus_recoveries, 1u);
  EXPECT_GT(h.claims, claims);  // re-claims after the bus returns
  // ... after asking everyone for their claims again (missed while off the bus).
  int requests_from_null = 0;
  for (const auto& e : h.everything) {
    const n2k::CanId id = n2k::parse_id(e.f.id);
    if (id.pgn == n2k::pgn::kIsoRequest && id.source == n2k::kNullAddress) ++requests_from_null;
  }
  EXPECT_EQ(requests_from_null, 2);  // at start-up and on the return
  EXPECT_EQ(h.ap->diagnostics().iso_requests_sent, 2u);
  EXPECT_FALSE(h.ap->alarms().active(Alarm::kHeadingLost));
  // Others may have taken the address while we were off the bus: the re-claim has its
  // 250 ms hold-off (ticks at +0, +80, +160, +240 ms of the return send nothing else).
  EXPECT_EQ(h.rudder_orders.size(), at_return);
  h.run(10);
  EXPECT_EQ(h.rudder_orders.size(), at_return + 9);
}

}  // namespace
}  // namespace usv::fw::test
