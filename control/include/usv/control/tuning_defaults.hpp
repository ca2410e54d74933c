#pragma once
#include <cstdint>

// The controller's default tuning: ONE definition, used by the firmware's mission defaults
// (firmware/config), the control-level closed-loop tests (tests/control/guidance) and the
// simulator's scenarios that leave [controller] out. These are the values the closed-loop
// evidence in docs/guidance-and-risk.md (section 6) was measured with: scenarios 1-3 at 1, 2
// and 4 m/s, on-path obstacle, crossing vessel and cross current all pass at Np/Nc = 60/10
// with at most 16 % rudder saturation and a few rudder reversals a minute. The paper's own
// weights (Q = 100 or 200 I, R = 0.05 or 1) saturate the rudder 86-98 % of the time at
// short horizons; see docs/scenarios.md for the as-published runs.
namespace usv::control::tuning {

inline constexpr double kQr = 1.0;         // weight on yaw rate r, per step
inline constexpr double kQpsi = 10.0;      // weight on heading error psi_bar, per step
inline constexpr double kQe = 1.0;         // weight on e - U_sum (m), per step
inline constexpr double kR = 10.0;         // weight on each rudder move (rad^2)
inline constexpr double kH = 1.0;          // risk weight: changes J, never the optimal U
inline constexpr double kRiskGain = 20.0;  // k_r: lateral repulsion -> U_sum rate
inline constexpr double kXi_per_s = 0.15;  // decay of U_sum back to the path
// Capture band of the cross-track error the MPC is given (TrackControllerConfig::capture_m,
// m): beyond it the approach is the one from 4 m. Without it a hull with 40 % of the
// model's rudder authority (K/T) hunts at full rudder after an 8 m offset; with it every
// first-order hull of K 0.4-1.1 /s, T 0.5-2 s settles (docs/guidance-and-risk.md, 6.2).
inline constexpr double kCapture_m = 4.0;
// The control tick: the one definition of the period. The firmware's scheduler, replay
// grid and board check, the simulator's lock-step clock and every Ts default derive from
// it. The controller's horizons and precomputed gains are built for this period only.
inline constexpr std::uint64_t kTickPeriod_us = 80000;
// Exact: 80000 / 1e6 is correctly rounded, so this is the double nearest 0.08.
inline constexpr double kTs_s = static_cast<double>(kTickPeriod_us) / 1e6;

}  // namespace usv::control::tuning
