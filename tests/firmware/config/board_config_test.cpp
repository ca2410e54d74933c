// Board file validation: table-driven over every required key, every range, types,
// unknown keys, unparsable and missing files; the shipped boards load; ISO NAME packing
// against an independent bit writer.
#include "usv/fw/board_config.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <set>
#include <string>
#include <vector>

#include "toml_doc.hpp"

namespace usv::fw {
namespace {

using test::TomlDoc;

constexpr double kPi = 3.14159265358979323846;
double deg(double d) { return d * kPi / 180.0; }

// Only the required keys (docs/configuration.md, "Board file").
TomlDoc minimal_board() {
  TomlDoc d;
  d.section("[board]").kv("name", "\"test-board\"");
  d.section("[can]").kv("interface", "\"vcan0\"");
  d.section("[iso_name]").kv("unique_number", "77");
  d.section("[sources]")
      .kv("heading", "[10]")
      .kv("rate_of_turn", "[10, 11]")
      .kv("position", "[20]")
      .kv("cog_sog", "[20]")
      .kv("rudder", "[30]")
      .kv("command", "[50]");
  d.section("[vessel]").kv("K", "0.6463").kv("T", "1.0674");
  return d;
}

// Every table with every key, values different from the defaults.
TomlDoc full_board() {
  TomlDoc d = minimal_board();
  d.set("[can]", "bitrate", "500000");
  d.set("[can]", "preferred_address", "40");
  d.set("[can]", "manufacturer_code", "1851");
  d.set("[iso_name]", "manufacturer_code", "999");
  d.set("[iso_name]", "device_function", "151");
  d.set("[iso_name]", "device_class", "41");
  d.set("[iso_name]", "industry_group", "3");
  d.set("[iso_name]", "device_instance_lower", "5");
  d.set("[iso_name]", "device_instance_upper", "17");
  d.set("[iso_name]", "system_instance", "9");
  d.set("[iso_name]", "arbitrary_address_capable", "false");
  d.set("[sources]", "perception", "[60, 61, 62, 63]");
  d.set("[vessel]", "speed_mps", "1.5");
  d.section("[rudder]")
      .kv("instance", "2")
      .kv("limit_deg", "25")
      .kv("rate_dps", "20.5")
      .kv("deadband_deg", "0.5");
  d.section("[timeouts]")
      .kv("heading_s", "0.3")
      .kv("rate_of_turn_s", "0.4")
      .kv("position_s", "3")
      .kv("speed_s", "4.5")
      .kv("rudder_feedback_s", "0.75")
      .kv("obstacle_s", "2.0")
      .kv("dead_reckoning_limit_s", "0");
  d.section("[perception]").kv("safety_factor", "7.5").kv("eta", "250");
  d.section("[sensor_noise]")
      .kv("heading_deg", "2.5")
      .kv("rate_degps", "0.8")
      .kv("position_m", "1.5");
  d.section("[compass]").kv("magnetic_variation_deg", "-15.25");
  d.section("[alarms]")
      .kv("off_track_m", "12.5")
      .kv("off_heading_deg", "45")
      .kv("rudder_jam_error_deg", "7")
      .kv("rudder_jam_time_s", "3")
      .kv("heading_disagreement_deg", "25");
  d.section("[actions]").kv("heading_loss", "\"hold\"").kv("arrival", "\"standby\"");
  d.section("[loop]")
      .kv("tick_s", "0.08")
      .kv("realtime_priority", "0")
      .kv("watchdog", "false")
      .kv("csv_path", "\"/tmp/ticks.csv\"");
  return d;
}

ConfigStatus load(TomlDoc& d, BoardConfig& b, ConfigError& e) {
  return load_board_from_string(d.render(), "board.toml", b, e);
}

TEST(BoardConfig, MinimalFileGetsTheDocumentedDefaults) {
  TomlDoc d = minimal_board();
  BoardConfig b;
  ConfigError e;
  ASSERT_EQ(load(d, b, e), ConfigStatus::kOk) << e.message;
  EXPECT_EQ(b.name.view(), "test-board");
  EXPECT_EQ(b.can_interface.view(), "vcan0");
  EXPECT_EQ(b.can_bitrate, 250000u);
  EXPECT_EQ(b.preferred_address, 35);
  EXPECT_EQ(b.proprietary_manufacturer_code, 2046);
  EXPECT_EQ(b.iso_name.unique_number, 77u);
  EXPECT_EQ(b.iso_name.manufacturer_code, 2046);
  EXPECT_EQ(b.iso_name.device_function, 150);
  EXPECT_EQ(b.iso_name.device_class, 40);
  EXPECT_EQ(b.iso_name.industry_group, 4);
  EXPECT_EQ(b.iso_name.device_instance_lower, 0);
  EXPECT_EQ(b.iso_name.device_instance_upper, 0);
  EXPECT_EQ(b.iso_name.system_instance, 0);
  EXPECT_TRUE(b.iso_name.arbitrary_address_capable);
  EXPECT_EQ(b.sources.rate_of_turn.count, 2);
  EXPECT_TRUE(b.sources.rate_of_turn.contains(11));
  EXPECT_FALSE(b.sources.rate_of_turn.contains(12));
  EXPECT_EQ(b.sources.perception.count, 0);  // optional: nobody trusted
  EXPECT_DOUBLE_EQ(b.vessel_K_per_s, 0.6463);
  EXPECT_DOUBLE_EQ(b.vessel_T_s, 1.0674);
  EXPECT_DOUBLE_EQ(b.nominal_speed_mps, 2.0);
  EXPECT_EQ(b.rudder_instance, 0);
  EXPECT_NEAR(b.rudder_limit_rad, deg(30), 1e-15);
  EXPECT_NEAR(b.rudder_rate_limit_radps, deg(40), 1e-15);
  EXPECT_EQ(b.rudder_deadband_rad, 0.0);
  EXPECT_EQ(b.heading_timeout_us, 500000u);
  EXPECT_EQ(b.rate_timeout_us, 500000u);
  EXPECT_EQ(b.position_timeout_us, 2000000u);
  EXPECT_EQ(b.speed_timeout_us, 2000000u);
  EXPECT_EQ(b.rudder_feedback_timeout_us, 1000000u);
  EXPECT_EQ(b.obstacle_timeout_us, 1000000u);
  EXPECT_EQ(b.dead_reckoning_limit_us, 10000000u);
  // Detected obstacles: the values the firmware used before these keys existed.
  EXPECT_EQ(b.perception_safety_factor, 5.0);
  EXPECT_EQ(b.perception_eta, 10.0);
  EXPECT_EQ(b.heading_noise_deg, 1.0);
  EXPECT_EQ(b.rate_noise_degps, 0.5);
  EXPECT_EQ(b.position_noise_m, 0.2);
  EXPECT_FALSE(b.has_magnetic_variation());  // unset: the World Magnetic Model is used
  EXPECT_DOUBLE_EQ(b.off_track_alarm_m, 10.0);
  EXPECT_NEAR(b.off_heading_alarm_rad, deg(30), 1e-15);
  EXPECT_NEAR(b.heading_disagreement_rad, deg(10), 1e-15);
  EXPECT_NEAR(b.rudder_jam_error_rad, deg(5), 1e-15);
  EXPECT_EQ(b.rudder_jam_time_us, 2000000u);
  EXPECT_EQ(b.heading_loss_action, HeadingLossAction::kCentre);
  EXPECT_EQ(b.arrival_action, ArrivalAction::kHoldHeading);
  EXPECT_EQ(b.tick_period_us, 80000u);
  EXPECT_EQ(b.realtime_priority, 50);
  EXPECT_TRUE(b.watchdog);
  EXPECT_TRUE(b.csv_path.empty());
}

TEST(BoardConfig, FullFileValuesAreConvertedToCodeUnits) {
  TomlDoc d = full_board();
  BoardConfig b;
  ConfigError e;
  ASSERT_EQ(load(d, b, e), ConfigStatus::kOk) << e.message;
  EXPECT_EQ(b.can_bitrate, 500000u);
  EXPECT_EQ(b.preferred_address, 40);
  EXPECT_EQ(b.proprietary_manufacturer_code, 1851);
  EXPECT_EQ(b.iso_name.manufacturer_code, 999);
  EXPECT_EQ(b.iso_name.device_function, 151);
  EXPECT_EQ(b.iso_name.device_class, 41);
  EXPECT_EQ(b.iso_name.industry_group, 3);
  EXPECT_EQ(b.iso_name.device_instance_lower, 5);
  EXPECT_EQ(b.iso_name.device_instance_upper, 17);
  EXPECT_EQ(b.iso_name.system_instance, 9);
  EXPECT_FALSE(b.iso_name.arbitrary_address_capable);
  EXPECT_EQ(b.sources.perception.count, 4);
  EXPECT_TRUE(b.sources.perception.contains(63));
  EXPECT_DOUBLE_EQ(b.nominal_speed_mps, 1.5);
  EXPECT_EQ(b.rudder_instance, 2);
  EXPECT_NEAR(b.rudder_limit_rad, 25.0 * kPi / 180.0, 1e-15);
  EXPECT_NEAR(b.rudder_rate_limit_radps, 20.5 * kPi / 180.0, 1e-15);
  EXPECT_NEAR(b.rudder_deadband_rad, 0.5 * kPi / 180.0, 1e-15);
  EXPECT_EQ(b.heading_timeout_us, 300000u);
  EXPECT_EQ(b.rate_timeout_us, 400000u);
  EXPECT_EQ(b.position_timeout_us, 3000000u);
  EXPECT_EQ(b.speed_timeout_us, 4500000u);
  EXPECT_EQ(b.rudder_feedback_timeout_us, 750000u);
  EXPECT_EQ(b.obstacle_timeout_us, 2000000u);
  EXPECT_EQ(b.dead_reckoning_limit_us, 0u);
  EXPECT_DOUBLE_EQ(b.perception_safety_factor, 7.5);
  EXPECT_DOUBLE_EQ(b.perception_eta, 250.0);
  EXPECT_DOUBLE_EQ(b.heading_noise_deg, 2.5);
  EXPECT_DOUBLE_EQ(b.rate_noise_degps, 0.8);
  EXPECT_DOUBLE_EQ(b.position_noise_m, 1.5);
  EXPECT_TRUE(b.has_magnetic_variation());
  EXPECT_DOUBLE_EQ(b.magnetic_variation_deg, -15.25);
  EXPECT_DOUBLE_EQ(b.off_track_alarm_m, 12.5);
  EXPECT_NEAR(b.off_heading_alarm_rad, deg(45), 1e-15);
  EXPECT_NEAR(b.heading_disagreement_rad, deg(25), 1e-15);
  EXPECT_NEAR(b.rudder_jam_error_rad, deg(7), 1e-15);
  EXPECT_EQ(b.rudder_jam_time_us, 3000000u);
  EXPECT_EQ(b.heading_loss_action, HeadingLossAction::kHold);
  EXPECT_EQ(b.arrival_action, ArrivalAction::kStandby);
  EXPECT_EQ(b.realtime_priority, 0);
  EXPECT_FALSE(b.watchdog);
  EXPECT_EQ(b.csv_path.view(), "/tmp/ticks.csv");
}

// --- every required key missing -------------------------------------------------------
struct RequiredKey {
  const char* header;
  const char* key;
  const char* dotted;
};

class BoardRequired : public ::testing::TestWithParam<RequiredKey> {};

TEST_P(BoardRequired, MissingKeyIsNamed) {
  const RequiredKey& c = GetParam();
  TomlDoc d = minimal_board();
  ASSERT_TRUE(d.erase(c.header, c.key));
  BoardConfig b;
  ConfigError e;
  EXPECT_EQ(load(d, b, e), ConfigStatus::kMissingKey) << e.message;
  EXPECT_EQ(e.key, c.dotted);
  EXPECT_EQ(e.file, "board.toml");
  EXPECT_NE(e.message.find(std::string(c.dotted) + ": missing required key"), std::string::npos)
      << e.message;
  EXPECT_EQ(e.message.rfind("board.toml", 0), 0u) << e.message;
}

INSTANTIATE_TEST_SUITE_P(
    EveryRequiredKey, BoardRequired,
    ::testing::Values(RequiredKey{"[board]", "name", "board.name"},
                      RequiredKey{"[can]", "interface", "can.interface"},
                      RequiredKey{"[iso_name]", "unique_number", "iso_name.unique_number"},
                      RequiredKey{"[sources]", "heading", "sources.heading"},
                      RequiredKey{"[sources]", "rate_of_turn", "sources.rate_of_turn"},
                      RequiredKey{"[sources]", "position", "sources.position"},
                      RequiredKey{"[sources]", "cog_sog", "sources.cog_sog"},
                      RequiredKey{"[sources]", "rudder", "sources.rudder"},
                      RequiredKey{"[sources]", "command", "sources.command"},
                      RequiredKey{"[vessel]", "K", "vessel.K"},
                      RequiredKey{"[vessel]", "T", "vessel.T"}));

TEST(BoardConfig, EveryRequiredTableMissingIsNamed) {
  for (const char* table : {"board", "can", "iso_name", "sources", "vessel"}) {
    TomlDoc d = minimal_board();
    ASSERT_TRUE(d.erase_section(std::string("[") + table + "]"));
    BoardConfig b;
    ConfigError e;
    EXPECT_EQ(load(d, b, e), ConfigStatus::kMissingKey) << table;
    EXPECT_EQ(e.key, table);
    EXPECT_NE(e.message.find(std::string("missing required table [") + table + "]"),
              std::string::npos)
        << e.message;
  }
}

// --- bad values -----------------------------------------------------------------------
struct BadValue {
  const char* header;
  const char* key;
  const char* value;  // raw TOML
  ConfigStatus status;
  const char* error_key;  // dotted key the error must name
  const char* accepted;   // text that must appear in the message (range, type, words)
};

void PrintTo(const BadValue& c, std::ostream* os) {
  *os << c.header << " " << c.key << " = " << c.value;
}

class BoardBadValue : public ::testing::TestWithParam<BadValue> {};

TEST_P(BoardBadValue, IsRejectedWithKeyRangeAndLine) {
  const BadValue& c = GetParam();
  TomlDoc d = full_board();
  ASSERT_TRUE(d.set(c.header, c.key, c.value));
  BoardConfig b;
  ConfigError e;
  EXPECT_EQ(load(d, b, e), c.status) << e.message;
  EXPECT_EQ(e.key, c.error_key) << e.message;
  EXPECT_NE(e.message.find(c.accepted), std::string::npos) << e.message;
  // The line is the key's own line in the file (computed by the test's renderer).
  const std::string base = std::string(c.header).substr(1, std::string(c.header).size() - 2);
  const int line = d.line_of(base + "." + c.key);
  ASSERT_GT(line, 0);
  EXPECT_EQ(e.line, static_cast<std::uint32_t>(line)) << e.message;
  EXPECT_EQ(e.message.rfind("board.toml:" + std::to_string(line) + ": " + c.error_key + ": ", 0),
            0u)
      << e.message;
}

using S = ConfigStatus;
const BadValue kBoardBad[] = {
    // [board], [can]
    {"[board]", "name", "\"\"", S::kOutOfRange, "board.name", "a string of 1 to 31 bytes"},
    {"[board]", "name", "\"0123456789012345678901234567890123\"", S::kTooLong, "board.name",
     "a string of 1 to 31 bytes"},
    {"[board]", "name", "5", S::kWrongType, "board.name", "got an integer"},
    {"[can]", "interface", "\"can0123456789abc\"", S::kTooLong, "can.interface", "1 to 15 bytes"},
    {"[can]", "interface", "\"can/0\"", S::kOutOfRange, "can.interface", "without '/'"},
    {"[can]", "interface", "[\"can0\"]", S::kWrongType, "can.interface", "got an array"},
    {"[can]", "bitrate", "300000", S::kOutOfRange, "can.bitrate",
     "125000, 250000, 500000 or 1000000"},
    {"[can]", "bitrate", "250000.0", S::kWrongType, "can.bitrate", "expected an integer"},
    {"[can]", "preferred_address", "252", S::kOutOfRange, "can.preferred_address",
     "an integer from 0 to 251"},
    {"[can]", "preferred_address", "-1", S::kOutOfRange, "can.preferred_address",
     "an integer from 0 to 251"},
    {"[can]", "preferred_address", "35.0", S::kWrongType, "can.preferred_address", "got a float"},
    {"[can]", "manufacturer_code", "2048", S::kOutOfRange, "can.manufacturer_code",
     "an integer from 0 to 2047"},
    // [iso_name]
    {"[iso_name]", "unique_number", "2097152", S::kOutOfRange, "iso_name.unique_number",
     "from 0 to 2097151"},
    {"[iso_name]", "unique_number", "\"77\"", S::kWrongType, "iso_name.unique_number",
     "got a string"},
    {"[iso_name]", "manufacturer_code", "-3", S::kOutOfRange, "iso_name.manufacturer_code",
     "from 0 to 2047"},
    {"[iso_name]", "device_function", "256", S::kOutOfRange, "iso_name.device_function",
     "from 0 to 255"},
    {"[iso_name]", "device_class", "128", S::kOutOfRange, "iso_name.device_class", "from 0 to 127"},
    {"[iso_name]", "industry_group", "8", S::kOutOfRange, "iso_name.industry_group", "from 0 to 7"},
    {"[iso_name]", "device_instance_lower", "8", S::kOutOfRange, "iso_name.device_instance_lower",
     "from 0 to 7"},
    {"[iso_name]", "device_instance_upper", "32", S::kOutOfRange, "iso_name.device_instance_upper",
     "from 0 to 31"},
    {"[iso_name]", "system_instance", "16", S::kOutOfRange, "iso_name.system_instance",
     "from 0 to 15"},
    {"[iso_name]", "arbitrary_address_capable", "1", S::kWrongType,
     "iso_name.arbitrary_address_capable", "expected true or false"},
    // [sources]
    {"[sources]", "heading", "[]", S::kOutOfRange, "sources.heading", "empty list"},
    {"[sources]", "heading", "[1, 2, 3, 4, 5]", S::kTooMany, "sources.heading",
     "an array of 1 to 4 distinct entries"},
    {"[sources]", "heading", "[1, \"0xA09628000F203E8C\", 3, 4, 5, 6]", S::kTooMany,
     "sources.heading", "6 entries"},
    {"[sources]", "heading", "10", S::kWrongType, "sources.heading", "expected an array of 1 to 4"},
    {"[sources]", "rudder", "[30, 30]", S::kDuplicate, "sources.rudder[1]",
     "duplicate source address 30"},
    {"[sources]", "position", "[20, 252]", S::kOutOfRange, "sources.position[1]",
     "a source address from 0 to 251"},
    {"[sources]", "cog_sog", "[\"gps\"]", S::kOutOfRange, "sources.cog_sog[0]",
     "not an ISO NAME: \"gps\""},
    {"[sources]", "cog_sog", "[true]", S::kWrongType, "sources.cog_sog[0]",
     "expected a source address (an integer from 0 to 251) or an ISO NAME"},
    // 15 digits (one lost in copying) and 17 digits are not NAMEs.
    {"[sources]", "heading", "[\"0xA09628000F203E8\"]", S::kOutOfRange, "sources.heading[0]",
     "16 hex digits"},
    {"[sources]", "heading", "[\"A09628000F203E8C0\"]", S::kOutOfRange, "sources.heading[0]",
     "16 hex digits"},
    {"[sources]", "heading", "[\"0xA09628000F203E8G\"]", S::kOutOfRange, "sources.heading[0]",
     "not an ISO NAME"},
    // Bit 48 is the NAME's spare bit, 0 in every claim.
    {"[sources]", "heading", "[\"0xA09728000F203E8C\"]", S::kOutOfRange, "sources.heading[0]",
     "reserved bit 48"},
    {"[sources]", "heading", "[\"0xA09628000F203E8C\", 10, \"a09628000f203e8c\"]", S::kDuplicate,
     "sources.heading[2]", "duplicate NAME a09628000f203e8c"},
    {"[sources]", "command", "[40]", S::kInconsistent, "sources.command", "own address 40"},
    {"[sources]", "perception", "[1, 1]", S::kDuplicate, "sources.perception[1]", "duplicate"},
    // [vessel]
    {"[vessel]", "K", "0", S::kOutOfRange, "vessel.K", "greater than 0 and at most 10 1/s"},
    {"[vessel]", "K", "10.5", S::kOutOfRange, "vessel.K", "greater than 0 and at most 10 1/s"},
    {"[vessel]", "K", "nan", S::kNotFinite, "vessel.K", "not a finite number"},
    {"[vessel]", "K", "inf", S::kNotFinite, "vessel.K", "not a finite number"},
    {"[vessel]", "K", "\"0.6\"", S::kWrongType, "vessel.K", "expected a number"},
    {"[vessel]", "T", "-1.0", S::kOutOfRange, "vessel.T", "greater than 0 and at most 100 s"},
    {"[vessel]", "T", "-inf", S::kNotFinite, "vessel.T", "not a finite number"},
    {"[vessel]", "speed_mps", "0.25", S::kOutOfRange, "vessel.speed_mps", "from 0.3 to 5 m/s"},
    {"[vessel]", "speed_mps", "5.5", S::kOutOfRange, "vessel.speed_mps", "from 0.3 to 5 m/s"},
    {"[vessel]", "speed_mps", "true", S::kWrongType, "vessel.speed_mps", "got a boolean"},
    // [rudder]
    {"[rudder]", "instance", "253", S::kOutOfRange, "rudder.instance", "from 0 to 252"},
    {"[rudder]", "limit_deg", "0.5", S::kOutOfRange, "rudder.limit_deg", "from 1 to 45 deg"},
    {"[rudder]", "limit_deg", "46", S::kOutOfRange, "rudder.limit_deg", "from 1 to 45 deg"},
    {"[rudder]", "rate_dps", "0", S::kOutOfRange, "rudder.rate_dps", "from 1 to 500 deg/s"},
    {"[rudder]", "deadband_deg", "5.5", S::kOutOfRange, "rudder.deadband_deg", "from 0 to 5 deg"},
    {"[rudder]", "deadband_deg", "-0.1", S::kOutOfRange, "rudder.deadband_deg", "from 0 to 5 deg"},
    // [timeouts]
    {"[timeouts]", "heading_s", "0.05", S::kOutOfRange, "timeouts.heading_s", "from 0.08 to 10 s"},
    {"[timeouts]", "rate_of_turn_s", "11", S::kOutOfRange, "timeouts.rate_of_turn_s",
     "from 0.08 to 10 s"},
    {"[timeouts]", "position_s", "61", S::kOutOfRange, "timeouts.position_s", "from 0.08 to 60 s"},
    {"[timeouts]", "speed_s", "0", S::kOutOfRange, "timeouts.speed_s", "from 0.08 to 60 s"},
    {"[timeouts]", "rudder_feedback_s", "10.01", S::kOutOfRange, "timeouts.rudder_feedback_s",
     "from 0.08 to 10 s"},
    {"[timeouts]", "obstacle_s", "nan", S::kNotFinite, "timeouts.obstacle_s", "from 0.08 to 60 s"},
    {"[timeouts]", "dead_reckoning_limit_s", "-1", S::kOutOfRange,
     "timeouts.dead_reckoning_limit_s", "from 0 to 120 s"},
    {"[timeouts]", "dead_reckoning_limit_s", "121", S::kOutOfRange,
     "timeouts.dead_reckoning_limit_s", "from 0 to 120 s"},
    // [perception]
    {"[perception]", "safety_factor", "0.99", S::kOutOfRange, "perception.safety_factor",
     "from 1 to 50"},
    {"[perception]", "safety_factor", "50.5", S::kOutOfRange, "perception.safety_factor",
     "from 1 to 50"},
    {"[perception]", "safety_factor", "inf", S::kNotFinite, "perception.safety_factor",
     "from 1 to 50"},
    {"[perception]", "safety_factor", "\"5\"", S::kWrongType, "perception.safety_factor",
     "got a string"},
    {"[perception]", "eta", "-0.5", S::kOutOfRange, "perception.eta", "from 0 to 1000000"},
    {"[perception]", "eta", "2e6", S::kOutOfRange, "perception.eta", "from 0 to 1000000"},
    {"[perception]", "eta", "true", S::kWrongType, "perception.eta", "got a boolean"},
    {"[perception]", "lambda0", "5", S::kUnknownKey, "perception.lambda0",
     "accepted here: safety_factor, eta"},
    // [compass]
    {"[compass]", "magnetic_variation_deg", "180.5", S::kOutOfRange,
     "compass.magnetic_variation_deg", "from -180 to 180 deg"},
    {"[compass]", "magnetic_variation_deg", "-181", S::kOutOfRange,
     "compass.magnetic_variation_deg", "from -180 to 180 deg"},
    {"[compass]", "magnetic_variation_deg", "nan", S::kNotFinite, "compass.magnetic_variation_deg",
     "from -180 to 180 deg"},
    {"[compass]", "magnetic_variation_deg", "\"2.4E\"", S::kWrongType,
     "compass.magnetic_variation_deg", "got a string"},
    {"[compass]", "variation_deg", "2", S::kUnknownKey, "compass.variation_deg",
     "accepted here: magnetic_variation_deg"},
    // [sensor_noise]
    {"[sensor_noise]", "heading_deg", "0", S::kOutOfRange, "sensor_noise.heading_deg",
     "from 0.05 to 20 deg"},
    {"[sensor_noise]", "heading_deg", "nan", S::kNotFinite, "sensor_noise.heading_deg",
     "from 0.05 to 20 deg"},
    {"[sensor_noise]", "rate_degps", "25", S::kOutOfRange, "sensor_noise.rate_degps",
     "from 0.02 to 20 deg/s"},
    {"[sensor_noise]", "position_m", "\"0.2\"", S::kWrongType, "sensor_noise.position_m",
     "got a string"},
    {"[sensor_noise]", "gnss_m", "0.2", S::kUnknownKey, "sensor_noise.gnss_m",
     "accepted here: heading_deg, rate_degps, position_m"},
    // [alarms]
    {"[alarms]", "off_track_m", "0.1", S::kOutOfRange, "alarms.off_track_m", "from 0.5 to 1000 m"},
    {"[alarms]", "off_heading_deg", "181", S::kOutOfRange, "alarms.off_heading_deg",
     "from 1 to 180 deg"},
    {"[alarms]", "rudder_jam_error_deg", "0.1", S::kOutOfRange, "alarms.rudder_jam_error_deg",
     "from 0.5 to 90 deg"},
    {"[alarms]", "rudder_jam_time_s", "0.01", S::kOutOfRange, "alarms.rudder_jam_time_s",
     "from 0.08 to 60 s"},
    {"[alarms]", "heading_disagreement_deg", "0.5", S::kOutOfRange,
     "alarms.heading_disagreement_deg", "from 1 to 180 deg"},
    // [actions]
    {"[actions]", "heading_loss", "\"left\"", S::kUnknownValue, "actions.heading_loss",
     "unknown value \"left\" (accepted: \"centre\", \"hold\")"},
    {"[actions]", "heading_loss", "\"center\"", S::kUnknownValue, "actions.heading_loss",
     "\"centre\", \"hold\""},
    {"[actions]", "arrival", "\"stop\"", S::kUnknownValue, "actions.arrival",
     "\"hold_heading\", \"standby\""},
    {"[actions]", "arrival", "0", S::kWrongType, "actions.arrival", "expected one of"},
    // [loop]
    {"[loop]", "tick_s", "0.1", S::kOutOfRange, "loop.tick_s", "only 0.08 s"},
    {"[loop]", "tick_s", "0.04", S::kOutOfRange, "loop.tick_s", "only 0.08 s"},
    {"[loop]", "realtime_priority", "100", S::kOutOfRange, "loop.realtime_priority",
     "from 0 to 99"},
    {"[loop]", "realtime_priority", "-1", S::kOutOfRange, "loop.realtime_priority", "from 0 to 99"},
    {"[loop]", "watchdog", "\"yes\"", S::kWrongType, "loop.watchdog", "expected true or false"},
    {"[loop]", "csv_path", "7", S::kWrongType, "loop.csv_path", "expected a string"},
    // unknown keys inside known tables
    {"[vessel]", "mass_kg", "15", S::kUnknownKey, "vessel.mass_kg", "accepted here: K, T"},
    {"[rudder]", "limit_rad", "0.5", S::kUnknownKey, "rudder.limit_rad", "limit_deg"},
    {"[sources]", "compass", "[1]", S::kUnknownKey, "sources.compass", "heading, rate_of_turn"},
    {"[loop]", "tick", "0.08", S::kUnknownKey, "loop.tick", "tick_s"},
};

INSTANTIATE_TEST_SUITE_P(EveryRangeAndType, BoardBadValue, ::testing::ValuesIn(kBoardBad));

TEST(BoardConfig, EveryBadValueHasItsOwnMessage) {
  std::set<std::string> seen;
  for (const BadValue& c : kBoardBad) {
    TomlDoc d = full_board();
    ASSERT_TRUE(d.set(c.header, c.key, c.value));
    BoardConfig b;
    ConfigError e;
    ASSERT_NE(load(d, b, e), ConfigStatus::kOk);
    EXPECT_TRUE(seen.insert(e.message).second) << "repeated message: " << e.message;
  }
}

// Entries of [sources] are addresses or NAMEs, mixed; a NAME is read as the 64-bit value
// the autopilot logs (checked against a value assembled digit by digit here).
TEST(BoardConfig, SourcesTakeAddressesAndIsoNames) {
  TomlDoc d = full_board();
  d.set("[sources]", "heading", "[\"0xA09628000F203E8C\", 10, \"00000000000000ff\"]");
  d.set("[sources]", "rudder", "[\"0X0122456789abcdef\"]");
  BoardConfig b;
  ConfigError e;
  ASSERT_EQ(load(d, b, e), ConfigStatus::kOk) << e.message;
  const SourceList& h = b.sources.heading;
  ASSERT_EQ(h.count, 1u);
  EXPECT_EQ(h.address[0], 10u);
  ASSERT_EQ(h.name_count, 2u);
  const std::uint64_t a09 = (0xA0962800ull << 32) | 0x0F203E8Cull;
  EXPECT_EQ(h.name[0], a09);
  EXPECT_EQ(h.name[1], 0xFFull);
  EXPECT_TRUE(h.has_name(a09));
  EXPECT_FALSE(h.has_name(a09 ^ 1u));
  EXPECT_TRUE(h.contains(10));
  EXPECT_FALSE(h.contains(0xFF));  // a NAME is not an address
  // Ranks are the places in the file's list (failover order).
  EXPECT_EQ(h.name_rank[0], 0u);
  EXPECT_EQ(h.address_rank[0], 1u);
  EXPECT_EQ(h.name_rank[1], 2u);
  EXPECT_EQ(b.sources.rudder.count, 0u);
  ASSERT_EQ(b.sources.rudder.name_count, 1u);
  EXPECT_EQ(b.sources.rudder.name[0], (0x01224567ull << 32) | 0x89ABCDEFull);
}

// The optional variation role (127258): addresses or NAMEs like every role, its own timeout.
TEST(BoardConfig, VariationRoleAndTimeout) {
  {
    TomlDoc d = full_board();
    BoardConfig b;
    ConfigError e;
    ASSERT_EQ(load(d, b, e), ConfigStatus::kOk) << e.message;
    EXPECT_EQ(b.sources.variation.count + b.sources.variation.name_count, 0u);  // optional
    EXPECT_EQ(b.variation_timeout_us, 5000000u);
  }
  TomlDoc d = full_board();
  d.set("[sources]", "variation", "[21, \"0xA09628000F203E8C\"]");
  d.set("[timeouts]", "variation_s", "12.5");
  BoardConfig b;
  ConfigError e;
  ASSERT_EQ(load(d, b, e), ConfigStatus::kOk) << e.message;
  ASSERT_EQ(b.sources.variation.count, 1u);
  EXPECT_EQ(b.sources.variation.address[0], 21u);
  EXPECT_EQ(b.sources.variation.address_rank[0], 0u);
  ASSERT_EQ(b.sources.variation.name_count, 1u);
  EXPECT_EQ(b.sources.variation.name_rank[0], 1u);
  EXPECT_EQ(b.variation_timeout_us, 12500000u);
  // Out of range: refused with the key.
  d.set("[timeouts]", "variation_s", "0.01");
  EXPECT_NE(load(d, b, e), ConfigStatus::kOk);
  EXPECT_NE(e.message.find("timeouts.variation_s"), std::string::npos) << e.message;
}

TEST(BoardConfig, SourcesMustNotListTheAutopilotsOwnName) {
  TomlDoc d = full_board();
  BoardConfig b;
  ConfigError e;
  ASSERT_EQ(load(d, b, e), ConfigStatus::kOk) << e.message;
  char own[24];
  std::snprintf(own, sizeof own, "\"%016llx\"",
                static_cast<unsigned long long>(pack_iso_name(b.iso_name)));
  d.set("[sources]", "command", std::string("[") + own + "]");
  EXPECT_EQ(load(d, b, e), ConfigStatus::kInconsistent);
  EXPECT_EQ(e.key, "sources.command");
  EXPECT_NE(e.message.find("own NAME"), std::string::npos) << e.message;
}

TEST(BoardConfig, DeadbandMustBeBelowTheLimit) {
  TomlDoc d = full_board();
  d.set("[rudder]", "limit_deg", "4");
  d.set("[rudder]", "deadband_deg", "4");
  BoardConfig b;
  ConfigError e;
  EXPECT_EQ(load(d, b, e), ConfigStatus::kInconsistent);
  EXPECT_EQ(e.key, "rudder.deadband_deg");
  EXPECT_NE(e.message.find("smaller than rudder.limit_deg"), std::string::npos) << e.message;
}

TEST(BoardConfig, UnknownTopLevelKeysAndTablesAreErrors) {
  {
    TomlDoc d = minimal_board();
    d.section("[extra]").kv("x", "1");
    BoardConfig b;
    ConfigError e;
    EXPECT_EQ(load(d, b, e), ConfigStatus::kUnknownKey);
    EXPECT_EQ(e.key, "extra");
    EXPECT_NE(e.message.find("accepted at top level: board, can"), std::string::npos) << e.message;
  }
  {
    const std::string text = "colour = \"red\"\n" + minimal_board().render();
    BoardConfig b;
    ConfigError e;
    EXPECT_EQ(load_board_from_string(text, "board.toml", b, e), ConfigStatus::kUnknownKey);
    EXPECT_EQ(e.key, "colour");
    EXPECT_EQ(e.line, 1u);
  }
  {
    TomlDoc d = minimal_board();
    d.section("[vessel.extra]").kv("x", "1");  // a sub-table of a known table
    BoardConfig b;
    ConfigError e;
    EXPECT_EQ(load(d, b, e), ConfigStatus::kUnknownKey);
    EXPECT_EQ(e.key, "vessel.extra");
  }
}

TEST(BoardConfig, KnownTableOfTheWrongType) {
  const std::string text = "can = 5\n" + [] {
    TomlDoc d = minimal_board();
    d.erase_section("[can]");
    return d.render();
  }();
  BoardConfig b;
  ConfigError e;
  EXPECT_EQ(load_board_from_string(text, "board.toml", b, e), ConfigStatus::kWrongType);
  EXPECT_EQ(e.key, "can");
  EXPECT_NE(e.message.find("expected a table, got an integer"), std::string::npos) << e.message;
}

TEST(BoardConfig, TextThatDoesNotParse) {
  for (const char* text : {"[board]\nname = \n", "[board\n", "[board]\nname = \"a\"\n[board]\n",
                           "x = 1\nx = 2\n", "\"unterminated\n",
                           // toml++ 3.3 asserted on these in Debug builds (upstream PR #301)
                           "[\nboard]\n", "[[[1]]]\n", "[[=\n", "[[[]]\n", "a = 1\n[ \n b]\n"}) {
    BoardConfig b;
    ConfigError e;
    EXPECT_EQ(load_board_from_string(text, "bad.toml", b, e), ConfigStatus::kParseError) << text;
    EXPECT_EQ(e.message.rfind("bad.toml:", 0), 0u) << e.message;
    EXPECT_GT(e.line, 0u) << e.message;
    EXPECT_NE(e.message.find("not valid TOML"), std::string::npos) << e.message;
  }
}

TEST(BoardConfig, FileThatDoesNotExist) {
  BoardConfig b;
  ConfigError e;
  EXPECT_EQ(load_board("/nonexistent/dir/board.toml", b, e), ConfigStatus::kFileNotFound);
  EXPECT_EQ(e.file, "/nonexistent/dir/board.toml");
  EXPECT_EQ(e.message.rfind("/nonexistent/dir/board.toml: cannot open", 0), 0u) << e.message;
}

TEST(BoardConfig, ShippedBoardFilesLoad) {
  for (const char* board : {"sl20y", "host-sim"}) {
    const std::string path = std::string(USV_SOURCE_DIR) + "/boards/" + board + "/board.toml";
    BoardConfig b;
    ConfigError e;
    ASSERT_EQ(load_board(path, b, e), ConfigStatus::kOk) << e.message;
    EXPECT_EQ(b.name.view(), board);
    // The SL-20Y figures of the paper's Table 1 and section 4.
    EXPECT_DOUBLE_EQ(b.vessel_K_per_s, 0.6463);
    EXPECT_DOUBLE_EQ(b.vessel_T_s, 1.0674);
    EXPECT_NEAR(b.rudder_limit_rad, deg(30), 1e-12);
    EXPECT_EQ(b.can_bitrate, 250000u);
    EXPECT_EQ(b.tick_period_us, 80000u);
  }
  BoardConfig b;
  ConfigError e;
  ASSERT_EQ(load_board(std::string(USV_SOURCE_DIR) + "/boards/sl20y/board.toml", b, e),
            ConfigStatus::kOk);
  EXPECT_EQ(b.can_interface.view(), "can0");
  ASSERT_EQ(load_board(std::string(USV_SOURCE_DIR) + "/boards/host-sim/board.toml", b, e),
            ConfigStatus::kOk);
  EXPECT_EQ(b.can_interface.view(), "vcan0");
}

// Independent bit writer: field (offset, length) of PGN 60928 from nmea2000-frames.md,
// least significant bit first, bytes little-endian.
void put_bits(std::uint8_t (&bytes)[8], int offset, int length, std::uint64_t value) {
  for (int i = 0; i < length; ++i) {
    const int bit = offset + i;
    if ((value >> i) & 1u)
      bytes[bit / 8] = static_cast<std::uint8_t>(bytes[bit / 8] | (1u << (bit % 8)));
  }
}

TEST(BoardConfig, IsoNamePackingMatchesTheFieldTable) {
  const IsoName names[] = {
      IsoName{},
      IsoName{0x1FFFFF, 2047, 7, 31, 255, 127, 15, 7, true},
      IsoName{123456, 2046, 3, 9, 150, 40, 2, 4, false},
      IsoName{1, 0, 0, 0, 0, 0, 0, 0, false},
  };
  for (const IsoName& n : names) {
    std::uint8_t bytes[8] = {};
    put_bits(bytes, 0, 21, n.unique_number);
    put_bits(bytes, 21, 11, n.manufacturer_code);
    put_bits(bytes, 32, 3, n.device_instance_lower);
    put_bits(bytes, 35, 5, n.device_instance_upper);
    put_bits(bytes, 40, 8, n.device_function);
    put_bits(bytes, 48, 1, 0);  // spare
    put_bits(bytes, 49, 7, n.device_class);
    put_bits(bytes, 56, 4, n.system_instance);
    put_bits(bytes, 60, 3, n.industry_group);
    put_bits(bytes, 63, 1, n.arbitrary_address_capable ? 1 : 0);
    std::uint64_t expected = 0;
    for (int i = 7; i >= 0; --i) expected = (expected << 8) | bytes[i];
    EXPECT_EQ(pack_iso_name(n), expected);
  }
  // Spot value by hand: function 150 = 0x96 in byte 5, class 40 << 1 = 0x50 in byte 6,
  // industry 4 << 4 | AAC << 7 = 0xC0 in byte 7.
  IsoName n{};
  n.unique_number = 0;
  EXPECT_EQ(pack_iso_name(n) >> 40, 0xC05096ull);
}

TEST(BoardConfig, EnumSpellingsRoundTripThroughTheLoader) {
  for (HeadingLossAction a : {HeadingLossAction::kCentre, HeadingLossAction::kHold}) {
    TomlDoc d = full_board();
    d.set("[actions]", "heading_loss", std::string("\"") + to_string(a) + "\"");
    BoardConfig b;
    ConfigError e;
    ASSERT_EQ(load(d, b, e), ConfigStatus::kOk) << e.message;
    EXPECT_EQ(b.heading_loss_action, a);
  }
  for (ArrivalAction a : {ArrivalAction::kHoldHeading, ArrivalAction::kStandby}) {
    TomlDoc d = full_board();
    d.set("[actions]", "arrival", std::string("\"") + to_string(a) + "\"");
    BoardConfig b;
    ConfigError e;
    ASSERT_EQ(load(d, b, e), ConfigStatus::kOk) << e.message;
    EXPECT_EQ(b.arrival_action, a);
  }
}

// [identify]: defaults (IMO's 10/10), values in code units, and every range refused with
// its key, the accepted range and the line.
TEST(BoardConfig, IdentifyTableDefaultsValuesAndRanges) {
  {
    TomlDoc d = minimal_board();
    BoardConfig b;
    ConfigError e;
    ASSERT_EQ(load(d, b, e), ConfigStatus::kOk) << e.message;
    EXPECT_NEAR(b.identify_rudder_rad * 180.0 / 3.141592653589793, 10.0, 1e-12);
    EXPECT_NEAR(b.identify_heading_change_rad * 180.0 / 3.141592653589793, 10.0, 1e-12);
    EXPECT_EQ(b.identify_max_duration_us, 120000000u);
    EXPECT_DOUBLE_EQ(b.identify_min_speed_mps, 1.0);
    EXPECT_DOUBLE_EQ(b.identify_clearance_m, 30.0);
    EXPECT_EQ(b.identify_output_path.view(), "");
  }
  {
    TomlDoc d = minimal_board();
    d.section("[identify]")
        .kv("rudder_deg", "20.0")
        .kv("heading_change_deg", "5.0")
        .kv("max_duration_s", "90.0")
        .kv("min_speed_mps", "1.5")
        .kv("clearance_m", "50.0")
        .kv("output_path", "\"/var/lib/usv/identified.toml\"");
    BoardConfig b;
    ConfigError e;
    ASSERT_EQ(load(d, b, e), ConfigStatus::kOk) << e.message;
    EXPECT_NEAR(b.identify_rudder_rad, 20.0 * 3.141592653589793 / 180.0, 1e-12);
    EXPECT_NEAR(b.identify_heading_change_rad, 5.0 * 3.141592653589793 / 180.0, 1e-12);
    EXPECT_EQ(b.identify_max_duration_us, 90000000u);
    EXPECT_DOUBLE_EQ(b.identify_min_speed_mps, 1.5);
    EXPECT_DOUBLE_EQ(b.identify_clearance_m, 50.0);
    EXPECT_EQ(b.identify_output_path.view(), "/var/lib/usv/identified.toml");
  }
  struct Bad {
    const char* key;
    const char* value;
    ConfigStatus status;
    const char* accepted;
  };
  // The rudder angle is bounded by [rudder] limit_deg (30 by default), the heading change by
  // half of [alarms] off_heading_deg (30 by default).
  for (const Bad& c :
       {Bad{"rudder_deg", "31.0", ConfigStatus::kOutOfRange, "from 2 to 30 deg"},
        Bad{"rudder_deg", "1.0", ConfigStatus::kOutOfRange, "from 2 to 30 deg"},
        Bad{"heading_change_deg", "16.0", ConfigStatus::kOutOfRange, "from 2 to 15 deg"},
        Bad{"max_duration_s", "5.0", ConfigStatus::kOutOfRange, "from 10 to 3600 s"},
        Bad{"min_speed_mps", "0.1", ConfigStatus::kOutOfRange, "m/s"},
        Bad{"clearance_m", "-1.0", ConfigStatus::kOutOfRange, "from 0 to 10000 m"},
        Bad{"output_path", "3", ConfigStatus::kWrongType, "expected a string"},
        Bad{"rudder_angle", "10.0", ConfigStatus::kUnknownKey, "rudder_deg"}}) {
    TomlDoc d = minimal_board();
    d.section("[identify]").kv(c.key, c.value);
    BoardConfig b;
    ConfigError e;
    EXPECT_EQ(load(d, b, e), c.status) << c.key << ": " << e.message;
    EXPECT_EQ(e.key, std::string("identify.") + c.key) << e.message;
    EXPECT_NE(e.message.find(c.accepted), std::string::npos) << e.message;
    EXPECT_EQ(e.message.rfind("board.toml:", 0), 0u) << e.message;
    EXPECT_GT(e.line, 0u) << e.message;
  }
}

}  // namespace
}  // namespace usv::fw
