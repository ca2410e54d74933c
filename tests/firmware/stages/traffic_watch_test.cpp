// TrafficWatch through its own API: our own ship from the inputs and the estimate (ground
// velocity from a fresh COG/SOG, else the heading at the estimate's speed; the encounters'
// heading the compass while fresh and true, else the course; no position without a datum
// and a fix), the COLREG parameters of board and mission checked together, the target
// table configured with the COLREG clearance and our MMSI, the counters copied each tick.
#include "usv/fw/traffic_watch.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "stage_fixtures.hpp"
#include "usv/control/angles.hpp"

namespace usv::fw::test::traffic_watch_test {
namespace {

constexpr double kPi = control::kPi;

struct Rig {
  BoardConfig board = two_source_board();
  MissionConfig mission;
  AddressClaimer claims{0x1234, 100};
  SensorInputs in{board, claims};
  NavEstimate est{board};
  FirmwareDiagnostics diag;
  CountingLogger log;
  void take(SensorRole r, const hal::CanFrame& f, std::uint64_t t) {
    in.take(r, f, 10, t, true, diag, log);
  }
};

TEST(TrafficWatch, GroundVelocityFromAFreshCogSog) {
  Rig r;
  const std::uint64_t t = 10000000;
  r.take(SensorRole::kHeading, heading_frame(0.3, 10), t);
  r.take(SensorRole::kCogSog, cog_sog_frame(kPi / 2, 2.0, 10), t);  // east at 2 m/s
  r.est.advance(t, r.in);
  const OwnShipNow s = own_ship(t, r.in, r.est);
  EXPECT_FALSE(s.own.valid);  // no datum, no fix
  // The wire carries angles in 1e-4 rad: 2 m/s x 1e-4 of a velocity's direction.
  EXPECT_NEAR(s.own.vx_mps, 2.0, 1e-3);
  EXPECT_NEAR(s.own.vy_mps, 0.0, 1e-3);
  EXPECT_DOUBLE_EQ(s.heading_rad, 0.3);  // the compass: fresh and true
}

TEST(TrafficWatch, HeadingAtTheEstimatesSpeedWhenCogSogIsStale) {
  Rig r;
  r.board.nominal_speed_mps = 1.5;
  const std::uint64_t t0 = 10000000;
  r.take(SensorRole::kCogSog, cog_sog_frame(kPi / 2, 2.0, 10), t0);
  const std::uint64_t t = t0 + r.board.speed_timeout_us + 1;
  r.take(SensorRole::kHeading, heading_frame(kPi, 10), t);  // south
  r.est.advance(t, r.in);
  ASSERT_DOUBLE_EQ(r.est.speed_mps(), 1.5);
  const OwnShipNow s = own_ship(t, r.in, r.est);
  EXPECT_NEAR(s.own.vx_mps, 0.0, 1e-3);
  EXPECT_NEAR(s.own.vy_mps, -1.5, 1e-3);
  EXPECT_NEAR(s.heading_rad, kPi, 1e-4);
}

TEST(TrafficWatch, AMagneticHeadingIsNotTheEncountersHeading) {
  Rig r;
  const std::uint64_t t = 10000000;
  r.take(SensorRole::kHeading, magnetic_heading_frame(0.3, 10), t);
  r.take(SensorRole::kCogSog, cog_sog_frame(1.0, 2.0, 10), t);
  ASSERT_FALSE(r.in.values().heading_true);
  r.est.advance(t, r.in);
  EXPECT_DOUBLE_EQ(own_ship(t, r.in, r.est).heading_rad, 1.0);  // the course over ground
}

TEST(TrafficWatch, AStaleHeadingIsNotTheEncountersHeading) {
  Rig r;
  const std::uint64_t t = 10000000;
  r.take(SensorRole::kHeading, heading_frame(0.3, 10), t);
  const std::uint64_t later = t + r.board.heading_timeout_us + 1;
  r.take(SensorRole::kCogSog, cog_sog_frame(1.2, 2.0, 10), later);
  r.est.advance(later, r.in);
  EXPECT_DOUBLE_EQ(own_ship(t, r.in, r.est).heading_rad, 0.3);  // fresh at t
  EXPECT_DOUBLE_EQ(own_ship(later, r.in, r.est).heading_rad, 1.2);
}

TEST(TrafficWatch, PositionFromTheEstimateOnceADatumAndAFixAreHad) {
  Rig r;
  control::GeodeticDatum datum{};
  ASSERT_EQ(control::make_datum(control::deg_to_rad(54.0), control::deg_to_rad(10.0), 0.0, datum),
            control::GeodesyStatus::kOk);
  r.in.set_datum(datum);
  const std::uint64_t t = 10000000;
  n2k::PositionRapid p;
  p.latitude_deg = 54.001;  // ~111 m north of the datum
  p.longitude_deg = 10.0;
  r.take(SensorRole::kPosition, frame_of(p, 10), t);
  r.est.advance(t, r.in);
  const OwnShipNow s = own_ship(t, r.in, r.est);
  EXPECT_TRUE(s.own.valid);
  EXPECT_DOUBLE_EQ(s.own.x_m, r.est.x_m());
  EXPECT_DOUBLE_EQ(s.own.y_m, r.est.y_m());
  EXPECT_NEAR(s.own.y_m, 111.3, 0.5);
}

TEST(TrafficWatch, MissionKeysReplaceTheBoardsAndMustFitWithThem) {
  Rig r;
  {
    TrafficWatch w(r.board, r.mission, r.diag, r.log);
    char why[256] = "untouched";
    EXPECT_TRUE(w.check(why, sizeof why));
    EXPECT_STREQ(why, "untouched");
  }
  // A minimum alteration above the board's maximum: each key in its range, not together.
  r.mission.colreg.min_alteration_deg =
      control::rad_to_deg(static_cast<double>(r.board.colreg.max_alteration_rad)) + 10.0;
  r.mission.colreg.min_cpa_m = 42.0;
  TrafficWatch w(r.board, r.mission, r.diag, r.log);
  EXPECT_FLOAT_EQ(static_cast<float>(w.colreg().min_cpa_m), 42.0f);
  char why[256] = "";
  EXPECT_FALSE(w.check(why, sizeof why));
  EXPECT_NE(std::strstr(why, "colreg: the mission's [colreg] with the board's"), nullptr) << why;
  EXPECT_FALSE(w.check(nullptr, 0));  // no room for the reason: still refused
}

TEST(TrafficWatch, TargetTableKeepsTheColregClearanceAndKnowsOurMmsi) {
  BoardConfig board = two_source_board();
  board.own_mmsi = 257000001;
  control::ColregParams colreg;
  colreg.min_cpa_m = 35.0f;
  const AisTargetConfig c = ais_config(board, colreg);
  EXPECT_EQ(c.own_mmsi, 257000001u);
  EXPECT_DOUBLE_EQ(c.domain.min_clearance_m, 35.0);
}

TEST(TrafficWatch, TickCopiesTheCountersIntoTheDiagnostics) {
  Rig r;
  TrafficWatch w(r.board, r.mission, r.diag, r.log);
  r.diag.ais.position_reports = 99;  // stale: the tick overwrites it with the table's
  w.tick(10000000, r.in, r.est);
  EXPECT_EQ(r.diag.ais.position_reports, w.traffic().table().diagnostics().position_reports);
  EXPECT_EQ(r.diag.ais.position_reports, 0u);
  double course = 0;
  EXPECT_FALSE(w.avoidance_course(course));  // nobody to give way to
}

}  // namespace
}  // namespace usv::fw::test::traffic_watch_test
