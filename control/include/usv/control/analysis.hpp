#pragma once
// Analysis of the model and of the unconstrained receding-horizon law (paper section 3.3,
// corrected by paper-notes.md items 2 and 3):
//   - poles and zeros of G(s) = C (sI - A)^-1 B for a 1x4 output row C (the paper's
//     "C = [1 1 1 1]" read as a scalar output y = r + psi_bar + e + U_sum);
//   - closed-loop eigenvalues of x+ = (Ad - Bd Kx) x, Kx = the explicit gain on the state
//     (the cost weights u, not its increment, so no input augmentation is needed);
//   - check_closed_loop_stable(), which the firmware calls at start-up (and after a speed
//     change if it wants) to reject a configuration whose unconstrained loop is unstable.
// Computed in double whatever Scalar is (start-up only). No heap (fixed-size Eigen).
#include <complex>
#include <cstdint>

#include "usv/control/model.hpp"
#include "usv/control/mpc.hpp"
#include "usv/control/scalar.hpp"

namespace usv::control {

enum class AnalysisStatus : std::uint8_t {
  kOk,
  kModelInvalid,   // model parameters rejected (see validate())
  kNotConfigured,  // the Mpc given was never configured
  kUnstable,       // a closed-loop eigenvalue at or outside the allowed radius
  kEigenFailed,    // the eigenvalue iteration did not converge
  kZeroOutput,     // C = 0: no transfer function
};

[[nodiscard]] const char* to_string(AnalysisStatus s) noexcept;

struct PolesZeros {
  std::complex<double> poles[kNx];
  int num_poles = 0;
  std::complex<double> zeros[kNx - 1];
  int num_zeros = 0;
  int cancelled = 0;            // pole-zero pairs at the origin removed (minimal transfer function)
  double gain = 0.0;            // leading numerator coefficient (the denominator is monic)
  double num_coeffs[kNx] = {};  // numerator after cancellation, highest degree first
  double den_coeffs[kNx + 1] = {};  // det(sI - A) before cancellation, monic, highest first
};

// Poles and zeros of the rudder -> C x transfer function of the continuous model.
// Cost: one 4x4 Faddeev-LeVerrier and two eigenvalue problems of size <= 4 (~5k flops).
// Fails: kModelInvalid, kZeroOutput (numerator identically zero), kEigenFailed.
[[nodiscard]] AnalysisStatus poles_zeros(const ModelParams& params, const Row4& C,
                                         PolesZeros& out) noexcept;

struct ClosedLoopReport {
  std::complex<double> eigenvalues[kNx];
  double spectral_radius = 0.0;     // over the modes that are checked
  double max_radius = 0.0;          // the limit used
  bool risk_mode_excluded = false;  // kPaperRUpsiE: U_sum neither observed nor fed back
  const char* reason = "";          // human-readable verdict
};

// Eigenvalues of Ad - Bd Kx. Cost: one 4x4 eigenvalue problem.
[[nodiscard]] AnalysisStatus closed_loop_eigenvalues(const DiscreteModel& m, const Row4& Kx,
                                                     std::complex<double> (&eig)[kNx]) noexcept;

// Stable when every checked eigenvalue has modulus < max_radius (default 1 - 1e-9: the
// risk state's own decay 1 - xi Ts must be strictly inside the unit circle, i.e. xi > 0
// with the default output selection). With kPaperRUpsiE the U_sum mode (eigenvalue 1,
// an integrator of e that nothing reads) is excluded and reported. Fails: kUnstable
// (reason says which mode), kEigenFailed.
[[nodiscard]] AnalysisStatus check_closed_loop_stable(const DiscreteModel& m, const Row4& Kx,
                                                      OutputSelection selection,
                                                      ClosedLoopReport& report,
                                                      double max_radius = 1.0 - 1e-9) noexcept;

// The same for a configured MpcCache or Mpc (its model, gain and output selection).
template <int Np, int Nc>
[[nodiscard]] AnalysisStatus check_closed_loop_stable(const MpcCache<Np, Nc>& mpc,
                                                      ClosedLoopReport& report,
                                                      double max_radius = 1.0 - 1e-9) noexcept {
  if (!mpc.configured()) {
    report.reason = "MPC not configured";
    return AnalysisStatus::kNotConfigured;
  }
  return check_closed_loop_stable(mpc.discrete_model(), mpc.gain_x(), mpc.output_selection(),
                                  report, max_radius);
}

// Checks the closed loop at n_speeds speeds spread over [0.3, 5] m/s by reconfiguring
// `scratch` (an Mpc the caller owns, since it is large) with the given configuration.
// Cost: n_speeds configure() calls. Returns the first failure (worst_speed_mps set).
template <int Np, int Nc>
[[nodiscard]] AnalysisStatus check_closed_loop_stable_over_speeds(
    Mpc<Np, Nc>& scratch, const ModelParams& params, const MpcWeights& weights,
    const MpcLimits& limits, OutputSelection selection, int n_speeds, ClosedLoopReport& report,
    Scalar& worst_speed_mps, double max_radius = 1.0 - 1e-9) noexcept {
  double worst = -1.0;
  worst_speed_mps = params.speed_mps;
  const int n = n_speeds < 2 ? 2 : n_speeds;
  for (int i = 0; i < n; ++i) {
    ModelParams p = params;
    p.speed_mps = kMinSpeed_mps + (kMaxSpeed_mps - kMinSpeed_mps) * static_cast<Scalar>(i) /
                                      static_cast<Scalar>(n - 1);
    if (scratch.configure(p, weights, limits, selection) != MpcStatus::kOk) {
      report.reason = "configuration rejected at a speed of the range";
      worst_speed_mps = p.speed_mps;
      return AnalysisStatus::kModelInvalid;
    }
    ClosedLoopReport r;
    const AnalysisStatus s = check_closed_loop_stable(scratch, r, max_radius);
    if (s != AnalysisStatus::kOk) {
      report = r;
      worst_speed_mps = p.speed_mps;
      return s;
    }
    if (r.spectral_radius > worst) {
      worst = r.spectral_radius;
      report = r;
      worst_speed_mps = p.speed_mps;
    }
  }
  return AnalysisStatus::kOk;
}

}  // namespace usv::control
