// Supervisor through its own API: the sensor-loss alarms by mode, the dead-reckoning limit
// and the fallback alarm, the rudder-jam monitor.
#include "usv/fw/supervisor.hpp"

#include <gtest/gtest.h>

#include "stage_fixtures.hpp"

namespace usv::fw::test::supervisor_test {
namespace {

struct Rig {
  BoardConfig board = two_source_board();
  AddressClaimer claims{0x1234, 100};
  SensorInputs in{board, claims};
  ModeMachine modes;
  CountingLogger log;
  AlarmLog alarms{log, modes};
  FirmwareDiagnostics diag;
  Supervisor sup{board, alarms, diag, log};
  TickStats timing{};
  control::TrackOutput track{};
  void take(SensorRole r, const hal::CanFrame& f, std::uint64_t t) {
    in.take(r, f, 10, t, true, diag, log);
  }
};

TEST(Supervisor, HeadingLossIsTheFailsafeOnlyWhileSteering) {
  Rig r;
  r.sup.sensors(1000000, r.in, false);  // STANDBY, never seen: nothing to miss
  EXPECT_FALSE(r.alarms.active(Alarm::kHeadingLost));
  r.sup.sensors(1000000, r.in, true);
  EXPECT_TRUE(r.alarms.active(Alarm::kHeadingLost));
  EXPECT_TRUE(r.alarms.active(Alarm::kRateLost));
  EXPECT_TRUE(r.alarms.active(Alarm::kSpeedLost));
  EXPECT_TRUE(r.sup.failsafe());
  EXPECT_EQ(r.diag.heading_failsafe_entries, 1u);
  r.take(SensorRole::kHeading, heading_frame(1.0, 10), 1080000);
  r.take(SensorRole::kRateOfTurn, rate_frame(0.0, 10), 1080000);
  r.sup.sensors(1080000, r.in, true);
  EXPECT_FALSE(r.sup.failsafe());
  // In STANDBY a heading once seen is missed when it goes quiet.
  r.sup.sensors(1080001 + r.board.heading_timeout_us, r.in, false);
  EXPECT_TRUE(r.alarms.active(Alarm::kHeadingLost));
  EXPECT_EQ(r.diag.heading_failsafe_entries, 1u);  // not steering: no failsafe entry
}

// The rig has no board variation and no WMM date: a magnetic heading stays magnetic.
TEST(Supervisor, TrueHeadingTurningMagneticWhileSteeringIsAHeadingLoss) {
  Rig r;
  std::uint64_t t = 1000000;
  r.take(SensorRole::kHeading, heading_frame(1.0, 10), t);
  r.take(SensorRole::kRateOfTurn, rate_frame(0.0, 10), t);
  r.sup.sensors(t, r.in, true);
  ASSERT_FALSE(r.sup.failsafe());
  ASSERT_TRUE(r.in.values().heading_true);
  // The compass keeps sending, but magnetic and with no variation to make it true.
  t += 80000;
  r.take(SensorRole::kHeading, magnetic_heading_frame(1.0, 10), t);
  r.take(SensorRole::kRateOfTurn, rate_frame(0.0, 10), t);
  ASSERT_TRUE(r.in.fresh(SensorRole::kHeading, t));
  ASSERT_FALSE(r.in.values().heading_true);
  r.sup.sensors(t, r.in, true);
  EXPECT_TRUE(r.sup.failsafe());
  EXPECT_TRUE(r.alarms.active(Alarm::kHeadingLost));
  EXPECT_TRUE(r.alarms.active(Alarm::kNoTrueHeading));
  EXPECT_EQ(r.diag.heading_failsafe_entries, 1u);
  EXPECT_EQ(r.diag.heading_reference_losses, 1u);
  // Still magnetic: still lost, counted once.
  t += 80000;
  r.take(SensorRole::kHeading, magnetic_heading_frame(1.0, 10), t);
  r.take(SensorRole::kRateOfTurn, rate_frame(0.0, 10), t);
  r.sup.sensors(t, r.in, true);
  EXPECT_TRUE(r.sup.failsafe());
  EXPECT_EQ(r.diag.heading_reference_losses, 1u);
  // True again: recovered, as from a silent compass.
  t += 80000;
  r.take(SensorRole::kHeading, heading_frame(1.0, 10), t);
  r.take(SensorRole::kRateOfTurn, rate_frame(0.0, 10), t);
  r.sup.sensors(t, r.in, true);
  EXPECT_FALSE(r.sup.failsafe());
  EXPECT_FALSE(r.alarms.active(Alarm::kNoTrueHeading));
  EXPECT_EQ(r.diag.heading_failsafe_entries, 1u);
}

TEST(Supervisor, HoldEngagedOnAMagneticHeadingKeepsHolding) {
  Rig r;
  std::uint64_t t = 1000000;
  for (int i = 0; i < 3; ++i, t += 80000) {
    r.take(SensorRole::kHeading, magnetic_heading_frame(1.0, 10), t);
    r.take(SensorRole::kRateOfTurn, rate_frame(0.0, 10), t);
    r.sup.sensors(t, r.in, true);  // HEADING_HOLD, engaged in magnetic
    EXPECT_FALSE(r.sup.failsafe());
    EXPECT_TRUE(r.alarms.active(Alarm::kNoTrueHeading));
  }
  EXPECT_EQ(r.diag.heading_reference_losses, 0u);
  // A mode that needs a true heading (TRACK) never steers on a magnetic one, even when
  // it never saw a true one.
  r.sup.sensors(t - 80000, r.in, true, true);
  EXPECT_TRUE(r.sup.failsafe());
  EXPECT_EQ(r.diag.heading_reference_losses, 1u);
}

TEST(Supervisor, LeavingTheSteeringModesForgetsTheTrueReference) {
  Rig r;
  std::uint64_t t = 1000000;
  r.take(SensorRole::kHeading, heading_frame(1.0, 10), t);
  r.take(SensorRole::kRateOfTurn, rate_frame(0.0, 10), t);
  r.sup.sensors(t, r.in, true);  // steered on a true heading
  t += 80000;
  r.take(SensorRole::kHeading, magnetic_heading_frame(1.0, 10), t);
  r.take(SensorRole::kRateOfTurn, rate_frame(0.0, 10), t);
  r.sup.sensors(t, r.in, false);  // STANDBY
  EXPECT_FALSE(r.alarms.active(Alarm::kHeadingLost));
  r.sup.sensors(t, r.in, true);  // a hold engaged again, now in magnetic
  EXPECT_FALSE(r.sup.failsafe());
  EXPECT_EQ(r.diag.heading_reference_losses, 0u);
}

TEST(Supervisor, DeadReckoningLimitCallsForTheFallback) {
  Rig r;
  const std::uint64_t t0 = 1000000;
  EXPECT_FALSE(r.sup.dead_reckoning_expired(t0, r.in, true));  // no datum, no fix: DR starts
  EXPECT_TRUE(r.sup.dead_reckoning());
  EXPECT_EQ(r.diag.position_dead_reckoning_entries, 1u);
  r.sup.position_alarms(t0, r.in);
  EXPECT_TRUE(r.alarms.active(Alarm::kPositionLost));
  EXPECT_FALSE(r.sup.dead_reckoning_expired(t0 + r.board.dead_reckoning_limit_us, r.in, true));
  EXPECT_TRUE(r.sup.dead_reckoning_expired(t0 + r.board.dead_reckoning_limit_us + 1, r.in, true));
  r.sup.fallen_back(t0 + r.board.dead_reckoning_limit_us + 1);
  EXPECT_FALSE(r.sup.dead_reckoning());
  EXPECT_TRUE(r.alarms.active(Alarm::kPositionFallback));
  EXPECT_EQ(r.diag.position_fallbacks, 1u);
  r.sup.position_alarms(t0 + r.board.dead_reckoning_limit_us + 1, r.in);
  EXPECT_FALSE(r.alarms.active(Alarm::kPositionLost));
  EXPECT_TRUE(r.alarms.active(Alarm::kPositionFallback));  // until a fix is back
  // Out of TRACK there is no dead reckoning.
  EXPECT_FALSE(r.sup.dead_reckoning_expired(t0 + 60000000, r.in, false));
  EXPECT_FALSE(r.sup.dead_reckoning());
}

TEST(Supervisor, RudderJamAfterItsHoldTime) {
  Rig r;
  n2k::Rudder fb;
  fb.position_rad = 0.0;
  std::uint64_t t = 1000000;
  const double cmd = r.board.rudder_jam_error_rad + 0.1;  // feedback stays at 0
  bool raised = false;
  std::uint64_t raised_at = 0;
  for (int i = 0; i < 200 && !raised; ++i, t += 80000) {
    r.take(SensorRole::kRudder, frame_of(fb, 10), t);
    r.sup.outputs(t, r.in, TickOutcome{cmd, false, false, r.track, r.timing});
    if (r.alarms.active(Alarm::kRudderJam)) {
      raised = true;
      raised_at = t;
    }
  }
  ASSERT_TRUE(raised);
  // Not before the board's jam time has passed since the error appeared (first tick).
  EXPECT_GE(raised_at - 1000000, r.board.rudder_jam_time_us);
  EXPECT_LE(raised_at - 1000000, r.board.rudder_jam_time_us + 80000);
  EXPECT_EQ(r.diag.jam_alarms, 1u);
}

}  // namespace
}  // namespace usv::fw::test::supervisor_test
