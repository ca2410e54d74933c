// [[traffic]] vessels: the scenario tables (strict, errors with file and line), the motion
// and hull geometry against hand-worked positions, the M.1371 reporting intervals against
// the standard's tables, and the encounter figures on synthetic tracks with known answers.
#include "usv/sim/traffic.hpp"

#include <dirent.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "usv/control/angles.hpp"
#include "usv/sim/metrics.hpp"
#include "usv/sim/scenario.hpp"

namespace usv::sim {
namespace {

using control::deg_to_rad;

const char* kBase = R"(name = "t"
duration_s = 100.0
[vessel]
K = 0.6463
T = 1.0674
speed_mps = 2.0
[start]
x_m = 0.0
y_m = 0.0
heading_deg = 0.0
[route]
waypoints_m = [[0.0, 0.0], [0.0, 100.0]]
datum_lat_deg = 30.0
datum_lon_deg = 120.0
)";

const char* kVessel = R"(
[[traffic]]
mmsi = 257000001
ais_class = "A"
name = "HEAD ON"
length_m = 8.0
beam_m = 3.0
x_m = 0.0
y_m = 160.0
course_deg = 180.0
speed_mps = 2.0
)";

ScenarioStatus load(const std::string& text, Scenario& sc, ScenarioError& err) {
  return load_scenario_from_string(text, "traffic.toml", sc, err);
}

TEST(TrafficScenario, ParsesEveryKey) {
  const std::string text = std::string(kBase) + kVessel + R"(
[[traffic]]
mmsi = 338000002
ais_class = "B"
length_m = 12.0
beam_m = 4.0
x_m = -50.0
y_m = 20.5
course_deg = 90
speed_mps = 0
nav_status = "moored"
ais = false
legs = [[10.0, 180.0, 1.5], [20, 270.0, 0.0]]
)";
  Scenario sc;
  ScenarioError err;
  ASSERT_EQ(load(text, sc, err), ScenarioStatus::kOk) << err.message;
  ASSERT_EQ(sc.traffic.size(), 2u);
  const TrafficSpec& a = sc.traffic[0];
  EXPECT_EQ(a.mmsi, 257000001u);
  EXPECT_EQ(a.ais_class, AisClassSpec::kA);
  EXPECT_EQ(a.name, "HEAD ON");
  EXPECT_DOUBLE_EQ(a.length_m, 8.0);
  EXPECT_DOUBLE_EQ(a.beam_m, 3.0);
  EXPECT_DOUBLE_EQ(a.y_m, 160.0);
  EXPECT_NEAR(a.course_rad, deg_to_rad(180.0), 1e-12);
  EXPECT_TRUE(a.ais);
  EXPECT_EQ(a.nav_status, TrafficNavStatus::kUnderWay);
  EXPECT_TRUE(a.legs.empty());
  const TrafficSpec& b = sc.traffic[1];
  EXPECT_EQ(b.ais_class, AisClassSpec::kB);
  EXPECT_EQ(b.name, "");
  EXPECT_FALSE(b.ais);
  EXPECT_EQ(b.nav_status, TrafficNavStatus::kMoored);
  ASSERT_EQ(b.legs.size(), 2u);
  EXPECT_DOUBLE_EQ(b.legs[1].t_s, 20.0);
  EXPECT_NEAR(b.legs[1].course_rad, deg_to_rad(270.0), 1e-12);
  EXPECT_DOUBLE_EQ(b.legs[0].speed_mps, 1.5);
}

TEST(TrafficScenario, NoTrafficIsEmpty) {
  Scenario sc;
  ScenarioError err;
  ASSERT_EQ(load(kBase, sc, err), ScenarioStatus::kOk) << err.message;
  EXPECT_TRUE(sc.traffic.empty());
}

struct Bad {
  const char* what;
  std::string from;
  std::string to;
  ScenarioStatus status;
  const char* key;
  const char* part;
};

TEST(TrafficScenario, BadTablesGiveClearErrors) {
  const std::vector<Bad> cases = {
      {"unknown key", "speed_mps = 2.0\n", "speed_mps = 2.0\nsog_kn = 4.0\n",
       ScenarioStatus::kUnknownKey, "traffic[0].sog_kn", "accepted in traffic[0]: mmsi, ais_class"},
      {"missing mmsi", "mmsi = 257000001\n", "", ScenarioStatus::kMissingKey, "traffic[0].mmsi",
       "missing"},
      {"mmsi zero", "mmsi = 257000001", "mmsi = 0", ScenarioStatus::kOutOfRange, "traffic[0].mmsi",
       "[1, 999999999]"},
      {"mmsi ten digits", "mmsi = 257000001", "mmsi = 2570000010", ScenarioStatus::kOutOfRange,
       "traffic[0].mmsi", "out of range"},
      {"mmsi as float", "mmsi = 257000001", "mmsi = 257000001.0", ScenarioStatus::kWrongType,
       "traffic[0].mmsi", "integer"},
      {"class C", "ais_class = \"A\"", "ais_class = \"C\"", ScenarioStatus::kUnknownValue,
       "traffic[0].ais_class", "\"A\", \"B\""},
      {"lower-case name", "name = \"HEAD ON\"", "name = \"head on\"", ScenarioStatus::kOutOfRange,
       "traffic[0].name", "AIS text"},
      {"long name", "name = \"HEAD ON\"", "name = \"ABCDEFGHIJKLMNOPQRSTU\"",
       ScenarioStatus::kOutOfRange, "traffic[0].name", "20 characters"},
      {"zero length", "length_m = 8.0", "length_m = 0.0", ScenarioStatus::kOutOfRange,
       "traffic[0].length_m", "out of range"},
      {"missing beam", "beam_m = 3.0\n", "", ScenarioStatus::kMissingKey, "traffic[0].beam_m",
       "missing"},
      {"course 400", "course_deg = 180.0", "course_deg = 400.0", ScenarioStatus::kOutOfRange,
       "traffic[0].course_deg", "[0, 360]"},
      {"negative speed", "speed_mps = 2.0\n", "speed_mps = -1.0\n", ScenarioStatus::kOutOfRange,
       "traffic[0].speed_mps", "out of range"},
      {"ais as string", "speed_mps = 2.0\n", "speed_mps = 2.0\nais = \"no\"\n",
       ScenarioStatus::kWrongType, "traffic[0].ais", "true or false"},
      {"unknown status", "speed_mps = 2.0\n", "speed_mps = 2.0\nnav_status = \"fishing\"\n",
       ScenarioStatus::kUnknownValue, "traffic[0].nav_status", "at_anchor"},
      {"leg not a triple", "speed_mps = 2.0\n", "speed_mps = 2.0\nlegs = [[10.0, 90.0]]\n",
       ScenarioStatus::kWrongType, "traffic[0].legs[0]", "[t_s, course_deg, speed_mps]"},
      {"legs out of order", "speed_mps = 2.0\n",
       "speed_mps = 2.0\nlegs = [[10.0, 90.0, 1.0], [5.0, 0.0, 1.0]]\n",
       ScenarioStatus::kOutOfRange, "traffic[0].legs[1][0]", "after the previous"},
      {"leg after the run", "speed_mps = 2.0\n", "speed_mps = 2.0\nlegs = [[200.0, 90.0, 1.0]]\n",
       ScenarioStatus::kOutOfRange, "traffic[0].legs[0][0]", "[0, 100]"},
  };
  for (const Bad& c : cases) {
    std::string v = kVessel;
    const auto pos = v.find(c.from);
    ASSERT_NE(pos, std::string::npos) << c.what;
    v.replace(pos, c.from.size(), c.to);
    Scenario sc;
    ScenarioError err;
    EXPECT_EQ(load(std::string(kBase) + v, sc, err), c.status) << c.what << ": " << err.message;
    EXPECT_EQ(err.key, c.key) << c.what;
    EXPECT_NE(err.message.find("traffic.toml:"), std::string::npos)
        << c.what << ": " << err.message;
    EXPECT_NE(err.message.find(c.part), std::string::npos) << c.what << ": " << err.message;
  }
}

TEST(TrafficScenario, ErrorNamesTheLineAndDuplicateMmsiIsRefused) {
  // kBase has 14 lines; kVessel starts with an empty line, so its "[[traffic]]" is line 16
  // and "speed_mps" line 25.
  std::string v = kVessel;
  v.replace(v.find("speed_mps = 2.0"), 15, "speed_mps = 99.0");
  Scenario sc;
  ScenarioError err;
  ASSERT_EQ(load(std::string(kBase) + v, sc, err), ScenarioStatus::kOutOfRange);
  EXPECT_EQ(err.message.rfind("traffic.toml:25: traffic[0].speed_mps", 0), 0u) << err.message;
  ASSERT_EQ(load(std::string(kBase) + kVessel + kVessel, sc, err), ScenarioStatus::kOutOfRange);
  EXPECT_EQ(err.key, "traffic[1].mmsi");
  EXPECT_NE(err.message.find("already used by traffic[0]"), std::string::npos) << err.message;
  ASSERT_EQ(load("traffic = 3\n" + std::string(kBase), sc, err), ScenarioStatus::kWrongType);
  EXPECT_EQ(err.key, "traffic");
  EXPECT_NE(err.message.find("[[traffic]]"), std::string::npos) << err.message;
}

TEST(TrafficScenario, AtMost64Vessels) {
  std::string text = kBase;
  for (int i = 0; i < 65; ++i) {
    std::string v = kVessel;
    v.replace(v.find("257000001"), 9, std::to_string(257000100 + i));
    text += v;
  }
  Scenario sc;
  ScenarioError err;
  EXPECT_EQ(load(text, sc, err), ScenarioStatus::kOutOfRange);
  EXPECT_NE(err.message.find("at most 64"), std::string::npos) << err.message;
}

std::vector<std::string> colreg_scenarios() {
  std::vector<std::string> out;
  DIR* d = opendir(USV_COLREG_SCENARIO_DIR);
  if (d == nullptr) return out;
  while (dirent* e = readdir(d)) {
    const std::string n = e->d_name;
    if (n.size() > 5 && n.substr(n.size() - 5) == ".toml") out.push_back(n);
  }
  closedir(d);
  return out;
}

TEST(TrafficScenario, EveryColregScenarioLoads) {
  const auto files = colreg_scenarios();
  ASSERT_GE(files.size(), 6u);
  for (const std::string& f : files) {
    Scenario sc;
    ScenarioError err;
    EXPECT_EQ(load_scenario(std::string(USV_COLREG_SCENARIO_DIR) + "/" + f, sc, err),
              ScenarioStatus::kOk)
        << err.message;
    EXPECT_EQ(sc.name + ".toml", f);
    EXPECT_FALSE(sc.traffic.empty()) << f;
  }
}

TrafficSpec vessel(double x, double y, double course_deg, double speed) {
  TrafficSpec v;
  v.mmsi = 1;
  v.length_m = 8.0;
  v.beam_m = 3.0;
  v.x_m = x;
  v.y_m = y;
  v.course_rad = deg_to_rad(course_deg);
  v.speed_mps = speed;
  return v;
}

TEST(Traffic, PositionAlongLegs) {
  TrafficSpec v = vessel(10.0, 20.0, 90.0, 2.0);  // east at 2 m/s
  TrafficState s = traffic_state(v, 5.0);
  EXPECT_NEAR(s.x_m, 20.0, 1e-9);
  EXPECT_NEAR(s.y_m, 20.0, 1e-9);
  // Then north at 1 m/s from t = 10, stopped from t = 30.
  v.legs = {{10.0, 0.0, 1.0}, {30.0, deg_to_rad(45.0), 0.0}};
  s = traffic_state(v, 10.0);
  EXPECT_NEAR(s.x_m, 30.0, 1e-9);
  EXPECT_NEAR(s.y_m, 20.0, 1e-9);
  EXPECT_NEAR(s.course_rad, 0.0, 1e-12);
  s = traffic_state(v, 25.0);
  EXPECT_NEAR(s.x_m, 30.0, 1e-9);
  EXPECT_NEAR(s.y_m, 35.0, 1e-9);
  s = traffic_state(v, 90.0);
  EXPECT_NEAR(s.x_m, 30.0, 1e-9);
  EXPECT_NEAR(s.y_m, 40.0, 1e-9);
  EXPECT_DOUBLE_EQ(s.speed_mps, 0.0);
  EXPECT_NEAR(s.course_rad, deg_to_rad(45.0), 1e-12);
}

TEST(Traffic, HullClearance) {
  const TrafficSpec v = vessel(0.0, 0.0, 90.0, 0.0);  // 8 m along east-west, 3 m across
  const TrafficState s = traffic_state(v, 0.0);
  EXPECT_NEAR(traffic_clearance_m(v, s, 10.0, 0.0), 6.0, 1e-9);   // off the bow
  EXPECT_NEAR(traffic_clearance_m(v, s, 0.0, -5.0), 3.5, 1e-9);   // abeam
  EXPECT_NEAR(traffic_clearance_m(v, s, 7.0, 5.5), 5.0, 1e-9);    // off a corner: 3-4-5
  EXPECT_NEAR(traffic_clearance_m(v, s, 0.0, 0.5), -1.0, 1e-9);   // inside
  EXPECT_NEAR(traffic_clearance_m(v, s, -3.5, 0.0), -0.5, 1e-9);  // inside, near the stern
}

TEST(Traffic, ReportingIntervalsOfM1371) {
  const double kn = 1852.0 / 3600.0;
  using A = AisClassSpec;
  using N = TrafficNavStatus;
  // Table 1 (class A).
  EXPECT_DOUBLE_EQ(ais_position_interval_s(A::kA, N::kAtAnchor, 0.0, false), 180.0);
  EXPECT_DOUBLE_EQ(ais_position_interval_s(A::kA, N::kMoored, 2.9 * kn, false), 180.0);
  EXPECT_DOUBLE_EQ(ais_position_interval_s(A::kA, N::kAtAnchor, 3.5 * kn, false), 10.0);
  EXPECT_DOUBLE_EQ(ais_position_interval_s(A::kA, N::kUnderWay, 0.0, false), 10.0);
  EXPECT_DOUBLE_EQ(ais_position_interval_s(A::kA, N::kUnderWay, 13.9 * kn, false), 10.0);
  EXPECT_NEAR(ais_position_interval_s(A::kA, N::kUnderWay, 10.0 * kn, true), 3.333, 1e-3);
  EXPECT_DOUBLE_EQ(ais_position_interval_s(A::kA, N::kUnderWay, 15.0 * kn, false), 6.0);
  EXPECT_DOUBLE_EQ(ais_position_interval_s(A::kA, N::kUnderWay, 15.0 * kn, true), 2.0);
  EXPECT_DOUBLE_EQ(ais_position_interval_s(A::kA, N::kUnderWay, 24.0 * kn, false), 2.0);
  // Table 2 (class B "CS").
  EXPECT_DOUBLE_EQ(ais_position_interval_s(A::kB, N::kUnderWay, 2.1 * kn, false), 30.0);
  EXPECT_DOUBLE_EQ(ais_position_interval_s(A::kB, N::kUnderWay, 1.9 * kn, false), 180.0);
  EXPECT_DOUBLE_EQ(ais_position_interval_s(A::kB, N::kAtAnchor, 8.0 * kn, true), 30.0);
  EXPECT_DOUBLE_EQ(kAisStaticInterval_s, 360.0);
}

// A straight northbound USV track at 2 m/s from (x0, 0), one point per 0.1 s.
std::vector<TrackPoint> straight_north(double x0, double seconds, double heading_deg = 0.0) {
  std::vector<TrackPoint> t;
  for (int i = 0; i <= static_cast<int>(seconds * 10.0); ++i) {
    const double ts = 0.1 * i;
    t.push_back(TrackPoint{ts, x0, 2.0 * ts, deg_to_rad(heading_deg)});
  }
  return t;
}

TEST(Traffic, EncounterHeadOnPassedPortToPort) {
  // The target comes south along x = -20 while the USV goes north along x = 0: they meet
  // at t = 40 s, 20 m apart, each with the other on its port side.
  const TrafficSpec v = vessel(-20.0, 160.0, 180.0, 2.0);
  const TrafficEncounter e = traffic_encounter(v, straight_north(0.0, 80.0));
  EXPECT_EQ(e.encounter, "head_on");
  EXPECT_NEAR(e.min_distance_m, 20.0, 1e-9);
  EXPECT_NEAR(e.min_distance_t_s, 40.0, 1e-9);
  EXPECT_NEAR(e.min_clearance_m, 18.5, 1e-9);
  EXPECT_NEAR(e.target_bearing_at_cpa_deg, -90.0, 1e-9);
  EXPECT_NEAR(e.usv_bearing_from_target_at_cpa_deg, -90.0, 1e-9);
  EXPECT_EQ(e.crossed, "none");
}

TEST(Traffic, EncounterCrossingFromStarboardAstern) {
  // Westbound along y = 100 from x = 40: it crosses x = 0 at t = 20 s, when the USV is at
  // y = 40; the USV crosses the target's track line at t = 50 s, 60 m astern of it.
  const TrafficSpec v = vessel(40.0, 100.0, 270.0, 2.0);
  const TrafficEncounter e = traffic_encounter(v, straight_north(0.0, 80.0));
  EXPECT_EQ(e.encounter, "crossing_starboard");
  EXPECT_EQ(e.crossed, "astern");
  // Closest when the relative position (40 - 2t, 100 - 2t) is shortest: t = 35 s.
  EXPECT_NEAR(e.min_distance_t_s, 35.0, 1e-9);
  EXPECT_NEAR(e.min_distance_m, std::hypot(-30.0, 30.0), 1e-9);
  // The same target starting farther east: the USV crosses its line first, ahead of it.
  const TrafficEncounter f =
      traffic_encounter(vessel(150.0, 100.0, 270.0, 2.0), straight_north(0.0, 80.0));
  EXPECT_EQ(f.crossed, "ahead");
  // From the other side: crossing from port, the USV stands on.
  EXPECT_EQ(traffic_encounter(vessel(-60.0, 100.0, 90.0, 2.0), straight_north(0.0, 80.0)).encounter,
            "crossing_port");
}

TEST(Traffic, EncounterOvertakingAndAlterations) {
  const TrafficSpec slow = vessel(0.0, 40.0, 0.0, 0.8);
  std::vector<TrackPoint> t = straight_north(0.0, 80.0);
  // A detour: 30 deg to starboard between t = 10 and 30 s, 5 deg to port after the CPA.
  for (TrackPoint& p : t) {
    if (p.t_s >= 10.0 && p.t_s < 30.0) p.heading_rad = deg_to_rad(30.0);
    if (p.t_s >= 60.0) p.heading_rad = deg_to_rad(355.0);
    if (p.t_s >= 10.0 && p.t_s < 40.0) p.x_m = 5.0;  // passes 5 m to starboard of it
    if (p.t_s >= 40.0) p.x_m = -1.0;                 // and crosses ahead of it to port
  }
  const TrafficEncounter e = traffic_encounter(slow, t);
  EXPECT_EQ(e.encounter, "overtaking");
  // It started on the target's course line, left it to starboard astern of the target and
  // crossed it ahead (leaving the line is no crossing).
  EXPECT_EQ(e.crossed, "ahead");
  EXPECT_NEAR(e.max_starboard_alteration_deg, 30.0, 1e-9);
  EXPECT_NEAR(e.max_port_alteration_deg, 0.0, 1e-9);  // the port turn came after the CPA
  EXPECT_NEAR(e.min_distance_m, 5.0, 0.1);
  EXPECT_GT(e.target_bearing_at_cpa_deg, -180.0);
  EXPECT_LT(e.target_bearing_at_cpa_deg, 0.0);  // the target is on the USV's port side
  // Being overtaken: a fast target from astern.
  EXPECT_EQ(traffic_encounter(vessel(5.0, -40.0, 0.0, 4.0), straight_north(0.0, 80.0)).encounter,
            "overtaken");
  // Passing 150 m off, on parallel courses: no encounter.
  EXPECT_EQ(
      traffic_encounter(vessel(150.0, 300.0, 180.0, 2.0), straight_north(0.0, 80.0)).encounter,
      "none");
  // Opening: no encounter.
  EXPECT_EQ(traffic_encounter(vessel(0.0, -40.0, 180.0, 2.0), straight_north(0.0, 80.0)).encounter,
            "none");
}

TEST(Traffic, MetricsCountAHitAsACollision) {
  Scenario sc;
  sc.route.waypoints = {{0, 0}, {0, 100}};
  sc.traffic.push_back(vessel(0.0, 120.0, 180.0, 2.0));  // head-on, on the track
  sc.traffic.push_back(vessel(300.0, 0.0, 90.0, 2.0));   // far off, opening
  std::vector<TrajectoryRow> rows;
  for (int i = 0; i <= 400; ++i) {
    TrajectoryRow r;
    r.t_s = 0.1 * i;
    r.y_m = 2.0 * r.t_s;
    rows.push_back(r);
  }
  Metrics m = compute_metrics(sc, rows, std::numeric_limits<double>::infinity(), {});
  ASSERT_EQ(m.traffic.size(), 2u);
  EXPECT_TRUE(m.collided);
  EXPECT_TRUE(m.traffic_collided);
  EXPECT_EQ(m.traffic_collision, 0u);
  EXPECT_NEAR(m.traffic[0].min_distance_m, 0.0, 1e-9);
  EXPECT_NEAR(m.traffic[0].min_distance_t_s, 30.0, 1e-9);
  EXPECT_GT(m.traffic[1].min_distance_m, 299.0);
  // Without the first vessel nothing is hit; the world's step minimum (a smaller value
  // than the rows show) decides when given.
  sc.traffic.erase(sc.traffic.begin());
  m = compute_metrics(sc, rows, std::numeric_limits<double>::infinity(), {});
  EXPECT_FALSE(m.collided);
  m = compute_metrics(sc, rows, std::numeric_limits<double>::infinity(), {}, {0.1});
  EXPECT_TRUE(m.collided);
  EXPECT_NEAR(m.traffic[0].min_clearance_m, 0.1, 1e-12);
}

}  // namespace
}  // namespace usv::sim
