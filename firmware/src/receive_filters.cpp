#include "usv/fw/receive_filters.hpp"

#include "usv/n2k/can_id.hpp"

namespace usv::fw {

hal::CanFilter acceptance_filter(n2k::Pgn pgn) noexcept {
  hal::CanFilter f;
  f.extended = true;
  if (n2k::is_pdu1(pgn)) {
    f.id = (pgn & 0x3FF00u) << 8;
    f.mask = 0x3FF0000u;  // DP + PF; any destination (checked in software)
  } else {
    f.id = (pgn & 0x3FFFFu) << 8;
    f.mask = 0x3FFFF00u;
  }
  return f;
}

ReceiveFilters receive_filters() noexcept {
  ReceiveFilters out{};
  for (std::size_t i = 0; i < kReceivePgns.size(); ++i) out[i] = acceptance_filter(kReceivePgns[i]);
  return out;
}

}  // namespace usv::fw
