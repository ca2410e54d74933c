#pragma once
// Private helpers used by more than one codec source: the saturating fault counter, the
// shared field scales and the payload writers over fields.hpp's bit and sentinel rules.
// One definition each, so that every codec writes a field the same way (and a unity
// build, where the sources share one translation unit, sees no second copy).
#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>

#include "fields.hpp"
#include "usv/hal/can_frame.hpp"
#include "usv/n2k/can_id.hpp"
#include "usv/n2k/status.hpp"

namespace usv::n2k::detail {

// Counts one event; stops at the maximum instead of wrapping to zero.
inline void bump(std::uint32_t& c) noexcept {
  if (c != std::numeric_limits<std::uint32_t>::max()) ++c;
}

// Angles, angle orders and bearings: 1e-4 rad per bit.
inline constexpr double kAngleScale = 1.0e4;
inline constexpr std::int64_t kTwoPiRaw = 62832;  // 2*pi rounded to 1e-4 rad
// Latitude and longitude in 32-bit fields: 1e-7 deg per bit.
inline constexpr double kLatLonScale = 1.0e7;

// A single-frame payload.
using FramePayload = std::array<std::uint8_t, 8>;

// Writes a scaled field (n/a for an empty optional); fails as to_raw, leaving p unchanged.
template <std::size_t N>
EncodeStatus put_scaled(std::array<std::uint8_t, N>& p, const Scaled& f,
                        const std::optional<double>& v, bool ceil = false) noexcept {
  std::uint64_t bits = 0;
  USV_N2K_TRY_ENC(to_raw(f, v, bits, ceil));
  put_bits(p.data(), f.off, f.len, bits);
  return EncodeStatus::kOk;
}

// Writes a direction (heading, course, bearing; 0 to 2 pi at 1e-4 rad, field maximum
// kTwoPiRaw) as put_scaled, except that one within half a bit of 2 pi is sent as 0, the
// same direction: a wrapped angle just below 2 pi rounds up to 62832, which a display
// shows as 360.0 deg and the AIS fields read as "not available".
template <std::size_t N>
EncodeStatus put_direction(std::array<std::uint8_t, N>& p, const Scaled& f,
                           const std::optional<double>& v) noexcept {
  std::uint64_t bits = 0;
  USV_N2K_TRY_ENC(to_raw(f, v, bits, false));
  if (v && bits == static_cast<std::uint64_t>(kTwoPiRaw)) bits = 0;
  put_bits(p.data(), f.off, f.len, bits);
  return EncodeStatus::kOk;
}

// Writes an enumeration field of `defined` values (n/a for an empty optional); fails as
// enum_to_raw, leaving p unchanged.
template <std::size_t N, typename E>
EncodeStatus put_enum(std::array<std::uint8_t, N>& p, unsigned off, unsigned len, unsigned defined,
                      const std::optional<E>& v) noexcept {
  std::uint64_t bits = 0;
  USV_N2K_TRY_ENC(enum_to_raw(v, len, defined, bits));
  put_bits(p.data(), off, len, bits);
  return EncodeStatus::kOk;
}

// A full single-frame broadcast; fails as finish_frame.
inline EncodeStatus finish(Pgn pgn, std::uint8_t prio, std::uint8_t source, const FramePayload& p,
                           hal::CanFrame& out) noexcept {
  return finish_frame(pgn, prio, source, kGlobalAddress, p.data(), 8, false, out);
}

}  // namespace usv::n2k::detail
