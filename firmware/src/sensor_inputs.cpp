#include "usv/fw/sensor_inputs.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

#include "usv/control/angles.hpp"
#include "usv/control/geomag.hpp"
#include "usv/n2k/messages.hpp"
#include "usv/n2k/pgns.hpp"

namespace usv::fw {
SensorInputs::SensorInputs(const BoardConfig& board, const AddressClaimer& claims) noexcept
    : board_(board),
      claims_(claims),
      variation_(board),
      limits_(usv::fw::plausibility_limits(board)) {
  const TrustedSources& s = board.sources;
  roles_[index(SensorRole::kHeading)].trusted = &s.heading;
  roles_[index(SensorRole::kHeading)].timeout_us = board.heading_timeout_us;
  roles_[index(SensorRole::kHeading)].name = "heading";
  roles_[index(SensorRole::kRateOfTurn)].trusted = &s.rate_of_turn;
  roles_[index(SensorRole::kRateOfTurn)].timeout_us = board.rate_timeout_us;
  roles_[index(SensorRole::kRateOfTurn)].name = "rate_of_turn";
  roles_[index(SensorRole::kPosition)].trusted = &s.position;
  roles_[index(SensorRole::kPosition)].timeout_us = board.position_timeout_us;
  roles_[index(SensorRole::kPosition)].name = "position";
  roles_[index(SensorRole::kCogSog)].trusted = &s.cog_sog;
  roles_[index(SensorRole::kCogSog)].timeout_us = board.speed_timeout_us;
  roles_[index(SensorRole::kCogSog)].name = "cog_sog";
  roles_[index(SensorRole::kRudder)].trusted = &s.rudder;
  roles_[index(SensorRole::kRudder)].timeout_us = board.rudder_feedback_timeout_us;
  roles_[index(SensorRole::kRudder)].name = "rudder";
  roles_[index(SensorRole::kVariation)].trusted = &s.variation;
  roles_[index(SensorRole::kVariation)].timeout_us = board.variation_timeout_us;
  roles_[index(SensorRole::kVariation)].name = "variation";
}

void SensorInputs::set_datum(const control::GeodeticDatum& datum) noexcept {
  datum_ = datum;
  datum_ok_ = true;
}

inline SensorInputs::Take SensorInputs::decode_and_store(SensorRole role, const hal::CanFrame& f,
                                                         std::uint64_t rx_us,
                                                         n2k::DecodeDiagnostics& diag) noexcept {
  switch (role) {
    case SensorRole::kHeading: {
      n2k::VesselHeading m;
      if (n2k::decode(f, m, diag) != n2k::DecodeStatus::kOk || !m.heading_rad) {
        return Take::kRejected;
      }
      // 127258 of the variation role, while fresh at this heading's receive time.
      const bool bus = fresh(SensorRole::kVariation, rx_us);
      const HeadingSample h = variation_.to_true(m, bus ? &values_.bus_variation_rad : nullptr);
      // As the compass sent it (before the variation): a variation that appears or
      // changes is not a turn of the boat.
      if (!plausible(role, control::wrap_two_pi(h.heading_rad - h.variation_rad), 0.0, rx_us)) {
        return Take::kImplausible;
      }
      values_.heading_rad = h.heading_rad;
      values_.heading_true = h.is_true;
      values_.variation_rad = h.variation_rad;
      values_.variation_source = h.source;
      values_.heading_reference_unknown = h.reference_unknown;
      heading_reference_unknown_ = h.reference_unknown;
      return Take::kFresh;
    }
    case SensorRole::kRateOfTurn: {
      n2k::RateOfTurn m;
      if (n2k::decode(f, m, diag) != n2k::DecodeStatus::kOk || !m.rate_radps) {
        return Take::kRejected;
      }
      if (!plausible(role, *m.rate_radps, 0.0, rx_us)) return Take::kImplausible;
      values_.rate_radps = *m.rate_radps;
      return Take::kFresh;
    }
    case SensorRole::kPosition: {
      n2k::PositionRapid m;
      if (n2k::decode(f, m, diag) != n2k::DecodeStatus::kOk || !m.latitude_deg ||
          !m.longitude_deg) {
        return Take::kRejected;
      }
      control::LocalPoint p;
      const double lat_rad = control::deg_to_rad(*m.latitude_deg);
      const double lon_rad = control::deg_to_rad(*m.longitude_deg);
      if (!datum_ok_) return Take::kRejected;
      const control::GeodesyStatus g = control::geodetic_to_local(datum_, lat_rad, lon_rad, p);
      if (g == control::GeodesyStatus::kTooFar) {
        // The distance for the log line, from the spherical law of cosines: a fix this far
        // off needs no better than a kilometre.
        const double c = std::sin(datum_.origin.lat_rad) * std::sin(lat_rad) +
                         std::cos(datum_.origin.lat_rad) * std::cos(lat_rad) *
                             std::cos(lon_rad - datum_.origin.lon_rad);
        out_of_frame_km_ = 6371.0 * std::acos(std::clamp(c, -1.0, 1.0));
        return Take::kOutOfFrame;
      }
      if (g != control::GeodesyStatus::kOk) return Take::kRejected;
      if (!plausible(role, p.east_m, p.north_m, rx_us)) return Take::kImplausible;
      variation_.position(lat_rad, lon_rad, rx_us);
      values_.fix_x_m = p.east_m;
      values_.fix_y_m = p.north_m;
      ++values_.fix_seq;
      return Take::kFresh;
    }
    case SensorRole::kCogSog: {
      n2k::CogSogRapid m;
      if (n2k::decode(f, m, diag) != n2k::DecodeStatus::kOk || !m.sog_mps) {
        return Take::kRejected;
      }
      values_.sog_mps = *m.sog_mps;
      values_.cog_rad = m.cog_rad ? *m.cog_rad : std::nan("");
      if (m.cog_rad && m.cog_reference == n2k::DirectionReference::kMagnetic) {
        // A magnetic course, made true as a heading is; without a variation it is no
        // course over ground in the route's frame: dead reckoning uses the heading then.
        const bool bus = fresh(SensorRole::kVariation, rx_us);
        const HeadingSample c =
            variation_.course_to_true(*m.cog_rad, bus ? &values_.bus_variation_rad : nullptr);
        values_.cog_rad = c.is_true ? c.heading_rad : std::nan("");
        cog_unconverted_ = !c.is_true;
      }
      return Take::kFresh;
    }
    case SensorRole::kVariation: {
      n2k::MagneticVariation m;
      // The decoder refuses a value beyond +-180 deg; a frame without one is no variation.
      if (n2k::decode(f, m, diag) != n2k::DecodeStatus::kOk || !m.variation_rad) {
        return Take::kRejected;
      }
      values_.bus_variation_rad = *m.variation_rad;
      return Take::kFresh;
    }
    case SensorRole::kRudder: {
      n2k::Rudder m;
      if (n2k::decode(f, m, diag) != n2k::DecodeStatus::kOk || !m.position_rad) {
        return Take::kRejected;
      }
      if (m.instance && *m.instance != board_.rudder_instance) return Take::kIgnored;
      values_.rudder_fb_rad = *m.position_rad;
      return Take::kFresh;
    }
  }
  return Take::kRejected;
}

bool SensorInputs::plausible(SensorRole role, double a, double b, std::uint64_t rx_us) noexcept {
  const PlausibilityLimits& l = limits_;
  GateVerdict v = GateVerdict::kAccepted;
  switch (role) {
    case SensorRole::kPosition: {
      // The speed over ground when fresh; else the stated bound alone.
      const double sog = fresh(SensorRole::kCogSog, rx_us) ? values_.sog_mps : 0.0;
      v = position_gate_.check(a, b, rx_us, plausible_speed_mps(sog), l.position_margin_m,
                               l.reinit_after_us, ContinuityGate::Metric::kPlane);
      break;
    }
    case SensorRole::kHeading:
      v = heading_gate_.check(a, b, rx_us, l.max_turn_rate_radps, l.heading_margin_rad,
                              l.reinit_after_us, ContinuityGate::Metric::kAngle);
      break;
    case SensorRole::kRateOfTurn:
      // No re-initialisation: no boat turns faster for long; a sensor that says so is
      // broken, and the role goes stale (the rate-lost failsafe).
      v = std::fabs(a) <= l.max_turn_rate_radps + l.rate_margin_radps ? GateVerdict::kAccepted
                                                                      : GateVerdict::kRejected;
      break;
    case SensorRole::kCogSog:
    case SensorRole::kRudder:
    case SensorRole::kVariation:
      break;
  }
  reinit_ = v == GateVerdict::kReinitialised;
  return v != GateVerdict::kRejected;
}

void SensorInputs::take(SensorRole role, const hal::CanFrame& f, std::uint8_t source,
                        std::uint64_t rx_us, bool fresh_at_rx, FirmwareDiagnostics& diag,
                        Logger& log) noexcept {
  Role& r = roles_[index(role)];
  assert(r.trusted != nullptr && "every role has its [sources] list");
  const int rank = trust_rank(*r.trusted, source, claims_);
  if (rank < 0) {
    ++diag.frames_untrusted;
    return;
  }
  const auto k = static_cast<std::size_t>(rank);
  if (role == SensorRole::kHeading) note_source_heading(k, f, rx_us);
  if (!r.priority.admit(k, rx_us, r.timeout_us)) {
    ++diag.frames_standby_source;  // an earlier source of the role is delivering
    return;
  }
  switch (decode_and_store(role, f, rx_us, diag.decode)) {
    case Take::kRejected:
      ++diag.frames_rejected;
      return;
    case Take::kIgnored:
      return;
    case Take::kOutOfFrame:
      ++diag.fixes_out_of_frame;
      if (out_of_frame_log_.admit("position fix beyond the local frame", log, rx_us)) {
        log_event(log, rx_us,
                  "position: fix %.1f km from the mission datum refused (the local frame "
                  "reaches %.0f km; TRACK needs a fix inside it)",
                  out_of_frame_km_, control::kGeodesyMaxRange_m / 1000.0);
      }
      return;
    case Take::kImplausible:
      if (role == SensorRole::kPosition) ++diag.fixes_implausible;
      if (role == SensorRole::kHeading) ++diag.headings_implausible;
      if (role == SensorRole::kRateOfTurn) ++diag.rates_implausible;
      plausibility_.rejected_any = true;
      plausibility_.last_rejected_us = rx_us;
      return;
    case Take::kFresh:
      break;
  }
  if (heading_reference_unknown_) {
    heading_reference_unknown_ = false;
    ++diag.headings_reference_unknown;
  }
  if (cog_unconverted_) {
    cog_unconverted_ = false;
    ++diag.cogs_magnetic_no_variation;
  }
  if (reinit_) {
    reinit_ = false;
    ++diag.nav_reinitialisations;
    plausibility_.reinitialised_any = true;
    plausibility_.last_reinit_us = rx_us;
    log_event(log, rx_us,
              "%s: an offset from the last plausible value held for %.1f s: accepted as a "
              "re-initialisation (source %d of sources.%s, address %u)",
              r.name, PlausibilityLimits::kReinitAfter_s, rank + 1, r.name, source);
  }
  const int was = r.priority.active();
  if (r.priority.used(k, rx_us)) {
    ++diag.source_switches;
    if (rank > was) {
      log_event(log, rx_us,
                "%s: failover to source %d of sources.%s (address %u): source %d silent", r.name,
                rank + 1, r.name, source, was + 1);
    } else {
      log_event(log, rx_us, "%s: back to source %d of sources.%s (address %u), from source %d",
                r.name, rank + 1, r.name, source, was + 1);
    }
  }
  assert(r.priority.active() == rank && "the frame just used is the role's source in use");
  if (role == SensorRole::kHeading) log_variation(rx_us, log);
  if (fresh_at_rx) {
    r.fresh.accept(rx_us);
  } else {
    r.fresh_at_tick = true;
  }
}

void SensorInputs::log_variation(std::uint64_t rx_us, Logger& log) noexcept {
  const SensorValues& v = values_;
  const bool same = variation_logged_ && v.heading_true == logged_true_ &&
                    v.heading_reference_unknown == logged_reference_unknown_ &&
                    v.variation_source == logged_source_ &&
                    std::fabs(v.variation_rad - logged_variation_rad_) <= control::deg_to_rad(0.1);
  if (same) return;
  const bool first = !variation_logged_;
  variation_logged_ = true;
  logged_true_ = v.heading_true;
  logged_source_ = v.variation_source;
  logged_variation_rad_ = v.variation_rad;
  logged_reference_unknown_ = v.heading_reference_unknown;
  // A true heading at the first frame is the case of every simulated or true-heading
  // compass: nothing to report.
  if (first && v.heading_true && v.variation_source == VariationSource::kNone) return;
  if (v.heading_reference_unknown) {
    log_event(log, rx_us,
              "heading: reference not available in 127250: not used as true (heading hold "
              "only; TRACK needs a true or magnetic heading)");
  } else if (!v.heading_true) {
    log_event(log, rx_us,
              "heading: magnetic, no variation known (no variation in the frame, no "
              "compass.magnetic_variation_deg, no position for the World Magnetic Model)");
  } else if (v.variation_source == VariationSource::kNone) {
    log_event(log, rx_us, "heading: true as sent");
  } else {
    log_event(log, rx_us, "heading: magnetic + variation %.2f deg (%s)",
              control::rad_to_deg(v.variation_rad), to_string(v.variation_source));
  }
}

void SensorInputs::settle(std::uint64_t now_us) noexcept {
  for (Role& r : roles_) {
    if (r.fresh_at_tick) r.fresh.accept(now_us);
    r.fresh_at_tick = false;
  }
}

namespace {

enum class DateRead : std::uint8_t { kOk, kOtherFrame, kBad };

// The date (days since 1970-01-01, UTC) and seconds of the day a 126992 or the first frame
// of a 129029 carries. Layouts (canboat's pgn.h, as its analyzer decodes the recordings in
// tests/data/real-n2k): 126992 = SID u8, time source 4 bits + 4 reserved, date u16, time
// u32 (1e-4 s); 129029 (fast packet, 43 bytes or more) frame 0 = sequence and frame
// counter, total length, then SID u8, date u16 and the first three bytes of the time, whose
// last byte is in frame 1: that date is taken at midnight, which moves the decimal year by
// under 1/365 and the declination by under 0.001 deg. A date of 0xFFFD..0xFFFF is "not
// available" (the Zeus3 iGPS of the can0-1 recording sends 0xFFFF before its fix).
DateRead read_date(n2k::Pgn pgn, const hal::CanFrame& f, std::uint16_t& days,
                   double& seconds) noexcept {
  if (f.len != 8) return DateRead::kBad;
  const std::uint8_t* d = f.data.data();
  std::size_t at = 2;
  seconds = 0.0;
  if (pgn == n2k::pgn::kGnssPositionData) {
    if ((d[0] & 0x1Fu) != 0) return DateRead::kOtherFrame;
    if (d[1] < 43) return DateRead::kBad;
    at = 3;
  } else {
    const std::uint32_t t =
        static_cast<std::uint32_t>(d[4]) | static_cast<std::uint32_t>(d[5]) << 8 |
        static_cast<std::uint32_t>(d[6]) << 16 | static_cast<std::uint32_t>(d[7]) << 24;
    if (t < 864010000u) seconds = static_cast<double>(t) * 1e-4;  // else not available
  }
  days = static_cast<std::uint16_t>(d[at] | d[at + 1] << 8);
  return days >= 0xFFFDu ? DateRead::kBad : DateRead::kOk;
}

}  // namespace

void SensorInputs::take_date(n2k::Pgn pgn, const hal::CanFrame& f, std::uint8_t source,
                             std::uint64_t rx_us, FirmwareDiagnostics& diag, Logger& log) noexcept {
  if (!trusts(board_.sources.position, source, claims_) &&
      !trusts(board_.sources.variation, source, claims_)) {
    ++diag.frames_untrusted;
    return;
  }
  std::uint16_t days = 0;
  double seconds = 0.0;
  const DateRead r = read_date(pgn, f, days, seconds);
  if (r == DateRead::kOtherFrame) return;
  double year = 0.0;
  if (r != DateRead::kOk ||
      control::decimal_year_from_days(days, seconds, year) != control::GeomagStatus::kOk) {
    ++diag.frames_rejected;
    return;
  }
  const DateSource from = pgn == n2k::pgn::kSystemTime ? DateSource::k126992 : DateSource::k129029;
  const double in_use = variation_.decimal_year();
  control::WmmModel model{};
  if (control::select_wmm_model(year, model) != control::GeomagStatus::kOk) {
    ++diag.dates_out_of_model_range;
    if (!date_range_logged_) {
      date_range_logged_ = true;
      log_event(log, rx_us,
                "magnetic variation: date %.3f from %s of address %u is outside the World "
                "Magnetic Model's %.0f-%.0f: not used, the date stays %.3f (%s)",
                year, to_string(from), source, control::kWmmFirstValid_year,
                control::kWmmLastValid_year, in_use, to_string(date_source_));
    }
    return;
  }
  // A day or more: the model is evaluated again at most once a day of bus time.
  if (std::isfinite(in_use) && std::fabs(year - in_use) < 1.0 / 366.0) return;
  log_event(log, rx_us,
            "magnetic variation: date %.3f (WMM%s) from %s of address %u, was %.3f (%s)", year,
            model == control::WmmModel::kWmm2020 ? "2020" : "2025", to_string(from), source, in_use,
            to_string(date_source_));
  date_source_ = from;
  variation_.set_decimal_year(year);
}

void SensorInputs::note_source_heading(std::size_t rank, const hal::CanFrame& f,
                                       std::uint64_t rx_us) noexcept {
  if (rank >= source_headings_.size()) return;
  n2k::VesselHeading m;
  n2k::DecodeDiagnostics quiet;  // counted once, by the path that uses the frame
  if (n2k::decode(f, m, quiet) != n2k::DecodeStatus::kOk || !m.heading_rad) return;
  const bool bus = fresh(SensorRole::kVariation, rx_us);
  const HeadingSample h = variation_.to_true(m, bus ? &values_.bus_variation_rad : nullptr);
  source_headings_[rank].heading_rad = h.heading_rad;
  source_headings_[rank].fresh.accept(rx_us);
}

double SensorInputs::heading_disagreement_rad(std::uint64_t now_us) const noexcept {
  const std::uint64_t timeout = roles_[index(SensorRole::kHeading)].timeout_us;
  double worst = 0.0;
  for (std::size_t i = 0; i < source_headings_.size(); ++i) {
    if (!source_headings_[i].fresh.fresh(now_us, timeout)) continue;
    for (std::size_t j = i + 1; j < source_headings_.size(); ++j) {
      if (!source_headings_[j].fresh.fresh(now_us, timeout)) continue;
      const double d = std::fabs(
          control::wrap_pi(source_headings_[i].heading_rad - source_headings_[j].heading_rad));
      worst = std::max(worst, d);
    }
  }
  return worst;
}

}  // namespace usv::fw
