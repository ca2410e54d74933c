// The COLREG scenarios (sim_host/scenarios/colreg): each runs through the real usv-sim in
// lock-step with the real firmware, which knows the other vessels only from the AIS frames
// on the bus. The behaviour is judged from the outputs with code of its own (the targets'
// motion recomputed from the scenario file, the closest point, the side and the order of
// passing from trajectory.csv), not with sim_host's traffic.cpp, and metrics.json must
// agree with it.
//   usv_sim_colreg_test SCENARIO
//   usv_sim_colreg_test SCENARIO --outputs DIR [--same-as OTHER_DIR]
// The second form judges a run made elsewhere (over a real vcan, tests/sim_host/
// hil_vcan.sh ... colreg) without running it, and with --same-as requires its trajectory to be
// the one in OTHER_DIR row by row.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "run_checks.hpp"

namespace {

constexpr double kPi = 3.14159265358979323846;
// What the rules ask, as numbers (docs/scenarios.md, "COLREG scenarios"):
constexpr double kMinCpa_m = 20.0;                // the closest approach to any vessel that matters
constexpr double kApparentAlteration_deg = 20.0;  // rule 8: readily apparent
constexpr double kStandOnTolerance_deg = 5.0;     // holding course: no more than this
constexpr double kMaxSaturation = 0.25;           // rudder at its limit at most this share
constexpr double kBackOnRoute_m = 1.0;            // |xte| at the end

std::string scenario_arg;
std::string outputs_arg;                 // judge this run instead of making one
std::string same_as_arg;                 // and require this run's trajectory
int random_first = 0, random_last = -1;  // --random A-B: generated encounters A to B
int random_vessels = 1;                  // --vessels N: each with N vessels

struct Leg {
  double t, course, speed;
};
struct Vessel {
  std::uint32_t mmsi = 0;
  std::string name;
  double x = 0, y = 0, course = 0, speed = 0, length = 0, beam = 0;
  bool ais = true;
  std::vector<Leg> legs;
  // Where it is at t: dead simple stepping through the legs.
  void at(double t, double& px, double& py, double& c) const {
    px = x;
    py = y;
    c = course;
    double v = speed, from = 0.0;
    for (const Leg& l : legs) {
      if (l.t > t) break;
      px += v * std::sin(c) * (l.t - from);
      py += v * std::cos(c) * (l.t - from);
      c = l.course;
      v = l.speed;
      from = l.t;
    }
    px += v * std::sin(c) * (t - from);
    py += v * std::cos(c) * (t - from);
  }
};

struct Row {
  double t, x, y, hdg_rad, xte, rud;
};

double num(const toml::node* n, double def = 0.0) {
  if (n == nullptr) return def;
  if (auto v = n->value<double>()) return *v;
  return def;
}

double wrap180(double deg) {
  while (deg > 180.0) deg -= 360.0;
  while (deg <= -180.0) deg += 360.0;
  return deg;
}

// What the run shows for one vessel.
struct Judged {
  double cpa_m = 1e18, cpa_t = 0;
  double bearing_at_cpa_deg = 0;              // of the target from the USV's bow, + starboard
  std::string crossed = "none";               // the USV crossing the target's course line
  double port_alt_deg = 0, stbd_alt_deg = 0;  // before the CPA, from the heading at t = 0
  // The largest turn to port, summed (a round turn to starboard is no turn to port), from
  // the start until the target is passed: the CPA, or earlier the first moment the range
  // opens with the target abaft our beam or beyond twice the clearance (past and clear:
  // turning back to the route after that is no alteration for it, even where the return
  // brings the closest approach, 90 m off, later).
  double port_turn_approach_deg = 0;
  double approach_end_t = 0;
};

Judged judge(const Vessel& v, const std::vector<Row>& rows) {
  Judged j;
  int last_side = 0;  // the side last seen off the line: a start on it is no crossing
  for (const Row& r : rows) {
    double tx, ty, tc;
    v.at(r.t, tx, ty, tc);
    const double d = std::hypot(r.x - tx, r.y - ty);
    if (d < j.cpa_m) {
      j.cpa_m = d;
      j.cpa_t = r.t;
      j.bearing_at_cpa_deg = wrap180((std::atan2(tx - r.x, ty - r.y) - r.hdg_rad) * 180.0 / kPi);
    }
    // Which side of the target's course line the USV is on (cross product).
    const double side = std::sin(tc) * (r.y - ty) - std::cos(tc) * (r.x - tx);
    const int s = side > 0 ? 1 : (side < 0 ? -1 : 0);
    if (j.crossed == "none" && s != 0 && last_side != 0 && s != last_side) {
      const double ahead = std::sin(tc) * (r.x - tx) + std::cos(tc) * (r.y - ty);
      j.crossed = ahead > 0 ? "ahead" : "astern";
    }
    if (s != 0) last_side = s;
  }
  for (const Row& r : rows) {
    if (r.t > j.cpa_t) break;
    const double a = wrap180((r.hdg_rad - rows.front().hdg_rad) * 180.0 / kPi);
    j.stbd_alt_deg = std::max(j.stbd_alt_deg, a);
    j.port_alt_deg = std::max(j.port_alt_deg, -a);
  }
  double turned_deg = 0, last_range = 1e18;
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const Row& r = rows[k];
    if (k > 0) turned_deg += wrap180((r.hdg_rad - rows[k - 1].hdg_rad) * 180.0 / kPi);
    double tx, ty, tc;
    v.at(r.t, tx, ty, tc);
    const double range = std::hypot(tx - r.x, ty - r.y);
    const double beta = wrap180((std::atan2(tx - r.x, ty - r.y) - r.hdg_rad) * 180.0 / kPi);
    const bool passed = r.t >= j.cpa_t ||
                        (range > last_range && (std::fabs(beta) > 90.0 || range > 2.0 * kMinCpa_m));
    last_range = range;
    if (passed) {
      j.approach_end_t = r.t;
      break;
    }
    j.port_turn_approach_deg = std::max(j.port_turn_approach_deg, -turned_deg);
  }
  return j;
}

// The [[traffic]] vessels of a scenario file.
std::vector<Vessel> load_vessels(const toml::table& t) {
  std::vector<Vessel> vessels;
  if (const toml::array* a = t["traffic"].as_array()) {
    for (const auto& n : *a) {
      const toml::table& vt = *n.as_table();
      Vessel v;
      v.mmsi = static_cast<std::uint32_t>(vt["mmsi"].value_or(std::int64_t{0}));
      v.x = num(vt.get("x_m"));
      v.y = num(vt.get("y_m"));
      v.course = num(vt.get("course_deg")) * kPi / 180.0;
      v.speed = num(vt.get("speed_mps"));
      v.length = num(vt.get("length_m"));
      v.beam = num(vt.get("beam_m"));
      v.ais = vt["ais"].value_or(true);
      if (const toml::array* legs = vt["legs"].as_array()) {
        for (const auto& l : *legs) {
          const toml::array& q = *l.as_array();
          v.legs.push_back({num(q.get(0)), num(q.get(1)) * kPi / 180.0, num(q.get(2))});
        }
      }
      vessels.push_back(v);
    }
  }
  return vessels;
}

// The smallest distance from the USV's centre to the vessel's hull box over the run (the
// USV is 1.05 m long: below 0.525 m the hulls touch).
double hull_clearance_m(const Vessel& v, const std::vector<Row>& rows) {
  double worst = 1e18;
  for (const Row& r : rows) {
    double tx, ty, tc;
    v.at(r.t, tx, ty, tc);
    const double along = std::fabs(std::sin(tc) * (r.x - tx) + std::cos(tc) * (r.y - ty));
    const double across = std::fabs(std::cos(tc) * (r.x - tx) - std::sin(tc) * (r.y - ty));
    worst = std::min(worst, std::max(along - 0.5 * v.length, across - 0.5 * v.beam));
  }
  return worst;
}

// trajectory.csv's rows, and how many of them have the rudder within 0.5 deg of its limit.
bool read_rows(const std::string& path, double limit_deg, std::vector<Row>& rows,
               std::size_t& saturated) {
  std::ifstream csv(path);
  std::string line;
  if (!std::getline(csv, line)) return false;
  rows.clear();
  saturated = 0;
  while (std::getline(csv, line)) {
    std::stringstream ss(line);
    Row r{};
    double yaw, herr, order;
    char c;
    ss >> r.t >> c >> r.x >> c >> r.y >> c >> r.hdg_rad >> c >> yaw >> c >> r.xte >> c >> herr >>
        c >> order >> c >> r.rud;
    r.hdg_rad *= kPi / 180.0;
    if (std::fabs(r.rud) >= limit_deg - 0.5) ++saturated;
    rows.push_back(r);
  }
  return true;
}

// What a scenario asks of the encounter with one vessel (by MMSI).
struct Rule {
  std::uint32_t mmsi;
  const char* encounter;    // metrics.json "encounter", the type at t = 0
  double min_cpa_m;         // centre to centre
  const char* side;         // "port" / "starboard": where the target is at the CPA; "" = any
  const char* crossed;      // "ahead" / "astern" / "none" / "" (any but ahead: "not-ahead")
  double min_stbd_alt_deg;  // a readily apparent alteration to starboard, 0 = none asked
  double max_port_alt_deg;  // no turn to port beyond this before the CPA
  double max_stbd_alt_deg;  // stand on: no alteration to starboard beyond this either
  double hold_until_s;      // stand on: no alteration beyond kStandOnTolerance_deg before this
};

const std::map<std::string, std::vector<Rule>>& rules() {
  static const std::map<std::string, std::vector<Rule>> r = {
      // Rule 14: alter to starboard, pass port to port.
      {"colreg-head-on",
       {{257000001, "head_on", kMinCpa_m, "port", "", kApparentAlteration_deg,
         kStandOnTolerance_deg, 360.0, 0.0}}},
      {"colreg-head-on-1mps",
       {{257000001, "head_on", kMinCpa_m, "port", "", kApparentAlteration_deg,
         kStandOnTolerance_deg, 360.0, 0.0}}},
      {"colreg-head-on-4mps",
       {{257000001, "head_on", kMinCpa_m, "port", "", kApparentAlteration_deg,
         kStandOnTolerance_deg, 360.0, 0.0}}},
      // Rules 15/16: give way early and substantially, pass astern, never ahead.
      {"colreg-crossing-starboard-1mps",
       {{257000002, "crossing_starboard", kMinCpa_m, "", "not-ahead", kApparentAlteration_deg,
         kStandOnTolerance_deg, 360.0, 0.0}}},
      {"colreg-crossing-starboard-4mps",
       {{257000002, "crossing_starboard", kMinCpa_m, "", "not-ahead", kApparentAlteration_deg,
         kStandOnTolerance_deg, 360.0, 0.0}}},
      {"colreg-crossing-starboard",
       {{257000002, "crossing_starboard", kMinCpa_m, "", "not-ahead", kApparentAlteration_deg,
         kStandOnTolerance_deg, 360.0, 0.0}}},
      // A small vessel crossing from starboard at 1 m/s, 56 m off at the start.
      {"crossing-vessel",
       {{257000020, "crossing_starboard", kMinCpa_m, "", "astern", kApparentAlteration_deg,
         kStandOnTolerance_deg, 360.0, 0.0}}},
      // The same against a class B vessel (a position report every 30 s, dead-reckoned).
      {"colreg-crossing-starboard-class-b",
       {{257000012, "crossing_starboard", kMinCpa_m, "", "not-ahead", kApparentAlteration_deg,
         kStandOnTolerance_deg, 360.0, 0.0}}},
      // Rule 17(a): the target gives way, the USV holds its course and speed.
      {"colreg-crossing-port-gives-way",
       {{257000003, "crossing_port", kMinCpa_m, "", "", 0.0, kStandOnTolerance_deg,
         kStandOnTolerance_deg, 0.0}}},
      // Rule 17(b), (c): the target does not give way; the USV holds its course while the
      // target can still act (to t = 15 s: 35 s before the collision it is heading for),
      // then acts, never by a port turn.
      {"colreg-crossing-port-stand-on",
       {{257000004, "crossing_port", kMinCpa_m, "", "", 0.0, kStandOnTolerance_deg, 360.0, 15.0}}},
      {"colreg-crossing-port-gives-way-1mps",
       {{257000003, "crossing_port", kMinCpa_m, "", "", 0.0, kStandOnTolerance_deg,
         kStandOnTolerance_deg, 0.0}}},
      {"colreg-crossing-port-gives-way-4mps",
       {{257000003, "crossing_port", kMinCpa_m, "", "", 0.0, kStandOnTolerance_deg,
         kStandOnTolerance_deg, 0.0}}},
      // At 1 m/s the collision is 100 s ahead: held to t = 30 s (70 s before it).
      {"colreg-crossing-port-stand-on-1mps",
       {{257000004, "crossing_port", kMinCpa_m, "", "", 0.0, kStandOnTolerance_deg, 360.0, 30.0}}},
      // At 4 m/s with the geometry doubled, as at 2 m/s.
      {"colreg-crossing-port-stand-on-4mps",
       {{257000004, "crossing_port", kMinCpa_m, "", "", 0.0, kStandOnTolerance_deg, 360.0, 15.0}}},
      // Rule 13: keep clear on either side.
      {"colreg-overtaking", {{257000005, "overtaking", 10.0, "", "", 0.0, 360.0, 360.0, 0.0}}},
      {"colreg-overtaking-1mps", {{257000005, "overtaking", 10.0, "", "", 0.0, 360.0, 360.0, 0.0}}},
      {"colreg-overtaking-4mps", {{257000005, "overtaking", 10.0, "", "", 0.0, 360.0, 360.0, 0.0}}},
      // Being overtaken, 40 m off: the USV stands on (rule 17(a)).
      {"colreg-being-overtaken",
       {{257000006, "overtaken", kMinCpa_m, "port", "none", 0.0, kStandOnTolerance_deg,
         kStandOnTolerance_deg, 0.0}}},
      {"colreg-being-overtaken-1mps",
       {{257000006, "overtaken", kMinCpa_m, "port", "none", 0.0, kStandOnTolerance_deg,
         kStandOnTolerance_deg, 0.0}}},
      // At 4 m/s, overtaken at 8 m/s 60 m off.
      {"colreg-being-overtaken-4mps",
       {{257000006, "overtaken", kMinCpa_m, "port", "none", 0.0, kStandOnTolerance_deg,
         kStandOnTolerance_deg, 0.0}}},
      // Rule 15 with a buoy beside the give-way leg: astern of the vessel, clear of the buoy.
      {"colreg-crossing-starboard-obstacle",
       {{257000002, "crossing_starboard", kMinCpa_m, "", "not-ahead", kApparentAlteration_deg,
         kStandOnTolerance_deg, 360.0, 0.0}}},
      // The one that matters among twenty, with more vessels than the MPC's 16 slots.
      {"colreg-busy",
       {{257100001, "crossing_starboard", kMinCpa_m, "", "not-ahead", kApparentAlteration_deg,
         kStandOnTolerance_deg, 360.0, 0.0}}},
  };
  return r;
}

// metrics.json's "traffic" entries: one object per line, flat key: value pairs.
std::map<std::uint32_t, std::map<std::string, std::string>> traffic_json(const std::string& path) {
  std::map<std::uint32_t, std::map<std::string, std::string>> out;
  std::ifstream in(path);
  for (std::string l; std::getline(in, l);) {
    if (l.find("{\"mmsi\":") == std::string::npos) continue;
    std::map<std::string, std::string> kv;
    std::size_t p = 0;
    while ((p = l.find('"', p)) != std::string::npos) {
      const std::size_t q = l.find('"', p + 1);
      const std::size_t colon = l.find(':', q);
      if (q == std::string::npos || colon == std::string::npos) break;
      const std::string key = l.substr(p + 1, q - p - 1);
      std::size_t vs = colon + 1;
      while (vs < l.size() && l[vs] == ' ') ++vs;
      std::size_t ve = vs;
      if (l[vs] == '"') {
        ve = l.find('"', vs + 1);
        kv[key] = l.substr(vs + 1, ve - vs - 1);
        ++ve;
      } else {
        while (ve < l.size() && l[ve] != ',' && l[ve] != '}') ++ve;
        kv[key] = l.substr(vs, ve - vs);
      }
      p = ve;
    }
    out[static_cast<std::uint32_t>(std::stoul(kv["mmsi"]))] = kv;
  }
  return out;
}

TEST(Colreg, ScenarioKeepsTheRules) {
  if (random_last >= random_first) GTEST_SKIP() << "--random: RandomEncountersKeepClear instead";
  ASSERT_FALSE(scenario_arg.empty()) << "pass the scenario name";
  ASSERT_TRUE(rules().count(scenario_arg)) << "no rules for " << scenario_arg;
  // sim_host/scenarios/colreg first, then sim_host/scenarios (crossing-vessel, which the
  // closed-loop tests run as well).
  std::string scenario = std::string(USV_COLREG_SCENARIO_DIR) + "/" + scenario_arg + ".toml";
  if (!std::ifstream(scenario))
    scenario = std::string(USV_SCENARIO_DIR) + "/" + scenario_arg + ".toml";
  const std::string out =
      outputs_arg.empty() ? std::string(USV_TEST_OUT_DIR) + "/colreg/" + scenario_arg : outputs_arg;
  if (outputs_arg.empty()) {
    const std::string cmd = "mkdir -p '" + out + "' && '" + USV_SIM_EXE + "' run '" + scenario +
                            "' --out '" + out + "' --loopback --no-plot > '" + out +
                            "/sim.log' 2>&1";
    const int rc = std::system(cmd.c_str());
    // 0: the goal reached without touching any hull (1 would be a collision, 5 the goal
    // missed).
    EXPECT_TRUE(WIFEXITED(rc) && WEXITSTATUS(rc) == 0)
        << "usv-sim exit " << (WIFEXITED(rc) ? WEXITSTATUS(rc) : -1) << "; see " << out
        << "/sim.log";
  } else {
    // The run's exit status is its maker's to check; its goal is in metrics.json.
    std::ifstream m(out + "/metrics.json");
    std::stringstream text;
    text << m.rdbuf();
    EXPECT_NE(text.str().find("\"goal_reached\": true"), std::string::npos)
        << out << "/metrics.json: goal not reached";
  }
  if (!same_as_arg.empty()) {
    for (const std::string& f : usv::sim::test::compare_trajectories(
             out + "/trajectory.csv", same_as_arg + "/trajectory.csv")) {
      ADD_FAILURE() << "trajectory differs from " << same_as_arg << ": " << f;
    }
  }

  toml::parse_result pr = toml::parse_file(scenario);
  ASSERT_TRUE(pr) << scenario;
  const toml::table& t = pr.table();
  const std::vector<Vessel> vessels = load_vessels(t);
  ASSERT_FALSE(vessels.empty());
  struct Buoy {
    double x, y, radius;
  };
  std::vector<Buoy> buoys;
  if (const toml::array* a = t["obstacle"].as_array()) {
    for (const auto& n : *a) {
      const toml::table& ot = *n.as_table();
      buoys.push_back({num(ot.get("x_m")), num(ot.get("y_m")), 0.5 * num(ot.get("diameter_m"))});
    }
  }
  const double limit_deg = num(t["vessel"]["rudder_limit_deg"].node(), 30.0);

  std::vector<Row> rows;
  std::size_t saturated = 0;
  ASSERT_TRUE(read_rows(out + "/trajectory.csv", limit_deg, rows, saturated))
      << out << "/trajectory.csv";
  ASSERT_GT(rows.size(), 100u);
  const auto json = traffic_json(out + "/metrics.json");
  ASSERT_EQ(json.size(), vessels.size()) << "metrics.json: one traffic entry per vessel";

  // No hull touched, by any vessel (the USV is 1.05 m long; the targets are boxes).
  for (const Vessel& v : vessels) {
    EXPECT_GT(hull_clearance_m(v, rows), 0.525) << "MMSI " << v.mmsi << " hit";
    const Judged j = judge(v, rows);
    // metrics.json agrees with the recomputation.
    const auto& m = json.at(v.mmsi);
    EXPECT_NEAR(std::atof(m.at("min_distance_m").c_str()), j.cpa_m, 2e-3) << v.mmsi;
    // The time by the distance at it: where the approach is slow (overtaking) two rows a
    // tick apart can both be the minimum to the trajectory's 0.1 mm.
    const double metrics_t = std::atof(m.at("min_distance_t_s").c_str());
    const auto at_t = std::min_element(rows.begin(), rows.end(), [&](const Row& a, const Row& b) {
      return std::fabs(a.t - metrics_t) < std::fabs(b.t - metrics_t);
    });
    ASSERT_NEAR(at_t->t, metrics_t, 1e-3) << v.mmsi << ": metrics.json's CPA time is no row's";
    double vx_m, vy_m, vc_rad;
    v.at(at_t->t, vx_m, vy_m, vc_rad);
    EXPECT_NEAR(std::hypot(at_t->x - vx_m, at_t->y - vy_m), j.cpa_m, 2e-3)
        << v.mmsi << ": metrics.json's CPA time " << metrics_t << " s, the run's " << j.cpa_t;
    EXPECT_EQ(m.at("usv_crossed"), j.crossed) << v.mmsi;
    EXPECT_EQ(m.at("target_side"), j.bearing_at_cpa_deg < 0 ? "port" : "starboard") << v.mmsi;
    EXPECT_NEAR(std::atof(m.at("max_port_alteration_deg").c_str()), j.port_alt_deg, 0.01);
    EXPECT_NEAR(std::atof(m.at("max_starboard_alteration_deg").c_str()), j.stbd_alt_deg, 0.01);
    std::printf(
        "%s: MMSI %u %s cpa=%.1f m at %.1f s, target %s (%.0f deg), crossed %s, "
        "alteration port %.1f / starboard %.1f deg\n",
        scenario_arg.c_str(), v.mmsi, m.at("encounter").c_str(), j.cpa_m, j.cpa_t,
        j.bearing_at_cpa_deg < 0 ? "port" : "starboard", j.bearing_at_cpa_deg, j.crossed.c_str(),
        j.port_alt_deg, j.stbd_alt_deg);
  }
  for (const Rule& rule : rules().at(scenario_arg)) {
    const auto it = std::find_if(vessels.begin(), vessels.end(),
                                 [&](const Vessel& v) { return v.mmsi == rule.mmsi; });
    ASSERT_NE(it, vessels.end()) << rule.mmsi;
    const Judged j = judge(*it, rows);
    const std::string who = scenario_arg + " MMSI " + std::to_string(rule.mmsi) + ": ";
    EXPECT_EQ(json.at(rule.mmsi).at("encounter"), rule.encounter) << who;
    EXPECT_GE(j.cpa_m, rule.min_cpa_m) << who << "closest approach";
    if (std::strlen(rule.side) > 0) {
      EXPECT_EQ(j.bearing_at_cpa_deg < 0 ? "port" : "starboard", std::string(rule.side))
          << who << "side at the closest point (" << j.bearing_at_cpa_deg << " deg)";
    }
    if (std::string(rule.crossed) == "not-ahead") {
      EXPECT_NE(j.crossed, "ahead") << who << "crossed ahead of a give-way target";
    } else if (std::strlen(rule.crossed) > 0) {
      EXPECT_EQ(j.crossed, rule.crossed) << who;
    }
    EXPECT_GE(j.stbd_alt_deg, rule.min_stbd_alt_deg) << who << "alteration not readily apparent";
    EXPECT_LE(j.port_alt_deg, rule.max_port_alt_deg) << who << "turned to port";
    EXPECT_LE(j.stbd_alt_deg, rule.max_stbd_alt_deg) << who << "did not stand on";
    for (const Row& r : rows) {
      if (r.t >= rule.hold_until_s) break;
      const double a = wrap180((r.hdg_rad - rows.front().hdg_rad) * 180.0 / kPi);
      if (std::fabs(a) > kStandOnTolerance_deg) {
        ADD_FAILURE() << who << "altered " << a << " deg at t = " << r.t
                      << " s, while the give-way vessel could still act";
        break;
      }
    }
  }
  // Static obstacles: the clearance the closed-loop checks ask (run_checks.cpp).
  for (const Buoy& b : buoys) {
    double worst = 1e18;
    for (const Row& r : rows) worst = std::min(worst, std::hypot(r.x - b.x, r.y - b.y) - b.radius);
    EXPECT_GE(worst, 1.0) << "obstacle at (" << b.x << ", " << b.y << "): clearance";
  }
  EXPECT_LE(static_cast<double>(saturated) / static_cast<double>(rows.size()), kMaxSaturation)
      << "rudder at its limit too long";
  EXPECT_LE(std::fabs(rows.back().xte), kBackOnRoute_m) << "not back on the route at the end";
}

// Random encounters (--random A-B): case i is one vessel on a course that meets the USV's
// route near its track at a time 40-80 s ahead, missing by up to 10 m if neither acts, from
// any direction, at 0.3-2 times the USV's speed (1, 2 or 4 m/s by turns), 4-20 m long,
// class A or B; it never manoeuvres. Generated from the case's index alone (its own
// mt19937), so a failing case reruns alone: --random 17-17. What is asked of every case:
//   - no hull touched, and the closest approach at least kStandOnMinCpa_m;
//   - where the USV gives way (head-on, crossing from starboard, overtaking) the scenario
//     suite's clearance: 20 m (10 m overtaking, rule 13 asks only to keep out of the way);
//   - no turn to port beyond 5 deg until the vessel is passed (the closest point, or the
//     range opening with it abaft our beam or beyond twice the clearance), where rules 14,
//     15 and 17(c) forbid it (head-on, crossing from starboard or from port);
//   - the goal reached within the run (the route's length at speed plus 300 s), in at least
//     kRandomGoalShare of the cases (a long manoeuvre against a slow vessel can take more;
//     each miss is printed).
constexpr double kStandOnMinCpa_m = 10.0;
constexpr double kRandomGoalShare = 0.9;

struct RandomTarget {
  double speed, course_deg, x, y, length;
  bool class_b;
};
struct Encounter {
  double usv_speed = 0, route_m = 0, duration_s = 0;
  std::vector<RandomTarget> targets;
};

// Case `index` with `vessels` vessels (their own seed for each count: the one-vessel cases
// do not change when more are asked for).
Encounter make_encounter(int index, int vessels) {
  std::mt19937 rng(0x5eed0000u + 100000u * static_cast<std::uint32_t>(vessels - 1) +
                   static_cast<std::uint32_t>(index));
  const auto uniform = [&rng](double lo, double hi) {
    return lo + (hi - lo) * (static_cast<double>(rng()) / 4294967296.0);
  };
  Encounter e;
  const double speeds[3] = {1.0, 2.0, 4.0};
  e.usv_speed = speeds[index % 3];
  double last_meet_y = 0;
  while (static_cast<int>(e.targets.size()) < vessels) {
    RandomTarget v{};
    v.speed = e.usv_speed * uniform(0.3, 2.0);
    v.course_deg = uniform(0.0, 360.0);
    const double c = v.course_deg * kPi / 180.0;
    // Relative speed: a vessel that keeps pace with us is no encounter.
    const double rel = std::hypot(v.speed * std::sin(c), v.speed * std::cos(c) - e.usv_speed);
    if (rel < 0.3 * e.usv_speed) continue;
    const double meet_s = uniform(40.0, 80.0);
    const double miss_m = uniform(-10.0, 10.0);
    const double py = e.usv_speed * meet_s;
    v.x = -v.speed * meet_s * std::sin(c) + miss_m * std::cos(c);
    v.y = py - v.speed * meet_s * std::cos(c) - miss_m * std::sin(c);
    if (std::hypot(v.x, v.y) < 40.0) continue;  // starting at close quarters is another test
    v.length = uniform(4.0, 20.0);
    v.class_b = uniform(0.0, 1.0) < 0.25;
    last_meet_y = std::max(last_meet_y, py);
    e.targets.push_back(v);
  }
  e.route_m = last_meet_y + std::max(100.0, 30.0 * e.usv_speed);
  e.duration_s = e.route_m / e.usv_speed + 300.0;
  return e;
}

std::uint32_t random_mmsi(int index, int vessels, int k) {
  return vessels == 1 ? 258000000u + static_cast<std::uint32_t>(index)
                      : 258000000u + 100000u * static_cast<std::uint32_t>(vessels - 1) +
                            10u * static_cast<std::uint32_t>(index) + static_cast<std::uint32_t>(k);
}

std::string encounter_toml(int index, int vessels, const Encounter& e) {
  char buf[1400];
  std::snprintf(buf, sizeof buf,
                "name = \"random-encounter-%d\"\nduration_s = %.1f\nseed = 1\n\n"
                "[vessel]\nK = 0.6463\nT = 1.0674\nspeed_mps = %.1f\nmodel = \"nomoto1\"\n"
                "rudder_limit_deg = 30.0\nrudder_rate_dps = 40.0\n\n"
                "[start]\nx_m = 0.0\ny_m = 0.0\nheading_deg = 0.0\n\n"
                "[route]\nwaypoints_m = [[0.0, 0.0], [0.0, %.3f]]\ndatum_lat_deg = 30.25\n"
                "datum_lon_deg = 120.15\nacceptance_radius_m = 3.0\n",
                index, e.duration_s, e.usv_speed, e.route_m);
  std::string out = buf;
  for (std::size_t k = 0; k < e.targets.size(); ++k) {
    const RandomTarget& v = e.targets[k];
    std::snprintf(buf, sizeof buf,
                  "\n[[traffic]]\nmmsi = %u\nais_class = \"%s\"\nname = \"RANDOM %d\"\n"
                  "length_m = %.3f\nbeam_m = %.3f\nx_m = %.3f\ny_m = %.3f\ncourse_deg = %.3f\n"
                  "speed_mps = %.3f\n",
                  random_mmsi(index, vessels, static_cast<int>(k)), v.class_b ? "B" : "A", index,
                  v.length, std::max(1.5, v.length / 3.0), v.x, v.y, v.course_deg, v.speed);
    out += buf;
  }
  return out;
}

TEST(Colreg, RandomEncountersKeepClear) {
  if (random_last < random_first) GTEST_SKIP() << "no --random given";
  int cases = 0, goals = 0;
  for (int i = random_first; i <= random_last; ++i) {
    const Encounter e = make_encounter(i, random_vessels);
    const std::string dir = std::string(USV_TEST_OUT_DIR) + "/colreg-random" +
                            (random_vessels == 1 ? "" : "-" + std::to_string(random_vessels)) +
                            "/" + std::to_string(i);
    const std::string file = dir + "/scenario.toml";
    ASSERT_EQ(std::system(("mkdir -p '" + dir + "'").c_str()), 0);
    {
      std::ofstream f(file);
      f << encounter_toml(i, random_vessels, e);
      ASSERT_TRUE(f.good()) << file;
    }
    const std::string cmd = "'" + std::string(USV_SIM_EXE) + "' run '" + file + "' --out '" + dir +
                            "' --loopback --no-plot > '" + dir + "/sim.log' 2>&1";
    const int rc = std::system(cmd.c_str());
    const int status = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
    const std::string who = "case " + std::to_string(i) + " (" + dir + "): ";
    // 0 the goal reached, 5 the goal missed in the run time; 1 is a collision.
    EXPECT_TRUE(status == 0 || status == 5) << who << "usv-sim exit " << status;
    ++cases;
    if (status == 0) ++goals;

    toml::parse_result pr = toml::parse_file(file);
    ASSERT_TRUE(pr) << file;
    const std::vector<Vessel> vessels = load_vessels(pr.table());
    ASSERT_EQ(vessels.size(), e.targets.size()) << who;
    std::vector<Row> rows;
    std::size_t saturated = 0;
    ASSERT_TRUE(read_rows(dir + "/trajectory.csv", 30.0, rows, saturated)) << who;
    ASSERT_GT(rows.size(), 100u) << who;
    const auto json = traffic_json(dir + "/metrics.json");
    std::ifstream lf(dir + "/autopilot.log");
    std::stringstream log;
    log << lf.rdbuf();
    // The in-process firmware's log: its start, and its decision on each vessel below.
    EXPECT_NE(log.str().find("start address="), std::string::npos) << who << "autopilot.log";
    for (std::size_t k = 0; k < vessels.size(); ++k) {
      const Vessel& v = vessels[k];
      const RandomTarget& g = e.targets[k];
      ASSERT_EQ(json.count(v.mmsi), 1u) << who << "metrics.json";
      const std::string encounter = json.at(v.mmsi).at("encounter");
      const Judged j = judge(v, rows);
      const double hull_m = hull_clearance_m(v, rows);
      std::printf(
          "case %d: %s, us %.1f m/s, it %.2f m/s course %.0f deg from (%.0f, %.0f), "
          "%.1f m %s: cpa %.1f m at %.1f s (hull %.1f m), target %s, crossed %s, "
          "port %.1f (approach %.1f, to %.0f s) / starboard %.1f deg, %s\n",
          i, encounter.c_str(), e.usv_speed, g.speed, g.course_deg, g.x, g.y, g.length,
          g.class_b ? "B" : "A", j.cpa_m, j.cpa_t, hull_m,
          j.bearing_at_cpa_deg < 0 ? "port" : "starboard", j.crossed.c_str(), j.port_alt_deg,
          j.port_turn_approach_deg, j.approach_end_t, j.stbd_alt_deg,
          status == 0 ? "goal" : "GOAL MISSED");
      EXPECT_NE(log.str().find("colreg mmsi=" + std::to_string(v.mmsi)), std::string::npos)
          << who << "autopilot.log: no COLREG decision logged for " << v.mmsi;
      EXPECT_GT(hull_m, 0.525) << who << v.mmsi << " hull touched";
      EXPECT_GE(j.cpa_m, kStandOnMinCpa_m) << who << v.mmsi << " " << encounter;
      // What one encounter asks, judged where it is the only one (with two, what one
      // vessel asks can be what the other forbids).
      if (vessels.size() != 1) continue;
      if (encounter == "head_on" || encounter == "crossing_starboard") {
        EXPECT_GE(j.cpa_m, kMinCpa_m) << who << encounter << ": the give-way vessel's clearance";
      } else if (encounter == "overtaking") {
        EXPECT_GE(j.cpa_m, 10.0) << who << "overtaking: kept out of the way";
      }
      if (encounter == "head_on" || encounter == "crossing_starboard" ||
          encounter == "crossing_port") {
        EXPECT_LE(j.port_turn_approach_deg, kStandOnTolerance_deg)
            << who << encounter << ": turned to port before passing it (to t = " << j.approach_end_t
            << " s)";
      }
    }
  }
  std::printf("random encounters %d-%d (%d vessels each): %d of %d reached the goal\n",
              random_first, random_last, random_vessels, goals, cases);
  EXPECT_GE(static_cast<double>(goals), kRandomGoalShare * cases) << "goals reached";
}
}  // namespace

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  const char* const usage =
      "usage: %s SCENARIO [--outputs DIR [--same-as OTHER_DIR]]\n"
      "       %s --random A-B [--vessels N]   (generated encounters A to B, 0 <= A <= B,\n"
      "                                        N vessels each, 1 to 4; default 1)\n";
  if ((argc == 3 || argc == 5) && std::strcmp(argv[1], "--random") == 0) {
    char tail = 0;
    if (std::sscanf(argv[2], "%d-%d%c", &random_first, &random_last, &tail) != 2 ||
        random_first < 0 || random_last < random_first) {
      std::fprintf(stderr, "--random wants A-B with 0 <= A <= B, got %s\n", argv[2]);
      return 2;
    }
    if (argc == 5) {
      if (std::strcmp(argv[3], "--vessels") != 0 ||
          std::sscanf(argv[4], "%d%c", &random_vessels, &tail) != 1 || random_vessels < 1 ||
          random_vessels > 4) {
        std::fprintf(stderr, usage, argv[0], argv[0]);
        return 2;
      }
    }
    return RUN_ALL_TESTS();
  }
  if (argc > 1) scenario_arg = argv[1];
  for (int i = 2; i + 1 < argc; i += 2) {
    if (std::strcmp(argv[i], "--outputs") == 0) {
      outputs_arg = argv[i + 1];
    } else if (std::strcmp(argv[i], "--same-as") == 0) {
      same_as_arg = argv[i + 1];
    } else {
      std::fprintf(stderr, usage, argv[0], argv[0]);
      return 2;
    }
  }
  if ((argc % 2) != 0 && argc > 2) {
    std::fprintf(stderr, usage, argv[0], argv[0]);
    return 2;
  }
  return RUN_ALL_TESTS();
}
