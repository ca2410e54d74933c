// Scenario files: every shipped file loads; bad files give clear errors naming file/key.
#include "usv/sim/scenario.hpp"

#include <dirent.h>
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "usv/control/angles.hpp"

namespace usv::sim {
namespace {

std::vector<std::string> shipped() {
  std::vector<std::string> out;
  DIR* d = opendir(USV_SCENARIO_DIR);
  if (d == nullptr) return out;
  while (dirent* e = readdir(d)) {
    const std::string n = e->d_name;
    if (n.size() > 5 && n.substr(n.size() - 5) == ".toml") out.push_back(n);
  }
  closedir(d);
  return out;
}

TEST(Scenario, EveryShippedFileLoads) {
  const auto files = shipped();
  ASSERT_GE(files.size(), 15u);
  for (const std::string& f : files) {
    Scenario sc;
    ScenarioError err;
    const std::string path = std::string(USV_SCENARIO_DIR) + "/" + f;
    EXPECT_EQ(load_scenario(path, sc, err), ScenarioStatus::kOk) << err.message;
    EXPECT_EQ(sc.name + ".toml", f) << "name must match the file name";
  }
}

TEST(Scenario, PaperScenarioTwoTranslatedOnce) {
  Scenario sc;
  ScenarioError err;
  ASSERT_EQ(load_scenario(std::string(USV_SCENARIO_DIR) + "/paper-2-single-obstacle.toml", sc, err),
            ScenarioStatus::kOk)
      << err.message;
  // The paper's start heading 90 deg (CCW from X) is compass 0; its path heading 45 deg
  // is compass 45 deg: check both against the one conversion function.
  EXPECT_NEAR(sc.start.heading_rad, control::compass_from_paper_rad(control::deg_to_rad(90.0)),
              1e-12);
  const auto& w = sc.route.waypoints;
  const double course = std::atan2(w[1].x_m - w[0].x_m, w[1].y_m - w[0].y_m);
  EXPECT_NEAR(course, control::compass_from_paper_rad(control::deg_to_rad(45.0)), 1e-12);
  ASSERT_EQ(sc.obstacles.size(), 1u);
  EXPECT_DOUBLE_EQ(sc.obstacles[0].diameter_m, 5.0);
  EXPECT_DOUBLE_EQ(sc.obstacles[0].safety_factor, 8.0);
}

const char* kGood = R"(
name = "t"
duration_s = 10.0
seed = 3
[vessel]
K = 0.6463
T = 1.0674
speed_mps = 2.0
[start]
x_m = 0.0
y_m = 0.0
heading_deg = 45.0
[route]
waypoints_m = [[0.0, 0.0], [10.0, 10.0]]
datum_lat_deg = 30.0
datum_lon_deg = 120.0
[controller]
Np = 60
extra_key_is_fine = 1
)";

TEST(Scenario, MinimalFileGivesDefaults) {
  Scenario sc;
  ScenarioError err;
  ASSERT_EQ(load_scenario_from_string(kGood, "mem.toml", sc, err), ScenarioStatus::kOk)
      << err.message;
  EXPECT_EQ(sc.seed, 3u);
  EXPECT_EQ(sc.vessel.model, PlantModel::kNomoto1);
  EXPECT_NEAR(sc.vessel.rudder_limit_rad, control::deg_to_rad(30.0), 1e-12);
  EXPECT_TRUE(sc.faults.empty());
  EXPECT_TRUE(sc.obstacles.empty());
}

struct BadCase {
  const char* what;
  std::string from;  // text replaced in kGood ...
  std::string to;    // ... by this
  ScenarioStatus status;
  const char* key;
  const char* message_part;
};

std::string patched(const BadCase& c) {
  std::string s = kGood;
  const auto pos = s.find(c.from);
  EXPECT_NE(pos, std::string::npos) << c.what;
  if (pos != std::string::npos) s.replace(pos, c.from.size(), c.to);
  return s;
}

TEST(Scenario, BadFilesGiveClearErrors) {
  const std::vector<BadCase> cases = {
      {"missing name", "name = \"t\"\n", "", ScenarioStatus::kMissingKey, "name", "missing"},
      {"missing duration", "duration_s = 10.0\n", "", ScenarioStatus::kMissingKey, "duration_s",
       "missing"},
      {"missing vessel.K", "K = 0.6463\n", "", ScenarioStatus::kMissingKey, "vessel.K", "missing"},
      {"missing [start]", "[start]\nx_m = 0.0\ny_m = 0.0\nheading_deg = 45.0\n", "",
       ScenarioStatus::kMissingKey, "start", "missing"},
      {"missing waypoints", "waypoints_m = [[0.0, 0.0], [10.0, 10.0]]\n", "",
       ScenarioStatus::kMissingKey, "route.waypoints_m", "missing"},
      {"missing datum", "datum_lat_deg = 30.0\n", "", ScenarioStatus::kMissingKey,
       "route.datum_lat_deg", "missing"},
      {"negative K", "K = 0.6463", "K = -1.0", ScenarioStatus::kOutOfRange, "vessel.K",
       "[0.01, 10]"},
      {"speed too high", "speed_mps = 2.0", "speed_mps = 9.0", ScenarioStatus::kOutOfRange,
       "vessel.speed_mps", "out of range"},
      {"heading as string", "heading_deg = 45.0", "heading_deg = \"north\"",
       ScenarioStatus::kWrongType, "start.heading_deg", "expected a number"},
      {"nan", "T = 1.0674", "T = nan", ScenarioStatus::kOutOfRange, "vessel.T", "out of range"},
      {"one waypoint", "[[0.0, 0.0], [10.0, 10.0]]", "[[0.0, 0.0]]", ScenarioStatus::kOutOfRange,
       "route.waypoints_m", "2 to 64"},
      {"waypoint not a pair", "[[0.0, 0.0], [10.0, 10.0]]", "[[0.0, 0.0], [10.0]]",
       ScenarioStatus::kWrongType, "route.waypoints_m[1]", "pair"},
      {"unknown model", "speed_mps = 2.0", "speed_mps = 2.0\nmodel = \"nomoto3\"",
       ScenarioStatus::kUnknownValue, "vessel.model", "nomoto3"},
      {"unknown fault kind", "[controller]",
       "[[fault]]\nkind = \"gps_spoof\"\nstart_s = 1.0\nend_s = 2.0\n[controller]",
       ScenarioStatus::kUnknownValue, "fault[0].kind", "heading_stop"},
      {"fault end before start", "[controller]",
       "[[fault]]\nkind = \"heading_stop\"\nstart_s = 5.0\nend_s = 2.0\n[controller]",
       ScenarioStatus::kOutOfRange, "fault[0].end_s", "greater"},
      {"fault missing start", "[controller]",
       "[[fault]]\nkind = \"rudder_jam\"\nend_s = 2.0\n[controller]", ScenarioStatus::kMissingKey,
       "fault[0].start_s", "missing"},
      {"obstacle zero diameter", "[controller]",
       "[[obstacle]]\nx_m = 1.0\ny_m = 1.0\ndiameter_m = 0.0\nsafety_factor = 5.0\neta = 1.0\n"
       "xi = 0.001\n[controller]",
       ScenarioStatus::kOutOfRange, "obstacle[0].diameter_m", "out of range"},
      {"obstacle missing eta", "[controller]",
       "[[obstacle]]\nx_m = 1.0\ny_m = 1.0\ndiameter_m = 2.0\nsafety_factor = 5.0\nxi = 0.001\n"
       "[controller]",
       ScenarioStatus::kMissingKey, "obstacle[0].eta", "missing"},
      {"negative noise", "[controller]", "[environment]\nheading_noise_deg = -1.0\n[controller]",
       ScenarioStatus::kOutOfRange, "environment.heading_noise_deg", "out of range"},
      {"velocity noise too large", "[controller]",
       "[environment]\nvelocity_noise_mps = 6.0\n[controller]", ScenarioStatus::kOutOfRange,
       "environment.velocity_noise_mps", "out of range"},
      {"not TOML", "duration_s = 10.0", "duration_s = = 10.0", ScenarioStatus::kParseError, "",
       "not valid TOML"},
      // Strict: integers where integers, no key silently ignored.
      {"fractional seed", "seed = 3", "seed = 1.5", ScenarioStatus::kWrongType, "seed",
       "expected an integer from 0 to 4294967295"},
      {"negative seed", "seed = 3", "seed = -5", ScenarioStatus::kOutOfRange, "seed",
       "out of range [0, 4294967295]"},
      {"misspelt environment key", "[controller]", "[environment]\ncurent_mps = 0.5\n[controller]",
       ScenarioStatus::kUnknownKey, "environment.curent_mps", "current_mps, current_to_deg"},
      {"unknown vessel key", "speed_mps = 2.0", "speed_mps = 2.0\nmass_kg = 30.0",
       ScenarioStatus::kUnknownKey, "vessel.mass_kg", "accepted in vessel: K, T, speed_mps"},
      {"unknown start key", "heading_deg = 45.0", "heading_deg = 45.0\nz_m = 1.0",
       ScenarioStatus::kUnknownKey, "start.z_m", "unknown key"},
      {"unknown obstacle key", "[controller]",
       "[[obstacle]]\nx_m = 1.0\ny_m = 1.0\ndiameter_m = 2.0\nsafety_factor = 5.0\neta = 1.0\n"
       "xi = 0.001\nradius_m = 1.0\n[controller]",
       ScenarioStatus::kUnknownKey, "obstacle[0].radius_m", "unknown key"},
      {"unknown fault key", "[controller]",
       "[[fault]]\nkind = \"rudder_jam\"\nstart_s = 1.0\nend_s = 2.0\nduration_s = 1.0\n"
       "[controller]",
       ScenarioStatus::kUnknownKey, "fault[0].duration_s", "unknown key"},
      {"unknown top-level table", "[controller]", "[enviroment]\ncurrent_mps = 0.5\n[controller]",
       ScenarioStatus::kUnknownKey, "enviroment", "accepted in the top level"},
  };
  for (const BadCase& c : cases) {
    Scenario sc;
    ScenarioError err;
    const ScenarioStatus s = load_scenario_from_string(patched(c), "bad.toml", sc, err);
    EXPECT_EQ(s, c.status) << c.what << ": " << err.message;
    EXPECT_EQ(err.key, c.key) << c.what;
    EXPECT_NE(err.message.find("bad.toml"), std::string::npos) << c.what << ": " << err.message;
    EXPECT_NE(err.message.find(c.key), std::string::npos) << c.what << ": " << err.message;
    EXPECT_NE(err.message.find(c.message_part), std::string::npos) << c.what << ": " << err.message;
  }
}

TEST(Scenario, ErrorCarriesTheLine) {
  Scenario sc;
  ScenarioError err;
  std::string s = kGood;
  s.replace(s.find("K = 0.6463"), 10, "K = 99.0");
  ASSERT_EQ(load_scenario_from_string(s, "f.toml", sc, err), ScenarioStatus::kOutOfRange);
  EXPECT_NE(err.message.find("f.toml:6: vessel.K"), std::string::npos) << err.message;
}

TEST(Scenario, MissingFile) {
  Scenario sc;
  ScenarioError err;
  EXPECT_EQ(load_scenario("/nonexistent/x.toml", sc, err), ScenarioStatus::kFileError);
  EXPECT_NE(err.message.find("/nonexistent/x.toml"), std::string::npos);
}

}  // namespace
}  // namespace usv::sim

namespace usv::sim {
namespace {

TEST(Scenario, UnknownKeyNamesItsLine) {
  std::string text = kGood;
  const std::string from = "[controller]";
  text.replace(text.find(from), from.size(), "[environment]\ncurent_mps = 0.5\n[controller]");
  std::size_t line = 1;
  for (std::size_t i = 0; i < text.find("curent_mps"); ++i) line += text[i] == '\n' ? 1u : 0u;
  Scenario sc;
  ScenarioError err;
  ASSERT_EQ(load_scenario_from_string(text, "bad.toml", sc, err), ScenarioStatus::kUnknownKey);
  EXPECT_EQ(err.message.rfind("bad.toml:" + std::to_string(line) + ": environment.curent_mps", 0),
            0u)
      << err.message;
}

TEST(Scenario, FileReadIsBounded) {
  Scenario sc;
  ScenarioError err;
  EXPECT_EQ(load_scenario("/dev/zero", sc, err), ScenarioStatus::kFileError);
  EXPECT_EQ(err.message,
            "/dev/zero: is a character device (a scenario file must be a regular file)");
  EXPECT_EQ(load_scenario("/", sc, err), ScenarioStatus::kFileError);
  EXPECT_EQ(err.message, "/: is a directory (a scenario file must be a regular file)");
}

// [vessel] rudder_offset_deg and [identify]: defaults, values, and refusals with the key.
TEST(Scenario, IdentifyTableAndRudderOffset) {
  Scenario sc;
  ScenarioError err;
  ASSERT_EQ(load_scenario_from_string(kGood, "mem.toml", sc, err), ScenarioStatus::kOk);
  EXPECT_FALSE(sc.identify.enabled);
  EXPECT_EQ(sc.vessel.rudder_offset_rad, 0.0);
  std::string s = kGood;
  s.replace(s.find("speed_mps = 2.0"), 15, "speed_mps = 2.0\nrudder_offset_deg = -1.5");
  s += "[identify]\nstart_s = 4.0\n";
  ASSERT_EQ(load_scenario_from_string(s, "mem.toml", sc, err), ScenarioStatus::kOk) << err.message;
  EXPECT_TRUE(sc.identify.enabled);
  EXPECT_DOUBLE_EQ(sc.identify.start_s, 4.0);
  EXPECT_NEAR(sc.vessel.rudder_offset_rad, control::deg_to_rad(-1.5), 1e-12);
  struct Bad {
    std::string extra;
    ScenarioStatus status;
    const char* key;
  };
  for (const Bad& b :
       {Bad{"[identify]\nstart_s = 11.0\n", ScenarioStatus::kOutOfRange, "identify.start_s"},
        Bad{"[identify]\n", ScenarioStatus::kMissingKey, "identify.start_s"},
        Bad{"[identify]\nstart_s = 1.0\nrudder_deg = 5.0\n", ScenarioStatus::kUnknownKey,
            "identify.rudder_deg"}}) {
    ASSERT_NE(load_scenario_from_string(std::string(kGood) + b.extra, "bad.toml", sc, err),
              ScenarioStatus::kOk);
    EXPECT_EQ(err.status, b.status) << err.message;
    EXPECT_EQ(err.key, b.key) << err.message;
  }
  std::string off = kGood;
  off.replace(off.find("speed_mps = 2.0"), 15, "speed_mps = 2.0\nrudder_offset_deg = 12.0");
  EXPECT_EQ(load_scenario_from_string(off, "bad.toml", sc, err), ScenarioStatus::kOutOfRange);
  EXPECT_EQ(err.key, "vessel.rudder_offset_deg");
}

// The compass keys of [environment]: defaults (a true compass, no variation anywhere),
// values, and refusals with the key.
TEST(Scenario, CompassReferenceAndVariation) {
  Scenario sc;
  ScenarioError err;
  ASSERT_EQ(load_scenario_from_string(kGood, "mem.toml", sc, err), ScenarioStatus::kOk);
  EXPECT_FALSE(sc.environment.heading_magnetic);
  EXPECT_EQ(sc.environment.magnetic_variation_rad, 0.0);
  EXPECT_FALSE(sc.environment.variation_in_heading);
  EXPECT_FALSE(sc.environment.variation_from_gnss);
  const std::string good = std::string(kGood) +
                           "[environment]\nheading_reference = \"magnetic\"\n"
                           "magnetic_variation_deg = -15.5\nvariation_in_heading = true\n"
                           "variation_from_gnss = true\n";
  ASSERT_EQ(load_scenario_from_string(good, "mem.toml", sc, err), ScenarioStatus::kOk)
      << err.message;
  EXPECT_TRUE(sc.environment.heading_magnetic);
  EXPECT_NEAR(sc.environment.magnetic_variation_rad, control::deg_to_rad(-15.5), 1e-12);
  EXPECT_TRUE(sc.environment.variation_in_heading);
  EXPECT_TRUE(sc.environment.variation_from_gnss);
  struct Bad {
    std::string extra;
    ScenarioStatus status;
    const char* key;
    const char* message_part;
  };
  for (const Bad& b : {
           Bad{"heading_reference = \"grid\"\n", ScenarioStatus::kUnknownValue,
               "environment.heading_reference", "\"true\", \"magnetic\""},
           Bad{"heading_reference = true\n", ScenarioStatus::kWrongType,
               "environment.heading_reference", "string"},
           Bad{"magnetic_variation_deg = 180.5\n", ScenarioStatus::kOutOfRange,
               "environment.magnetic_variation_deg", "[-180, 180]"},
           Bad{"magnetic_variation_deg = nan\n", ScenarioStatus::kOutOfRange,
               "environment.magnetic_variation_deg", "out of range"},
           Bad{"heading_reference = \"magnetic\"\nvariation_in_heading = 1\n",
               ScenarioStatus::kWrongType, "environment.variation_in_heading", "true or false"},
           Bad{"variation_from_gnss = \"yes\"\n", ScenarioStatus::kWrongType,
               "environment.variation_from_gnss", "true or false"},
           Bad{"variation_in_heading = true\n", ScenarioStatus::kOutOfRange,
               "environment.variation_in_heading", "magnetic"},
           Bad{"magnetic_variation = 15.0\n", ScenarioStatus::kUnknownKey,
               "environment.magnetic_variation", "magnetic_variation"},
       }) {
    ASSERT_NE(load_scenario_from_string(std::string(kGood) + "[environment]\n" + b.extra,
                                        "bad.toml", sc, err),
              ScenarioStatus::kOk)
        << b.extra;
    EXPECT_EQ(err.status, b.status) << err.message;
    EXPECT_EQ(err.key, b.key) << err.message;
    EXPECT_NE(err.message.find(b.message_part), std::string::npos) << err.message;
    EXPECT_EQ(err.message.rfind("bad.toml:", 0), 0u) << err.message;
  }
}

}  // namespace
}  // namespace usv::sim
