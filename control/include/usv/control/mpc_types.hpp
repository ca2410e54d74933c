#pragma once
// The MPC's settings, statuses and result types, without the solver: what a caller that
// configures or reports on an MPC (the track controller's users, the firmware, the board
// file) needs, at a fraction of mpc.hpp's compile cost. mpc.hpp includes it.
#include <cstdint>

#include "usv/control/model.hpp"
#include "usv/control/scalar.hpp"

namespace usv::control {

enum class OutputSelection : std::uint8_t {
  kTrackOffset,  // y = [r, psi_bar, e - U_sum]: the risk state shifts the tracked path (default)
  kPaperRUpsiE,  // y = [r, psi_bar, e]: the paper's reading; T = 0, risk cannot reach the rudder
};

struct MpcWeights {
  Scalar q_r = Scalar(0);    // weight on r per step
  Scalar q_psi = Scalar(0);  // weight on psi_bar per step
  Scalar q_e = Scalar(0);    // weight on e (or e - U_sum) per step
  Scalar R = Scalar(0);      // weight on every move u_k^2 (0 is refused by configure)
  Scalar H = Scalar(0);      // weight on P' H P: reported in the cost, inert for U (P is fixed)
  Scalar q_terminal_scale = Scalar(1);  // multiplies the three weights of the last step
};

struct MpcLimits {
  Scalar rudder_limit_rad;         // amplitude bound on every move (> 0)
  Scalar rudder_rate_limit_radps;  // rate bound; <= 0 means no rate constraint
};

enum class SolverMethod : std::uint8_t {
  // Double: with amplitude bounds only, the primal method (block iterations first); with
  // the rate bound, the primal chain method when sequential clamping of the unconstrained
  // optimum (or of the previous plan, warm) puts 60 % or more of the moves on a bound, else
  // the dual range-space form. A capped solve is handed to the dual QR form, cold, with a
  // fresh cap. Float: the dual QR form (the range-space pivots lose cond(S) eps_float).
  kAuto,
  // Goldfarb-Idnani dual active set in range-space form: the dual matrix
  // n_i' Hs^-1 n_j of every bound is precomputed per speed, the active part is held as a
  // Cholesky factor updated per change, so a change costs O(q^2 + Nc q) with no rotation.
  kDualActiveSet,
  // The same method in null-space form (J = L^-T, QR of J' N by Givens rotations):
  // O(Nc^2) per change, more robust to near-dependent bounds; kept as a cross-check.
  kDualActiveSetQR,
  // Primal active set on chains of rate-linked moves: the reduced Hessian has one row per
  // free chain, so saturated solutions (few free chains) cost O(Nc^2) per change. With
  // amplitude bounds only it is preceded by block (primal-dual active-set) iterations,
  // which correct every wrong bound at once (MpcSettings::block_iterations).
  kPrimalActiveSet,
  kHildreth,  // plain Hildreth coordinate ascent on the dual (the paper's reference, slow)
};

struct MpcSettings {
  SolverMethod method = SolverMethod::kAuto;
  // Active-set changes (adds + drops) before the fallback; <= 0 selects the default
  // kDefaultIterationCap(Nc) (see docs/control.md for why it is never reached in tests).
  int max_iterations = 0;
  int hildreth_max_sweeps = 2000;
  // Primal method, amplitude bounds only: block iterations before the one-at-a-time
  // changes take over; < 0 selects the default Nc / 2 + 2, 0 turns them off. Each counts
  // as one change towards max_iterations.
  int block_iterations = -1;
  // Start from the previous solve's plan (or active set), except where the state jumped
  // since it (MpcWorkspace: a leg switch, a position fix that jumps).
  bool warm_start = true;
  Scalar speed_step_mps = Scalar(0.1);  // update_speed() recomputes beyond this change
  Scalar kkt_tol = kScalarIsFloat ? Scalar(2e-4) : Scalar(1e-9);         // certificate
  Scalar primal_tol_rad = kScalarIsFloat ? Scalar(2e-5) : Scalar(1e-9);  // certificate
};

enum class MpcStatus : std::uint8_t {
  kOk,
  kModelInvalid,     // see model_status()
  kWeightsInvalid,   // a weight negative / non-finite, or R <= 0 with Q = 0
  kLimitsInvalid,    // rudder limit <= 0 or non-finite, rate non-finite
  kSettingsInvalid,  // non-positive step, tolerance, or sweeps
  kHessianNotPositiveDefinite,
  kNotConfigured,
  kSpeedInvalid,  // non-finite speed given to update_speed (configuration kept)
  kSpeedClamped,  // speed outside [0.3, 5] m/s: configured at the nearest bound
};

enum class SolveStatus : std::uint8_t {
  kOptimal,               // the QP optimum (see certified for the certificate)
  kIterationCapFallback,  // cap hit: u0 is a feasible fallback (fallback = true)
  kInvalidInput,          // non-finite input: u0 holds the (clamped) previous rudder or 0
  kNotConfigured,         // configure() never succeeded: u0 = 0
};

[[nodiscard]] const char* to_string(OutputSelection s) noexcept;
[[nodiscard]] const char* to_string(MpcStatus s) noexcept;
[[nodiscard]] const char* to_string(SolveStatus s) noexcept;

template <int Np>
struct MpcInput {
  StateVec x0 = StateVec::Zero();
  Eigen::Matrix<Scalar, Np, 1> risk = Eigen::Matrix<Scalar, Np, 1>::Zero();  // p_0..p_(Np-1)
  Scalar drift_mps = Scalar(0);
  Scalar u_prev_rad = Scalar(0);  // measured or last commanded rudder (rate bound only)
};

// Number of one-sided constraints: 2 amplitude bounds per move, 2 rate bounds per move
// after the first (the first move's rate bound is folded into its amplitude box).
constexpr int mpc_num_constraints(int nc) { return 4 * nc - 2; }

template <int Nc>
struct MpcSolution {
  Eigen::Matrix<Scalar, Nc, 1> U = Eigen::Matrix<Scalar, Nc, 1>::Zero();
  Scalar u0_rad = Scalar(0);  // always finite, within the amplitude and rate bounds
  SolveStatus status = SolveStatus::kNotConfigured;
  int iterations = 0;                   // active-set changes (or Hildreth sweeps)
  Scalar kkt_residual = Scalar(0);      // relative, see docs/control.md
  Scalar primal_violation = Scalar(0);  // rad, max bound violation of U
  bool certified = false;               // both above below MpcSettings tolerances
  bool fallback = false;                // u0 is not the QP optimum (cap hit or invalid input)
  bool u_prev_clamped = false;          // u_prev was outside the amplitude bound and was clamped
  int active_count = 0;
  // Multipliers of the one-sided constraints, ordered: for k = 0..Nc-1 (u_k >= lb_k,
  // u_k <= ub_k), then for k = 1..Nc-1 (u_k - u_(k-1) >= -rate Ts, <= rate Ts).
  Eigen::Matrix<Scalar, mpc_num_constraints(Nc), 1> multipliers =
      Eigen::Matrix<Scalar, mpc_num_constraints(Nc), 1>::Zero();
  Scalar u0_unconstrained_rad = Scalar(0);  // the explicit-gain move, for comparison
};

// Non-fatal faults and events; counters only grow.
struct MpcDiagnostics {
  std::uint32_t solves = 0;
  std::uint32_t cap_fallbacks = 0;
  std::uint32_t primal_solves = 0;  // solves by the primal chain method (kAuto's choice or set)
  std::uint32_t rescues = 0;        // kAuto: the chosen method hit the cap, the QR form solved cold
  std::uint32_t block_handoffs = 0;  // block iterations did not settle; one-at-a-time finished
  std::uint32_t state_jumps = 0;     // warm start on, but the state jumped: solved cold
  std::uint32_t invalid_inputs = 0;
  std::uint32_t not_configured_solves = 0;
  std::uint32_t uncertified = 0;
  std::uint32_t u_prev_clamped = 0;
  std::uint32_t infeasible_detected = 0;  // cannot happen with u_prev clamped; counted anyway
  std::uint32_t speed_recomputes = 0;
  std::uint32_t speed_clamped = 0;
  std::uint32_t speed_invalid = 0;
  std::uint32_t configure_failures = 0;
};

// Default cap on active-set changes. Each full step adds one constraint and each partial
// step drops one; the cold start from the unconstrained optimum with every bound active
// needs about Nc adds, and the tests observe at most ~2 Nc changes (docs/control.md).
constexpr int kDefaultIterationCap(int nc) { return 8 * nc + 16; }

}  // namespace usv::control
