#include "usv/fw/scan_devices.hpp"

#include <cmath>

#include "usv/control/angles.hpp"
#include "usv/n2k/ais.hpp"
#include "usv/n2k/can_id.hpp"
#include "usv/n2k/messages.hpp"
#include "usv/n2k/pgns.hpp"

namespace usv::fw {

const char* to_string(QueryState s) noexcept {
  switch (s) {
    case QueryState::kNotAsked:
      return "not asked";
    case QueryState::kAsked:
      return "asked";
    case QueryState::kAnswered:
      return "answered";
    case QueryState::kNotProvided:
      return "not provided (NACK)";
    case QueryState::kNoAnswer:
      return "no answer";
    case QueryState::kSkipped:
      return "not asked (no answer for 126996)";
  }
  return "?";
}

namespace {

// One STRING_LAU field at data[0..len): its text into out (see decode_configuration).
// Advances `used` by the field's length.
bool string_lau(const std::uint8_t* data, std::size_t len, std::size_t& used,
                std::array<char, kConfigTextMax + 1>& out) noexcept {
  out[0] = '\0';
  if (len - used < 2) return false;
  const std::size_t field = data[used];
  const std::uint8_t encoding = data[used + 1];
  if (field < 2) return false;
  const std::size_t room = len - used;
  const std::size_t n = (field < room ? field : room) - 2;
  const std::uint8_t* text = data + used + 2;
  used += field < room ? field : room;
  std::size_t k = 0;
  if (encoding == 0) {  // UTF-16LE
    for (std::size_t i = 0; 2 * i + 1 < n && k < kConfigTextMax; ++i) {
      const unsigned c = text[2 * i] | (static_cast<unsigned>(text[2 * i + 1]) << 8);
      if (c == 0) break;
      out[k++] = c < 0x80 ? static_cast<char>(c) : '?';
    }
  } else if (encoding == 1 || encoding == 0xFF) {
    for (std::size_t i = 0; i < n && k < kConfigTextMax; ++i) {
      if (text[i] == 0) break;
      out[k++] = static_cast<char>(text[i]);
    }
  } else {
    return false;
  }
  while (k > 0) {
    const auto c = static_cast<unsigned char>(out[k - 1]);
    if (c != 0xFF && c != '@' && c != ' ' && (c < '\t' || c > '\r')) break;
    --k;
  }
  out[k] = '\0';
  return true;
}

}  // namespace

bool decode_configuration(const std::uint8_t* data, std::size_t len,
                          ConfigurationText& out) noexcept {
  std::size_t used = 0;
  return string_lau(data, len, used, out.installation_1) &&
         string_lau(data, len, used, out.installation_2) &&
         string_lau(data, len, used, out.manufacturer);
}

void BusScan::record_claim(std::uint8_t source, std::uint64_t name) noexcept {
  // One address per NAME: the one it left (or a cannot-claim) is nobody's now.
  for (std::size_t a = 0; a < info_.size(); ++a) {
    if (a != source && info_[a].name == name) info_[a].name = 0;
  }
  if (source > kMaxClaimableAddress) return;
  DeviceInfo& d = info_[source];
  // Another device took the address: what was learnt there was about the one before.
  if (d.name != 0 && d.name != name) d = DeviceInfo{};
  d.name = name;
}

void BusScan::record_info(const n2k::FastPacketMessage& m) noexcept {
  ++info_messages_;
  if (m.source >= info_.size()) return;
  DeviceInfo& d = info_[m.source];
  if (m.pgn == n2k::pgn::kProductInformation) {
    n2k::ProductInformation p;
    n2k::DecodeDiagnostics diag;
    if (n2k::decode_payload(m.data.data(), m.len, p, diag) != n2k::DecodeStatus::kOk) {
      ++rejected_;
      return;
    }
    d.product = p;
    d.product_state = QueryState::kAnswered;
    if (d.config_state == QueryState::kSkipped) d.config_state = QueryState::kNotAsked;
    return;
  }
  ConfigurationText c;
  if (!decode_configuration(m.data.data(), m.len, c)) {
    ++rejected_;
    return;
  }
  d.config = c;
  d.config_state = QueryState::kAnswered;
}

bool BusScan::feed(const hal::CanFrame& f, std::uint64_t now_us) noexcept {
  ++frames_;
  if (!f.extended) return false;
  const n2k::CanId id = n2k::parse_id(f.id);
  const std::uint64_t t = now_us != 0 ? now_us : f.timestamp_us;
  if (id.pgn == n2k::pgn::kProductInformation || id.pgn == n2k::pgn::kConfigurationInformation) {
    hal::CanFrame g = f;
    g.timestamp_us = t;  // the reassembly's timeout runs on the scan's clock
    n2k::FastPacketMessage m;
    if (assembler_.accept(g, m) == n2k::FastPacketStatus::kComplete) record_info(m);
    return false;
  }
  if (n2k::is_ais_pgn(id.pgn)) {
    ++ais_frames_;
    traffic_.frame(f, t, traffic_diag_);
    return false;
  }
  if (id.pgn == n2k::pgn::kPositionRapid) {
    n2k::PositionRapid p;
    n2k::DecodeDiagnostics d;
    if (n2k::decode(f, p, d) != n2k::DecodeStatus::kOk || !p.latitude_deg || !p.longitude_deg) {
      return false;
    }
    const double lat = control::deg_to_rad(*p.latitude_deg);
    const double lon = control::deg_to_rad(*p.longitude_deg);
    if (!own_.valid) {
      if (control::make_datum(lat, lon, 0.0, datum_) != control::GeodesyStatus::kOk) return false;
      traffic_.set_datum(datum_);
      own_.valid = true;
      fix_source_ = id.source;
    }
    control::LocalPoint lp;
    if (id.source == fix_source_ &&
        control::geodetic_to_local(datum_, lat, lon, lp) == control::GeodesyStatus::kOk) {
      own_.x_m = lp.east_m;
      own_.y_m = lp.north_m;
    }
    return false;
  }
  if (id.pgn == n2k::pgn::kCogSogRapid) {
    n2k::CogSogRapid c;
    n2k::DecodeDiagnostics d;
    if (n2k::decode(f, c, d) == n2k::DecodeStatus::kOk && c.cog_rad && c.sog_mps &&
        c.cog_reference == n2k::DirectionReference::kTrue) {
      own_cog_rad_ = *c.cog_rad;
      own_sog_mps_ = *c.sog_mps;
      own_.vx_mps = own_sog_mps_ * std::sin(own_cog_rad_);
      own_.vy_mps = own_sog_mps_ * std::cos(own_cog_rad_);
    }
    return false;
  }
  if (id.pgn != n2k::pgn::kIsoAddressClaim) return false;
  n2k::AddressClaim c;
  n2k::DecodeDiagnostics d;
  if (n2k::decode(f, c, d) != n2k::DecodeStatus::kOk) {
    ++rejected_;
    return false;
  }
  const std::uint64_t name = n2k::name_of(c);
  record_claim(id.source, name);
  for (std::size_t i = 0; i < n_; ++i) {
    if (dev_[i].name == name) {
      dev_[i].address = id.source;
      return true;
    }
  }
  if (n_ < dev_.size()) dev_[n_++] = ScannedDevice{name, id.source};
  return true;
}

void BusScan::sort() noexcept {
  for (std::size_t i = 1; i < n_; ++i) {
    const ScannedDevice v = dev_[i];
    std::size_t j = i;
    for (; j > 0 && dev_[j - 1].address > v.address; --j) dev_[j] = dev_[j - 1];
    dev_[j] = v;
  }
}

namespace {
class NoLog final : public Logger {
 public:
  void line(const char*) noexcept override {}
};
}  // namespace

void BusScan::finish(std::uint64_t now_us) noexcept {
  end_us_ = now_us;
  NoLog quiet;
  traffic_.tick(now_us, own_, own_cog_rad_, quiet);
}

}  // namespace usv::fw
