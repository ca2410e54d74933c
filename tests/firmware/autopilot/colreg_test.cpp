// Each COLREG encounter through the whole autopilot in TRACK: the harness's vessel on a
// straight route (north-east, 2 m/s), another vessel on a constant course and speed whose
// class A reports reach the bus every 2 s from the trusted AIS address. What the rules ask is
// judged from the two vessels' true positions and our heading, by this test's own geometry:
//   head-on (rule 14): an alteration to starboard of at least the rule 8 minimum, passing
//     port to port;
//   crossing, the other on our starboard side (rules 15, 16): to starboard, passing astern;
//   crossing, the other on our port side (rule 17): course held while the give-way vessel
//     can still act, then action by the stand-on threshold, never a turn to port;
//   overtaking (rule 13): clear of it, and past;
// and in every case: never closer than the minimum CPA, and back on the route (its leg,
// not the first waypoint) once the encounter is released.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>

#include "ais_frames.hpp"
#include "harness.hpp"

namespace usv::fw::test {
namespace {

using n2k::AutopilotCommandKind;
constexpr double kDeg = control::kPi / 180.0;
constexpr double kRouteCourse = 45.0 * kDeg;

struct Vessel {
  double x = 0, y = 0, course = 0, speed = 0;
};

// A point `along` metres along the route from the origin and `right` metres to its
// starboard side.
Vessel place(double along, double right, double course_deg, double speed) {
  const double tx = std::sin(kRouteCourse), ty = std::cos(kRouteCourse);
  Vessel v;
  v.x = along * tx + right * ty;
  v.y = along * ty - right * tx;
  v.course = course_deg * kDeg;
  v.speed = speed;
  return v;
}

struct Trace {
  double min_range_m = 1e9;
  // While on the avoidance leg (the encounter engaged): + = to starboard of the route.
  // (unwrapped: a round turn to starboard stays +).
  double max_heading_change_deg = -1e9;
  double min_heading_change_deg = 1e9;
  double max_abs_change_before_avoid_deg = 0;  // course held before the avoidance leg
  double bearing_at_cpa_deg = 0;    // of the other vessel from our heading, + = starboard
  double astern_at_cpa = 0;         // (us - it) . its velocity at the CPA: < 0 = astern of it
  double first_avoid_range_m = -1;  // range when the avoidance leg began
  double first_avoid_tcpa_s = -1;   // and the TCPA then (true positions and velocities)
  bool avoided = false;
  bool released = false;
  double final_xte_m = 0;
  std::uint32_t final_leg = 0;
  control::Encounter encounter = control::Encounter::kNone;
};

// `keys`: the mission's [colreg] table.
Trace run_encounter(const Vessel& start, int ticks, const ColregKeys& keys = {}) {
  Harness h(false);
  h.mission->colreg = keys;
  h.mission->obstacle_count = 0;  // the test's vessel only
  h.mission->waypoints[1].x_m = 600.0;
  h.mission->waypoints[1].y_m = 600.0;
  h.init();
  h.heading_rad = kRouteCourse;
  h.run(3);
  h.command(AutopilotCommandKind::kTrack);
  const std::uint8_t ais = h.board->sources.ais.address[0];
  Vessel o = start;
  Trace tr;
  std::uint8_t seq = 0;
  double unwrapped_deg = 0, prev_heading = h.heading_rad;
  for (int i = 0; i < ticks; ++i) {
    if (i % 25 == 0) {
      control::GeodeticPoint g;
      EXPECT_EQ(control::local_to_geodetic(h.datum, o.x, o.y, g), control::GeodesyStatus::kOk);
      AisReport r;
      r.mmsi = 257000009;
      r.lat_deg = control::rad_to_deg(g.lat_rad);
      r.lon_deg = control::rad_to_deg(g.lon_rad);
      r.cog_rad = o.course;
      r.sog_mps = o.speed;
      r.heading_rad = o.course;
      for (const auto& f : class_a_frames(r, ais, seq)) h.send_frame(f);
      seq = static_cast<std::uint8_t>((seq + 1) & 7);
    }
    h.tick();
    o.x += 0.08 * o.speed * std::sin(o.course);
    o.y += 0.08 * o.speed * std::cos(o.course);
    const double dx = o.x - h.x_m, dy = o.y - h.y_m;
    const double range = std::hypot(dx, dy);
    unwrapped_deg += control::wrap_pi(h.heading_rad - prev_heading) / kDeg;
    prev_heading = h.heading_rad;
    const double change = unwrapped_deg;
    if (!tr.avoided && std::fabs(change) > tr.max_abs_change_before_avoid_deg) {
      tr.max_abs_change_before_avoid_deg = std::fabs(change);
    }
    if (h.ap->last_tick().avoiding && !tr.released) {
      if (change > tr.max_heading_change_deg) tr.max_heading_change_deg = change;
      if (change < tr.min_heading_change_deg) tr.min_heading_change_deg = change;
    }
    if (range < tr.min_range_m) {
      tr.min_range_m = range;
      tr.bearing_at_cpa_deg = control::wrap_pi(std::atan2(dx, dy) - h.heading_rad) / kDeg;
      tr.astern_at_cpa = -dx * std::sin(o.course) - dy * std::cos(o.course);
    }
    const TickRecord& rec = h.ap->last_tick();
    if (rec.avoiding && !tr.avoided) {
      tr.avoided = true;
      tr.first_avoid_range_m = range;
      const double vx = o.speed * std::sin(o.course) - 2.0 * std::sin(h.heading_rad);
      const double vy = o.speed * std::cos(o.course) - 2.0 * std::cos(h.heading_rad);
      tr.first_avoid_tcpa_s = -(dx * vx + dy * vy) / (vx * vx + vy * vy);
      if (h.ap->traffic().count() > 0) tr.encounter = h.ap->traffic().decision(0).encounter;
    }
    if (tr.avoided && !rec.avoiding) tr.released = true;
    if (std::getenv("COLREG_TRACE") != nullptr && i % 25 == 0) {
      double c = 0;
      const bool a = h.ap->traffic().avoidance_course(c);
      std::printf(
          "t=%5.1f hdg=%+6.1f range=%6.1f avoid=%d course=%6.1f xte=%6.1f rud=%+5.1f obs=%u "
          "st=%d\n",
          i * 0.08, change, range, a ? 1 : 0, c / kDeg, rec.xte_m, rec.rudder_cmd_rad / kDeg,
          rec.obstacles, static_cast<int>(rec.steer_status));
    }
    tr.final_xte_m = rec.xte_m;
    tr.final_leg = rec.leg;
    EXPECT_EQ(rec.mode, Mode::kTrack) << "tick " << i;
  }
  std::printf(
      "[colreg] min range %.1f m, heading change %+.0f..%+.0f deg, bearing at CPA "
      "%+.0f deg, astern %.1f, avoid from %.0f m / TCPA %.0f s, final xte %.1f m\n",
      tr.min_range_m, tr.min_heading_change_deg, tr.max_heading_change_deg, tr.bearing_at_cpa_deg,
      tr.astern_at_cpa, tr.first_avoid_range_m, tr.first_avoid_tcpa_s, tr.final_xte_m);
  return tr;
}

void back_on_route(const Trace& t) {
  EXPECT_TRUE(t.released);
  EXPECT_LT(std::fabs(t.final_xte_m), 5.0);
  EXPECT_EQ(t.final_leg, 0u);  // the one leg of the route, not restarted elsewhere
}

TEST(ColregAutopilot, HeadOnAltersToStarboardAndPassesPortToPort) {
  const Trace t = run_encounter(place(300.0, 0.0, 225.0, 2.0), 2500);
  EXPECT_TRUE(t.avoided);
  EXPECT_EQ(t.encounter, control::Encounter::kHeadOn);
  EXPECT_GE(t.max_heading_change_deg, 25.0);  // readily apparent (30 deg ordered)
  EXPECT_GT(t.min_heading_change_deg, -5.0);  // no turn to port
  EXPECT_LT(t.bearing_at_cpa_deg, 0.0);       // it passes on our port side
  EXPECT_GE(t.min_range_m, 20.0);
  back_on_route(t);
}

// The mission's [colreg] keys take the board's place: a 60 deg smallest alteration makes the
// head-on alteration 60 deg (30 with the board's).
TEST(ColregAutopilot, MissionColregKeysTakeTheBoardsPlace) {
  ColregKeys keys;
  keys.min_alteration_deg = 60.0;
  const Trace t = run_encounter(place(300.0, 0.0, 225.0, 2.0), 2500, keys);
  EXPECT_TRUE(t.avoided);
  EXPECT_EQ(t.encounter, control::Encounter::kHeadOn);
  EXPECT_GE(t.max_heading_change_deg, 55.0);
  EXPECT_GT(t.min_heading_change_deg, -5.0);
  back_on_route(t);
  const Trace board = run_encounter(place(300.0, 0.0, 225.0, 2.0), 2500);
  EXPECT_LT(board.max_heading_change_deg, 45.0);
}

// A mission key that does not fit with the board's others (each was in its range when the
// files were read) stops the autopilot at init, saying which.
TEST(ColregAutopilot, MissionColregInconsistentWithTheBoardRefusedAtInit) {
  Harness h(false);
  h.board->colreg.max_alteration_rad = control::deg_to_rad(control::Scalar(50));
  h.mission->colreg.min_alteration_deg = 70.0;
  Autopilot ap(*h.board, *h.mission, h.ap_bus, h.log);
  char why[256] = {};
  EXPECT_EQ(ap.init(why, sizeof why), AutopilotStatus::kControllerRejected);
  EXPECT_NE(std::string(why).find("colreg"), std::string::npos) << why;
  EXPECT_NE(std::string(why).find("max_alteration_deg 50.0"), std::string::npos) << why;
  h.mission->colreg.min_alteration_deg = 45.0;
  Autopilot ok(*h.board, *h.mission, h.ap_bus, h.log);
  EXPECT_EQ(ok.init(why, sizeof why), AutopilotStatus::kOk) << why;
}

TEST(ColregAutopilot, CrossingFromStarboardGivesWayAndPassesAstern) {
  const Trace t = run_encounter(place(150.0, 150.0, 315.0, 2.0), 2500);
  EXPECT_TRUE(t.avoided);
  EXPECT_EQ(t.encounter, control::Encounter::kCrossingGiveWay);
  EXPECT_GE(t.max_heading_change_deg, 25.0);
  EXPECT_GT(t.min_heading_change_deg, -5.0);
  EXPECT_LT(t.astern_at_cpa, 0.0);  // astern of it, never ahead
  EXPECT_GE(t.min_range_m, 20.0);
  back_on_route(t);
}

TEST(ColregAutopilot, CrossingFromPortStandsOnUntilTheThresholdThenActsToStarboard) {
  const Trace t = run_encounter(place(150.0, -150.0, 135.0, 2.0), 2500);
  EXPECT_TRUE(t.avoided);
  EXPECT_EQ(t.encounter, control::Encounter::kCrossingStandOn);
  // Course held while the give-way vessel could act ...
  EXPECT_LT(t.max_abs_change_before_avoid_deg, 3.0);
  // ... then action by the threshold (30 s, with a report interval of slack), to starboard.
  EXPECT_LE(t.first_avoid_tcpa_s, 32.5);
  EXPECT_GT(t.first_avoid_tcpa_s, 20.0);
  EXPECT_GE(t.max_heading_change_deg, 25.0);
  EXPECT_GT(t.min_heading_change_deg, -5.0);  // never to port for a vessel on our port side
}

// The stand-on action against a vessel of our speed crossing from port: the smallest
// starboard alteration that clears it (66 deg) runs nearly parallel to it and takes about
// 80 s to open the range, then the rejoin. It keeps the clearance only if nothing but the
// COLREG course steers it: the MPC's repulsion from the vessel's domain, when it was also
// an obstacle, swung us back towards it and the hulls passed 1.4 m apart.
TEST(ColregAutopilot, CrossingFromPortActionKeepsTheCpaAndRejoins) {
  const Trace t = run_encounter(place(150.0, -150.0, 135.0, 2.0), 6200);
  EXPECT_TRUE(t.avoided);
  EXPECT_GT(t.min_range_m, 20.0);
  EXPECT_GT(t.min_heading_change_deg, -5.0);  // never to port for a vessel on our port side
  back_on_route(t);
}

TEST(ColregAutopilot, OvertakingKeepsClearAndPasses) {
  const Trace t = run_encounter(place(80.0, 0.0, 45.0, 0.8), 4000);
  EXPECT_TRUE(t.avoided);
  EXPECT_EQ(t.encounter, control::Encounter::kOvertaking);
  EXPECT_GE(std::fabs(t.max_heading_change_deg) > std::fabs(t.min_heading_change_deg)
                ? std::fabs(t.max_heading_change_deg)
                : std::fabs(t.min_heading_change_deg),
            25.0);
  EXPECT_GE(t.min_range_m, 20.0);
  back_on_route(t);
}

TEST(ColregAutopilot, NoTrafficNoAvoidanceLeg) {
  // A vessel far off the route and opening: never an encounter.
  const Trace t = run_encounter(place(0.0, 400.0, 135.0, 2.0), 500);
  EXPECT_FALSE(t.avoided);
  EXPECT_LT(std::fabs(t.final_xte_m), 5.0);
}

}  // namespace
}  // namespace usv::fw::test
