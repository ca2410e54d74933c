// Board file loader: every key of docs/configuration.md "Board file", checked in file
// order of the tables so the first message is about the first problem a reader meets.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>

#include "colreg_reader.hpp"
#include "sources_reader.hpp"
#include "toml_reader.hpp"
#include "usv/control/model.hpp"
#include "usv/fw/board_config.hpp"

namespace usv::fw {
namespace {

using detail::check_colreg;
using detail::get;
using detail::kDegToRad;
using detail::Range;
using detail::read_colreg_keys;
using detail::Reader;

constexpr std::int64_t kAddrMax = kMaxClaimableAddress;

std::uint64_t seconds_to_us(double s) { return static_cast<std::uint64_t>(std::llround(s * 1e6)); }

ConfigStatus seconds(Reader& rd, const toml::table* t, std::string_view prefix,
                     std::string_view key, const Range& r, std::uint64_t& out_us) {
  double s = static_cast<double>(out_us) * 1e-6;
  USV_TRY(rd.number(t, prefix, key, r, false, s));
  out_us = seconds_to_us(s);
  return ConfigStatus::kOk;
}

ConfigStatus degrees(Reader& rd, const toml::table* t, std::string_view prefix,
                     std::string_view key, const Range& r, double& out_rad) {
  double d = out_rad / kDegToRad;
  USV_TRY(rd.number(t, prefix, key, r, false, d));
  out_rad = d * kDegToRad;
  return ConfigStatus::kOk;
}

template <std::size_t N>
ConfigStatus fixed(Reader& rd, const toml::table* t, std::string_view prefix, std::string_view key,
                   std::size_t min_len, bool required, FixedString<N>& out) {
  std::string v;
  const bool present = get(t, key) != nullptr;
  USV_TRY(rd.string(t, prefix, key, min_len, FixedString<N>::kCapacity, required, v));
  if (present && !out.assign(v)) {
    return rd.fail(ConfigStatus::kTooLong, detail::join_key(prefix, key), get(t, key),
                   "does not fit its storage");
  }
  return ConfigStatus::kOk;
}

// [colreg]: each key in its range, then the keys together (control::validate); an
// inconsistency names the key it is found at.
ConfigStatus read_colreg(Reader& rd, const toml::table& root, control::ColregParams& p) {
  ColregKeys keys;
  const toml::table* t = nullptr;
  USV_TRY(read_colreg_keys(rd, root, keys, t));
  if (t == nullptr) return ConfigStatus::kOk;
  p = with_keys(p, keys);
  return check_colreg(rd, root, t, p);
}

ConfigStatus load(Reader& rd, const toml::table& root, BoardConfig& b) {
  b = BoardConfig{};
  if (root.get("route") != nullptr && root.get("board") == nullptr) {
    return rd.fail(ConfigStatus::kUnknownKey, "route", root.get("route"),
                   "a [route] table in a board file: is this a mission file? (usv-autopilot "
                   "--board BOARD.toml --mission MISSION.toml)");
  }
  USV_TRY(rd.check_keys(
      root, "",
      {"board", "can", "iso_name", "sources", "vessel", "rudder", "timeouts", "perception",
       "sensor_noise", "compass", "alarms", "actions", "loop", "identify", "colreg"}));

  // [board]
  const toml::table* t = nullptr;
  USV_TRY(rd.table(root, "", "board", true, t));
  USV_TRY(rd.check_keys(*t, "board", {"name", "own_mmsi"}));
  USV_TRY(fixed(rd, t, "board", "name", 1, true, b.name));
  {
    // A ship station's MMSI: its first digit (of the maritime identification digits) 2-7.
    std::int64_t mmsi = 0;
    USV_TRY(rd.integer(t, "board", "own_mmsi", 200000000, 799999999, false, mmsi));
    b.own_mmsi = static_cast<std::uint32_t>(mmsi);
  }

  // [can]
  USV_TRY(rd.table(root, "", "can", true, t));
  USV_TRY(
      rd.check_keys(*t, "can", {"interface", "bitrate", "preferred_address", "manufacturer_code"}));
  USV_TRY(fixed(rd, t, "can", "interface", 1, true, b.can_interface));
  {
    // Linux's own rule (dev_valid_name), with every control character refused as well:
    // a name the kernel could never have would fail only later, at the socket.
    const std::string_view name = b.can_interface.view();
    bool ok = name != "." && name != "..";
    std::string shown;
    for (const char c : name) {
      const auto u = static_cast<unsigned char>(c);
      ok = ok && u > ' ' && u < 127 && c != '/' && c != ':';
      if (u < ' ' || u >= 127) {
        char hex[8];
        std::snprintf(hex, sizeof hex, "\\x%02x", u);
        shown += hex;
      } else {
        shown += c;
      }
    }
    if (!ok) {
      return rd.fail(ConfigStatus::kOutOfRange, "can.interface", get(t, "interface"),
                     "not a network interface name: \"" + shown +
                         "\" (accepted: 1 to 15 printable bytes without '/', ':' or blanks, "
                         "not \".\" or \"..\", e.g. \"can0\")");
    }
  }
  if (const toml::node* n = get(t, "bitrate"); n != nullptr) {
    std::int64_t v = 0;
    USV_TRY(rd.integer(t, "can", "bitrate", 10000, 1000000, false, v));
    if (v != 125000 && v != 250000 && v != 500000 && v != 1000000) {
      return rd.fail(ConfigStatus::kOutOfRange, "can.bitrate", n,
                     "unsupported bitrate " + std::to_string(v) +
                         " (accepted: 125000, 250000, 500000 or 1000000 bit/s; NMEA 2000 is "
                         "250000)");
    }
    b.can_bitrate = static_cast<std::uint32_t>(v);
  }
  std::int64_t iv = b.preferred_address;
  USV_TRY(rd.integer(t, "can", "preferred_address", 0, kAddrMax, false, iv));
  b.preferred_address = static_cast<std::uint8_t>(iv);
  iv = b.proprietary_manufacturer_code;
  USV_TRY(rd.integer(t, "can", "manufacturer_code", 0, 2047, false, iv));
  b.proprietary_manufacturer_code = static_cast<std::uint16_t>(iv);

  // [iso_name]
  USV_TRY(rd.table(root, "", "iso_name", true, t));
  USV_TRY(rd.check_keys(*t, "iso_name",
                        {"unique_number", "manufacturer_code", "device_function", "device_class",
                         "industry_group", "device_instance_lower", "device_instance_upper",
                         "system_instance", "arbitrary_address_capable"}));
  IsoName& nm = b.iso_name;
  iv = 0;
  USV_TRY(rd.integer(t, "iso_name", "unique_number", 0, 0x1FFFFF, true, iv));
  nm.unique_number = static_cast<std::uint32_t>(iv);
  iv = b.proprietary_manufacturer_code;  // one code for both unless the file says otherwise
  USV_TRY(rd.integer(t, "iso_name", "manufacturer_code", 0, 2047, false, iv));
  nm.manufacturer_code = static_cast<std::uint16_t>(iv);
  iv = nm.device_function;
  USV_TRY(rd.integer(t, "iso_name", "device_function", 0, 255, false, iv));
  nm.device_function = static_cast<std::uint8_t>(iv);
  iv = nm.device_class;
  USV_TRY(rd.integer(t, "iso_name", "device_class", 0, 127, false, iv));
  nm.device_class = static_cast<std::uint8_t>(iv);
  iv = nm.industry_group;
  USV_TRY(rd.integer(t, "iso_name", "industry_group", 0, 7, false, iv));
  nm.industry_group = static_cast<std::uint8_t>(iv);
  iv = nm.device_instance_lower;
  USV_TRY(rd.integer(t, "iso_name", "device_instance_lower", 0, 7, false, iv));
  nm.device_instance_lower = static_cast<std::uint8_t>(iv);
  iv = nm.device_instance_upper;
  USV_TRY(rd.integer(t, "iso_name", "device_instance_upper", 0, 31, false, iv));
  nm.device_instance_upper = static_cast<std::uint8_t>(iv);
  iv = nm.system_instance;
  USV_TRY(rd.integer(t, "iso_name", "system_instance", 0, 15, false, iv));
  nm.system_instance = static_cast<std::uint8_t>(iv);
  USV_TRY(
      rd.boolean(t, "iso_name", "arbitrary_address_capable", false, nm.arbitrary_address_capable));

  // [sources]: after [can] and [iso_name], whose address and NAME no source may have.
  USV_TRY(detail::read_sources_table(rd, root, b.preferred_address, pack_iso_name(b.iso_name),
                                     b.sources));

  // [vessel]
  USV_TRY(rd.table(root, "", "vessel", true, t));
  USV_TRY(rd.check_keys(*t, "vessel", {"K", "T", "speed_mps"}));
  USV_TRY(rd.number(t, "vessel", "K", Range{0.0, 10.0, "1/s", true}, true, b.vessel_K_per_s));
  USV_TRY(rd.number(t, "vessel", "T", Range{0.0, 100.0, "s", true}, true, b.vessel_T_s));
  // The control core's model (and its precomputed gains) covers this speed range only.
  USV_TRY(rd.number(t, "vessel", "speed_mps",
                    Range{static_cast<double>(control::kMinSpeed_mps),
                          static_cast<double>(control::kMaxSpeed_mps), "m/s"},
                    false, b.nominal_speed_mps));

  // [rudder]
  USV_TRY(rd.table(root, "", "rudder", false, t));
  if (t != nullptr) {
    USV_TRY(rd.check_keys(*t, "rudder", {"instance", "limit_deg", "rate_dps", "deadband_deg"}));
  }
  iv = b.rudder_instance;
  USV_TRY(rd.integer(t, "rudder", "instance", 0, 252, false, iv));
  b.rudder_instance = static_cast<std::uint8_t>(iv);
  USV_TRY(degrees(rd, t, "rudder", "limit_deg", Range{1.0, 45.0, "deg"}, b.rudder_limit_rad));
  USV_TRY(
      degrees(rd, t, "rudder", "rate_dps", Range{1.0, 500.0, "deg/s"}, b.rudder_rate_limit_radps));
  USV_TRY(degrees(rd, t, "rudder", "deadband_deg", Range{0.0, 5.0, "deg"}, b.rudder_deadband_rad));
  if (b.rudder_deadband_rad >= b.rudder_limit_rad) {
    return rd.fail(ConfigStatus::kInconsistent, "rudder.deadband_deg", get(t, "deadband_deg"),
                   "must be smaller than rudder.limit_deg");
  }

  // [timeouts]
  USV_TRY(rd.table(root, "", "timeouts", false, t));
  if (t != nullptr) {
    USV_TRY(
        rd.check_keys(*t, "timeouts",
                      {"heading_s", "rate_of_turn_s", "position_s", "speed_s", "rudder_feedback_s",
                       "obstacle_s", "dead_reckoning_limit_s", "variation_s"}));
  }
  // A timeout shorter than one tick would declare every sensor stale between two ticks.
  const double tick_s = control::tuning::kTs_s;
  const Range sensor{tick_s, 10.0, "s"};
  const Range slow{tick_s, 60.0, "s"};
  USV_TRY(seconds(rd, t, "timeouts", "heading_s", sensor, b.heading_timeout_us));
  USV_TRY(seconds(rd, t, "timeouts", "rate_of_turn_s", sensor, b.rate_timeout_us));
  USV_TRY(seconds(rd, t, "timeouts", "position_s", slow, b.position_timeout_us));
  USV_TRY(seconds(rd, t, "timeouts", "speed_s", slow, b.speed_timeout_us));
  USV_TRY(seconds(rd, t, "timeouts", "rudder_feedback_s", sensor, b.rudder_feedback_timeout_us));
  USV_TRY(seconds(rd, t, "timeouts", "obstacle_s", slow, b.obstacle_timeout_us));
  USV_TRY(seconds(rd, t, "timeouts", "variation_s", slow, b.variation_timeout_us));
  USV_TRY(seconds(rd, t, "timeouts", "dead_reckoning_limit_s", Range{0.0, 120.0, "s"},
                  b.dead_reckoning_limit_us));

  // [perception]: the ranges of the mission's [[obstacle]] keys (mission_loader.cpp).
  USV_TRY(rd.table(root, "", "perception", false, t));
  if (t != nullptr) USV_TRY(rd.check_keys(*t, "perception", {"safety_factor", "eta"}));
  USV_TRY(rd.number(t, "perception", "safety_factor", Range{1.0, 50.0, ""}, false,
                    b.perception_safety_factor));
  USV_TRY(rd.number(t, "perception", "eta", Range{0.0, 1e6, ""}, false, b.perception_eta));

  // [colreg]
  USV_TRY(read_colreg(rd, root, b.colreg));

  // [sensor_noise]: what the filters trust the samples by. A zero would make a filter
  // follow the raw samples exactly (no filtering) or divide by zero: not accepted.
  USV_TRY(rd.table(root, "", "sensor_noise", false, t));
  if (t != nullptr)
    USV_TRY(rd.check_keys(*t, "sensor_noise", {"heading_deg", "rate_degps", "position_m"}));
  USV_TRY(rd.number(t, "sensor_noise", "heading_deg", Range{0.05, 20.0, "deg"}, false,
                    b.heading_noise_deg));
  USV_TRY(rd.number(t, "sensor_noise", "rate_degps", Range{0.02, 20.0, "deg/s"}, false,
                    b.rate_noise_degps));
  USV_TRY(rd.number(t, "sensor_noise", "position_m", Range{0.01, 20.0, "m"}, false,
                    b.position_noise_m));

  // [compass]: a variation beyond a half turn is a typing error, not a place on Earth.
  USV_TRY(rd.table(root, "", "compass", false, t));
  if (t != nullptr) USV_TRY(rd.check_keys(*t, "compass", {"magnetic_variation_deg"}));
  USV_TRY(rd.number(t, "compass", "magnetic_variation_deg", Range{-180.0, 180.0, "deg"}, false,
                    b.magnetic_variation_deg));

  // [alarms]
  USV_TRY(rd.table(root, "", "alarms", false, t));
  if (t != nullptr) {
    USV_TRY(rd.check_keys(*t, "alarms",
                          {"off_track_m", "off_heading_deg", "rudder_jam_error_deg",
                           "rudder_jam_time_s", "heading_disagreement_deg"}));
  }
  USV_TRY(
      rd.number(t, "alarms", "off_track_m", Range{0.5, 1000.0, "m"}, false, b.off_track_alarm_m));
  USV_TRY(degrees(rd, t, "alarms", "off_heading_deg", Range{1.0, 180.0, "deg"},
                  b.off_heading_alarm_rad));
  USV_TRY(degrees(rd, t, "alarms", "rudder_jam_error_deg", Range{0.5, 90.0, "deg"},
                  b.rudder_jam_error_rad));
  USV_TRY(degrees(rd, t, "alarms", "heading_disagreement_deg", Range{1.0, 180.0, "deg"},
                  b.heading_disagreement_rad));
  USV_TRY(seconds(rd, t, "alarms", "rudder_jam_time_s", Range{control::tuning::kTs_s, 60.0, "s"},
                  b.rudder_jam_time_us));

  // [identify]: the zig-zag must fit within the rudder limit, and its heading change must
  // be one the off-heading alarm lets it make (an alarm aborts the manoeuvre).
  USV_TRY(rd.table(root, "", "identify", false, t));
  if (t != nullptr) {
    USV_TRY(rd.check_keys(*t, "identify",
                          {"rudder_deg", "heading_change_deg", "max_duration_s", "min_speed_mps",
                           "clearance_m", "output_path"}));
  }
  // The bounds in whole micro-degrees: the file's own figures, not their radian round trip.
  const auto deg_of = [](double rad) { return std::round(rad / kDegToRad * 1e6) / 1e6; };
  USV_TRY(degrees(rd, t, "identify", "rudder_deg", Range{2.0, deg_of(b.rudder_limit_rad), "deg"},
                  b.identify_rudder_rad));
  USV_TRY(degrees(rd, t, "identify", "heading_change_deg",
                  Range{2.0, 0.5 * deg_of(b.off_heading_alarm_rad), "deg"},
                  b.identify_heading_change_rad));
  USV_TRY(seconds(rd, t, "identify", "max_duration_s", Range{10.0, 3600.0, "s"},
                  b.identify_max_duration_us));
  USV_TRY(rd.number(t, "identify", "min_speed_mps",
                    Range{static_cast<double>(control::kMinSpeed_mps),
                          static_cast<double>(control::kMaxSpeed_mps), "m/s"},
                    false, b.identify_min_speed_mps));
  USV_TRY(rd.number(t, "identify", "clearance_m", Range{0.0, 10000.0, "m"}, false,
                    b.identify_clearance_m));
  USV_TRY(fixed(rd, t, "identify", "output_path", 0, false, b.identify_output_path));

  // [actions]
  USV_TRY(rd.table(root, "", "actions", false, t));
  if (t != nullptr) USV_TRY(rd.check_keys(*t, "actions", {"heading_loss", "arrival"}));
  std::size_t w = 0;
  USV_TRY(rd.word(t, "actions", "heading_loss", {"centre", "hold"}, false, w));
  b.heading_loss_action = w == 1 ? HeadingLossAction::kHold : HeadingLossAction::kCentre;
  w = 0;
  USV_TRY(rd.word(t, "actions", "arrival", {"hold_heading", "standby"}, false, w));
  b.arrival_action = w == 1 ? ArrivalAction::kStandby : ArrivalAction::kHoldHeading;

  // [loop]
  USV_TRY(rd.table(root, "", "loop", false, t));
  if (t != nullptr) {
    USV_TRY(rd.check_keys(*t, "loop", {"tick_s", "realtime_priority", "watchdog", "csv_path"}));
  }
  double loop_tick_s = control::tuning::kTs_s;
  USV_TRY(rd.number(t, "loop", "tick_s", Range{0.001, 10.0, "s"}, false, loop_tick_s));
  if (std::fabs(loop_tick_s - control::tuning::kTs_s) > 1e-9) {
    return rd.fail(ConfigStatus::kOutOfRange, "loop.tick_s", get(t, "tick_s"),
                   "unsupported tick period " + detail::number_text(loop_tick_s) +
                       " s (accepted: only " + detail::number_text(control::tuning::kTs_s) +
                       " s; the controller's horizons, gains and timeouts are built for it)");
  }
  b.tick_period_us = kTickPeriodUs;
  iv = b.realtime_priority;
  USV_TRY(rd.integer(t, "loop", "realtime_priority", 0, 99, false, iv));
  b.realtime_priority = static_cast<int>(iv);
  USV_TRY(rd.boolean(t, "loop", "watchdog", false, b.watchdog));
  USV_TRY(fixed(rd, t, "loop", "csv_path", 0, false, b.csv_path));
  return ConfigStatus::kOk;
}

}  // namespace

ConfigStatus load_board_from_string(std::string_view toml_text, std::string_view source_name,
                                    BoardConfig& out, ConfigError& err) {
  err = ConfigError{};
  Reader rd(source_name, err);
  toml::table root;
  USV_TRY(rd.parse_text(toml_text, root));
  return load(rd, root, out);
}

ConfigStatus load_board(const std::string& path, BoardConfig& out, ConfigError& err) {
  err = ConfigError{};
  Reader rd(path, err);
  toml::table root;
  USV_TRY(rd.parse_file(path, InputKind::kBoard, root));
  return load(rd, root, out);
}

}  // namespace usv::fw
