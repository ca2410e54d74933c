#include "usv/fw/identify_manoeuvre.hpp"

#include <cmath>
#include <cstdio>

#include "usv/control/angles.hpp"

namespace usv::fw {
namespace {

int lowest_bit(std::uint32_t bits) noexcept {
  for (int i = 0; i < 32; ++i) {
    if ((bits & (1u << static_cast<unsigned>(i))) != 0) return i;
  }
  return -1;
}

}  // namespace

void IdentifyManoeuvre::start(std::uint64_t now_us, double heading_rad) noexcept {
  id_.reset();
  result_ = IdentifyResult{};
  running_ = true;
  start_us_ = now_us;
  psi0_rad_ = heading_rad;
  order_rad_ = board_.identify_rudder_rad;  // IMO: the first execution to starboard
  reversals_ = 0;
  chain_ = 0;
  last_us_ = now_us;
  speed_sum_ = 0.0;
  slow_ = false;
  ++diag_.started;
}

void IdentifyManoeuvre::end(std::uint64_t now_us, IdentifyOutcome o) noexcept {
  running_ = false;
  result_.outcome = o;
  result_.reversals = reversals_;
  result_.duration_s = static_cast<double>(now_us - start_us_) * 1e-6;
  const int samples = id_.samples();
  result_.speed_mps = samples > 0 ? speed_sum_ / samples : 0.0;
  ++diag_.ended[static_cast<std::size_t>(o)];
  ++results_;
}

void IdentifyManoeuvre::cancel(std::uint64_t now_us) noexcept {
  if (running_) end(now_us, IdentifyOutcome::kCancelled);
}

void IdentifyManoeuvre::fit(std::uint64_t now_us) noexcept {
  control::IdentifySettings s;
  s.period_s = static_cast<double>(board_.tick_period_us) * 1e-6;
  // The zig-zag's own excitation: at least 100 rows (8 s) and the rudder span it ordered.
  s.min_samples = 100;
  result_.fit = id_.solve(s);
  result_.fitted = true;
  const control::NomotoFit& f = result_.fit;
  IdentifyOutcome o = IdentifyOutcome::kIdentified;
  if (f.status != control::IdentifyStatus::kOk) {
    o = IdentifyOutcome::kPoorFit;
    result_.detail = control::to_string(f.status);
  } else if (!(f.rel_std <= kMaxRelStd)) {
    o = IdentifyOutcome::kPoorFit;
    result_.detail = "confidence too low (relative std above 0.2)";
  } else if (!(f.K_per_s <= kMaxK_per_s) || !(f.T_s <= kMaxT_s)) {
    o = IdentifyOutcome::kPoorFit;
    result_.detail = "K or T beyond a plausible hull (K <= 5 1/s, T <= 60 s)";
  }
  end(now_us, o);
}

IdentifyStep IdentifyManoeuvre::step(std::uint64_t now_us, const IdentifyInput& in) noexcept {
  IdentifyStep out;
  if (!running_) return out;
  out.ended = true;
  // Aborts, the most specific reason first: a lost sensor also raises its alarm.
  if (!in.heading_fresh || !in.rate_fresh || !in.rudder_fresh || !in.speed_fresh) {
    end(now_us, IdentifyOutcome::kSensorLost);
    return out;
  }
  if (in.alarm_bits != 0) {
    result_.alarm = lowest_bit(in.alarm_bits);
    end(now_us, IdentifyOutcome::kAlarm);
    return out;
  }
  if (!(in.clearance_m >= 0.0)) {
    end(now_us, IdentifyOutcome::kObstacle);
    return out;
  }
  if (!(in.speed_mps >= board_.identify_min_speed_mps)) {
    if (!slow_) {
      slow_ = true;
      slow_since_us_ = now_us;
    }
    if (now_us - slow_since_us_ >= kSlowHoldUs) {
      end(now_us, IdentifyOutcome::kTooSlow);
      return out;
    }
  } else {
    slow_ = false;
  }
  if (now_us - start_us_ > board_.identify_max_duration_us) {
    end(now_us, IdentifyOutcome::kDurationExceeded);
    return out;
  }
  // One row per tick: r[k+1] = a r[k] + b delta[k] + c with delta[k] the rudder over
  // [k, k+1), taken as the mean of the feedback at both ends (a servo slewing through a
  // reversal is half-way on average), and r[k-1] the instrument.
  const std::uint64_t period = board_.tick_period_us;
  const std::uint64_t gap = now_us - last_us_;
  if (chain_ > 0 && (gap + period / 10 < period || gap > period + period / 10)) {
    chain_ = 0;  // a skipped or late tick: the rows need the period between samples
    ++diag_.chain_breaks;
  }
  if (chain_ >= 2) {
    if (id_.add(r_prev_, r_k_, 0.5 * (fb_k_ + in.rudder_fb_rad), in.rate_radps)) {
      speed_sum_ += in.speed_mps;
    }
  }
  r_prev_ = r_k_;
  r_k_ = in.rate_radps;
  fb_k_ = in.rudder_fb_rad;
  if (chain_ < 2) ++chain_;
  last_us_ = now_us;
  // The zig-zag on the heading change from the start (through north as anywhere else).
  const double change = control::wrap_pi(in.heading_rad - psi0_rad_);
  if (order_rad_ > 0.0 && change >= board_.identify_heading_change_rad) {
    order_rad_ = -board_.identify_rudder_rad;
    ++reversals_;
  } else if (order_rad_ < 0.0 && change <= -board_.identify_heading_change_rad) {
    order_rad_ = board_.identify_rudder_rad;
    ++reversals_;
  }
  if (reversals_ >= kReversals) {
    fit(now_us);
    return out;
  }
  out.ended = false;
  out.rudder_order_rad = order_rad_;
  return out;
}

std::size_t identified_vessel_table(const IdentifyResult& r, double nominal_speed_mps, char* buf,
                                    std::size_t n) noexcept {
  if (buf != nullptr && n > 0) buf[0] = '\0';
  if (r.outcome != IdentifyOutcome::kIdentified || !r.fitted) return 0;
  const control::NomotoFit& f = r.fit;
  double Kn = f.K_per_s;
  double Tn = f.T_s;
  const bool scaled =
      control::nomoto_at_speed(f.K_per_s, f.T_s, r.speed_mps, nominal_speed_mps, Kn, Tn);
  const int len = std::snprintf(
      buf, n,
      "# identified by the IDENTIFY zig-zag (%d reversals, %.1f s, %d rows)\n"
      "[vessel]\n"
      "K = %.4f          # 1/s at %.2f m/s (+- %.4f, 1 sigma)\n"
      "T = %.4f          # s (+- %.4f, 1 sigma)\n"
      "speed_mps = %.2f  # the speed K and T hold at\n"
      "# rudder offset %+.2f deg (+- %.2f): the rudder reads %+.2f deg when the boat goes "
      "straight\n"
      "# residual %.3f deg/s, relative std %.3f, condition %.3g\n"
      "# The controller uses K and T unscaled at every speed of its speed table; for a boat\n"
      "# that mostly runs at %.2f m/s Nomoto's similarity (K ~ U, T ~ 1/U) gives\n"
      "# K = %.4f, T = %.4f there%s.\n",
      r.reversals, r.duration_s, f.samples, f.K_per_s, r.speed_mps, f.K_std_per_s, f.T_s, f.T_std_s,
      r.speed_mps, control::rad_to_deg(f.rudder_offset_rad),
      control::rad_to_deg(f.rudder_offset_std_rad), -control::rad_to_deg(f.rudder_offset_rad),
      f.residual_rms_degps, f.rel_std, f.condition, nominal_speed_mps, Kn, Tn,
      scaled ? "" : " (speed unknown: unscaled)");
  return len > 0 ? static_cast<std::size_t>(len) : 0;
}

}  // namespace usv::fw
