#include "sources_reader.hpp"

#include <string>

namespace usv::fw::detail {
namespace {

constexpr std::int64_t kAddrMax = kMaxClaimableAddress;

// A NAME as written in the board file: 16 hexadecimal digits, optionally after "0x" (the
// 64-bit value of PGN 60928's data, as the autopilot's log prints it). Exactly 16, so a
// digit lost in copying is an error rather than another device's NAME.
bool parse_iso_name(std::string_view text, std::uint64_t& out) {
  if (text.size() == 18 && text[0] == '0' && (text[1] == 'x' || text[1] == 'X')) {
    text.remove_prefix(2);
  }
  if (text.size() != 16) return false;
  std::uint64_t v = 0;
  for (const char c : text) {
    unsigned d = 0;
    if (c >= '0' && c <= '9') {
      d = static_cast<unsigned>(c - '0');
    } else if (c >= 'a' && c <= 'f') {
      d = static_cast<unsigned>(c - 'a') + 10u;
    } else if (c >= 'A' && c <= 'F') {
      d = static_cast<unsigned>(c - 'A') + 10u;
    } else {
      return false;
    }
    v = (v << 4) | d;
  }
  out = v;
  return true;
}

// 1..kMaxTrustedSources distinct entries: source addresses (integers 0..251) and NAMEs
// (strings of 16 hex digits), in any mix.
ConfigStatus read_sources(Reader& rd, const toml::table* t, std::string_view key, bool required,
                          SourceList& out) {
  const std::string k = detail::join_key("sources", key);
  const std::string accepted = "an array of 1 to " + std::to_string(kMaxTrustedSources) +
                               " distinct entries, each a source address (an integer from 0 to " +
                               std::to_string(kAddrMax) +
                               ") or an ISO NAME (a string of 16 hex digits, e.g. "
                               "\"0xC0788C00FFC01234\")";
  const toml::node* n = t == nullptr ? nullptr : t->get(key);
  out = SourceList{};
  if (n == nullptr) {
    if (!required) return ConfigStatus::kOk;
    return rd.fail(ConfigStatus::kMissingKey, k, t, "missing required key (" + accepted + ")");
  }
  const toml::array* a = n->as_array();
  if (a == nullptr) {
    return rd.fail(ConfigStatus::kWrongType, k, n,
                   "wrong type: expected " + accepted + ", got " + detail::type_name(*n));
  }
  if (a->empty()) {
    return rd.fail(ConfigStatus::kOutOfRange, k, n, "empty list (accepted: " + accepted + ")");
  }
  if (a->size() > kMaxTrustedSources) {
    return rd.fail(ConfigStatus::kTooMany, k, n,
                   std::to_string(a->size()) + " entries (accepted: " + accepted + ")");
  }
  for (std::size_t i = 0; i < a->size(); ++i) {
    const toml::node& e = *a->get(i);
    const std::string ek = k + "[" + std::to_string(i) + "]";
    if (const auto* str = e.as_string(); str != nullptr) {
      std::uint64_t name = 0;
      if (!parse_iso_name(str->get(), name)) {
        return rd.fail(ConfigStatus::kOutOfRange, ek, &e,
                       "not an ISO NAME: \"" + std::string(str->get()) +
                           "\" (accepted: 16 hex digits, optionally after 0x, as the "
                           "autopilot logs a device's address claim)");
      }
      if ((name >> 48) & 1u) {
        // Bit 48 is the NAME's spare bit, 0 in every claim: such a NAME could never match.
        return rd.fail(ConfigStatus::kOutOfRange, ek, &e,
                       "not an ISO NAME: \"" + std::string(str->get()) +
                           "\" has the reserved bit 48 set (digit 4 from the left must be even)");
      }
      if (out.has_name(name)) {
        return rd.fail(
            ConfigStatus::kDuplicate, ek, &e,
            "duplicate NAME " + std::string(str->get()) + " (accepted: " + accepted + ")");
      }
      out.name[out.name_count] = name;
      out.name_rank[out.name_count] = static_cast<std::uint8_t>(i);
      ++out.name_count;
      continue;
    }
    const auto* v = e.as_integer();
    if (v == nullptr) {
      return rd.fail(ConfigStatus::kWrongType, ek, &e,
                     std::string("wrong type: expected a source address (an integer from 0 to ") +
                         std::to_string(kAddrMax) + ") or an ISO NAME (a string), got " +
                         detail::type_name(e));
    }
    if (v->get() < 0 || v->get() > kAddrMax) {
      return rd.fail(ConfigStatus::kOutOfRange, ek, &e,
                     "out of range: " + std::to_string(v->get()) +
                         " (accepted: a source address from 0 to " + std::to_string(kAddrMax) +
                         ")");
    }
    const auto sa = static_cast<std::uint8_t>(v->get());
    if (out.contains(sa)) {
      return rd.fail(
          ConfigStatus::kDuplicate, ek, &e,
          "duplicate source address " + std::to_string(sa) + " (accepted: " + accepted + ")");
    }
    out.address[out.count] = sa;
    out.address_rank[out.count] = static_cast<std::uint8_t>(i);
    ++out.count;
  }
  return ConfigStatus::kOk;
}

}  // namespace

ConfigStatus read_sources_table(Reader& rd, const toml::table& root, std::uint8_t own_address,
                                std::uint64_t own_name, TrustedSources& out) {
  const toml::table* t = nullptr;
  USV_TRY(rd.table(root, "", "sources", true, t));
  USV_TRY(rd.check_keys(*t, "sources",
                        {"heading", "rate_of_turn", "position", "cog_sog", "rudder", "perception",
                         "command", "variation", "ais"}));
  TrustedSources& s = out;
  USV_TRY(read_sources(rd, t, "heading", true, s.heading));
  USV_TRY(read_sources(rd, t, "rate_of_turn", true, s.rate_of_turn));
  USV_TRY(read_sources(rd, t, "position", true, s.position));
  USV_TRY(read_sources(rd, t, "cog_sog", true, s.cog_sog));
  USV_TRY(read_sources(rd, t, "rudder", true, s.rudder));
  USV_TRY(read_sources(rd, t, "perception", false, s.perception));
  USV_TRY(read_sources(rd, t, "command", true, s.command));
  USV_TRY(read_sources(rd, t, "variation", false, s.variation));
  USV_TRY(read_sources(rd, t, "ais", false, s.ais));
  // Trusting our own address would let a second node that claimed it steer us.
  for (const auto& [role, list] : trusted_roles(s)) {
    if (list->contains(own_address)) {
      return rd.fail(ConfigStatus::kInconsistent, std::string("sources.") + role, get(t, role),
                     "lists the autopilot's own address " + std::to_string(own_address) +
                         " (can.preferred_address); a trusted device must have another address");
    }
    if (list->has_name(own_name)) {
      return rd.fail(ConfigStatus::kInconsistent, std::string("sources.") + role, get(t, role),
                     "lists the autopilot's own NAME ([iso_name]); a trusted device must have "
                     "another NAME");
    }
  }
  return ConfigStatus::kOk;
}

}  // namespace usv::fw::detail
