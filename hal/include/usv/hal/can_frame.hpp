#pragma once
// A classic CAN 2.0 frame as the HAL moves it. No OS headers here: only the
// SocketCAN backend includes <linux/can.h>. Acceptance filters (CanFilter, CanFilterSet)
// are in can_filter_set.hpp.
#include <array>
#include <cstdint>

namespace usv::hal {

struct CanFrame {
  static constexpr std::uint32_t kExtIdMask = 0x1FFFFFFFu;  // 29-bit identifier
  static constexpr std::uint32_t kStdIdMask = 0x7FFu;       // 11-bit identifier

  std::uint32_t id = 0;  // 29-bit when extended, 11-bit otherwise; no flag bits
  bool extended = true;  // NMEA 2000 uses 29-bit identifiers only
  std::uint8_t len = 0;  // 0..8 data bytes
  std::array<std::uint8_t, 8> data{};
  std::uint64_t timestamp_us = 0;  // receive time on the bus clock (monotonic), 0 on TX
};

// The validity rule every backend applies before sending: len <= 8 and the id fits in
// 29 (extended) or 11 (standard) bits. O(1).
[[nodiscard]] constexpr bool frame_is_valid(const CanFrame& frame) noexcept {
  return frame.len <= 8 &&
         frame.id <= (frame.extended ? CanFrame::kExtIdMask : CanFrame::kStdIdMask);
}

}  // namespace usv::hal
