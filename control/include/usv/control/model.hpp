#pragma once
// The risk-augmented Nomoto / Serret-Frenet model of the paper (eqs. 2-7, 12-14), with the
// corrections of docs/control.md:
//   r'       = (K delta - r) / T            first-order Nomoto (K, T)
//   psi_bar' = r                            heading error to the path tangent
//   e'       = w psi_bar + d                cross-track error; d = drift estimate (m/s)
//   U_sum'   = -xi e + w k_r p              risk state (m): lateral offset of the tracked
//                                           path; p = signed lateral repulsion (guidance)
// State x = [r, psi_bar, e, U_sum], input delta (rad, + = starboard, see angles.hpp).
// The surge speed w sits in A and in the risk column, so every gain depends on speed.
#include <cstdint>

#include "usv/control/scalar.hpp"

namespace usv::control {

enum class Discretisation : std::uint8_t {
  kEuler,          // Ad = I + A Ts (the paper's choice)
  kZeroOrderHold,  // exact for inputs held over a tick (Ad = exp(A Ts)); recommended
};

struct ModelParams {
  Scalar K;          // Nomoto gain, 1/s per rad of rudder (SL-20Y: 0.6463)
  Scalar T_s;        // Nomoto time constant, s (SL-20Y: 1.0674)
  Scalar speed_mps;  // surge speed w used in A, m/s, within [kMinSpeed_mps, kMaxSpeed_mps]
  Scalar xi_per_s;   // decay of the risk state towards the path, 1/s (>= 0)
  Scalar risk_gain;  // k_r: risk input gain (>= 0); U_sum' gets w k_r p
  Scalar Ts_s;       // sample period, s (> 0, at most 1 s)
  Discretisation discretisation;
};

inline constexpr Scalar kMinSpeed_mps = Scalar(0.3);
inline constexpr Scalar kMaxSpeed_mps = Scalar(5.0);

// x(k+1) = A x(k) + B delta(k) + D_risk p(k) + G_drift d
struct DiscreteModel {
  Mat4 A;
  Vec4 B;
  Vec4 D_risk;
  Vec4 G_drift;
};

// Continuous-time matrices of the same model (x' = Ac x + Bc delta + Dc p + Gc d).
struct ContinuousModel {
  Mat4 A;
  Vec4 B;
  Vec4 D_risk;
  Vec4 G_drift;
};

enum class ModelStatus : std::uint8_t {
  kOk,
  kNonFinite,                // a parameter is NaN or infinite
  kGainNotPositive,          // K <= 0
  kTimeConstantNotPositive,  // T <= 0
  kSpeedOutOfRange,          // speed outside [0.3, 5] m/s
  kSamplePeriodInvalid,      // Ts <= 0 or Ts > 1 s
  kXiNegative,               // xi < 0
  kRiskGainNegative,         // k_r < 0
  kBadDiscretisation,        // unknown enum value
};

[[nodiscard]] const char* to_string(ModelStatus s) noexcept;

// Validates p. Cost: a few compares. Fails with the first reason found.
[[nodiscard]] ModelStatus validate(const ModelParams& p) noexcept;

// Continuous matrices. Cost: ~20 flops. Fails like validate(); `out` untouched on failure.
[[nodiscard]] ModelStatus continuous_model(const ModelParams& p, ContinuousModel& out) noexcept;

// Discretises the model with p.discretisation. Euler: ~40 flops. Zero-order hold: the
// exponential of the 7x7 augmented matrix [A B D G; 0 0] by scaling and squaring with a
// degree-12 Taylor series (~15k flops, exact to rounding for |A Ts| < 10). Fails like
// validate(); `out` is untouched on failure. No heap.
[[nodiscard]] ModelStatus discretise(const ModelParams& p, DiscreteModel& out) noexcept;

// SL-20Y defaults (paper Table 1, Ts = 0.08 s, w = 2 m/s, xi 0.1/s, k_r 5, ZOH).
[[nodiscard]] ModelParams sl20y_default_model() noexcept;

}  // namespace usv::control
