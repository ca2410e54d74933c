#pragma once
// The can-utils log format (candump -L / -l, read by canplayer and log2asc):
//   (1700000000.010000) can0 09F11223#01AE1EFF7FFF7FFD
// timestamp (seconds.microseconds), interface, identifier in hex (8 digits = 29-bit,
// 3 digits = 11-bit), '#', 0..8 data bytes in hex. Lines not starting with '(' are
// skipped, as canplayer does. Classic CAN data frames only: remote frames, CAN FD
// ("##") and error frames are refused with their own status.
//
// No heap, no OS calls: the caller owns every buffer. For a reader over std::istream see
// candump_reader.hpp.
#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "usv/hal/can_frame.hpp"

namespace usv::n2k {

// Longest interface name (Linux IFNAMSIZ - 1).
inline constexpr std::size_t kMaxInterfaceName = 15;
// Longest line format_candump_line() writes, without the terminating NUL:
// '(' + 14 digits (UINT64_MAX us is 18446744073709 s) + '.' + 6 digits + ") " +
// 15 + ' ' + 8 + '#' + 16.
inline constexpr std::size_t kMaxCandumpLine =
    1 + 14 + 1 + 6 + 2 + kMaxInterfaceName + 1 + 8 + 1 + 16;

enum class CandumpStatus : std::uint8_t {
  kOk,
  kSkip,            // not a frame line (does not start with '('): ignore it
  kBadTimestamp,    // not "(digits.6digits)" or overflows 64-bit microseconds
  kBadInterface,    // missing, longer than 15 characters, or with invalid characters
  kBadId,           // not 3 or 8 hex digits, or 11-bit id > 0x7FF, or 29-bit > 0x1FFFFFFF
  kBadData,         // odd hex digit count, non-hex, more than 8 bytes, trailing junk
  kRemoteFrame,     // "id#R...": remote transmission request, not carried by the HAL
  kCanFd,           // "id##...": CAN FD frame, not supported
  kBufferTooSmall,  // format: output buffer shorter than the line + NUL
  kBadFrame,        // format: len > 8 or id out of range for its kind
};

[[nodiscard]] constexpr const char* to_string(CandumpStatus s) noexcept {
  switch (s) {
    case CandumpStatus::kOk:
      return "ok";
    case CandumpStatus::kSkip:
      return "skip";
    case CandumpStatus::kBadTimestamp:
      return "bad-timestamp";
    case CandumpStatus::kBadInterface:
      return "bad-interface";
    case CandumpStatus::kBadId:
      return "bad-id";
    case CandumpStatus::kBadData:
      return "bad-data";
    case CandumpStatus::kRemoteFrame:
      return "remote-frame";
    case CandumpStatus::kCanFd:
      return "can-fd";
    case CandumpStatus::kBufferTooSmall:
      return "buffer-too-small";
    case CandumpStatus::kBadFrame:
      return "bad-frame";
  }
  return "?";
}

struct CandumpRecord {
  std::uint64_t timestamp_us = 0;  // from the line (wall clock in candump's own logs)
  std::array<char, kMaxInterfaceName + 1> interface {};  // NUL-terminated
  std::size_t interface_len = 0;
  hal::CanFrame frame{};  // frame.timestamp_us = timestamp_us

  [[nodiscard]] std::string_view interface_name() const noexcept {
    return {interface.data(), interface_len};
  }
};

// Writes one line (no newline, NUL-terminated) for `frame` seen on `interface` at
// `timestamp_us`. Hex digits uppercase, as candump writes them. `written` = characters
// without the NUL. Cost: O(line length). Fails (buffer content unspecified) with
// kBufferTooSmall, kBadInterface or kBadFrame.
[[nodiscard]] CandumpStatus format_candump_line(const hal::CanFrame& frame,
                                                std::string_view interface,
                                                std::uint64_t timestamp_us, char* buf,
                                                std::size_t capacity,
                                                std::size_t& written) noexcept;

// Parses one line. Trailing spaces, tabs, '\r' and '\n' are accepted; anything else
// after the data is kBadData. Leading whitespace before '(' makes the line kSkip, as in
// canplayer. Hex digits in either case. Cost: O(line length). `out` is valid only after
// kOk.
[[nodiscard]] CandumpStatus parse_candump_line(std::string_view line, CandumpRecord& out) noexcept;

}  // namespace usv::n2k
