#include "usv/fw/lockstep_bus.hpp"

#include "usv/n2k/can_id.hpp"
#include "usv/n2k/pgns.hpp"

namespace usv::fw {

hal::CanFilter LockstepBus::clock_filter() noexcept {
  static_assert(!n2k::is_pdu1(n2k::pgn::kPropLockstepClock), "the clock PGN is PDU2");
  hal::CanFilter f;
  f.extended = true;
  f.id = (n2k::pgn::kPropLockstepClock & 0x3FFFFu) << 8;
  f.mask = 0x3FFFF00u;  // DP + PF + PS, any priority and source
  return f;
}

hal::CanStatus LockstepBus::receive(hal::CanFrame& frame) noexcept {
  if (clock_kept_) return hal::CanStatus::kWouldBlock;
  const hal::CanStatus s = inner_.receive(frame);
  if (s != hal::CanStatus::kOk) return s;
  if (frame.extended && n2k::parse_id(frame.id).pgn == n2k::pgn::kPropLockstepClock) {
    ClockMsg c;
    if (decode_clock(frame, mfr_, c, decode_) == n2k::DecodeStatus::kOk) {
      clock_ = c;
      clock_kept_ = true;
      ++clock_frames_;
      return hal::CanStatus::kWouldBlock;
    }
    // Another manufacturer's frame on that PGN, or a broken one: the autopilot's to count.
  }
  frame.timestamp_us = 0;
  return hal::CanStatus::kOk;
}

hal::CanStatus LockstepBus::set_filters(const hal::CanFilter* filters, std::size_t count) noexcept {
  if (count == 0) return inner_.set_filters(filters, 0);
  if (count + 1 > hal::kMaxCanFilters) return hal::CanStatus::kInvalidArgument;
  hal::CanFilter all[hal::kMaxCanFilters];
  for (std::size_t i = 0; i < count; ++i) all[i] = filters[i];
  all[count] = clock_filter();
  return inner_.set_filters(all, count + 1);
}

}  // namespace usv::fw
