// NavEstimate through its own API, against hand-computed kinematics: a fix carried forward
// to the tick, dead reckoning on COG/SOG, the nominal speed along the heading when SOG is
// stale, the heading and rate carried forward for the controller, and the filters.
#include "usv/fw/nav_estimate.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "stage_fixtures.hpp"
#include "usv/control/angles.hpp"

namespace usv::fw::test::nav_estimate_test {
namespace {

constexpr double kPi = control::kPi;

struct Rig {
  BoardConfig board = two_source_board();
  AddressClaimer claims{0x1234, 100};
  SensorInputs in{board, claims};
  NavEstimate est{board};
  FirmwareDiagnostics diag;
  CountingLogger log;
  control::GeodeticDatum datum{};
  Rig() {
    EXPECT_EQ(control::make_datum(control::deg_to_rad(54.0), control::deg_to_rad(10.0), 0.0, datum),
              control::GeodesyStatus::kOk);
    in.set_datum(datum);
  }
  void take(SensorRole r, const hal::CanFrame& f, std::uint64_t t) {
    in.take(r, f, 10, t, true, diag, log);
  }
  void fix_at_datum(std::uint64_t t) {
    n2k::PositionRapid p;
    p.latitude_deg = 54.0;
    p.longitude_deg = 10.0;
    take(SensorRole::kPosition, frame_of(p, 10), t);
  }
};

TEST(NavEstimate, FixCarriedForwardThenDeadReckoned) {
  Rig r;
  const std::uint64_t t0 = 10000000;
  r.take(SensorRole::kHeading, heading_frame(0.0, 10), t0);
  r.take(SensorRole::kCogSog, cog_sog_frame(kPi / 2, 2.0, 10), t0);  // east at 2 m/s
  r.fix_at_datum(t0);
  r.est.advance(t0 + 100000, r.in);  // the fix is 0.1 s old: 0.2 m east of it
  EXPECT_NEAR(r.est.x_m(), 0.2, 1e-3);
  EXPECT_NEAR(r.est.y_m(), 0.0, 1e-3);
  EXPECT_NEAR(r.est.speed_mps(), 2.0, 0.01);
  r.est.advance(t0 + 180000, r.in);  // no new fix: 0.08 s more at 2 m/s
  EXPECT_NEAR(r.est.x_m(), 0.36, 1e-3);
  EXPECT_NEAR(r.est.y_m(), 0.0, 1e-3);
}

TEST(NavEstimate, NominalSpeedAlongTheHeadingWhenSogIsStale) {
  Rig r;
  r.board.nominal_speed_mps = 1.5;
  const std::uint64_t t0 = 10000000;
  r.take(SensorRole::kHeading, heading_frame(kPi, 10), t0);  // south
  r.fix_at_datum(t0);
  r.est.advance(t0, r.in);
  EXPECT_NEAR(r.est.x_m(), 0.0, 1e-9);
  EXPECT_NEAR(r.est.y_m(), 0.0, 1e-9);
  r.take(SensorRole::kHeading, heading_frame(kPi, 10), t0 + 80000);
  r.est.advance(t0 + 80000, r.in);
  EXPECT_EQ(r.est.speed_mps(), 1.5);
  EXPECT_NEAR(r.est.x_m(), 0.0, 1e-6);
  EXPECT_NEAR(r.est.y_m(), -0.12, 1e-6);
}

TEST(NavEstimate, NoMotionWithoutAFreshHeading) {
  Rig r;
  const std::uint64_t t0 = 10000000;
  r.take(SensorRole::kCogSog, cog_sog_frame(0.0, 2.0, 10), t0);
  r.fix_at_datum(t0);
  r.est.advance(t0 + 100000, r.in);  // no heading: the fix is not carried forward
  EXPECT_NEAR(r.est.y_m(), 0.0, 1e-9);
  r.est.advance(t0 + 180000, r.in);
  EXPECT_NEAR(r.est.y_m(), 0.0, 1e-9);
}

TEST(NavEstimate, ControllerInputCarriesHeadingAndRateForward) {
  Rig r;
  const std::uint64_t t0 = 10000000;
  r.take(SensorRole::kHeading, heading_frame(1.0, 10), t0);
  r.take(SensorRole::kRateOfTurn, rate_frame(0.1, 10), t0 + 20000);
  r.est.advance(t0 + 50000, r.in);
  control::NavInput nav;
  const double cmd = 0.2;
  r.est.controller_input(t0 + 50000, r.in, cmd, nav);
  const double h = r.in.values().heading_rad, w = r.in.values().rate_radps;
  // Heading 50 ms old, rate 30 ms old (first-order Nomoto towards K * command).
  EXPECT_NEAR(static_cast<double>(nav.heading_rad), h + w * 0.05, 1e-12);
  EXPECT_NEAR(static_cast<double>(nav.yaw_rate_radps),
              w + (r.board.vessel_K_per_s * cmd - w) / r.board.vessel_T_s * 0.03, 1e-12);
  EXPECT_EQ(static_cast<double>(nav.rudder_prev_rad), cmd);
  // No SOG: the nominal speed, inside the MPC's range.
  EXPECT_EQ(static_cast<double>(nav.speed_mps), r.board.nominal_speed_mps);
}

TEST(NavEstimate, ControllerSpeedKeptInTheMpcRange) {
  Rig r;
  const std::uint64_t t0 = 10000000;
  r.take(SensorRole::kCogSog, cog_sog_frame(0.0, 0.05, 10), t0);
  r.est.advance(t0, r.in);
  control::NavInput nav;
  r.est.controller_input(t0, r.in, 0.0, nav);
  EXPECT_EQ(static_cast<double>(nav.speed_mps), NavEstimate::kMinControlSpeed_mps);
  // 9 m/s for 5 s: the low-passed speed passes 5 m/s and is held there.
  std::uint64_t t = t0;
  for (int k = 0; k < 63; ++k) {
    t += 80000;
    r.take(SensorRole::kCogSog, cog_sog_frame(0.0, 9.0, 10), t);
    r.est.advance(t, r.in);
  }
  r.est.controller_input(t, r.in, 0.0, nav);
  EXPECT_GT(r.est.control_speed_mps(), NavEstimate::kMaxControlSpeed_mps);
  EXPECT_EQ(static_cast<double>(nav.speed_mps), NavEstimate::kMaxControlSpeed_mps);
}

// The controller's speed is SOG through a first-order low-pass of kControlSpeedFilter_s,
// computed here from its difference equation: it starts at the first SOG, follows a step
// as 1 - (tau / (tau + dt))^n, cuts an alternating +-5 cm/s to under a fifth, restarts
// from the first sample after a stale SOG (the nominal speed meanwhile). Dead reckoning
// keeps the raw SOG.
TEST(NavEstimate, ControllerSpeedIsTheSogLowPassed) {
  Rig r;
  const double tau = NavEstimate::kControlSpeedFilter_s, dt = 0.08;
  std::uint64_t t = 10000000;
  const auto tick = [&](double sog) {
    t += 80000;
    r.take(SensorRole::kCogSog, cog_sog_frame(0.0, sog, 10), t);
    r.est.advance(t, r.in);
  };
  tick(2.0);
  EXPECT_EQ(r.est.control_speed_mps(), 2.0);
  double ref = 2.0;
  for (int n = 1; n <= 25; ++n) {  // a step to 3 m/s
    tick(3.0);
    ref += dt / (tau + dt) * (3.0 - ref);
    ASSERT_NEAR(r.est.control_speed_mps(), ref, 1e-12) << n;
    ASSERT_NEAR(r.est.control_speed_mps(), 3.0 - std::pow(tau / (tau + dt), n), 1e-9) << n;
    EXPECT_EQ(r.est.speed_mps(), 3.0);
  }
  double lo = 1e9, hi = -1e9;
  for (int n = 0; n < 200; ++n) {
    tick(n % 2 == 0 ? 2.95 : 3.05);
    if (n >= 100) {
      lo = std::min(lo, r.est.control_speed_mps());
      hi = std::max(hi, r.est.control_speed_mps());
    }
  }
  EXPECT_LT(hi - lo, 0.2 * 0.1);  // peak to peak, against 0.1 in
  EXPECT_NEAR(0.5 * (hi + lo), 3.0, 1e-3);
  // SOG stale (no frame for 5 s): the nominal speed; back, restarted from its first sample.
  t += 5000000;
  r.est.advance(t, r.in);
  EXPECT_EQ(r.est.control_speed_mps(), r.board.nominal_speed_mps);
  tick(1.2);
  EXPECT_EQ(r.est.control_speed_mps(), 1.2);
  tick(1.2);
  EXPECT_EQ(r.est.control_speed_mps(), 1.2);
}

TEST(NavEstimate, FiltersSettleOnASteadyHeadingAndRestartOnReset) {
  Rig r;
  MissionConfig m;
  char why[200] = {};
  ASSERT_TRUE(r.est.configure(m, why, sizeof why)) << why;
  using control::Scalar;
  control::NavInput nav;
  for (int k = 0; k < 200; ++k) {
    nav.x_m = 0;
    nav.y_m = static_cast<Scalar>(0.08 * 2.0 * k);
    nav.heading_rad = static_cast<Scalar>(0.5);
    nav.yaw_rate_radps = 0;
    nav.speed_mps = 2;
    nav.rudder_prev_rad = 0;
    r.est.filter(nav);
  }
  EXPECT_TRUE(r.est.filter_report().heading_filtered);
  EXPECT_NEAR(r.est.filter_report().filtered_heading_rad, 0.5, 1e-3);
  EXPECT_NEAR(static_cast<double>(nav.heading_rad), 0.5, 1e-3);
  // After a reset the next sample starts the filter afresh: its estimate is the sample.
  r.est.reset_filters();
  nav.heading_rad = static_cast<Scalar>(2.0);
  nav.yaw_rate_radps = 0;
  r.est.filter(nav);
  EXPECT_NEAR(r.est.filter_report().filtered_heading_rad, 2.0, 1e-9);
}

TEST(NavEstimate, UnconfiguredFilterPassesTheRawSampleOn) {
  Rig r;
  control::NavInput nav;
  nav.heading_rad = 1.25;
  nav.yaw_rate_radps = static_cast<control::Scalar>(0.01);
  nav.speed_mps = 2;
  r.est.filter(nav);
  EXPECT_FALSE(r.est.filter_report().heading_filtered);
  EXPECT_EQ(static_cast<double>(nav.heading_rad), 1.25);
}

}  // namespace
}  // namespace usv::fw::test::nav_estimate_test
