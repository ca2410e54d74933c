// The plausibility gates: ContinuityGate through its own API, then through SensorInputs and
// NavEstimate (the estimate the controller and guidance see), then the supervisor's alarms.
// References are computed here from the stated limits, not taken from the code under test.
#include "usv/fw/plausibility.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "stage_fixtures.hpp"
#include "usv/control/angles.hpp"
#include "usv/fw/nav_estimate.hpp"
#include "usv/fw/supervisor.hpp"

namespace usv::fw::test::plausibility_test {
namespace {

using control::deg_to_rad;
using Metric = ContinuityGate::Metric;
constexpr double kPi = control::kPi;

TEST(ContinuityGate, PlaneStepWithinSpeedTimesTimePlusMargin) {
  ContinuityGate g;
  EXPECT_EQ(g.check(0, 0, 1000000, 10.0, 20.0, 3000000, Metric::kPlane), GateVerdict::kAccepted);
  // 1 s later at 10 m/s with a 20 m margin: 30 m is the edge.
  EXPECT_EQ(g.check(29.9, 0, 2000000, 10.0, 20.0, 3000000, Metric::kPlane), GateVerdict::kAccepted);
  EXPECT_EQ(g.check(29.9, 30.1 + 0.1, 3000000, 10.0, 20.0, 3000000, Metric::kPlane),
            GateVerdict::kRejected);
  // The anchor is still the last accepted sample (29.9, 0) at 2 s: 2 s on, 40 m allowed.
  EXPECT_EQ(g.check(29.9, 39.9, 4000000, 10.0, 20.0, 3000000, Metric::kPlane),
            GateVerdict::kAccepted);
  EXPECT_EQ(g.check(std::nan(""), 0, 4100000, 10.0, 20.0, 3000000, Metric::kPlane),
            GateVerdict::kRejected);
}

TEST(ContinuityGate, AngleWrapsAroundNorth) {
  ContinuityGate g;
  EXPECT_EQ(g.check(deg_to_rad(359.0), 0, 0, 0.0, deg_to_rad(5.0), 3000000, Metric::kAngle),
            GateVerdict::kAccepted);
  EXPECT_EQ(g.check(deg_to_rad(3.0), 0, 80000, 0.0, deg_to_rad(5.0), 3000000, Metric::kAngle),
            GateVerdict::kAccepted);  // 4 deg across north
  EXPECT_EQ(g.check(deg_to_rad(183.0), 0, 160000, 0.0, deg_to_rad(5.0), 3000000, Metric::kAngle),
            GateVerdict::kRejected);
}

TEST(ContinuityGate, PersistentOffsetReinitialisesAfterTheStatedTime) {
  ContinuityGate g;
  const std::uint64_t reinit = 3000000;
  std::uint64_t t = 1000000;
  ASSERT_EQ(g.check(0, 0, t, 1.0, 5.0, reinit, Metric::kPlane), GateVerdict::kAccepted);
  // A source 100 m off, every 0.2 s, agreeing with itself.
  const std::uint64_t first_off = t + 200000;
  GateVerdict v = GateVerdict::kRejected;
  for (t = first_off; v == GateVerdict::kRejected; t += 200000) {
    v = g.check(100.0, 0, t, 1.0, 5.0, reinit, Metric::kPlane);
    if (v == GateVerdict::kRejected) {
      EXPECT_LT(t - first_off, reinit);
    }
  }
  EXPECT_EQ(v, GateVerdict::kReinitialised);
  EXPECT_EQ(t - 200000 - first_off, reinit);  // exactly when the offset had lasted 3 s
  EXPECT_EQ(g.check(100.1, 0, t, 1.0, 5.0, reinit, Metric::kPlane), GateVerdict::kAccepted);
}

TEST(ContinuityGate, ValueFlippingBackAndForthNeverReinitialises) {
  ContinuityGate g;
  int rejected = 0;
  for (int k = 0; k < 500; ++k) {  // 40 s at 12.5 Hz: 0 deg, 180 deg, 0 deg, ...
    const double h = (k % 2) != 0 ? kPi : 0.0;
    const GateVerdict v = g.check(h, 0, static_cast<std::uint64_t>(k) * 80000, deg_to_rad(20.0),
                                  deg_to_rad(10.0), 3000000, Metric::kAngle);
    ASSERT_NE(v, GateVerdict::kReinitialised) << k;
    EXPECT_EQ(v == GateVerdict::kRejected, (k % 2) != 0) << k;
    rejected += v == GateVerdict::kRejected ? 1 : 0;
  }
  EXPECT_EQ(rejected, 250);
}

TEST(PlausibilityLimits, FromTheBoardsModelAndNoise) {
  BoardConfig b = two_source_board();  // K = 0.2 1/s, rudder limit 30 deg
  b.heading_noise_deg = 1.0;
  b.rate_noise_degps = 0.5;
  b.position_noise_m = 0.5;
  const PlausibilityLimits l = plausibility_limits(b);
  EXPECT_NEAR(l.max_turn_rate_radps, 2.0 * 0.2 * deg_to_rad(30.0), 1e-12);  // 12 deg/s
  EXPECT_NEAR(l.heading_margin_rad, deg_to_rad(5.0 + 6.0), 1e-12);
  EXPECT_NEAR(l.rate_margin_radps, deg_to_rad(1.0 + 3.0), 1e-12);
  EXPECT_NEAR(l.position_margin_m, 20.0 + 3.0, 1e-12);
  EXPECT_EQ(l.reinit_after_us, 3000000u);
  b.vessel_K_per_s = 0.01;  // a slow model: the floor
  EXPECT_NEAR(plausibility_limits(b).max_turn_rate_radps, deg_to_rad(10.0), 1e-12);
  EXPECT_EQ(plausible_speed_mps(2.0), 15.0);
  EXPECT_EQ(plausible_speed_mps(20.0), 30.0);
  EXPECT_EQ(plausible_speed_mps(std::nan("")), 15.0);
}

// SensorInputs and NavEstimate with a datum, as the Autopilot has them.
struct Rig {
  BoardConfig board = two_source_board();
  AddressClaimer claims{0x1234, 100};
  SensorInputs in{board, claims};
  NavEstimate est{board};
  FirmwareDiagnostics diag;
  CountingLogger log;
  control::GeodeticDatum datum{};
  ModeMachine modes;
  AlarmLog alarms{log, modes};
  Supervisor sup{board, alarms, diag, log};
  Rig() {
    EXPECT_EQ(control::make_datum(deg_to_rad(54.0), deg_to_rad(10.0), 0.0, datum),
              control::GeodesyStatus::kOk);
    in.set_datum(datum);
  }
  void take(SensorRole r, const hal::CanFrame& f, std::uint64_t t, std::uint8_t sa = 10) {
    in.take(r, f, sa, t, true, diag, log);
  }
  // A fix north_m north of the datum (along the meridian: 1e-3 deg of latitude ~ 111 m).
  void fix_north(double north_m, std::uint64_t t, std::uint8_t sa = 10) {
    control::GeodeticPoint g;
    ASSERT_EQ(control::local_to_geodetic(datum, 0.0, north_m, g), control::GeodesyStatus::kOk);
    n2k::PositionRapid p;
    p.latitude_deg = control::rad_to_deg(g.lat_rad);
    p.longitude_deg = control::rad_to_deg(g.lon_rad);
    take(SensorRole::kPosition, frame_of(p, sa), t, sa);
  }
};

TEST(NavEstimatePlausibility, OneFixFiveKilometresOffDoesNotMoveTheEstimate) {
  Rig r;
  std::uint64_t t = 10000000;
  r.take(SensorRole::kHeading, heading_frame(0.0, 10), t);
  r.take(SensorRole::kCogSog, cog_sog_frame(0.0, 2.0, 10), t);  // north at 2 m/s
  r.fix_north(0.0, t);
  r.est.advance(t, r.in);
  t += 200000;
  r.take(SensorRole::kCogSog, cog_sog_frame(0.0, 2.0, 10), t);
  r.fix_north(0.4, t);
  r.est.advance(t, r.in);
  EXPECT_NEAR(r.est.y_m(), 0.4, 0.02);
  const std::uint32_t fixes = r.in.values().fix_seq;
  t += 200000;
  r.take(SensorRole::kCogSog, cog_sog_frame(0.0, 2.0, 10), t);
  r.fix_north(5000.0, t);  // the glitch
  EXPECT_EQ(r.in.values().fix_seq, fixes);
  EXPECT_EQ(r.diag.fixes_implausible, 1u);
  EXPECT_EQ(r.diag.frames_rejected, 0u);  // not a decode failure
  r.est.advance(t, r.in);
  EXPECT_NEAR(r.est.y_m(), 0.8, 0.02);  // dead reckoned from the last good fix
  r.sup.sensors(t, r.in, true);
  EXPECT_TRUE(r.alarms.active(Alarm::kImplausibleSample));
  t += 200000;
  r.take(SensorRole::kCogSog, cog_sog_frame(0.0, 2.0, 10), t);
  r.fix_north(1.2, t);  // the receiver is back on track
  EXPECT_EQ(r.in.values().fix_seq, fixes + 1);
  r.est.advance(t, r.in);
  EXPECT_NEAR(r.est.y_m(), 1.2, 0.02);  // 1e-7 deg on the wire: ~1 cm
  EXPECT_EQ(r.diag.nav_reinitialisations, 0u);
  // The alarm holds for its stated time after the last refusal, then clears.
  r.sup.sensors(t - 200000 + Supervisor::kImplausibleAlarmHoldUs - 1, r.in, true);
  EXPECT_TRUE(r.alarms.active(Alarm::kImplausibleSample));
  r.sup.sensors(t - 200000 + Supervisor::kImplausibleAlarmHoldUs, r.in, true);
  EXPECT_FALSE(r.alarms.active(Alarm::kImplausibleSample));
}

TEST(NavEstimatePlausibility, GnssSourceSwitchWithAnOffsetIsAReinitialisation) {
  Rig r;
  std::uint64_t t = 10000000;
  r.fix_north(0.0, t);
  // The position now comes 200 m off (another receiver, another datum): a stationary boat.
  const std::uint64_t first_off = t + 200000;
  for (t = first_off; t < first_off + 3000000; t += 200000) {
    r.fix_north(200.0, t);
    r.est.advance(t, r.in);
    EXPECT_NEAR(r.est.y_m(), 0.0, 0.02) << t;
  }
  EXPECT_EQ(r.diag.fixes_implausible, 15u);  // 3 s at 5 Hz
  EXPECT_EQ(r.diag.nav_reinitialisations, 0u);
  r.fix_north(200.0, t);  // 3 s of the offset
  EXPECT_EQ(r.diag.nav_reinitialisations, 1u);
  r.est.advance(t, r.in);
  EXPECT_NEAR(r.est.y_m(), 200.0, 0.02);
  r.sup.sensors(t, r.in, false);
  EXPECT_TRUE(r.alarms.active(Alarm::kNavReinitialised));
  r.sup.sensors(t + Supervisor::kReinitAlarmHoldUs, r.in, false);
  EXPECT_FALSE(r.alarms.active(Alarm::kNavReinitialised));
}

TEST(NavEstimatePlausibility, HeadingFlipping180DegreesIsNotFollowed) {
  Rig r;
  std::uint64_t t = 10000000;
  for (int k = 0; k < 100; ++k, t += 40000) {  // 25 Hz, flipping every second frame pair
    const double h = ((k / 2) % 2) != 0 ? kPi : 0.1;
    r.take(SensorRole::kHeading, heading_frame(h, 10), t);
    EXPECT_NEAR(r.in.values().heading_rad, 0.1, 1e-4) << k;
  }
  EXPECT_EQ(r.diag.headings_implausible, 50u);
  EXPECT_EQ(r.diag.nav_reinitialisations, 0u);
  control::NavInput nav{};
  r.est.controller_input(t, r.in, 0.0, nav);
  EXPECT_NEAR(static_cast<double>(nav.heading_rad), 0.1, 1e-4);
}

TEST(NavEstimatePlausibility, TurnAtTheModelsRateIsFollowed) {
  Rig r;
  // The maximum turn rate of the rig's model (2 K delta_max = 12 deg/s), sampled at 10 Hz:
  // every sample is taken.
  const double rate = 2.0 * r.board.vessel_K_per_s * r.board.rudder_limit_rad;
  std::uint64_t t = 10000000;
  double h = 0.0;
  for (int k = 0; k < 300; ++k, t += 100000) {
    h = control::wrap_two_pi(h + rate * 0.1);
    r.take(SensorRole::kHeading, heading_frame(h, 10), t);
    r.take(SensorRole::kRateOfTurn, rate_frame(rate, 10), t);
    // As a direction (a heading just below 2 pi is sent as 0, north).
    ASSERT_NEAR(control::wrap_pi(r.in.values().heading_rad - h), 0.0, 1e-4) << k;
  }
  EXPECT_EQ(r.diag.headings_implausible + r.diag.rates_implausible, 0u);
}

TEST(NavEstimatePlausibility, RateOfTurnBeyondTheModelsLimitRefused) {
  Rig r;
  const PlausibilityLimits l = plausibility_limits(r.board);
  const double edge = l.max_turn_rate_radps + l.rate_margin_radps;
  r.take(SensorRole::kRateOfTurn, rate_frame(0.9 * edge, 10), 1000000);
  EXPECT_NEAR(r.in.values().rate_radps, 0.9 * edge, 1e-4);
  r.take(SensorRole::kRateOfTurn, rate_frame(-1.1 * edge, 10), 1080000);
  EXPECT_NEAR(r.in.values().rate_radps, 0.9 * edge, 1e-4);
  EXPECT_EQ(r.diag.rates_implausible, 1u);
  // Not fresh from a refused sample: a sensor that only says so goes stale.
  EXPECT_EQ(r.in.freshness(SensorRole::kRateOfTurn).last_us(), 1000000u);
}

TEST(NavEstimatePlausibility, AVariationThatAppearsIsNotATurn) {
  Rig r;
  r.take(SensorRole::kHeading, heading_frame(1.0, 10), 1000000);  // true
  r.board.magnetic_variation_deg = 20.0;                          // the board key in use
  n2k::VesselHeading m;
  m.heading_rad = 1.0;
  m.reference = n2k::DirectionReference::kMagnetic;
  r.take(SensorRole::kHeading, frame_of(m, 10), 1080000);
  EXPECT_NEAR(r.in.values().heading_rad, 1.0 + deg_to_rad(20.0), 1e-4);
  EXPECT_EQ(r.diag.headings_implausible, 0u);
}

TEST(NavEstimatePlausibility, RefusedSamplesFromTheFirstSourceLetTheSecondTakeOver) {
  Rig r;
  std::uint64_t t = 1000000;
  // Source 10 sends a good heading, then only implausible ones; source 11 a good one.
  r.take(SensorRole::kHeading, heading_frame(0.5, 10), t);
  for (int k = 0; k < 20; ++k) {
    t += 100000;
    r.take(SensorRole::kHeading, heading_frame(0.5 + kPi, 10), t, 10);
    r.take(SensorRole::kHeading, heading_frame(0.5, 11), t, 11);
  }
  EXPECT_NEAR(r.in.values().heading_rad, 0.5, 1e-4);
  EXPECT_TRUE(r.in.fresh(SensorRole::kHeading, t));
}

}  // namespace
}  // namespace usv::fw::test::plausibility_test
