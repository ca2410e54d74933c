#include "usv/fw/plausibility.hpp"

#include <algorithm>
#include <cmath>

#include "usv/control/angles.hpp"

namespace usv::fw {

PlausibilityLimits plausibility_limits(const BoardConfig& board) noexcept {
  PlausibilityLimits l;
  const auto noise = [](double sigma) { return std::isfinite(sigma) && sigma > 0 ? sigma : 0.0; };
  l.position_margin_m = PlausibilityLimits::kPositionMargin_m + 6.0 * noise(board.position_noise_m);
  l.heading_margin_rad = control::deg_to_rad(PlausibilityLimits::kHeadingMargin_deg +
                                             6.0 * noise(board.heading_noise_deg));
  const double model = 2.0 * board.vessel_K_per_s * board.rudder_limit_rad;
  const double floor = control::deg_to_rad(PlausibilityLimits::kMinTurnRate_degps);
  l.max_turn_rate_radps = std::isfinite(model) && model > floor ? model : floor;
  l.rate_margin_radps = control::deg_to_rad(PlausibilityLimits::kRateMargin_degps +
                                            6.0 * noise(board.rate_noise_degps));
  return l;
}

double plausible_speed_mps(double sog_mps) noexcept {
  const double from_sog = std::isfinite(sog_mps) && sog_mps > 0 ? 1.5 * sog_mps : 0.0;
  return std::max(PlausibilityLimits::kMaxSpeed_mps, from_sog);
}

double ContinuityGate::distance(double a0, double b0, double a1, double b1, Metric m) noexcept {
  if (m == Metric::kAngle) return std::fabs(control::wrap_pi(a1 - a0));
  return std::hypot(a1 - a0, b1 - b0);
}

GateVerdict ContinuityGate::check(double a, double b, std::uint64_t t_us, double bound_per_s,
                                  double margin, std::uint64_t reinit_after_us,
                                  Metric metric) noexcept {
  const auto allowed = [&](std::uint64_t since_us) {
    const double dt_s = t_us > since_us ? static_cast<double>(t_us - since_us) * 1e-6 : 0.0;
    return bound_per_s * dt_s + margin;
  };
  if (!std::isfinite(a) || !std::isfinite(b)) return GateVerdict::kRejected;
  if (!have_ || distance(a_, b_, a, b, metric) <= allowed(t_us_)) {
    have_ = true;
    a_ = a;
    b_ = b;
    t_us_ = t_us;
    run_ = false;
    return GateVerdict::kAccepted;
  }
  if (run_ && distance(run_a_, run_b_, a, b, metric) <= allowed(run_last_us_)) {
    run_a_ = a;
    run_b_ = b;
    run_last_us_ = t_us;
    if (t_us >= run_since_us_ && t_us - run_since_us_ >= reinit_after_us) {
      a_ = a;
      b_ = b;
      t_us_ = t_us;
      run_ = false;
      return GateVerdict::kReinitialised;
    }
    return GateVerdict::kRejected;
  }
  run_ = true;
  run_a_ = a;
  run_b_ = b;
  run_since_us_ = t_us;
  run_last_us_ = t_us;
  return GateVerdict::kRejected;
}

}  // namespace usv::fw
