#include "usv/fw/identify_log.hpp"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>
#include <vector>

#include "usv/n2k/can_id.hpp"
#include "usv/n2k/candump_log.hpp"
#include "usv/n2k/messages.hpp"
#include "usv/n2k/pgns.hpp"

namespace usv::fw {
namespace {

constexpr double kRadToDeg = 57.29577951308232;
constexpr double kPi = 3.14159265358979323846;
constexpr n2k::Pgn kSpeedWater = 128259;  // no decoder in hal/nmea2000: bytes 1-2, 0.01 m/s

struct Sample {
  double t_s;
  double v;
};

// Linear interpolation at t; NaN outside the series or across a gap > max_gap_s. `hint`
// walks forward with t (the grid is increasing), so a whole resampling is O(n).
double interp(const std::vector<Sample>& x, double t, double max_gap_s, std::size_t& hint) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (x.empty() || t < x.front().t_s || t > x.back().t_s) return nan;
  while (hint + 1 < x.size() && x[hint + 1].t_s < t) ++hint;
  if (hint + 1 >= x.size()) return x.back().t_s == t ? x.back().v : nan;
  const Sample& a = x[hint];
  const Sample& b = x[hint + 1];
  if (b.t_s - a.t_s > max_gap_s) return nan;
  if (b.t_s <= a.t_s) return b.v;
  return a.v + (b.v - a.v) * (t - a.t_s) / (b.t_s - a.t_s);
}

// The first source of a PGN is the one used; others are ignored (two gyros disagree).
bool from_source(std::optional<std::uint8_t>& chosen, std::uint8_t src) {
  if (!chosen) chosen = src;
  return *chosen == src;
}

// printf into a std::string; the format is checked at each call site by the attribute.
__attribute__((format(printf, 1, 2))) std::string fmt(const char* f, ...) {
  char buf[320];
  va_list ap;
  va_start(ap, f);
  std::vsnprintf(buf, sizeof buf, f, ap);
  va_end(ap);
  return buf;
}

}  // namespace

IdentifyLogResult identify_from_candump(std::istream& in, const IdentifyLogSettings& s) {
  IdentifyLogResult res;
  std::vector<Sample> rate, heading, rudder, sog, stw;
  std::optional<std::uint8_t> src_rate, src_hdg, src_rud, src_sog, src_stw;
  std::optional<std::uint8_t> rudder_instance;
  n2k::DecodeDiagnostics diag{};
  std::string line;
  double t0 = std::numeric_limits<double>::quiet_NaN();
  while (std::getline(in, line)) {
    ++res.lines;
    n2k::CandumpRecord rec;
    const n2k::CandumpStatus st = n2k::parse_candump_line(line, rec);
    if (st == n2k::CandumpStatus::kSkip) continue;
    if (st != n2k::CandumpStatus::kOk) {
      ++res.bad_lines;
      continue;
    }
    ++res.frames;
    const double t = static_cast<double>(rec.timestamp_us) * 1e-6;
    if (std::isnan(t0)) t0 = t;
    const n2k::CanId id = n2k::parse_id(rec.frame.id);
    const hal::CanFrame& f = rec.frame;
    switch (id.pgn) {
      case n2k::pgn::kRateOfTurn: {
        n2k::RateOfTurn m;
        if (n2k::decode(f, m, diag) != n2k::DecodeStatus::kOk) {
          ++res.decode_errors;
        } else if (m.rate_radps && from_source(src_rate, id.source)) {
          rate.push_back({t - t0, *m.rate_radps});
        }
        break;
      }
      case n2k::pgn::kVesselHeading: {
        n2k::VesselHeading m;
        if (n2k::decode(f, m, diag) != n2k::DecodeStatus::kOk) {
          ++res.decode_errors;
        } else if (m.heading_rad && from_source(src_hdg, id.source)) {
          double h = *m.heading_rad;
          if (!heading.empty()) {  // unwrap: differences stay within +-pi
            const double prev = heading.back().v;
            h = prev + std::remainder(h - prev, 2.0 * kPi);
          }
          heading.push_back({t - t0, h});
        }
        break;
      }
      case n2k::pgn::kRudder: {
        n2k::Rudder m;
        if (n2k::decode(f, m, diag) != n2k::DecodeStatus::kOk) {
          ++res.decode_errors;
        } else if (m.position_rad && from_source(src_rud, id.source)) {
          const std::uint8_t inst = m.instance.value_or(0);
          if (!rudder_instance) rudder_instance = inst;
          if (*rudder_instance == inst) rudder.push_back({t - t0, *m.position_rad});
        }
        break;
      }
      case n2k::pgn::kCogSogRapid: {
        n2k::CogSogRapid m;
        if (n2k::decode(f, m, diag) != n2k::DecodeStatus::kOk) {
          ++res.decode_errors;
        } else if (m.sog_mps && from_source(src_sog, id.source)) {
          sog.push_back({t - t0, *m.sog_mps});
        }
        break;
      }
      case kSpeedWater: {
        if (f.len < 3) {
          ++res.decode_errors;
          break;
        }
        const unsigned raw =
            static_cast<unsigned>(f.data[1]) | (static_cast<unsigned>(f.data[2]) << 8u);
        if (raw < 0xFFFDu && from_source(src_stw, id.source)) {
          stw.push_back({t - t0, static_cast<double>(raw) * 0.01});
        }
        break;
      }
      default:
        break;
    }
  }

  res.rate_from_heading = rate.empty();
  if (rate.empty() && heading.size() < 2) {
    res.status = IdentifyLogStatus::kNoRate;
    res.message = "no rate of turn: neither 127251 nor 127250 heading in the log";
    return res;
  }
  if (rudder.empty()) {
    res.status = IdentifyLogStatus::kNoRudder;
    res.message = "no rudder position feedback (127245 with a position) in the log";
    return res;
  }
  const std::vector<Sample>& speed = sog.empty() ? stw : sog;
  if (speed.empty() && s.require_speed) {
    res.status = IdentifyLogStatus::kNoSpeed;
    res.message = "no speed (129026 SOG or 128259 speed through water) in the log";
    return res;
  }

  // Resample. Rate from heading: the central difference over one period, the mean rate
  // over [t - h/2, t + h/2].
  const double h = s.period_s;
  const std::vector<Sample>& rsrc = res.rate_from_heading ? heading : rate;
  const double t_begin = std::max(rsrc.front().t_s, rudder.front().t_s) + h;
  const double t_end = std::min(rsrc.back().t_s, rudder.back().t_s) - h;
  const auto n = t_end > t_begin ? static_cast<std::size_t>((t_end - t_begin) / h) + 1 : 0u;
  std::vector<double> gr(n), gd(n), gs(n);
  std::size_t h1 = 0, h2 = 0, h3 = 0, h4 = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const double t = t_begin + static_cast<double>(k) * h;
    if (res.rate_from_heading) {
      const double a = interp(heading, t - 0.5 * h, s.max_gap_s, h1);
      const double b = interp(heading, t + 0.5 * h, s.max_gap_s, h4);
      gr[k] = (b - a) / h;
    } else {
      gr[k] = interp(rate, t, s.max_gap_s, h1);
    }
    gd[k] = interp(rudder, t, s.max_gap_s, h2);
    gs[k] = speed.empty() ? 0.0 : interp(speed, t, s.max_gap_s, h3);
  }

  // Segments: consecutive samples with every signal, fast enough, speed within the band of
  // the segment's first sample.
  auto ok = [&](std::size_t k) {
    if (!std::isfinite(gr[k]) || !std::isfinite(gd[k])) return false;
    if (!s.require_speed) return true;
    return std::isfinite(gs[k]) && gs[k] >= s.min_speed_mps;
  };
  std::size_t best_begin = 0, best_len = 0;
  bool any_fast = false;
  for (std::size_t k = 0; k < n;) {
    if (!ok(k)) {
      ++k;
      continue;
    }
    any_fast = true;
    const double ref = gs[k];
    std::size_t e = k;
    while (e < n && ok(e) && (!s.require_speed || std::fabs(gs[e] - ref) <= s.speed_band_mps)) ++e;
    ++res.segments;
    if (e - k > best_len) {
      best_len = e - k;
      best_begin = k;
    }
    k = e;
  }
  if (!any_fast) {
    res.status = IdentifyLogStatus::kTooSlow;
    res.message = fmt("no stretch above the minimum speed %.2f m/s with rate and rudder present",
                      s.min_speed_mps);
    return res;
  }

  control::NomotoIdentifier id;
  double speed_sum = 0.0;
  for (std::size_t k = best_begin + 1; k + 1 < best_begin + best_len; ++k) {
    (void)id.add(gr[k - 1], gr[k], gd[k], gr[k + 1]);
  }
  for (std::size_t k = best_begin; k < best_begin + best_len; ++k) speed_sum += gs[k];
  res.speed_mps = best_len > 0 ? speed_sum / static_cast<double>(best_len) : 0.0;
  res.segment_start_s = t_begin + static_cast<double>(best_begin) * h;
  res.segment_end_s = t_begin + static_cast<double>(best_begin + best_len) * h;
  control::IdentifySettings fs = s.fit;
  fs.period_s = h;
  res.fit = id.solve(fs);
  const control::NomotoFit& f = res.fit;
  const std::string where =
      fmt(" (%.0f samples, %.1f..%.1f s, %.2f m/s)", static_cast<double>(f.samples),
          res.segment_start_s, res.segment_end_s, res.speed_mps);
  switch (f.status) {
    case control::IdentifyStatus::kOk:
      res.status = IdentifyLogStatus::kOk;
      res.message =
          fmt("K %.4f 1/s, T %.4f s, rudder offset %+.2f deg, residual %.3f deg/s, "
              "relative std %.3f",
              f.K_per_s, f.T_s, f.rudder_offset_rad * kRadToDeg, f.residual_rms_degps, f.rel_std) +
          where;
      return res;
    case control::IdentifyStatus::kNotExcited:
      res.message =
          fmt("does not excite the dynamics: rudder %+.1f..%+.1f deg (span %.1f, needs %.1f), "
              "rate of turn std %.2f deg/s (needs %.2f)",
              f.rudder_min_rad * kRadToDeg, f.rudder_max_rad * kRadToDeg,
              (f.rudder_max_rad - f.rudder_min_rad) * kRadToDeg, fs.min_rudder_span_rad * kRadToDeg,
              f.rate_std_radps * kRadToDeg, fs.min_rate_std_radps * kRadToDeg) +
          (f.condition > 0.0 ? fmt(", condition %.3g", f.condition) : std::string()) + where;
      break;
    case control::IdentifyStatus::kPoorFit:
      res.message = fmt("fit poor: residual %.3f deg/s above %.3f (K %.4f, T %.4f)",
                        f.residual_rms_degps, fs.max_residual_rms_degps, f.K_per_s, f.T_s) +
                    where;
      break;
    case control::IdentifyStatus::kUnstableFit:
    case control::IdentifyStatus::kGainNotPositive:
      res.message =
          std::string(control::to_string(f.status)) + fmt(": a %.5f, b %.5f", f.a, f.b) + where;
      break;
    case control::IdentifyStatus::kTooFewSamples:
    case control::IdentifyStatus::kBadSettings:
      res.message = std::string(control::to_string(f.status)) + where;
      break;
  }
  res.status = IdentifyLogStatus::kFitRefused;
  return res;
}

std::string vessel_table(const IdentifyLogResult& r) {
  if (r.status != IdentifyLogStatus::kOk) return {};
  const control::NomotoFit& f = r.fit;
  std::string out = "[vessel]\n";
  out += fmt("K = %.4f                    # 1/s, identified at %.2f m/s (+- %.4f, 1 sigma)\n",
             f.K_per_s, r.speed_mps, f.K_std_per_s);
  out += fmt("T = %.4f                    # s (+- %.4f, 1 sigma)\n", f.T_s, f.T_std_s);
  if (r.speed_mps > 0.0) {
    out += fmt("speed_mps = %.2f              # the speed K and T hold at\n", r.speed_mps);
  }
  out +=
      fmt("# rudder offset %+.2f deg (+- %.2f): the rudder reads %+.2f deg when the boat "
          "goes straight\n",
          f.rudder_offset_rad * kRadToDeg, f.rudder_offset_std_rad * kRadToDeg,
          -f.rudder_offset_rad * kRadToDeg);
  out += fmt("# residual %.3f deg/s, relative std %.3f, condition %.3g, %.0f samples\n",
             f.residual_rms_degps, f.rel_std, f.condition, static_cast<double>(f.samples));
  return out;
}

int identify_main(const char* path, std::FILE* out, std::FILE* err) {
  std::ifstream file(path != nullptr ? path : "");
  if (!file) {
    std::fprintf(err, "usv-autopilot: identify: cannot open %s\n", path != nullptr ? path : "");
    return 2;
  }
  std::stringstream text;
  text << file.rdbuf();
  std::istringstream in(text.str());
  const IdentifyLogResult r = identify_from_candump(in, IdentifyLogSettings{});
  if (r.status == IdentifyLogStatus::kNoSpeed) {
    // Say also what the rest of the log holds, so a log without speed that would not have
    // identified anyway is not taken for one that only lacks a speed.
    IdentifyLogSettings s;
    s.require_speed = false;
    std::istringstream again(text.str());
    const IdentifyLogResult q = identify_from_candump(again, s);
    std::fprintf(err, "usv-autopilot: identify: %s; without a speed: %s\n", r.message.c_str(),
                 q.status == IdentifyLogStatus::kOk ? "the fit would succeed (speed unknown)"
                                                    : q.message.c_str());
    return 1;
  }
  if (r.status != IdentifyLogStatus::kOk) {
    std::fprintf(err, "usv-autopilot: identify: %s\n", r.message.c_str());
    return 1;
  }
  std::fprintf(out, "# identified from %s: %s\n%s", path, r.message.c_str(),
               vessel_table(r).c_str());
  return 0;
}

}  // namespace usv::fw
