#pragma once
// Private: the [sources] table of a board file: per sensor role, the trusted senders by
// source address or ISO NAME, in the order of preference.
#include <cstdint>

#include "toml_reader.hpp"
#include "usv/fw/board_config.hpp"

namespace usv::fw::detail {

// Every role's list (1..kMaxTrustedSources distinct addresses 0..251 or NAMEs of 16 hex
// digits; the optional roles may be absent), into `out`. The autopilot's own address
// (own_address, can.preferred_address) and NAME (own_name, [iso_name]) are refused in every
// list: trusting them would let a second node that claimed them steer us.
ConfigStatus read_sources_table(Reader& rd, const toml::table& root, std::uint8_t own_address,
                                std::uint64_t own_name, TrustedSources& out);

}  // namespace usv::fw::detail
