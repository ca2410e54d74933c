#pragma once
// Drift (cross-track current) estimator: the d of e' = w sin(psi_bar) + d.
//
// A one-state disturbance observer on the cross-track error: each tick it predicts the
// next e from the kinematics (midpoint heading error over the tick) and its estimate d_hat,
// and corrects d_hat by the prediction error: d_hat += (Ts / tau) * (innovation / Ts). With e
// measured, a constant d gives a first-order error decay (1 - Ts/tau)^k, stable for
// 0 < Ts/tau < 2 (the gain is capped at 1). d_hat is bounded by max_drift_mps and by
// max_speed_fraction * w (a current faster than the boat cannot be compensated by heading).
// Innovations beyond a gate (a position jump, a leg switch) are rejected and counted.
//
// Learned on straight running: each update is weighted by exp(-(r / turn_rate_scale)^2).
// A hull that sways crabs outward in a turn (the 3-DOF plant: up to 15 deg between heading
// and course), a lateral velocity the kinematics above lack; learned as if it were a
// current, it lags the turn by tau and makes the crab angle steer the boat into a weave
// (slalom on the 3-DOF plant: 0.55 m off the path at the end, a 28 s limit cycle). A
// current is steady, so it is learned when the boat runs straight and kept through the
// turns; at 2 deg/s the update weight is 1/e. A Nomoto hull has no sway: it only learns a
// little slower while turning.
// No heap, no I/O.
#include <cmath>
#include <cstdint>

#include "usv/control/scalar.hpp"
#include "usv/control/tuning_defaults.hpp"

namespace usv::control {

struct CurrentParams {
  bool enabled = true;
  Scalar time_constant_s = Scalar(3.0);     // tau of the estimate's convergence (> 0)
  Scalar max_drift_mps = Scalar(1.5);       // |d_hat| bound
  Scalar max_speed_fraction = Scalar(0.7);  // |d_hat| <= this * w as well
  Scalar innovation_gate_m = Scalar(1.0);   // reject one-tick prediction errors beyond this
  Scalar min_speed_mps = Scalar(0.3);       // no update below this speed (kinematics poor)
  // Yaw rate at which an update's weight falls to 1/e (rad/s; 0: every update whole).
  Scalar turn_rate_scale_radps = Scalar(0.0349);
};

enum class CurrentStatus : std::uint8_t { kOk = 0, kBadParams };

struct CurrentDiagnostics {
  std::uint32_t updates = 0;
  std::uint32_t innovations_rejected = 0;
  std::uint32_t saturated = 0;  // ticks the estimate sat at its bound
};

class CurrentEstimator {
 public:
  // Cost: trivial. Fails (params kept) on non-positive tau/Ts or negative bounds.
  [[nodiscard]] CurrentStatus configure(const CurrentParams& p, Scalar Ts_s) noexcept {
    if (!(p.time_constant_s > Scalar(0)) || !(Ts_s > Scalar(0)) || !(p.max_drift_mps >= 0) ||
        !(p.max_speed_fraction >= 0) || !(p.innovation_gate_m > 0) || !std::isfinite(Ts_s) ||
        !(p.turn_rate_scale_radps >= 0) || !std::isfinite(p.turn_rate_scale_radps))
      return CurrentStatus::kBadParams;
    params_ = p;
    Ts_s_ = Ts_s;
    gain_ = Ts_s / p.time_constant_s;
    if (gain_ > Scalar(1)) gain_ = Scalar(1);
    reset();
    return CurrentStatus::kOk;
  }

  // Forgets the estimate and the pending prediction.
  void reset() noexcept {
    drift_mps_ = 0;
    have_prediction_ = false;
  }

  // Forgets only the pending prediction (the path changed, so e is now measured on another
  // leg). d_hat is kept: it is the current's component across the old leg, a fair start on
  // the new one; it re-converges within ~tau after a corner.
  void path_changed() noexcept { have_prediction_ = false; }

  // One tick with the measured e (m), heading error psi_bar (rad), yaw rate (rad/s) and
  // surge speed w (m/s); returns d_hat (m/s). Cost: one sin, one exp. Non-finite input: no
  // update.
  Scalar update(Scalar e_m, Scalar psi_bar_rad, Scalar yaw_rate_radps, Scalar speed_mps) noexcept {
    if (!params_.enabled) return drift_mps_ = 0;
    if (!std::isfinite(e_m) || !std::isfinite(psi_bar_rad) || !std::isfinite(yaw_rate_radps) ||
        !std::isfinite(speed_mps)) {
      have_prediction_ = false;
      return drift_mps_;
    }
    if (speed_mps < params_.min_speed_mps) {
      have_prediction_ = false;
      return drift_mps_;
    }
    if (have_prediction_) {
      const Scalar innovation = e_m - e_predicted_m_;
      if (std::fabs(innovation) <= params_.innovation_gate_m) {
        Scalar weight = Scalar(1);
        if (params_.turn_rate_scale_radps > Scalar(0)) {
          const Scalar q = yaw_rate_radps / params_.turn_rate_scale_radps;
          weight = std::exp(-q * q);
        }
        drift_mps_ += weight * gain_ * innovation / Ts_s_;
        ++diag_.updates;
      } else {
        ++diag_.innovations_rejected;
      }
    }
    Scalar bound = params_.max_drift_mps;
    const Scalar speed_bound = params_.max_speed_fraction * speed_mps;
    if (speed_bound < bound) bound = speed_bound;
    if (drift_mps_ > bound) {
      drift_mps_ = bound;
      ++diag_.saturated;
    } else if (drift_mps_ < -bound) {
      drift_mps_ = -bound;
      ++diag_.saturated;
    }
    const Scalar psi_mid = psi_bar_rad + Scalar(0.5) * yaw_rate_radps * Ts_s_;
    e_predicted_m_ = e_m + Ts_s_ * (speed_mps * std::sin(psi_mid) + drift_mps_);
    have_prediction_ = true;
    return drift_mps_;
  }

  [[nodiscard]] Scalar drift_mps() const noexcept { return drift_mps_; }
  [[nodiscard]] const CurrentDiagnostics& diagnostics() const noexcept { return diag_; }
  [[nodiscard]] const CurrentParams& params() const noexcept { return params_; }

 private:
  CurrentParams params_{};
  CurrentDiagnostics diag_{};
  Scalar Ts_s_ = Scalar(tuning::kTs_s);
  Scalar gain_ = Scalar(tuning::kTs_s) / Scalar(3.0);
  Scalar drift_mps_ = 0;
  Scalar e_predicted_m_ = 0;
  bool have_prediction_ = false;
};

}  // namespace usv::control
