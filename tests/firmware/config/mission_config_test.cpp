// Mission file validation: table-driven over required keys, ranges, types, unknown keys;
// geodetic waypoints against an independent curvature-radius reference; scenario files
// (the simulator's schema) load as missions.
#include "usv/fw/mission_config.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "toml_doc.hpp"
#include "usv/control/horizons.hpp"
#include "usv/control/model.hpp"

namespace usv::fw::mission_config_test {
namespace {

using test::TomlDoc;

TomlDoc minimal_mission() {
  TomlDoc d;
  d.section("").kv("name", "\"m\"");
  d.section("[route]")
      .kv("waypoints_m", "[[0.0, 0.0], [140.0, 140.0]]")
      .kv("datum_lat_deg", "30.25")
      .kv("datum_lon_deg", "120.15");
  return d;
}

TomlDoc full_mission() {
  TomlDoc d = minimal_mission();
  d.set("[route]", "waypoints_m", "[[0.0, 0.0], [50.0, 0.0], [50, 50], [0.0, 50.0]]");
  d.set("[route]", "acceptance_radius_m", "4.5");
  d.section("[[obstacle]]")
      .kv("x_m", "30.0")
      .kv("y_m", "30.0")
      .kv("diameter_m", "5.0")
      .kv("safety_factor", "8.0")
      .kv("eta", "12.0")
      .kv("xi", "0.001");
  d.section("[[obstacle]]")
      .kv("x_m", "-10")
      .kv("y_m", "20")
      .kv("diameter_m", "3")
      .kv("safety_factor", "5")
      .kv("eta", "10")
      .kv("xi", "0.002")
      .kv("vx_mps", "0.5")
      .kv("vy_mps", "-1.5");
  d.section("[controller]")
      .kv("Np", "10")
      .kv("Nc", "10")
      .kv("Ts_s", "0.08")
      .kv("Q", "[100.0, 150.0, 250.0]")
      .kv("R", "0.05")
      .kv("H", "2.0")
      .kv("K", "0.7")
      .kv("T", "1.2")
      .kv("risk_gain", "3.0")
      .kv("xi", "0.2")
      .kv("discretisation", "\"euler\"");
  return d;
}

ConfigStatus load(TomlDoc& d, MissionConfig& m, ConfigError& e) {
  return load_mission_from_string(d.render(), "mission.toml", m, e);
}

TEST(MissionConfig, MinimalFileGetsTheDocumentedDefaults) {
  TomlDoc d = minimal_mission();
  MissionConfig m;
  ConfigError e;
  ASSERT_EQ(load(d, m, e), ConfigStatus::kOk) << e.message;
  EXPECT_EQ(m.name.view(), "m");
  ASSERT_EQ(m.waypoint_count, 2u);
  EXPECT_EQ(m.waypoints[1].x_m, 140.0);
  EXPECT_EQ(m.waypoints[1].y_m, 140.0);
  EXPECT_TRUE(m.datum_given);
  EXPECT_FALSE(m.route_given_in_degrees);
  EXPECT_EQ(m.datum_lat_deg, 30.25);
  EXPECT_EQ(m.datum_lon_deg, 120.15);
  EXPECT_EQ(m.acceptance_radius_m, 3.0);
  EXPECT_EQ(m.obstacle_count, 0u);
  EXPECT_EQ(m.simulator_only, 0u);
  EXPECT_TRUE(simulator_only_note(m, "mission.toml").empty());
  const ControllerConfig& c = m.controller;
  EXPECT_EQ(c.Np, 60);
  EXPECT_EQ(c.Nc, 10);
  EXPECT_EQ(c.Ts_s, 0.08);
  // The tuned defaults the closed-loop evidence was measured with (tuning_defaults.hpp).
  EXPECT_EQ(c.q_r, 1.0);
  EXPECT_EQ(c.q_psi, 10.0);
  EXPECT_EQ(c.q_e, 1.0);
  EXPECT_EQ(c.R, 10.0);
  EXPECT_EQ(c.H, 1.0);
  EXPECT_EQ(c.risk_gain, 20.0);
  EXPECT_EQ(c.xi_per_s, 0.15);
  EXPECT_FALSE(c.K_per_s.has_value());  // = the board's vessel K
  EXPECT_FALSE(c.T_s.has_value());
  EXPECT_EQ(c.discretisation, Discretisation::kZoh);
}

TEST(MissionConfig, ControllerDefaultsAreTheControlCoreDefaults) {
  const ControllerConfig c{};
  const control::ModelParams p = control::sl20y_default_model();
  EXPECT_EQ(c.Np, control::kDefaultNp);
  EXPECT_EQ(c.Nc, control::kDefaultNc);
  EXPECT_NEAR(c.Ts_s, static_cast<double>(p.Ts_s), 1e-7);
  EXPECT_EQ(c.xi_per_s, control::tuning::kXi_per_s);
  EXPECT_EQ(c.risk_gain, control::tuning::kRiskGain);
  EXPECT_EQ(c.discretisation == Discretisation::kZoh,
            p.discretisation == control::Discretisation::kZeroOrderHold);
  // Every compiled pair is accepted, and only those (every Np up to 100, a spread of Nc).
  std::set<std::pair<int, int>> accepted;
  for (int np = 1; np <= 100; ++np) {
    for (int nc : {1, 2, 5, 10, 20, 40, 60, 80, np}) {
      if (nc > np) continue;
      TomlDoc d = minimal_mission();
      d.section("[controller]").kv("Np", std::to_string(np)).kv("Nc", std::to_string(nc));
      MissionConfig m;
      ConfigError e;
      const bool ok = load(d, m, e) == ConfigStatus::kOk;
      EXPECT_EQ(ok, control::is_compiled_horizon(np, nc)) << np << "," << nc << ": " << e.message;
      if (ok) accepted.insert({np, nc});
    }
  }
  EXPECT_EQ(accepted.size(), static_cast<std::size_t>(control::kNumCompiledHorizons));
}

TEST(MissionConfig, FullFileValues) {
  TomlDoc d = full_mission();
  MissionConfig m;
  ConfigError e;
  ASSERT_EQ(load(d, m, e), ConfigStatus::kOk) << e.message;
  ASSERT_EQ(m.waypoint_count, 4u);
  EXPECT_EQ(m.waypoints[2].x_m, 50.0);  // integers accepted for numbers
  EXPECT_EQ(m.waypoints[3].y_m, 50.0);
  EXPECT_EQ(m.acceptance_radius_m, 4.5);
  ASSERT_EQ(m.obstacle_count, 2u);
  EXPECT_EQ(m.obstacles[0].diameter_m, 5.0);
  EXPECT_EQ(m.obstacles[0].safety_factor, 8.0);
  EXPECT_EQ(m.obstacles[0].eta, 12.0);
  EXPECT_EQ(m.obstacles[0].xi, 0.001);
  EXPECT_EQ(m.obstacles[0].vx_mps, 0.0);
  EXPECT_EQ(m.obstacles[1].x_m, -10.0);
  EXPECT_EQ(m.obstacles[1].vx_mps, 0.5);
  EXPECT_EQ(m.obstacles[1].vy_mps, -1.5);
  const ControllerConfig& c = m.controller;
  EXPECT_EQ(c.Np, 10);
  EXPECT_EQ(c.Nc, 10);
  EXPECT_EQ(c.q_r, 100.0);
  EXPECT_EQ(c.q_psi, 150.0);
  EXPECT_EQ(c.q_e, 250.0);
  EXPECT_EQ(c.R, 0.05);
  EXPECT_EQ(c.H, 2.0);
  ASSERT_TRUE(c.K_per_s.has_value());
  EXPECT_EQ(*c.K_per_s, 0.7);
  ASSERT_TRUE(c.T_s.has_value());
  EXPECT_EQ(*c.T_s, 1.2);
  EXPECT_EQ(c.risk_gain, 3.0);
  EXPECT_EQ(c.xi_per_s, 0.2);
  EXPECT_EQ(c.discretisation, Discretisation::kEuler);
}

struct RequiredKey {
  const char* header;
  const char* key;
  const char* dotted;
};

class MissionRequired : public ::testing::TestWithParam<RequiredKey> {};

TEST_P(MissionRequired, MissingKeyIsNamed) {
  const RequiredKey& c = GetParam();
  TomlDoc d = full_mission();
  ASSERT_TRUE(d.erase(c.header, c.key));
  MissionConfig m;
  ConfigError e;
  EXPECT_EQ(load(d, m, e), ConfigStatus::kMissingKey) << e.message;
  EXPECT_EQ(e.key, c.dotted);
  EXPECT_NE(e.message.find(std::string(c.dotted) + ": missing required key"), std::string::npos)
      << e.message;
  EXPECT_EQ(e.message.rfind("mission.toml", 0), 0u) << e.message;
}

INSTANTIATE_TEST_SUITE_P(
    EveryRequiredKey, MissionRequired,
    ::testing::Values(RequiredKey{"", "name", "name"},
                      RequiredKey{"[route]", "waypoints_m", "route.waypoints_m"},
                      RequiredKey{"[route]", "datum_lat_deg", "route.datum_lat_deg"},
                      RequiredKey{"[route]", "datum_lon_deg", "route.datum_lon_deg"},
                      RequiredKey{"[[obstacle]]", "x_m", "obstacle[0].x_m"},
                      RequiredKey{"[[obstacle]]", "y_m", "obstacle[0].y_m"},
                      RequiredKey{"[[obstacle]]", "diameter_m", "obstacle[0].diameter_m"},
                      RequiredKey{"[[obstacle]]", "safety_factor", "obstacle[0].safety_factor"},
                      RequiredKey{"[[obstacle]]", "eta", "obstacle[0].eta"},
                      RequiredKey{"[[obstacle]]", "xi", "obstacle[0].xi"}));

TEST(MissionConfig, MissingRouteTable) {
  TomlDoc d = minimal_mission();
  d.erase_section("[route]");
  MissionConfig m;
  ConfigError e;
  EXPECT_EQ(load(d, m, e), ConfigStatus::kMissingKey);
  EXPECT_EQ(e.key, "route");
  EXPECT_NE(e.message.find("missing required table [route]"), std::string::npos) << e.message;
}

TEST(MissionConfig, EveryOptionalKeyCanBeLeftOut) {
  // Removing any optional key from the full file still loads, with that key's default.
  const std::vector<RequiredKey> optional = {{"[route]", "acceptance_radius_m", ""},
                                             {"[[obstacle]]", "vx_mps", ""},
                                             {"[controller]", "Np", ""},
                                             {"[controller]", "Ts_s", ""},
                                             {"[controller]", "Q", ""},
                                             {"[controller]", "R", ""},
                                             {"[controller]", "H", ""},
                                             {"[controller]", "K", ""},
                                             {"[controller]", "T", ""},
                                             {"[controller]", "risk_gain", ""},
                                             {"[controller]", "xi", ""},
                                             {"[controller]", "discretisation", ""}};
  for (const RequiredKey& k : optional) {
    TomlDoc d = full_mission();
    if (std::string(k.key) == "Np") d.erase("[controller]", "Nc");  // (60, 10) together
    ASSERT_TRUE(d.erase(k.header, k.key, std::string(k.header) == "[[obstacle]]" ? 1 : 0));
    MissionConfig m;
    ConfigError e;
    EXPECT_EQ(load(d, m, e), ConfigStatus::kOk) << k.key << ": " << e.message;
  }
}

struct BadValue {
  const char* header;
  std::size_t index;  // which section with that header
  const char* key;
  const char* value;
  ConfigStatus status;
  const char* error_key;
  const char* accepted;
};

void PrintTo(const BadValue& c, std::ostream* os) {
  *os << c.header << "#" << c.index << " " << c.key << " = " << c.value;
}

class MissionBadValue : public ::testing::TestWithParam<BadValue> {};

TEST_P(MissionBadValue, IsRejectedWithKeyAndRange) {
  const BadValue& c = GetParam();
  TomlDoc d = full_mission();
  ASSERT_TRUE(d.set(c.header, c.key, c.value, c.index));
  MissionConfig m;
  ConfigError e;
  EXPECT_EQ(load(d, m, e), c.status) << e.message;
  EXPECT_EQ(e.key, c.error_key) << e.message;
  EXPECT_NE(e.message.find(c.accepted), std::string::npos) << e.message;
  EXPECT_EQ(e.message.rfind("mission.toml:", 0), 0u) << e.message;
  EXPECT_GT(e.line, 0u) << e.message;
}

using S = ConfigStatus;
const BadValue kMissionBad[] = {
    {"", 0, "name", "\"\"", S::kOutOfRange, "name", "a string of 1 to 63 bytes"},
    {"", 0, "name", "3", S::kWrongType, "name", "got an integer"},
    {"", 0, "speed", "2.0", S::kUnknownKey, "speed", "accepted at top level: name, route"},
    // [route]
    {"[route]", 0, "waypoints_m", "[[0.0, 0.0]]", S::kOutOfRange, "route.waypoints_m",
     "at least one leg"},
    {"[route]", 0, "waypoints_m", "[]", S::kOutOfRange, "route.waypoints_m",
     "an array of 2 to 64 [x_m, y_m] pairs"},
    {"[route]", 0, "waypoints_m", "\"0,0 10,10\"", S::kWrongType, "route.waypoints_m",
     "an array of 2 to 64 [x_m, y_m] pairs"},
    {"[route]", 0, "waypoints_m", "[[0.0, 0.0], [1.0, 2.0, 3.0]]", S::kWrongType,
     "route.waypoints_m[1]", "got an array of 3"},
    {"[route]", 0, "waypoints_m", "[[0.0, 0.0], 5]", S::kWrongType, "route.waypoints_m[1]",
     "[x_m, y_m] pairs, got an integer"},
    {"[route]", 0, "waypoints_m", "[[0.0, 0.0], [10.0, \"n\"]]", S::kWrongType,
     "route.waypoints_m[1][1]", "expected a number from -50000 to 50000 m"},
    {"[route]", 0, "waypoints_m", "[[0.0, 0.0], [10.0, nan]]", S::kNotFinite,
     "route.waypoints_m[1][1]", "not a finite number"},
    {"[route]", 0, "waypoints_m", "[[0.0, 0.0], [60000.0, 0.0]]", S::kOutOfRange,
     "route.waypoints_m[1][0]", "from -50000 to 50000 m"},
    {"[route]", 0, "waypoints_m", "[[0.0, 0.0], [10.0, 10.0], [12.0, 11.0]]", S::kInconsistent,
     "route.waypoints_m[2]", "at least route.acceptance_radius_m = 4.5 m apart"},
    {"[route]", 0, "waypoints_m", "[[0.0, 0.0], [0.0, 0.0]]", S::kInconsistent,
     "route.waypoints_m[1]", "only 0 m from waypoint 0"},
    {"[route]", 0, "waypoints_deg", "[[30.25, 120.15], [30.26, 120.15]]", S::kInconsistent,
     "route.waypoints_deg", "either route.waypoints_m or route.waypoints_deg, not both"},
    {"[route]", 0, "datum_lat_deg", "86.0", S::kOutOfRange, "route.datum_lat_deg",
     "from -85 to 85 deg"},
    {"[route]", 0, "datum_lon_deg", "180.5", S::kOutOfRange, "route.datum_lon_deg",
     "from -180 to 180 deg"},
    {"[route]", 0, "datum_lon_deg", "\"E120\"", S::kWrongType, "route.datum_lon_deg",
     "expected a number"},
    {"[route]", 0, "acceptance_radius_m", "0.1", S::kOutOfRange, "route.acceptance_radius_m",
     "from 0.5 to 50 m"},
    {"[route]", 0, "acceptance_radius_m", "51", S::kOutOfRange, "route.acceptance_radius_m",
     "from 0.5 to 50 m"},
    {"[route]", 0, "speed_mps", "2", S::kUnknownKey, "route.speed_mps",
     "waypoints_m, waypoints_deg"},
    // [[obstacle]]
    {"[[obstacle]]", 0, "diameter_m", "0", S::kOutOfRange, "obstacle[0].diameter_m",
     "greater than 0 and at most 500 m"},
    {"[[obstacle]]", 1, "diameter_m", "-1.0", S::kOutOfRange, "obstacle[1].diameter_m",
     "greater than 0 and at most 500 m"},
    {"[[obstacle]]", 0, "x_m", "inf", S::kNotFinite, "obstacle[0].x_m", "not a finite number"},
    {"[[obstacle]]", 1, "y_m", "\"north\"", S::kWrongType, "obstacle[1].y_m", "expected a number"},
    {"[[obstacle]]", 0, "safety_factor", "0.5", S::kOutOfRange, "obstacle[0].safety_factor",
     "from 1 to 50"},
    {"[[obstacle]]", 0, "eta", "-1", S::kOutOfRange, "obstacle[0].eta", "from 0 to 1000000"},
    {"[[obstacle]]", 1, "xi", "11", S::kOutOfRange, "obstacle[1].xi", "from 0 to 10"},
    {"[[obstacle]]", 1, "vx_mps", "10.5", S::kOutOfRange, "obstacle[1].vx_mps",
     "from -10 to 10 m/s"},
    {"[[obstacle]]", 1, "vy_mps", "nan", S::kNotFinite, "obstacle[1].vy_mps",
     "not a finite number"},
    {"[[obstacle]]", 0, "radius_m", "2", S::kUnknownKey, "obstacle[0].radius_m",
     "x_m, y_m, diameter_m"},
    // [controller]
    {"[controller]", 0, "Np", "30", S::kOutOfRange, "controller.Np",
     "is not compiled into this firmware (accepted (Np, Nc) pairs: (10, 10)"},
    {"[controller]", 0, "Np", "0", S::kOutOfRange, "controller.Np", "from 1 to 200"},
    {"[controller]", 0, "Np", "10.0", S::kWrongType, "controller.Np", "expected an integer"},
    {"[controller]", 0, "Nc", "20", S::kInconsistent, "controller.Nc", "Nc <= Np"},
    {"[controller]", 0, "Nc", "\"ten\"", S::kWrongType, "controller.Nc", "got a string"},
    {"[controller]", 0, "Ts_s", "0.1", S::kOutOfRange, "controller.Ts_s", "only 0.08 s"},
    {"[controller]", 0, "Ts_s", "-0.08", S::kOutOfRange, "controller.Ts_s", "from 0.001 to 10 s"},
    {"[controller]", 0, "Q", "[1.0, 2.0]", S::kWrongType, "controller.Q",
     "an array of 3 numbers [q_r, q_psi, q_e]"},
    {"[controller]", 0, "Q", "200.0", S::kWrongType, "controller.Q", "got a float"},
    {"[controller]", 0, "Q", "[1.0, -2.0, 3.0]", S::kOutOfRange, "controller.Q[1]",
     "from 0 to 1000000"},
    {"[controller]", 0, "Q", "[1.0, 2.0, nan]", S::kNotFinite, "controller.Q[2]",
     "not a finite number"},
    {"[controller]", 0, "Q", "[0, 0, 0]", S::kOutOfRange, "controller.Q", "not all zero"},
    {"[controller]", 0, "R", "0", S::kOutOfRange, "controller.R", "from 1e-06 to 1000000"},
    {"[controller]", 0, "R", "5e-324", S::kOutOfRange, "controller.R", "from 1e-06 to 1000000"},
    {"[controller]", 0, "H", "-1", S::kOutOfRange, "controller.H", "from 0 to 1000000"},
    {"[controller]", 0, "K", "0", S::kOutOfRange, "controller.K",
     "greater than 0 and at most 10 1/s"},
    {"[controller]", 0, "T", "1000", S::kOutOfRange, "controller.T",
     "greater than 0 and at most 100 s"},
    {"[controller]", 0, "risk_gain", "-3", S::kOutOfRange, "controller.risk_gain", "from 0 to 100"},
    {"[controller]", 0, "xi", "inf", S::kNotFinite, "controller.xi", "from 0 to 10 1/s"},
    {"[controller]", 0, "discretisation", "\"rk4\"", S::kUnknownValue, "controller.discretisation",
     "unknown value \"rk4\" (accepted: \"euler\", \"zoh\")"},
    {"[controller]", 0, "discretisation", "true", S::kWrongType, "controller.discretisation",
     "expected one of \"euler\", \"zoh\""},
    {"[controller]", 0, "Nq", "3", S::kUnknownKey, "controller.Nq", "Np, Nc, Ts_s"},
};

INSTANTIATE_TEST_SUITE_P(EveryRangeAndType, MissionBadValue, ::testing::ValuesIn(kMissionBad));

TEST(MissionConfig, EveryBadValueHasItsOwnMessage) {
  std::set<std::string> seen;
  for (const BadValue& c : kMissionBad) {
    TomlDoc d = full_mission();
    ASSERT_TRUE(d.set(c.header, c.key, c.value, c.index));
    MissionConfig m;
    ConfigError e;
    ASSERT_NE(load(d, m, e), ConfigStatus::kOk);
    EXPECT_TRUE(seen.insert(e.message).second) << "repeated message: " << e.message;
  }
}

TEST(MissionConfig, FixedCapacityLimits) {
  {
    std::string wps = "[";
    for (int i = 0; i < 65; ++i) wps += (i ? ", [" : "[") + std::to_string(10 * i) + ".0, 0.0]";
    wps += "]";
    TomlDoc d = minimal_mission();
    d.set("[route]", "waypoints_m", wps);
    MissionConfig m;
    ConfigError e;
    EXPECT_EQ(load(d, m, e), ConfigStatus::kTooMany);
    EXPECT_EQ(e.key, "route.waypoints_m");
    EXPECT_NE(e.message.find("65 waypoints"), std::string::npos) << e.message;
    // 64 fit.
    wps = "[";
    for (int i = 0; i < 64; ++i) wps += (i ? ", [" : "[") + std::to_string(10 * i) + ".0, 0.0]";
    wps += "]";
    d.set("[route]", "waypoints_m", wps);
    ASSERT_EQ(load(d, m, e), ConfigStatus::kOk) << e.message;
    EXPECT_EQ(m.waypoint_count, 64u);
    EXPECT_EQ(m.waypoints[63].x_m, 630.0);
  }
  {
    TomlDoc d = minimal_mission();
    for (int i = 0; i < 17; ++i) {
      d.section("[[obstacle]]")
          .kv("x_m", std::to_string(i))
          .kv("y_m", "50")
          .kv("diameter_m", "1")
          .kv("safety_factor", "5")
          .kv("eta", "1")
          .kv("xi", "0");
    }
    MissionConfig m;
    ConfigError e;
    EXPECT_EQ(load(d, m, e), ConfigStatus::kTooMany);
    EXPECT_EQ(e.key, "obstacle");
    EXPECT_NE(e.message.find("at most 16"), std::string::npos) << e.message;
  }
}

TEST(MissionConfig, ObstacleMustBeAnArrayOfTables) {
  TomlDoc d = minimal_mission();
  d.set("", "obstacle", "[1, 2]");
  MissionConfig m;
  ConfigError e;
  EXPECT_EQ(load(d, m, e), ConfigStatus::kWrongType);
  EXPECT_EQ(e.key, "obstacle");
  EXPECT_NE(e.message.find("expected [[obstacle]] tables"), std::string::npos) << e.message;
}

TEST(MissionConfig, DatumAloneIsRejected) {
  // waypoints_deg with only one half of an explicit datum.
  TomlDoc d;
  d.section("").kv("name", "\"g\"");
  d.section("[route]")
      .kv("waypoints_deg", "[[30.25, 120.15], [30.2509, 120.15]]")
      .kv("datum_lat_deg", "30.25");
  MissionConfig m;
  ConfigError e;
  EXPECT_EQ(load(d, m, e), ConfigStatus::kMissingKey);
  EXPECT_EQ(e.key, "route.datum_lon_deg");
}

// Independent reference: over 100 m the exact ENU offset of a point due north (east) of
// the datum equals the meridian (prime-vertical parallel) arc to far better than 1 mm, and
// the arcs follow from the WGS-84 radii of curvature at the datum.
TEST(MissionConfig, GeodeticWaypointsConvertThroughTheDatum) {
  const double a = 6378137.0;
  const double f = 1.0 / 298.257223563;
  const double e2 = f * (2.0 - f);
  const double lat0 = 30.25;
  const double lon0 = 120.15;
  const double rad = 3.14159265358979323846 / 180.0;
  const double s = std::sin(lat0 * rad);
  const double w = std::sqrt(1.0 - e2 * s * s);
  const double meridian = a * (1.0 - e2) / (w * w * w);
  const double normal = a / w;
  const double dlat = 0.0009;  // ~100 m
  const double dlon = 0.00104;

  TomlDoc d;
  d.section("").kv("name", "\"geo\"");
  d.section("[route]").kv("waypoints_deg",
                          "[[30.25, 120.15], [30.2509, 120.15], [30.25, 120.15104]]");
  MissionConfig m;
  ConfigError e;
  ASSERT_EQ(load(d, m, e), ConfigStatus::kOk) << e.message;
  EXPECT_TRUE(m.route_given_in_degrees);
  EXPECT_TRUE(m.datum_given);
  EXPECT_EQ(m.datum_lat_deg, lat0);  // default datum = first waypoint
  EXPECT_EQ(m.datum_lon_deg, lon0);
  ASSERT_EQ(m.waypoint_count, 3u);
  EXPECT_NEAR(m.waypoints[0].x_m, 0.0, 1e-9);
  EXPECT_NEAR(m.waypoints[0].y_m, 0.0, 1e-9);
  EXPECT_NEAR(m.waypoints[1].x_m, 0.0, 1e-6);
  EXPECT_NEAR(m.waypoints[1].y_m, meridian * dlat * rad, 1e-3);
  // Due east on the parallel: the ENU east of the chord; its north part is the parallel's
  // curvature, ~ d^2 tan(lat) / (2 N) = 0.45 mm here.
  EXPECT_NEAR(m.waypoints[2].x_m, normal * std::cos(lat0 * rad) * dlon * rad, 1e-3);
  EXPECT_NEAR(m.waypoints[2].y_m, 0.0, 2e-3);

  // An explicit datum shifts the frame: the first waypoint is then ~100 m south of it.
  d.set("[route]", "datum_lat_deg", "30.2509");
  d.set("[route]", "datum_lon_deg", "120.15");
  ASSERT_EQ(load(d, m, e), ConfigStatus::kOk) << e.message;
  EXPECT_EQ(m.datum_lat_deg, 30.2509);
  EXPECT_NEAR(m.waypoints[0].y_m, -meridian * dlat * rad, 2e-3);
  EXPECT_NEAR(m.waypoints[1].y_m, 0.0, 1e-9);

  // Beyond the local frame's 50 km: refused, naming the waypoint.
  d.set("[route]", "waypoints_deg", "[[30.25, 120.15], [31.0, 120.15]]");
  EXPECT_EQ(load(d, m, e), ConfigStatus::kOutOfRange);
  EXPECT_EQ(e.key, "route.waypoints_deg[1]");
  EXPECT_NE(e.message.find("farther than 50 km"), std::string::npos) << e.message;

  d.set("[route]", "waypoints_deg", "[[30.25, 120.15], [95.0, 120.15]]");
  EXPECT_EQ(load(d, m, e), ConfigStatus::kOutOfRange);
  EXPECT_EQ(e.key, "route.waypoints_deg[1][0]");
  EXPECT_NE(e.message.find("from -90 to 90 deg"), std::string::npos) << e.message;
}

// The simulator's scenario schema (docs/scenarios.md) verbatim: a valid mission file.
const char* kIssueScenario = R"(name = "issue-5-example"
duration_s = 60.0
seed = 1
[vessel]
K = 0.6463
T = 1.0674
speed_mps = 2.0
model = "nomoto1"
rudder_limit_deg = 30
rudder_rate_dps = 40
[start]
x_m = 5.0
y_m = 5.0
heading_deg = 0.0
[route]
waypoints_m = [[0.0, 0.0], [140.0, 140.0]]
datum_lat_deg = 30.25
datum_lon_deg = 120.15
[[obstacle]]
x_m = 30.0
y_m = 30.0
diameter_m = 5.0
safety_factor = 8.0
eta = 12.0
xi = 0.001
vx_mps = 0.0
vy_mps = 0.0
[controller]
Np = 60
Nc = 10
Ts_s = 0.08
Q = [200.0, 200.0, 200.0]
R = 1.0
H = 1.0
K = 0.6463
T = 1.0674
[environment]
current_mps = 0.0
current_to_deg = 0.0
heading_noise_deg = 0.0
position_noise_m = 0.0
wave_yaw_rate_dps = 0.0
[[fault]]
kind = "heading_stop"
start_s = 20.0
end_s = 22.0
)";

// A scenario with other vessels loads as a mission: the firmware learns of them only as
// AIS on the bus, so [[traffic]] is the simulator's and is named in the note.
TEST(MissionConfig, ScenarioWithTrafficLoadsAndNamesIt) {
  std::string text = kIssueScenario;
  text +=
      "[[traffic]]\nmmsi = 244000001\nais_class = \"A\"\nlength_m = 20.0\nbeam_m = 5.0\n"
      "x_m = 0.0\ny_m = 200.0\ncourse_deg = 180.0\nspeed_mps = 3.0\n";
  MissionConfig m;
  ConfigError e;
  ASSERT_EQ(load_mission_from_string(text, "scenario.toml", m, e), ConfigStatus::kOk) << e.message;
  EXPECT_NE(m.simulator_only & kSimTraffic, 0u);
  EXPECT_NE(simulator_only_note(m, "scenario.toml").find("[[traffic]]"), std::string::npos);
}

TEST(MissionConfig, ScenarioShapedFileLoadsAsAMission) {
  MissionConfig m;
  ConfigError e;
  ASSERT_EQ(load_mission_from_string(kIssueScenario, "scenario.toml", m, e), ConfigStatus::kOk)
      << e.message;
  EXPECT_EQ(m.name.view(), "issue-5-example");
  EXPECT_EQ(m.waypoint_count, 2u);
  EXPECT_EQ(m.obstacle_count, 1u);
  EXPECT_EQ(m.controller.Np, 60);
  EXPECT_EQ(*m.controller.K_per_s, 0.6463);
  EXPECT_EQ(m.simulator_only, static_cast<std::uint32_t>(kSimDurationS | kSimSeed | kSimVessel |
                                                         kSimStart | kSimEnvironment | kSimFault));
  EXPECT_EQ(simulator_only_note(m, "scenario.toml"),
            "scenario.toml: simulator-only, ignored by the firmware: duration_s, seed, "
            "[vessel], [start], [environment], [[fault]]");
  // An unknown key inside a simulator-only table is the simulator's business...
  std::string text = kIssueScenario;
  text.replace(text.find("[start]\n"), 8, "[start]\nfuture_key = 1\n");
  ASSERT_EQ(load_mission_from_string(text, "scenario.toml", m, e), ConfigStatus::kOk) << e.message;
  // ...but one in a table the firmware uses is an error.
  text = kIssueScenario;
  text.replace(text.find("[controller]\n"), 13, "[controller]\nfuture_key = 1\n");
  EXPECT_EQ(load_mission_from_string(text, "scenario.toml", m, e), ConfigStatus::kUnknownKey);
  EXPECT_EQ(e.key, "controller.future_key");
}

TEST(MissionConfig, ShippedMissionsAndScenariosLoad) {
  std::vector<std::string> files = {std::string(USV_SOURCE_DIR) + "/boards/sl20y/mission.toml",
                                    std::string(USV_SOURCE_DIR) + "/boards/host-sim/mission.toml"};
  const std::filesystem::path scen = std::filesystem::path(USV_SOURCE_DIR) / "sim_host/scenarios";
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(scen, ec)) {
    if (entry.path().extension() == ".toml") files.push_back(entry.path().string());
  }
  for (const std::string& f : files) {
    MissionConfig m;
    ConfigError e;
    EXPECT_EQ(load_mission(f, m, e), ConfigStatus::kOk) << e.message;
  }
  MissionConfig m;
  ConfigError e;
  ASSERT_EQ(load_mission(files[0], m, e), ConfigStatus::kOk);
  EXPECT_TRUE(m.route_given_in_degrees);
  EXPECT_EQ(m.waypoint_count, 5u);
  // The loop closes on its start.
  EXPECT_NEAR(m.waypoints[4].x_m, 0.0, 1e-9);
  EXPECT_NEAR(m.waypoints[4].y_m, 0.0, 1e-9);
}

TEST(MissionConfig, ParseErrorsAndMissingFile) {
  MissionConfig m;
  ConfigError e;
  EXPECT_EQ(load_mission_from_string("name = \"x\"\n[route\n", "bad.toml", m, e),
            ConfigStatus::kParseError);
  EXPECT_EQ(e.line, 2u);
  EXPECT_EQ(e.message.rfind("bad.toml:2: not valid TOML", 0), 0u) << e.message;
  EXPECT_EQ(load_mission("/nonexistent/mission.toml", m, e), ConfigStatus::kFileNotFound);
  EXPECT_EQ(e.message.rfind("/nonexistent/mission.toml: cannot open", 0), 0u) << e.message;
}

TEST(MissionConfig, BoardFileGivenAsMissionIsNamedAsSuch) {
  MissionConfig m;
  ConfigError e;
  const std::string board = std::string(USV_SOURCE_DIR) + "/boards/sl20y/board.toml";
  EXPECT_EQ(load_mission(board, m, e), ConfigStatus::kUnknownKey);
  EXPECT_NE(e.message.find("is this a board file?"), std::string::npos) << e.message;
}

}  // namespace
}  // namespace usv::fw::mission_config_test

namespace usv::fw::mission_config_test {
namespace {

// Byte-level corruption of valid files (deterministic): the loaders either accept the
// result or refuse it with a message naming the file; never a crash, never a silent
// half-filled success with an empty route (run under ASan/UBSan in CI).
TEST(ConfigRobustness, CorruptedFilesAreAcceptedOrRefusedCleanly) {
  TomlDoc md = full_mission();
  const std::string mission = md.render();
  std::uint32_t rng = 12345u;
  auto next = [&rng]() {
    rng = rng * 1664525u + 1013904223u;
    return rng >> 8;
  };
  const char alphabet[] = "=[]{}\"'#.,-+0123456789abcdefinx_ \n\t\\";
  int refused = 0;
  for (int it = 0; it < 1000; ++it) {
    std::string text = mission;
    const int edits = 1 + static_cast<int>(next() % 4);
    for (int k = 0; k < edits; ++k) {
      const std::size_t pos = next() % text.size();
      switch (next() % 3) {
        case 0:
          text.erase(pos, 1 + next() % 3);
          break;
        case 1:
          text.insert(pos, 1, alphabet[next() % (sizeof alphabet - 1)]);
          break;
        default:
          text[pos] = alphabet[next() % (sizeof alphabet - 1)];
          break;
      }
    }
    MissionConfig m;
    ConfigError e;
    const ConfigStatus s = load_mission_from_string(text, "fuzz.toml", m, e);
    if (s == ConfigStatus::kOk) {
      EXPECT_GE(m.waypoint_count, 2u);
      EXPECT_LE(m.waypoint_count, kMaxWaypoints);
      EXPECT_LE(m.obstacle_count, kMaxObstacles);
      EXPECT_FALSE(m.name.empty());
    } else {
      ++refused;
      EXPECT_EQ(e.status, s);
      EXPECT_EQ(e.message.rfind("fuzz.toml", 0), 0u) << e.message;
    }
  }
  EXPECT_GT(refused, 500);  // the corruption does corrupt
}

}  // namespace
}  // namespace usv::fw::mission_config_test
