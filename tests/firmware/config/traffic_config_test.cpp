// The board's AIS keys: the `ais` role in [sources] (optional, by address or NAME, never
// the autopilot's own address) and the [colreg] table (each key in its range, in file units
// converted to the code's; the keys together checked by control::validate, the error naming
// the file, line and key).
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

#include "usv/control/angles.hpp"
#include "usv/fw/board_config.hpp"
#include "usv/fw/mission_config.hpp"

namespace usv::fw {
namespace {

std::string host_sim_board() {
  std::ifstream in(USV_SOURCE_DIR "/boards/host-sim/board.toml");
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The host-sim board with its `ais = [60]` line replaced by `ais_line` (empty: removed),
// and `extra` appended.
std::string board_with(const std::string& ais_line, const std::string& extra) {
  std::string text = host_sim_board();
  const auto at = text.find("\nais = [60]");
  EXPECT_NE(at, std::string::npos);
  const auto end = text.find('\n', at + 1);
  text.replace(at + 1, end - at - 1, ais_line);
  return text + "\n" + extra;
}

ConfigStatus load(const std::string& text, BoardConfig& b, ConfigError& e) {
  return load_board_from_string(text, "board.toml", b, e);
}

TEST(TrafficConfig, AisRoleOptionalByAddressOrName) {
  BoardConfig b;
  ConfigError e;
  ASSERT_EQ(load(board_with("", ""), b, e), ConfigStatus::kOk) << e.message;
  EXPECT_EQ(b.sources.ais.count, 0);
  EXPECT_EQ(b.sources.ais.name_count, 0);
  ASSERT_EQ(load(board_with("ais = [60, \"0xC0788C00FFC01234\"]", ""), b, e), ConfigStatus::kOk)
      << e.message;
  EXPECT_TRUE(b.sources.ais.contains(60));
  EXPECT_TRUE(b.sources.ais.has_name(0xC0788C00FFC01234ull));
  bool listed = false;
  for (const auto& [key, list] : trusted_roles(b.sources)) {
    listed = listed || (std::string(key) == "ais" && list == &b.sources.ais);
  }
  EXPECT_TRUE(listed);
}

TEST(TrafficConfig, AisRoleRefusesOurOwnAddressAndBadEntries) {
  BoardConfig b;
  ConfigError e;
  ASSERT_EQ(load(host_sim_board(), b, e), ConfigStatus::kOk) << e.message;
  const std::string own = "ais = [" + std::to_string(b.preferred_address) + "]";
  EXPECT_EQ(load(board_with(own, ""), b, e), ConfigStatus::kInconsistent);
  EXPECT_NE(e.message.find("sources.ais"), std::string::npos) << e.message;
  EXPECT_NE(load(board_with("ais = [300]", ""), b, e), ConfigStatus::kOk);
  EXPECT_NE(e.message.find("sources.ais"), std::string::npos) << e.message;
}

TEST(TrafficConfig, ColregDefaultsAreTheUnitsOwn) {
  BoardConfig b;
  ConfigError e;
  ASSERT_EQ(load(host_sim_board(), b, e), ConfigStatus::kOk) << e.message;
  const control::ColregParams d{};
  EXPECT_EQ(b.colreg.min_cpa_m, d.min_cpa_m);
  EXPECT_EQ(b.colreg.min_alteration_rad, d.min_alteration_rad);
  EXPECT_EQ(b.colreg.stand_on_act_tcpa_s, d.stand_on_act_tcpa_s);
  EXPECT_EQ(control::validate(b.colreg), control::ColregParamStatus::kOk);
}

TEST(TrafficConfig, ColregKeysInFileUnits) {
  BoardConfig b;
  ConfigError e;
  ASSERT_EQ(load(board_with("ais = [60]",
                            "[colreg]\nmin_cpa_m = 35.0\nengage_tcpa_s = 200.0\n"
                            "engage_cpa_factor = 2.0\nhead_on_sector_deg = 8.0\n"
                            "overtaking_sector_deg = 115.0\nmin_alteration_deg = 40.0\n"
                            "max_alteration_deg = 80.0\nstand_on_act_tcpa_s = 45.0\n"
                            "clear_range_factor = 2.0\nclear_hold_s = 8.0\n"),
                 b, e),
            ConfigStatus::kOk)
      << e.message;
  const double k = control::kPi / 180.0;
  EXPECT_NEAR(static_cast<double>(b.colreg.min_cpa_m), 35.0, 1e-5);
  EXPECT_NEAR(static_cast<double>(b.colreg.engage_tcpa_s), 200.0, 1e-4);
  EXPECT_NEAR(static_cast<double>(b.colreg.engage_cpa_factor), 2.0, 1e-6);
  EXPECT_NEAR(static_cast<double>(b.colreg.head_on_sector_rad), 8.0 * k, 1e-6);
  EXPECT_NEAR(static_cast<double>(b.colreg.overtaking_sector_rad), 115.0 * k, 1e-6);
  EXPECT_NEAR(static_cast<double>(b.colreg.min_alteration_rad), 40.0 * k, 1e-6);
  EXPECT_NEAR(static_cast<double>(b.colreg.max_alteration_rad), 80.0 * k, 1e-6);
  EXPECT_NEAR(static_cast<double>(b.colreg.stand_on_act_tcpa_s), 45.0, 1e-5);
  EXPECT_NEAR(static_cast<double>(b.colreg.clear_range_factor), 2.0, 1e-6);
  EXPECT_NEAR(static_cast<double>(b.colreg.clear_hold_s), 8.0, 1e-6);
}

struct BadColreg {
  const char* text;
  const char* key;      // named in the message
  const char* because;  // and why
};

TEST(TrafficConfig, ColregOutOfRangeOrInconsistentNamesTheKeyAndLine) {
  const BadColreg cases[] = {
      {"min_cpa_m = 0.0", "colreg.min_cpa_m", "from 1 to 2000 m"},
      {"head_on_sector_deg = 60.0", "colreg.head_on_sector_deg", "45"},
      {"overtaking_sector_deg = 180.0", "colreg.overtaking_sector_deg", "180"},
      {"engage_cpa_factor = 0.5", "colreg.engage_cpa_factor", "10"},
      {"min_alteration_deg = 60.0\nmax_alteration_deg = 45.0", "colreg.max_alteration_deg",
       "at least colreg.min_alteration_deg"},
      {"min_cpa = 20.0", "colreg.min_cpa", "unknown"},
      {"stand_on_act_tcpa_s = \"soon\"", "colreg.stand_on_act_tcpa_s", "number"},
  };
  for (const BadColreg& c : cases) {
    BoardConfig b;
    ConfigError e;
    const std::string text = board_with("ais = [60]", std::string("[colreg]\n") + c.text + "\n");
    EXPECT_NE(load(text, b, e), ConfigStatus::kOk) << c.text;
    EXPECT_NE(e.message.find(c.key), std::string::npos) << c.text << ": " << e.message;
    EXPECT_NE(e.message.find(c.because), std::string::npos) << c.text << ": " << e.message;
    EXPECT_NE(e.message.find("board.toml:"), std::string::npos) << c.text << ": " << e.message;
  }
}

// A mission file: a route, and the [colreg] lines given.
std::string mission_with(const std::string& colreg_lines) {
  return "name = \"m\"\n[route]\nwaypoints_m = [[0.0, 0.0], [0.0, 100.0]]\n"
         "datum_lat_deg = 30.25\ndatum_lon_deg = 120.15\n" +
         colreg_lines;
}

TEST(TrafficConfig, MissionColregReplacesTheBoardsKeysOneByOne) {
  BoardConfig b;
  ConfigError e;
  ASSERT_EQ(
      load(board_with("ais = [60]", "[colreg]\nmin_cpa_m = 30.0\nclear_hold_s = 9.0\n"), b, e),
      ConfigStatus::kOk)
      << e.message;
  MissionConfig m;
  ASSERT_EQ(load_mission_from_string(mission_with(""), "mission.toml", m, e), ConfigStatus::kOk)
      << e.message;
  EXPECT_FALSE(m.colreg.min_cpa_m.has_value());
  const control::ColregParams none = with_keys(b.colreg, m.colreg);
  EXPECT_EQ(none.min_cpa_m, b.colreg.min_cpa_m);
  EXPECT_EQ(none.clear_hold_s, b.colreg.clear_hold_s);
  ASSERT_EQ(load_mission_from_string(
                mission_with("[colreg]\nmin_cpa_m = 45.0\nmax_alteration_deg = 70.0\n"),
                "mission.toml", m, e),
            ConfigStatus::kOk)
      << e.message;
  const control::ColregParams p = with_keys(b.colreg, m.colreg);
  EXPECT_NEAR(static_cast<double>(p.min_cpa_m), 45.0, 1e-5);  // the mission's
  EXPECT_NEAR(static_cast<double>(p.max_alteration_rad), 70.0 * control::kPi / 180.0, 1e-6);
  EXPECT_NEAR(static_cast<double>(p.clear_hold_s), 9.0, 1e-6);        // the board's
  EXPECT_EQ(p.engage_tcpa_s, control::ColregParams{}.engage_tcpa_s);  // the default
}

TEST(TrafficConfig, MissionColregOutOfRangeNamesTheFileKeyAndLine) {
  const BadColreg cases[] = {
      {"min_cpa_m = 0.5", "colreg.min_cpa_m", "from 1 to 2000 m"},
      {"head_on_sector_deg = 50.0", "colreg.head_on_sector_deg", "45"},
      {"overtaking_sector_deg = 90.0", "colreg.overtaking_sector_deg", "90"},
      {"clear_range_factor = 11.0", "colreg.clear_range_factor", "10"},
      {"min_alteration_deg = 60.0\nmax_alteration_deg = 45.0", "colreg.max_alteration_deg",
       "at least colreg.min_alteration_deg"},
      {"min_cpa = 20.0", "colreg.min_cpa", "unknown"},
      {"engage_tcpa_s = true", "colreg.engage_tcpa_s", "number"},
  };
  for (const BadColreg& c : cases) {
    MissionConfig m;
    ConfigError e;
    const std::string text = mission_with(std::string("[colreg]\n") + c.text + "\n");
    EXPECT_NE(load_mission_from_string(text, "mission.toml", m, e), ConfigStatus::kOk) << c.text;
    EXPECT_NE(e.message.find(c.key), std::string::npos) << c.text << ": " << e.message;
    EXPECT_NE(e.message.find(c.because), std::string::npos) << c.text << ": " << e.message;
    // [colreg] is line 6; the key (the last one for the pair) on the lines after it.
    EXPECT_GE(e.line, 7u) << c.text << ": " << e.message;
    EXPECT_NE(e.message.find("mission.toml:"), std::string::npos) << c.text << ": " << e.message;
  }
}

TEST(TrafficConfig, OwnMmsiIsAShipStationOrAbsent) {
  BoardConfig b;
  ConfigError e;
  ASSERT_EQ(load(host_sim_board(), b, e), ConfigStatus::kOk) << e.message;
  EXPECT_EQ(b.own_mmsi, 0u);
  std::string text = host_sim_board();
  const auto at = text.find("name = \"host-sim\"");
  ASSERT_NE(at, std::string::npos);
  const auto with = [&](const std::string& line) {
    std::string t = text;
    t.insert(at, line + "\n");
    return t;
  };
  ASSERT_EQ(load(with("own_mmsi = 257000001"), b, e), ConfigStatus::kOk) << e.message;
  EXPECT_EQ(b.own_mmsi, 257000001u);
  // Not a ship station (0, an AtoN's 99..., a coast station's 00..., ten digits), or not an
  // integer: refused, naming the key and the line.
  for (const char* bad : {"own_mmsi = 0", "own_mmsi = 992000001", "own_mmsi = 2570000010",
                          "own_mmsi = 2.57e8", "own_mmsi = \"257000001\""}) {
    EXPECT_NE(load(with(bad), b, e), ConfigStatus::kOk) << bad;
    EXPECT_NE(e.message.find("board.own_mmsi"), std::string::npos) << bad << ": " << e.message;
    EXPECT_NE(e.message.find("board.toml:"), std::string::npos) << bad << ": " << e.message;
  }
}

}  // namespace
}  // namespace usv::fw
