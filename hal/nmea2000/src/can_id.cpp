#include "usv/n2k/can_id.hpp"

namespace usv::n2k {

IdStatus compose_id(const CanId& id, std::uint32_t& id_out) noexcept {
  if (id.priority > 7) return IdStatus::kBadPriority;
  if (id.pgn > 0x1FFFFu) return IdStatus::kBadPgn;  // bit 25 (EDP) is reserved: 0
  if (id.source == kGlobalAddress) return IdStatus::kBadSource;
  std::uint32_t v = std::uint32_t{id.priority} << 26;
  if (is_pdu1(id.pgn)) {
    if ((id.pgn & 0xFFu) != 0) return IdStatus::kBadPgn;
    v |= (id.pgn & 0x1FF00u) << 8;
    v |= std::uint32_t{id.destination} << 8;
  } else {
    v |= id.pgn << 8;
  }
  v |= id.source;
  id_out = v;
  return IdStatus::kOk;
}

CanId parse_id(std::uint32_t id29) noexcept {
  CanId out;
  out.priority = static_cast<std::uint8_t>((id29 >> 26) & 0x7u);
  out.source = static_cast<std::uint8_t>(id29 & 0xFFu);
  const std::uint32_t dp_pf_ps = (id29 >> 8) & 0x1FFFFu;  // DP, PF, PS (bit 25 dropped)
  const std::uint32_t pf = (dp_pf_ps >> 8) & 0xFFu;
  if (pf < 240u) {
    out.pgn = dp_pf_ps & 0x1FF00u;
    out.destination = static_cast<std::uint8_t>(dp_pf_ps & 0xFFu);
  } else {
    out.pgn = dp_pf_ps;
    out.destination = kGlobalAddress;
  }
  return out;
}

}  // namespace usv::n2k
