#pragma once
// Small helpers for the n2k tests, independent of the production code paths they test.
#include <cstdint>
#include <cstring>
#include <string>

#include "usv/hal/can_frame.hpp"
#include "usv/n2k/status.hpp"

namespace usv::n2k::test {

// "09F11223#01AE1EFF7FFF7FFD" -> frame (own hex reader, not the candump parser).
inline hal::CanFrame frame_from(const std::string& text) {
  hal::CanFrame f;
  const auto hash = text.find('#');
  f.id = static_cast<std::uint32_t>(std::stoul(text.substr(0, hash), nullptr, 16));
  f.extended = hash == 8;
  const std::string data = text.substr(hash + 1);
  f.len = static_cast<std::uint8_t>(data.size() / 2);
  for (std::size_t i = 0; i < f.len; ++i) {
    f.data[i] = static_cast<std::uint8_t>(std::stoul(data.substr(2 * i, 2), nullptr, 16));
  }
  return f;
}

inline std::string bytes_of(const hal::CanFrame& f) {
  static const char* hex = "0123456789ABCDEF";
  std::string s;
  for (std::size_t i = 0; i < f.len; ++i) {
    s += hex[f.data[i] >> 4];
    s += hex[f.data[i] & 15];
  }
  return s;
}

inline std::uint32_t counter_of(const DecodeDiagnostics& d, DecodeStatus s) {
  switch (s) {
    case DecodeStatus::kOk:
      return d.ok;
    case DecodeStatus::kNotExtended:
      return d.not_extended;
    case DecodeStatus::kWrongPgn:
      return d.wrong_pgn;
    case DecodeStatus::kWrongLength:
      return d.wrong_length;
    case DecodeStatus::kOutOfRange:
      return d.out_of_range;
    case DecodeStatus::kErrorIndicated:
      return d.error_indicated;
    case DecodeStatus::kReservedValue:
      return d.reserved_value;
    case DecodeStatus::kMissingField:
      return d.missing_field;
    case DecodeStatus::kNotOurs:
      return d.not_ours;
  }
  return 0;
}

}  // namespace usv::n2k::test
