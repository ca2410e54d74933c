// Enum spellings and the ISO NAME packing: tiny, allocation-free helpers.
#include "usv/fw/board_config.hpp"
#include "usv/fw/config_error.hpp"
#include "usv/fw/mission_config.hpp"

namespace usv::fw {

const char* to_string(ConfigStatus s) noexcept {
  switch (s) {
    case ConfigStatus::kOk:
      return "ok";
    case ConfigStatus::kFileNotFound:
      return "cannot read file";
    case ConfigStatus::kParseError:
      return "not valid TOML";
    case ConfigStatus::kMissingKey:
      return "missing required key";
    case ConfigStatus::kWrongType:
      return "wrong type";
    case ConfigStatus::kOutOfRange:
      return "out of range";
    case ConfigStatus::kNotFinite:
      return "not a finite number";
    case ConfigStatus::kUnknownKey:
      return "unknown key";
    case ConfigStatus::kUnknownValue:
      return "unknown value";
    case ConfigStatus::kDuplicate:
      return "duplicate";
    case ConfigStatus::kInconsistent:
      return "inconsistent";
    case ConfigStatus::kTooMany:
      return "too many elements";
    case ConfigStatus::kTooLong:
      return "too long";
  }
  return "unknown status";
}

const char* to_string(HeadingLossAction a) noexcept {
  return a == HeadingLossAction::kHold ? "hold" : "centre";
}

const char* to_string(ArrivalAction a) noexcept {
  return a == ArrivalAction::kStandby ? "standby" : "hold_heading";
}

const char* to_string(Discretisation d) noexcept {
  return d == Discretisation::kEuler ? "euler" : "zoh";
}

std::uint64_t pack_iso_name(const IsoName& n) noexcept {
  // Bit layout of PGN 60928 (nmea2000-frames.md): offset:length.
  std::uint64_t v = 0;
  v |= static_cast<std::uint64_t>(n.unique_number & 0x1FFFFFu);                  // 0:21
  v |= static_cast<std::uint64_t>(n.manufacturer_code & 0x7FFu) << 21;           // 21:11
  v |= static_cast<std::uint64_t>(n.device_instance_lower & 0x7u) << 32;         // 32:3
  v |= static_cast<std::uint64_t>(n.device_instance_upper & 0x1Fu) << 35;        // 35:5
  v |= static_cast<std::uint64_t>(n.device_function) << 40;                      // 40:8
  v |= static_cast<std::uint64_t>(n.device_class & 0x7Fu) << 49;                 // 49:7
  v |= static_cast<std::uint64_t>(n.system_instance & 0xFu) << 56;               // 56:4
  v |= static_cast<std::uint64_t>(n.industry_group & 0x7u) << 60;                // 60:3
  v |= static_cast<std::uint64_t>(n.arbitrary_address_capable ? 1u : 0u) << 63;  // 63:1
  return v;
}

}  // namespace usv::fw
