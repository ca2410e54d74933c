#pragma once
// The 29-bit NMEA 2000 / ISO 11783 identifier: priority, data page, PDU format, PDU
// specific (destination for PDU1, group extension for PDU2) and source address.
#include <cstdint>

#include "usv/n2k/pgns.hpp"

namespace usv::n2k {

inline constexpr std::uint8_t kGlobalAddress = 255;  // PDU1 destination "everyone"
inline constexpr std::uint8_t kNullAddress = 254;    // source of a device without address
inline constexpr std::uint8_t kMaxUnicastAddress = 253;

struct CanId {
  std::uint8_t priority = 6;                  // 0..7, 0 = highest
  Pgn pgn = 0;                                // 17 bits: DP, PF, PS (PS = 0 for PDU1)
  std::uint8_t source = 0;                    // 0..253 (254 only in a "cannot claim" address claim)
  std::uint8_t destination = kGlobalAddress;  // PDU1 only; 255 for PDU2 broadcasts
};

// PDU1 (PF < 240) PGNs are addressed: their low byte carries the destination.
[[nodiscard]] constexpr bool is_pdu1(Pgn p) noexcept { return ((p >> 8) & 0xFFu) < 240u; }

enum class IdStatus : std::uint8_t {
  kOk,
  kBadPriority,  // priority > 7
  kBadPgn,       // PGN > 0x1FFFF, or a PDU1 PGN with a non-zero low byte
  kBadSource,    // source address 255
};

// Builds the 29-bit identifier into `id_out` (no flag bits). For PDU2 PGNs the
// destination is ignored. Cost: O(1). Fails (id_out untouched) on the IdStatus reasons.
[[nodiscard]] IdStatus compose_id(const CanId& id, std::uint32_t& id_out) noexcept;

// Splits a 29-bit identifier. Bits above bit 28 are ignored (callers pass hal::CanFrame::id,
// which has no flag bits); reserved bit 25 is ignored as ISO 11783 receivers do. For PDU1
// the PGN has its low byte zeroed and `destination` is PS; for PDU2 destination = 255.
// Cost: O(1). Never fails.
[[nodiscard]] CanId parse_id(std::uint32_t id29) noexcept;

}  // namespace usv::n2k
