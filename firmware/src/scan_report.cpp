#include "usv/fw/scan_report.hpp"

#include <cmath>
#include <cstdio>

#include "usv/control/angles.hpp"
#include "usv/n2k/can_id.hpp"
#include "usv/n2k/messages.hpp"

namespace usv::fw {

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

namespace {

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
  // Every vessel of the table, ranked or not (at anchor, far, static data only): what was
  // heard while the scan listened.
  for (const AisTarget& t : tr.table().slots()) {
    if (!t.used) continue;
    char where[96];
    if (!t.have_position) {
      std::snprintf(where, sizeof where, "static data only");
    } else {
      const double age_s = scan.end_us() > t.report_us
                               ? static_cast<double>(scan.end_us() - t.report_us) * 1e-6
                               : 0.0;
      if (scan.own().valid) {
        const double dx = t.x_m - scan.own().x_m, dy = t.y_m - scan.own().y_m;
        // Whole degrees 0..359 (a bearing a hair west of north is 0, not 360).
        const long bearing =
            std::lround(control::rad_to_deg(control::wrap_two_pi(std::atan2(dx, dy)))) % 360;
        std::snprintf(where, sizeof where,
                      "range=%.0fm bearing=%lddeg sog=%.1fm/s cog=%.0fdeg report %.0f s old",
                      std::hypot(dx, dy), bearing, t.sog_mps, control::rad_to_deg(t.cog_rad),
                      age_s);
      } else {
        std::snprintf(where, sizeof where, "sog=%.1fm/s cog=%.0fdeg report %.0f s old", t.sog_mps,
                      control::rad_to_deg(t.cog_rad), age_s);
      }
    }
    std::snprintf(line, sizeof line, "ais vessel mmsi=%u class=%s name=\"%s\" %s", t.mmsi,
                  t.ais_class == n2k::AisClass::kA ? "A" : "B", t.name.data(), where);
    log.line(line);
  }
}

// The product line of the device at `address`: what its 126996 says, or why there is
// none; then its 126998's state when that was not answered.
void product_line(const BusScan& scan, std::uint8_t address, const ScanAsker* asker,
                  const char* prefix, Logger& log) noexcept {
  char line[kLogLineMax + 200];
  if (address > kMaxClaimableAddress) {
    std::snprintf(line, sizeof line, "%sproduct: none asked (the device holds no address)", prefix);
    log.line(line);
    return;
  }
  const DeviceInfo& d = scan.info(address);
  char config_state[80] = "";
  if (d.config_state != QueryState::kAnswered && d.config_state != QueryState::kSkipped) {
    std::snprintf(config_state, sizeof config_state, "; configuration: %s",
                  d.config_state == QueryState::kNotAsked && asker != nullptr &&
                          asker->claim == ClaimState::kCannotClaim
                      ? "not asked"
                      : to_string(d.config_state));
  }
  if (d.product_state == QueryState::kAnswered) {
    const n2k::ProductInformation& p = d.product;
    char level[16];
    if (!p.certification_level) {
      std::snprintf(level, sizeof level, "n/a");
    } else if (*p.certification_level <= 1) {
      std::snprintf(level, sizeof level, "%s", *p.certification_level == 0 ? "A" : "B");
    } else {
      std::snprintf(level, sizeof level, "%u", *p.certification_level);
    }
    char load[24];
    if (p.load_equivalency) {
      std::snprintf(load, sizeof load, "%u (%u mA)", *p.load_equivalency,
                    50u * *p.load_equivalency);
    } else {
      std::snprintf(load, sizeof load, "n/a");
    }
    char version[16];
    if (p.nmea2000_version) {
      std::snprintf(version, sizeof version, "%.3f", *p.nmea2000_version);
    } else {
      std::snprintf(version, sizeof version, "n/a");
    }
    char code[8];
    if (p.product_code) {
      std::snprintf(code, sizeof code, "%u", *p.product_code);
    } else {
      std::snprintf(code, sizeof code, "n/a");
    }
    std::snprintf(line, sizeof line,
                  "%sproduct: model \"%s\" software \"%s\" model-version \"%s\" serial \"%s\" "
                  "level %s load %s nmea2000 %s code %s%s",
                  prefix, p.model_id.data(), p.software_version.data(), p.model_version.data(),
                  p.serial_code.data(), level, load, version, code, config_state);
  } else if (d.product_state == QueryState::kNotAsked && asker != nullptr &&
             asker->claim == ClaimState::kCannotClaim) {
    std::snprintf(line, sizeof line, "%sproduct: not asked (the scan could not claim an address)",
                  prefix);
  } else if (d.product_state == QueryState::kNotAsked) {
    std::snprintf(line, sizeof line, "%sproduct: not asked (%s)", prefix,
                  asker == nullptr ? "listening only" : "the scan ended first");
  } else if (d.product_state == QueryState::kNoAnswer) {
    std::snprintf(line, sizeof line, "%sproduct: no answer (%u request(s), %.2f s each)%s", prefix,
                  d.product_requests, static_cast<double>(kQueryTimeoutUs) * 1e-6, config_state);
  } else {
    std::snprintf(line, sizeof line, "%sproduct: %s%s", prefix, to_string(d.product_state),
                  config_state);
  }
  log.line(line);
  if (d.config_state == QueryState::kAnswered &&
      (d.config.installation_1[0] != '\0' || d.config.installation_2[0] != '\0' ||
       d.config.manufacturer[0] != '\0')) {
    std::snprintf(line, sizeof line,
                  "%sconfiguration: installation \"%s\" \"%s\" manufacturer \"%s\"", prefix,
                  d.config.installation_1.data(), d.config.installation_2.data(),
                  d.config.manufacturer.data());
    log.line(line);
  }
}

}  // namespace

std::size_t report_scan(const BusScan& scan, const BoardConfig& board, Logger& log,
                        const ScanAsker* asker) noexcept {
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
    product_line(scan, d.address, asker, "         ", log);
  }
  // Product information from addresses whose claim was not heard (a device that claimed
  // before the scan began and answered someone else's request, or a recording).
  for (unsigned a = 0; a <= kMaxClaimableAddress; ++a) {
    const DeviceInfo& d = scan.info(static_cast<std::uint8_t>(a));
    if (d.name != 0 || d.product_state != QueryState::kAnswered) continue;
    char prefix[40];
    std::snprintf(prefix, sizeof prefix, "%-8u (no claim heard) ", a);
    product_line(scan, static_cast<std::uint8_t>(a), asker, prefix, log);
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
  if (asker != nullptr) {
    std::size_t answered = 0, silent = 0, refused = 0, asked = 0;
    for (std::size_t i = 0; i < scan.count(); ++i) {
      const std::uint8_t a = scan.device(i).address;
      if (a > kMaxClaimableAddress || scan.device(i).name == asker->name) continue;
      ++asked;
      const QueryState q = scan.info(a).product_state;
      answered += q == QueryState::kAnswered ? 1 : 0;
      silent += q == QueryState::kNoAnswer ? 1 : 0;
      refused += q == QueryState::kNotProvided ? 1 : 0;
    }
    char as[48];
    if (asker->claim == ClaimState::kCannotClaim) {
      std::snprintf(as, sizeof as, "could not claim an address");
    } else {
      std::snprintf(as, sizeof as, "asked from address %u", asker->address);
    }
    std::snprintf(line, sizeof line,
                  "product information: %zu of %zu device(s) answered, %zu no answer, %zu not "
                  "provided; %s as NAME %016llx (System tools, Diagnostic); %llu request(s)",
                  answered, asked, silent, refused, as,
                  static_cast<unsigned long long>(asker->name),
                  static_cast<unsigned long long>(asker->requests_sent));
    log.line(line);
  }
  report_traffic(scan, log);
  return missing;
}

}  // namespace usv::fw
