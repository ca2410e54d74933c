// TrafficWatch through its own API: our own ship from the inputs and the estimate (ground
// velocity from a fresh COG/SOG, else the heading at the estimate's speed; the encounters'
// heading the compass while fresh and true, else the course; no position without a datum
// and a fix), the COLREG parameters of board and mission checked together, the target
// table configured with the COLREG clearance and our MMSI, the counters copied each tick.
#include "usv/fw/traffic_watch.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "../autopilot/ais_frames.hpp"
#include "stage_fixtures.hpp"
#include "usv/control/angles.hpp"
#include "usv/control/geodesy.hpp"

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
  ModeMachine modes;
  AlarmLog alarms{log, modes};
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
    TrafficWatch w(r.board, r.mission, r.diag, r.log, r.alarms);
    char why[256] = "untouched";
    EXPECT_TRUE(w.check(why, sizeof why));
    EXPECT_STREQ(why, "untouched");
  }
  // A minimum alteration above the board's maximum: each key in its range, not together.
  r.mission.colreg.min_alteration_deg =
      control::rad_to_deg(static_cast<double>(r.board.colreg.max_alteration_rad)) + 10.0;
  r.mission.colreg.min_cpa_m = 42.0;
  TrafficWatch w(r.board, r.mission, r.diag, r.log, r.alarms);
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
  TrafficWatch w(r.board, r.mission, r.diag, r.log, r.alarms);
  r.diag.ais.position_reports = 99;  // stale: the tick overwrites it with the table's
  w.tick(10000000, r.in, r.est);
  EXPECT_EQ(r.diag.ais.position_reports, w.traffic().table().diagnostics().position_reports);
  EXPECT_EQ(r.diag.ais.position_reports, 0u);
  double course = 0;
  EXPECT_FALSE(w.avoidance_course(course));  // nobody to give way to
}

// Keeps the lines that mention `what`.
class Lines final : public Logger {
 public:
  explicit Lines(const char* what) : what_(what) {}
  void line(const char* text) noexcept override {
    if (std::strstr(text, what_) != nullptr) {
      ++count;
      std::snprintf(last, sizeof last, "%s", text);
    }
  }
  int count = 0;
  char last[kLogLineMax] = {};

 private:
  const char* what_;
};

// A vessel 25 m dead ahead, coming at us at 3 m/s while we make 2 m/s: head-on, give way to
// starboard, but no alteration up to 90 deg passes it at the clearance (on 90 deg it passes
// about 14 m off). The decision must not be silent: one log line with the CPA on the course
// steered, and the colreg-insufficient alarm until no decision falls short (here the target
// goes stale and is dropped).
// Our own ship at 54 N 10 E heading north at 2 m/s, fresh every time own_frames() is
// called, and vessels reported north of it heading south at 3 m/s: the setting of the
// alarm and encounter-line tests below.
struct Encounters {
  Rig& r;
  TrafficWatch& w;
  control::GeodeticDatum datum{};
  std::uint8_t seq = 0;
  Encounters(Rig& rig, TrafficWatch& watch) : r(rig), w(watch) {
    EXPECT_EQ(control::make_datum(54.0 * kPi / 180.0, 10.0 * kPi / 180.0, 0.0, datum),
              control::GeodesyStatus::kOk);
    r.in.set_datum(datum);
    w.set_datum(datum);
  }
  void own_frames(std::uint64_t t) {
    n2k::PositionRapid p;
    p.latitude_deg = 54.0;
    p.longitude_deg = 10.0;
    r.take(SensorRole::kPosition, frame_of(p, 10), t);
    r.take(SensorRole::kCogSog, cog_sog_frame(0.0, 2.0, 10), t);
    r.take(SensorRole::kHeading, heading_frame(0.0, 10), t);
    r.est.advance(t, r.in);
  }
  void report(std::uint32_t mmsi, double east_m, double north_m, std::uint64_t t) {
    control::GeodeticPoint g;
    ASSERT_EQ(control::local_to_geodetic(datum, east_m, north_m, g), control::GeodesyStatus::kOk);
    AisReport rep;
    rep.mmsi = mmsi;
    rep.lat_deg = control::rad_to_deg(g.lat_rad);
    rep.lon_deg = control::rad_to_deg(g.lon_rad);
    rep.cog_rad = kPi;
    rep.sog_mps = 3.0;
    rep.heading_rad = kPi;
    for (const auto& f : class_a_frames(rep, 60, seq)) w.traffic().frame(f, t, r.diag);
    seq = static_cast<std::uint8_t>((seq + 1) & 7);
  }
};

TEST(TrafficWatch, AnInsufficientDecisionIsLoggedAndRaisesTheAlarmUntilNoneIs) {
  Rig r;
  Lines lines("no alteration clears");
  ModeMachine modes;
  AlarmLog alarms{lines, modes};
  TrafficWatch w(r.board, r.mission, r.diag, lines, alarms);
  Encounters e(r, w);
  std::uint64_t t = 10000000;
  e.own_frames(t);
  e.report(257000009, 0.0, 25.0, t);
  w.tick(t, r.in, r.est);
  ASSERT_EQ(w.traffic().count(), 1u);
  const control::ColregDecision& d = w.traffic().decision(0);
  EXPECT_EQ(d.encounter, control::Encounter::kHeadOn);
  EXPECT_FALSE(d.alteration_sufficient);
  EXPECT_TRUE(alarms.active(Alarm::kColregInsufficient));
  EXPECT_EQ(r.diag.colreg.insufficient_now, 1u);
  ASSERT_EQ(lines.count, 1);
  EXPECT_NE(std::strstr(lines.last, "mmsi=257000009 head-on"), nullptr) << lines.last;
  // The CPA on the course steered (90 deg to starboard, at our 2 m/s), computed here.
  const double rx = 0.0 - 2.0, ry = -3.0;  // its velocity relative to ours
  const double tc = -(25.0 * ry) / (rx * rx + ry * ry);
  const double cpa = std::hypot(rx * tc, 25.0 + ry * tc);
  char want[32];
  std::snprintf(want, sizeof want, "cpa=%.0fm", cpa);
  EXPECT_NE(std::strstr(lines.last, want), nullptr) << lines.last << " want " << want;
  EXPECT_NE(std::strstr(lines.last, "steering 90deg (starboard 90deg)"), nullptr) << lines.last;
  // Still short the next tick: the alarm stays, no second line.
  t += 100000;
  e.own_frames(t);
  w.tick(t, r.in, r.est);
  EXPECT_TRUE(alarms.active(Alarm::kColregInsufficient));
  EXPECT_EQ(lines.count, 1);
  // No report for a minute: the target is dropped, no decision falls short, cleared.
  t += 60000000;
  e.own_frames(t);
  w.tick(t, r.in, r.est);
  EXPECT_EQ(w.traffic().count(), 0u);
  EXPECT_EQ(r.diag.colreg.insufficient_now, 0u);
  EXPECT_FALSE(alarms.active(Alarm::kColregInsufficient));
  EXPECT_EQ(alarms.alarms().raised_count(Alarm::kColregInsufficient), 1u);
  EXPECT_STREQ(to_string(Alarm::kColregInsufficient), "colreg-insufficient");
}

// Every line, for the encounter lines' test below.
class AllLines final : public Logger {
 public:
  void line(const char* text) noexcept override { lines.emplace_back(text); }
  [[nodiscard]] int count(const char* needle) const {
    int n = 0;
    for (const auto& l : lines) n += l.find(needle) != std::string::npos ? 1 : 0;
    return n;
  }
  std::vector<std::string> lines;
};

// The encounter lines follow which vessels are ranked, not the order they are ranked in:
// two head-on vessels engaged (a line each), then swapping ranks (no line: neither was
// released nor is new), then the nearer one's reports stop and it is dropped (one "released
// (no longer tracked)" line, for it alone).
TEST(TrafficWatch, EncounterLinesFollowTheRankingNotItsOrder) {
  Rig r;
  AllLines lines;
  ModeMachine modes;
  AlarmLog alarms{lines, modes};
  TrafficWatch w(r.board, r.mission, r.diag, lines, alarms);
  Encounters e(r, w);
  std::uint64_t t = 10000000;
  const std::uint32_t a = 257000021, b = 257000022;
  e.own_frames(t);
  e.report(a, 2.0, 300.0, t);   // TCPA 60 s (closing at 5 m/s)
  e.report(b, -2.0, 500.0, t);  // TCPA 100 s
  w.tick(t, r.in, r.est);
  ASSERT_EQ(w.traffic().count(), 2u);
  EXPECT_EQ(w.traffic().target(0).mmsi, a);
  EXPECT_EQ(w.traffic().decision(0).encounter, control::Encounter::kHeadOn);
  EXPECT_EQ(w.traffic().decision(1).encounter, control::Encounter::kHeadOn);
  EXPECT_EQ(lines.count("colreg mmsi=257000021"), 1);
  EXPECT_EQ(lines.count("colreg mmsi=257000022"), 1);
  EXPECT_EQ(lines.count("released"), 0);
  // a now farther than b: the ranks swap, the encounters held.
  t += 100000;
  e.own_frames(t);
  e.report(a, 2.0, 700.0, t);
  w.tick(t, r.in, r.est);
  ASSERT_EQ(w.traffic().count(), 2u);
  EXPECT_EQ(w.traffic().target(0).mmsi, b);
  EXPECT_EQ(w.traffic().decision(1).encounter, control::Encounter::kHeadOn);
  EXPECT_EQ(lines.count("released"), 0);
  EXPECT_EQ(lines.count("ais target mmsi="), 2);  // each tracked once, not again
  // b reported every 2 s, a no more: a is dropped as stale (30 s at 3 m/s, class A).
  for (int k = 0; k < 20; ++k) {
    t += 2000000;
    e.own_frames(t);
    e.report(b, -2.0, 500.0, t);
    w.tick(t, r.in, r.est);
  }
  ASSERT_EQ(w.traffic().count(), 1u);
  EXPECT_EQ(w.traffic().target(0).mmsi, b);
  EXPECT_EQ(lines.count("colreg mmsi=257000021 head-on released (no longer tracked)"), 1);
  EXPECT_EQ(lines.count("released"), 1);
}

}  // namespace
}  // namespace usv::fw::test::traffic_watch_test
