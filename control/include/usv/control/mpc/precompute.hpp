#pragma once
// The precompute: everything of one configuration that does not change between ticks
// (MpcCache::configure), the model-only operations on a cache (explicit_control, predict),
// the cost from the prediction matrices, and Mpc's configuration and speed following.
// (Included by usv/control/mpc.hpp; do not include directly.)

namespace usv::control {

template <int Np, int Nc>
MpcStatus MpcCache<Np, Nc>::configure(const ModelParams& params, const MpcWeights& w,
                                      const MpcLimits& limits, OutputSelection selection,
                                      const MpcSettings& settings,
                                      MpcPrediction<Np, Nc>& report) noexcept {
  const ModelStatus ms = validate(params);
  if (ms != ModelStatus::kOk) {
    model_status_ = ms;
    return MpcStatus::kModelInvalid;
  }
  const Scalar wv[] = {w.q_r, w.q_psi, w.q_e, w.R, w.H, w.q_terminal_scale};
  for (Scalar v : wv)
    if (!std::isfinite(v) || v < Scalar(0)) return MpcStatus::kWeightsInvalid;
  if (w.R <= Scalar(0) && w.q_r + w.q_psi + w.q_e <= Scalar(0)) return MpcStatus::kWeightsInvalid;
  if (!std::isfinite(limits.rudder_limit_rad) || limits.rudder_limit_rad <= Scalar(0) ||
      !std::isfinite(limits.rudder_rate_limit_radps))
    return MpcStatus::kLimitsInvalid;
  if (selection != OutputSelection::kTrackOffset && selection != OutputSelection::kPaperRUpsiE)
    return MpcStatus::kSettingsInvalid;
  if (!(settings.speed_step_mps > Scalar(0)) || !(settings.kkt_tol > Scalar(0)) ||
      !(settings.primal_tol_rad > Scalar(0)) || settings.hildreth_max_sweeps <= 0 ||
      (settings.method != SolverMethod::kDualActiveSetQR &&
       settings.method != SolverMethod::kPrimalActiveSet &&
       settings.method != SolverMethod::kDualActiveSet && settings.method != SolverMethod::kAuto &&
       settings.method != SolverMethod::kHildreth))
    return MpcStatus::kSettingsInvalid;

  DiscreteModel m{};
  const ModelStatus ds = discretise(params, m);
  if (ds != ModelStatus::kOk) {
    model_status_ = ds;
    return MpcStatus::kModelInvalid;
  }

  OutputMatrix C = OutputMatrix::Zero();
  C(0, 0) = Scalar(1);
  C(1, 1) = Scalar(1);
  C(2, 2) = Scalar(1);
  if (selection == OutputSelection::kTrackOffset) C(2, 3) = Scalar(-1);

  // Markov parameters C Ad^m {B, D, G} and C Ad^(m+1) for F.
  Eigen::Matrix<Scalar, kNy, Np> cb, cg;
  Markov cd;
  Eigen::Matrix<Scalar, kNy, kNx> CA = C;  // C Ad^m
  for (int mm = 0; mm < Np; ++mm) {
    cb.col(mm).noalias() = CA * m.B;
    cd.col(mm).noalias() = CA * m.D_risk;
    cg.col(mm).noalias() = CA * m.G_drift;
    const Eigen::Matrix<Scalar, kNy, kNx> next = CA * m.A;
    CA = next;
    report.F_.template block<kNy, kNx>(kNy * mm, 0) = CA;
  }
  // Phi: block (i, j) = C Ad^(i-1-j) B for j < Nc-1; the held last move sums the tail.
  report.Phi_.setZero();
  report.g_.setZero();
  for (int i = 1; i <= Np; ++i) {
    const int r0 = kNy * (i - 1);
    for (int j = 0; j < Nc - 1 && j < i; ++j)
      report.Phi_.template block<kNy, 1>(r0, j) = cb.col(i - 1 - j);
    Eigen::Matrix<Scalar, kNy, 1> acc = Eigen::Matrix<Scalar, kNy, 1>::Zero();
    for (int mm = 0; mm <= i - Nc; ++mm) acc += cb.col(mm);
    report.Phi_.template block<kNy, 1>(r0, Nc - 1) = acc;
    Eigen::Matrix<Scalar, kNy, 1> accg = Eigen::Matrix<Scalar, kNy, 1>::Zero();
    for (int mm = 0; mm < i; ++mm) accg += cg.col(mm);
    report.g_.template segment<kNy>(r0) = accg;
  }
  report.cd_ = cd;
  for (int i = 0; i < Np; ++i) {
    const Scalar sc = (i == Np - 1) ? w.q_terminal_scale : Scalar(1);
    report.qdiag_(kNy * i + 0) = w.q_r * sc;
    report.qdiag_(kNy * i + 1) = w.q_psi * sc;
    report.qdiag_(kNy * i + 2) = w.q_e * sc;
  }
  report.r_weight_ = w.R;

  // E = Phi' Q Phi + R I; Hs = 2 E.
  MatNc E = MatNc::Zero();
  for (int a = 0; a < Nc; ++a)
    for (int b = a; b < Nc; ++b) {
      Scalar s = Scalar(0);
      for (int r = 0; r < kNY; ++r) s += report.Phi_(r, a) * report.qdiag_(r) * report.Phi_(r, b);
      E(a, b) = s;
      E(b, a) = s;
    }
  E.diagonal().array() += w.R;
  const MatNc H = Scalar(2) * E;
  // Cholesky Hs = L L', L^-1 and Hs^-1 = L^-T L^-1 by plain loops: Eigen's blocked
  // triangular solve and GEMM take a heap workspace where alloca is missing (bare metal).
  MatNc L = MatNc::Zero();
  for (int j = 0; j < Nc; ++j) {
    Scalar d = H(j, j);
    for (int k = 0; k < j; ++k) d -= L(j, k) * L(j, k);
    if (!(d > Scalar(0)) || !std::isfinite(d)) return MpcStatus::kHessianNotPositiveDefinite;
    L(j, j) = std::sqrt(d);
    for (int i = j + 1; i < Nc; ++i) {
      Scalar v = H(i, j);
      for (int k = 0; k < j; ++k) v -= L(i, k) * L(j, k);
      L(i, j) = v / L(j, j);
    }
  }
  // Past the last check: from here on the cache is overwritten (the configuration is kept
  // whole on every failure above).
  H_ = H;
  MatNc Linv = MatNc::Zero();
  for (int c = 0; c < Nc; ++c) {
    Linv(c, c) = Scalar(1) / L(c, c);
    for (int i = c + 1; i < Nc; ++i) {
      Scalar v = Scalar(0);
      for (int k = c; k < i; ++k) v -= L(i, k) * Linv(k, c);
      Linv(i, c) = v / L(i, i);
    }
  }
  J0_ = Linv.transpose();
  for (int a = 0; a < Nc; ++a)
    for (int b = a; b < Nc; ++b) {
      Scalar v = Scalar(0);
      for (int k = std::max(a, b); k < Nc; ++k) v += Linv(k, a) * Linv(k, b);
      Hinv_(a, b) = v;
      Hinv_(b, a) = v;
    }

  // Linear-term maps f = 2 Phi'Q (F x0 + T P + g d).
  Sx_.setZero();
  Sp_.setZero();
  Sd_.setZero();
  for (int a = 0; a < Nc; ++a) {
    for (int r = 0; r < kNY; ++r) {
      const Scalar pq = Scalar(2) * report.Phi_(r, a) * report.qdiag_(r);
      if (pq == Scalar(0)) continue;
      Sx_.row(a) += pq * report.F_.row(r);
      Sd_(a) += pq * report.g_(r);
      const int i = r / kNy, o = r % kNy;  // output o of step i+1
      for (int c = 0; c <= i; ++c) Sp_(a, c) += pq * cd(o, i - c);
    }
  }
  // Explicit gain row: first row of E^-1 Phi'Q = first row of 2 Hs^-1 Phi'Q.
  for (int r = 0; r < kNY; ++r) {
    Scalar s = Scalar(0);
    for (int a = 0; a < Nc; ++a) s += Hinv_(0, a) * report.Phi_(r, a);
    report.gain_row_(r) = Scalar(2) * s * report.qdiag_(r);
  }
  // Plain loops: Eigen's row-vector GEMV trips a GCC 12 -Waggressive-loop-optimizations
  // false positive in float Release builds.
  gain_x_.setZero();
  gain_p_.setZero();
  gain_d_ = Scalar(0);
  for (int a = 0; a < Nc; ++a) {
    const Scalar h = Hinv_(0, a);
    for (int c = 0; c < kNx; ++c) gain_x_(c) += h * Sx_(a, c);
    for (int c = 0; c < Np; ++c) gain_p_(c) += h * Sp_(a, c);
    gain_d_ += h * Sd_(a);
  }

  // The dual matrix over all constraints, P(i, j) = n_i' Hs^-1 n_j, and Hs^-1 n_j.
  // Even constraints only (see dual_entry).
  for (int i = 0; i < kM; i += 2) {
    VecNc ni = VecNc::Zero(), hn;
    Base::constraint_axpy(i, Scalar(1), ni);
    hn.noalias() = Hinv_ * ni;
    HN_half_.col(i >> 1) = hn;
    for (int j = 0; j < kM; j += 2) P_half_(i >> 1, j >> 1) = Base::constraint_dot(j, hn);
  }
  h_scale_ = H_.cwiseAbs().maxCoeff();
  Hcum_.col(0).setZero();
  for (int j = 0; j < Nc; ++j) Hcum_.col(j + 1) = Hcum_.col(j) + H_.col(j);

  params_ = params;
  model_status_ = ModelStatus::kOk;
  weights_ = w;
  limits_ = limits;
  settings_ = settings;
  selection_ = selection;
  cap_ = settings.max_iterations > 0 ? settings.max_iterations : kDefaultIterationCap(Nc);
  model_ = m;
  C_ = C;
  configured_ = true;
  return MpcStatus::kOk;
}

template <int Np, int Nc>
Scalar MpcCache<Np, Nc>::explicit_control(const MpcInput<Np>& in) const noexcept {
  if (!configured_) return Scalar(0);
  return -(gain_x_.dot(in.x0) + gain_p_.dot(in.risk) + gain_d_ * in.drift_mps);
}

template <int Np, int Nc>
void MpcCache<Np, Nc>::predict(const StateVec& x0, const VecNc& U, const VecNp& risk,
                               Scalar drift_mps, StatePred& x_pred) const noexcept {
  StateVec x = x0;
  for (int k = 0; k < Np; ++k) {
    const Scalar u = U(k < Nc ? k : Nc - 1);
    StateVec xn;
    xn.noalias() = model_.A * x;
    xn += model_.B * u + model_.D_risk * risk(k) + model_.G_drift * drift_mps;
    x = xn;
    x_pred.col(k) = x;
  }
}

template <int Np, int Nc>
Scalar MpcPrediction<Np, Nc>::cost(const MpcInput<Np>& in, const VecNc& U) const noexcept {
  Scalar J = r_weight_ * U.squaredNorm();
  for (int i = 0; i < kNY; ++i) {
    Scalar y = F_.row(i).dot(in.x0) + Phi_.row(i).dot(U) + g_(i) * in.drift_mps;
    const int st = i / kNy, o = i % kNy;
    for (int c = 0; c <= st; ++c) y += cd_(o, st - c) * in.risk(c);
    J += qdiag_(i) * y * y;
  }
  return J;
}

template <int Np, int Nc>
MpcStatus Mpc<Np, Nc>::configure(const ModelParams& params, const MpcWeights& weights,
                                 const MpcLimits& limits, OutputSelection selection) noexcept {
  return configure(params, weights, limits, selection, this->settings());
}

template <int Np, int Nc>
MpcStatus Mpc<Np, Nc>::configure(const ModelParams& params, const MpcWeights& weights,
                                 const MpcLimits& limits, OutputSelection selection,
                                 const MpcSettings& settings) noexcept {
  const MpcStatus s = Cache::configure(params, weights, limits, selection, settings, pred_);
  if (s != MpcStatus::kOk) {
    ++ws_.diag_.configure_failures;
    return s;
  }
  ws_.reset_warm_start();
  return s;
}

template <int Np, int Nc>
MpcStatus Mpc<Np, Nc>::update_speed(Scalar speed_mps, bool& recomputed) noexcept {
  recomputed = false;
  if (!this->configured()) return MpcStatus::kNotConfigured;
  if (!std::isfinite(speed_mps)) {
    ++ws_.diag_.speed_invalid;
    return MpcStatus::kSpeedInvalid;
  }
  const Scalar v = std::clamp(speed_mps, kMinSpeed_mps, kMaxSpeed_mps);
  const bool clamped = v != speed_mps;
  if (clamped) ++ws_.diag_.speed_clamped;
  // At a range bound, recompute as soon as the clamped speed differs at all, so a gain
  // for another speed is never kept just because the step was not exceeded.
  const Scalar diff = std::abs(v - this->configured_speed_mps());
  if (diff > this->settings().speed_step_mps || (clamped && diff > Scalar(0))) {
    ModelParams p = this->model_params();
    p.speed_mps = v;
    const MpcStatus s =
        configure(p, this->weights(), this->limits(), this->output_selection(), this->settings());
    if (s != MpcStatus::kOk) return s;
    recomputed = true;
    ++ws_.diag_.speed_recomputes;
  }
  return clamped ? MpcStatus::kSpeedClamped : MpcStatus::kOk;
}

}  // namespace usv::control
