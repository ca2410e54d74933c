#pragma once
// MpcWorkspace::solve: input checks, the bounds of this solve, the warm-start guess, the
// dispatch between the methods (kAuto's choice and rescue), the fallback, the certificate
// (primal feasibility and the KKT residual) and the warm-start memory for the next solve.
// (Included by usv/control/mpc.hpp; do not include directly.)
#include "usv/control/mpc/kernels.hpp"

namespace usv::control {

template <int Np, int Nc>
Scalar MpcWorkspace<Np, Nc>::primal_violation(const VecNc& U) const noexcept {
  // max over j of b_j - n_j' U, by move rather than by constraint index (the same
  // differences, and a maximum does not depend on the order).
  Scalar v = Scalar(0);
  for (int k = 0; k < Nc; ++k) v = std::max({v, amp_lo(k) - U(k), U(k) - amp_hi(k)});
  if (rate_on_) {
    for (int k = 1; k < Nc; ++k) {
      const Scalar dv = U(k) - U(k - 1);
      v = std::max({v, -dmax_ - dv, dv - dmax_});
    }
  }
  return v;
}

// Sequential clamping: u_k into the intersection of the amplitude box and the rate box
// around u_(k-1). Always non-empty because u_(k-1) lies in the amplitude box.
template <int Np, int Nc>
void MpcWorkspace<Np, Nc>::make_feasible(VecNc& U) const noexcept {
  for (int k = 0; k < Nc; ++k) {
    Scalar lo = amp_lo(k);
    Scalar hi = amp_hi(k);
    if (rate_on_ && k > 0) {
      lo = std::max(lo, U(k - 1) - dmax_);
      hi = std::min(hi, U(k - 1) + dmax_);
    }
    const Scalar v = std::isfinite(U(k)) ? U(k) : Scalar(0);
    U(k) = std::clamp(v, lo, hi);
  }
}

// The previous tick's active set shifted by one move (the plan moves one step ahead);
// the last move is held, so its constraints stay. The old first move's rate bound
// becomes the new first move's box (where the rate bound is folded in).
template <int Np, int Nc>
void MpcWorkspace<Np, Nc>::shifted_guess(int& count, int* ids) const noexcept {
  count = 0;
  bool used[kMU] = {};
  const int m = num_constraints();
  auto push = [&](int j) {
    if (j < 0 || j >= m || used[j] || used[j ^ 1] || count >= Nc) return;
    used[j] = true;
    ids[count++] = j;
  };
  for (int t = 0; t < prev_q_; ++t) {
    const int j = prev_active_[t];
    if (j < 2 * Nc) {
      const int k = j >> 1, side = j & 1;
      if (k >= 1) push(2 * (k - 1) + side);
      if (k == Nc - 1) push(j);
    } else {
      const int k = ((j - 2 * Nc) >> 1) + 1, side = j & 1;
      if (k >= 2)
        push(2 * Nc + 2 * (k - 2) + side);
      else
        push(side);  // u_1 - u_0 bound -> the first move's box
      if (k == Nc - 1) push(j);
    }
  }
}

template <int Np, int Nc>
SolveStatus MpcWorkspace<Np, Nc>::solve(const MpcCache<Np, Nc>& cache, const MpcInput<Np>& in,
                                        MpcSolution<Nc>& out) noexcept {
  c_ = &cache;
  ++diag_.solves;
  out.iterations = 0;
  out.kkt_residual = Scalar(0);
  out.primal_violation = Scalar(0);
  out.certified = false;
  out.fallback = false;
  out.u_prev_clamped = false;
  out.active_count = 0;
  out.multipliers.setZero();
  if (!c_->configured_) {
    ++diag_.not_configured_solves;
    out.U.setZero();
    out.u0_rad = Scalar(0);
    out.u0_unconstrained_rad = Scalar(0);
    out.fallback = true;
    out.status = SolveStatus::kNotConfigured;
    return out.status;
  }
  umax_ = c_->limits_.rudder_limit_rad;
  rate_on_ = c_->limits_.rudder_rate_limit_radps > Scalar(0);
  dmax_ = rate_on_ ? c_->limits_.rudder_rate_limit_radps * c_->params_.Ts_s : Scalar(0);
  const bool uprev_ok = std::isfinite(in.u_prev_rad);
  if (!detail::all_finite(in.x0) || !detail::all_finite(in.risk) || !std::isfinite(in.drift_mps) ||
      (rate_on_ && !uprev_ok)) {
    ++diag_.invalid_inputs;
    // Hold the previous rudder if it is usable (clamped: within both bounds), else centre.
    const Scalar hold = uprev_ok ? std::clamp(in.u_prev_rad, -umax_, umax_) : Scalar(0);
    out.U.setConstant(hold);
    out.u0_rad = hold;
    out.u0_unconstrained_rad = hold;
    out.fallback = true;
    out.status = SolveStatus::kInvalidInput;
    prev_q_ = 0;
    prev_u_valid_ = false;
    return out.status;
  }
  lb0_ = -umax_;
  ub0_ = umax_;
  if (rate_on_) {
    const Scalar up = std::clamp(in.u_prev_rad, -umax_, umax_);
    if (up != in.u_prev_rad) {
      out.u_prev_clamped = true;
      ++diag_.u_prev_clamped;
    }
    lb0_ = std::max(-umax_, up - dmax_);
    ub0_ = std::min(umax_, up + dmax_);
  }

  VecNc f, u_unc, x;
  c_->linear_term(in, f);
  detail::matvec(c_->Hinv_, f, u_unc);
  u_unc = -u_unc;
  out.u0_unconstrained_rad = u_unc(0);

  int iters = 0;
  bool ok;
  grad_valid_ = false;
  // A tick on which the state jumped (a leg switch, a position fix that jumps, the tests'
  // random states) is solved cold: the previous plan is then a poor start, from which the
  // warm start needed 2.5-3.7 times the cold start's changes at 60/10 (docs/control.md,
  // "Warm ticks").
  warm_ok_ = c_->settings_.warm_start;
  if (warm_ok_ && prev_u_valid_ &&
      (std::abs(in.x0(1) - prev_x0_(1)) > kJumpHeadingRad ||
       std::abs(in.x0(2) - prev_x0_(2)) > kJumpOffsetM)) {
    warm_ok_ = false;
    ++diag_.state_jumps;
  }
  if (c_->settings_.method == SolverMethod::kHildreth) {
    ok = solve_hildreth(u_unc, x, iters);
  } else if ((c_->settings_.method == SolverMethod::kPrimalActiveSet ||
              (c_->settings_.method == SolverMethod::kAuto && !kScalarIsFloat)) &&
             primal_pick(f, u_unc, x)) {
    ++diag_.primal_solves;
    const int block = std::min(
        c_->settings_.block_iterations < 0 ? Nc / 2 + 2 : c_->settings_.block_iterations, c_->cap_);
    ok = !rate_on_ && block > 0 && primal_block(f, u_unc, x, iters, block);
    if (!ok) {
      if (!rate_on_ && block > 0) ++diag_.block_handoffs;
      ok = solve_primal_chains(f, x, iters);
    }
    if (!ok && c_->settings_.method == SolverMethod::kAuto) {
      // Never seen in the tests; degenerate ties could make the primal method cycle. The
      // dual QR form, whose steps stay orthogonal to its active set, solves cold with a
      // fresh cap before the fallback.
      ++diag_.rescues;
      ok = solve_dual_active_set(u_unc, x, iters, nullptr, 0);
    }
  } else {
    int guess[kNcU] = {};
    int count = 0;
    if (warm_ok_ && prev_q_ > 0) shifted_guess(count, guess);
    ok = false;
    const bool range = c_->settings_.method == SolverMethod::kDualActiveSet ||
                       (c_->settings_.method == SolverMethod::kAuto && !kScalarIsFloat);
    if (range) {
      ok = solve_dual_range(u_unc, x, iters, guess, count);
      if (!ok && c_->settings_.method == SolverMethod::kAuto) {
        // The range form accumulates its steps; where rounding makes it cycle (seen once
        // on aarch64, whose compiler fuses multiply-adds, at 80/10 warm-started) the QR
        // form, whose steps stay orthogonal to the active set, solves cold with a fresh cap.
        ++diag_.rescues;
        ok = solve_dual_active_set(u_unc, x, iters, nullptr, 0);
      }
    } else {
      ok = solve_dual_active_set(u_unc, x, iters, guess, count);
    }
  }
  if (c_->settings_.method != SolverMethod::kHildreth) {  // Hildreth keeps lambda_ itself
    lambda_.setZero();
    for (int i = 0; i < q_; ++i) lambda_(active_[i]) = u_[i];
  }
  out.iterations = iters;
  const int m = num_constraints();

  if (!ok) {
    ++diag_.cap_fallbacks;
    make_feasible(x);
    out.U = x;
    out.u0_rad = x(0);
    out.primal_violation = primal_violation(x);
    out.kkt_residual = std::numeric_limits<Scalar>::infinity();
    out.fallback = true;
    out.status = SolveStatus::kIterationCapFallback;
    prev_q_ = 0;
    prev_u_valid_ = false;
    prev_lambda_.setZero();
    ++diag_.uncertified;
    return out.status;
  }

  // Certificate: primal feasibility and the KKT residual (stationarity, complementarity,
  // dual feasibility), relative to the size of the linear term.
  out.primal_violation = primal_violation(x);
  VecNc grad;
  if (grad_valid_) {
    grad = grad_;
  } else {
    detail::matvec(c_->H_, x, grad);
    grad += f;
  }
  grad_valid_ = false;
  Scalar comp = Scalar(0), dual_inf = Scalar(0);
  int active = 0;
  // An inactive constraint (lambda 0) adds nothing to any of the three terms.
  for (int j = 0; j < m; ++j) {
    const Scalar lj = lambda_(j);
    if (lj == Scalar(0)) continue;
    caxpy(j, -lj, grad);
    ++active;
    comp = std::max(comp, std::abs(lj * (cdot(j, x) - cb(j))));
    dual_inf = std::max(dual_inf, -lj);
  }
  const Scalar scale = Scalar(1) + f.cwiseAbs().maxCoeff() + c_->h_scale_ * umax_;
  out.kkt_residual = std::max({grad.cwiseAbs().maxCoeff(), comp, dual_inf}) / scale;
  out.certified = out.primal_violation <= c_->settings_.primal_tol_rad &&
                  out.kkt_residual <= c_->settings_.kkt_tol;
  if (!out.certified) ++diag_.uncertified;
  out.multipliers = lambda_;
  out.active_count = active;
  out.U = x;
  // The returned move honours both bounds even when rounding left U slightly outside.
  out.u0_rad = std::clamp(x(0), lb0_, ub0_);
  out.status = SolveStatus::kOptimal;

  // Warm-start memory for the next tick.
  if (c_->settings_.method == SolverMethod::kHildreth) {
    prev_lambda_.setZero();
    for (int j = 0; j < m; ++j) {  // shift the multipliers one move ahead
      const Scalar lj = lambda_(j);
      if (lj == Scalar(0)) continue;
      if (j < 2 * Nc) {
        const int k = j >> 1;
        if (k >= 1) prev_lambda_(j - 2) = lj;
      } else {
        const int k = ((j - 2 * Nc) >> 1) + 1;
        if (k >= 2) prev_lambda_(j - 2) = lj;
      }
    }
    prev_q_ = 0;
  } else {
    prev_q_ = q_;
    for (int i = 0; i < q_; ++i) prev_active_[i] = active_[i];
  }
  prev_U_ = x;
  prev_x0_ = in.x0;
  prev_u_valid_ = true;
  return out.status;
}

}  // namespace usv::control
