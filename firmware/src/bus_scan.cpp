#include "usv/fw/bus_scan.hpp"

#include <cmath>
#include <cstdio>

#include "usv/control/angles.hpp"
#include "usv/n2k/ais.hpp"
#include "usv/n2k/can_id.hpp"
#include "usv/n2k/messages.hpp"
#include "usv/n2k/pgns.hpp"

namespace usv::fw {

bool BusScan::feed(const hal::CanFrame& f, std::uint64_t now_us) noexcept {
  ++frames_;
  if (!f.extended) return false;
  const n2k::CanId id = n2k::parse_id(f.id);
  const std::uint64_t t = now_us != 0 ? now_us : f.timestamp_us;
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
  NoLog quiet;
  traffic_.tick(now_us, own_, own_cog_rad_, quiet);
}

hal::CanStatus run_scan(hal::CanBus& bus, hal::MonotonicClock& clock, std::uint64_t listen_us,
                        BusScan& out) noexcept {
  n2k::IsoRequest r;
  r.requested_pgn = n2k::pgn::kIsoAddressClaim;
  hal::CanFrame req;
  hal::CanStatus sent = hal::CanStatus::kInvalidArgument;
  if (n2k::encode(r, n2k::kNullAddress, n2k::kGlobalAddress, req) == n2k::EncodeStatus::kOk) {
    sent = bus.send(req);
  }
  const std::uint64_t deadline = clock.now_us() + listen_us;
  for (;;) {
    hal::CanFrame f;
    while (bus.receive(f) == hal::CanStatus::kOk) (void)out.feed(f, clock.now_us());
    const std::uint64_t now = clock.now_us();
    if (now >= deadline) {
      out.finish(now);
      break;
    }
    const std::uint64_t left = deadline - now;
    const auto wait = static_cast<std::uint32_t>(left < 50000u ? left : 50000u);
    // An in-process bus answers at once: sleep instead of spinning.
    if (bus.wait_readable(wait) != hal::CanStatus::kOk) clock.sleep_until_us(now + wait);
  }
  return sent;
}

namespace {

// "heading (address), rate_of_turn (NAME)" for the roles that trust this device.
void roles_trusting(const BoardConfig& board, const ScannedDevice& d, char* buf,
                    std::size_t len) noexcept {
  std::size_t used = 0;
  buf[0] = '\0';
  for (const auto& [role, list] : trusted_roles(board.sources)) {
    const bool by_name = list->has_name(d.name);
    const bool by_address = d.address <= kMaxClaimableAddress && list->contains(d.address);
    if (!by_name && !by_address) continue;
    const int w = std::snprintf(buf + used, len - used, "%s%s (%s)", used > 0 ? ", " : "", role,
                                by_name ? "NAME" : "address");
    if (w < 0 || static_cast<std::size_t>(w) >= len - used) break;
    used += static_cast<std::size_t>(w);
  }
  if (used == 0) std::snprintf(buf, len, "-");
}

// The AIS part of the report: what was heard, and each ranked target.
void report_traffic(const BusScan& scan, Logger& log) noexcept {
  if (scan.ais_frames() == 0) return;
  const Traffic& tr = scan.traffic();
  char line[kLogLineMax + 64];
  const AisTargetDiagnostics& d = tr.table().diagnostics();
  char own[96];
  if (scan.own().valid) {
    std::snprintf(own, sizeof own, "ranked from our position (129025 from address %u)",
                  scan.own_fix_source());
  } else {
    std::snprintf(own, sizeof own, "no 129025 seen: none placed or ranked");
  }
  std::snprintf(line, sizeof line,
                "ais: %llu frame(s), %llu position and %llu static report(s), %zu vessel(s) in "
                "the table; %s",
                static_cast<unsigned long long>(scan.ais_frames()),
                static_cast<unsigned long long>(d.position_reports),
                static_cast<unsigned long long>(d.static_reports), tr.table().size(), own);
  log.line(line);
  for (std::size_t i = 0; i < tr.count(); ++i) {
    char target[kLogLineMax];
    (void)format_target(target, sizeof target, tr.target(i), scan.own(), &tr.decision(i));
    std::snprintf(line, sizeof line, "ais target %s", target);
    log.line(line);
  }
}

}  // namespace

std::size_t report_scan(const BusScan& scan, const BoardConfig& board, Logger& log) noexcept {
  // A device line with every role in its last column is longer than a log line.
  char line[kLogLineMax + 160];
  log.line(
      "address  NAME              mfr   unique   function class instance system aac  trusted as");
  for (std::size_t i = 0; i < scan.count(); ++i) {
    const ScannedDevice& d = scan.device(i);
    const n2k::AddressClaim c = n2k::address_claim_of(d.name);
    char roles[160];  // every role, by address: 125 characters
    roles_trusting(board, d, roles, sizeof roles);
    char addr[8];
    if (d.address == n2k::kNullAddress) {
      std::snprintf(addr, sizeof addr, "none");
    } else {
      std::snprintf(addr, sizeof addr, "%u", d.address);
    }
    std::snprintf(line, sizeof line, "%-8s %016llx  %-5u %-8lu %-8u %-5u %u/%-6u %-6u %-4s %s",
                  addr, static_cast<unsigned long long>(d.name), c.manufacturer_code,
                  static_cast<unsigned long>(c.unique_number), c.device_function, c.device_class,
                  c.device_instance_lower, c.device_instance_upper, c.system_instance,
                  c.arbitrary_address_capable ? "yes" : "no", roles);
    log.line(line);
  }
  // Trusted entries that no claim matched: the device is absent, silent, or elsewhere.
  std::size_t missing = 0;
  for (const auto& [role, list] : trusted_roles(board.sources)) {
    for (std::uint8_t k = 0; k < list->count; ++k) {
      bool seen = false;
      for (std::size_t i = 0; i < scan.count() && !seen; ++i) {
        seen = scan.device(i).address == list->address[k];
      }
      if (seen) continue;
      ++missing;
      std::snprintf(line, sizeof line, "not seen: sources.%s address %u (no device claims it)",
                    role, list->address[k]);
      log.line(line);
    }
    for (std::uint8_t k = 0; k < list->name_count; ++k) {
      bool seen = false;
      for (std::size_t i = 0; i < scan.count() && !seen; ++i) {
        seen =
            scan.device(i).name == list->name[k] && scan.device(i).address <= kMaxClaimableAddress;
      }
      if (seen) continue;
      ++missing;
      std::snprintf(line, sizeof line,
                    "not seen: sources.%s NAME %016llx (no claim with it, or it cannot claim)",
                    role, static_cast<unsigned long long>(list->name[k]));
      log.line(line);
    }
  }
  if (scan.count() == 0) {
    log.line(
        "no device answered: is the interface connected to the bus, the bus powered "
        "and terminated? (on a real controller a frame nobody acknowledges is retried)");
  }
  std::snprintf(line, sizeof line,
                "%zu device(s) answered; %zu trusted source(s) not seen; %llu malformed claim(s)",
                scan.count(), missing, static_cast<unsigned long long>(scan.rejected()));
  log.line(line);
  report_traffic(scan, log);
  return missing;
}

}  // namespace usv::fw
