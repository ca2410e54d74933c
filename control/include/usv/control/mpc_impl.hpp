#pragma once
// Implementation of Mpc<Np, Nc> (included by mpc.hpp; do not include directly).

namespace usv::control {

namespace detail {
// Dot product with four partial sums: breaks the add latency chain of the triangular
// solves (the order of the sums changes rounding only).
inline Scalar dot_n(const Scalar* a, const Scalar* b, int n) noexcept {
  Scalar s0 = Scalar(0), s1 = Scalar(0), s2 = Scalar(0), s3 = Scalar(0);
  int k = 0;
  for (; k + 4 <= n; k += 4) {
    s0 += a[k] * b[k];
    s1 += a[k + 1] * b[k + 1];
    s2 += a[k + 2] * b[k + 2];
    s3 += a[k + 3] * b[k + 3];
  }
  for (; k < n; ++k) s0 += a[k] * b[k];
  return (s0 + s1) + (s2 + s3);
}
// Small dense Cholesky for the primal methods: the m x m matrix's lower triangle is stored
// row-major in L with row stride ld (entry (i, j) at L[i * ld + j], j <= i) and is
// overwritten by the factor; dinv gets the reciprocal pivots (multiplications replace the
// divisions, whose latency, not the flops, bounds a factorisation this small). Cost
// m^3/6 multiply-adds. False if a pivot is not positive (not positive definite).
inline bool chol_rows(Scalar* L, int ld, int m, Scalar* dinv) noexcept {
  for (int i = 0; i < m; ++i) {
    Scalar* li = L + i * ld;
    for (int j = 0; j < i; ++j) li[j] = (li[j] - dot_n(li, L + j * ld, j)) * dinv[j];
    const Scalar s = li[i] - dot_n(li, li, i);
    if (!(s > Scalar(0))) return false;
    dinv[i] = Scalar(1) / std::sqrt(s);
  }
  return true;
}
// Solves L L' y = b in place for a factor from chol_rows. Both substitutions read L along
// rows (the backward one as column updates), so the loads are contiguous. Cost m^2.
inline void chol_solve_rows(const Scalar* L, int ld, int m, const Scalar* dinv,
                            Scalar* b) noexcept {
  for (int i = 0; i < m; ++i) b[i] = (b[i] - dot_n(L + i * ld, b, i)) * dinv[i];
  for (int i = m - 1; i >= 0; --i) {
    const Scalar bi = b[i] * dinv[i];
    b[i] = bi;
    const Scalar* li = L + i * ld;
    for (int j = 0; j < i; ++j) b[j] -= li[j] * bi;
  }
}
// chol_rows then chol_solve_rows for a size N known at compile time, fully unrolled:
// the same multiply-adds, each dot product summed in one chain instead of four partial
// sums (so the rounding differs in the last bits, well inside every test's tolerance;
// the change counts on the bench sets are identical). At the primal methods' sizes (the
// block iterations' at most Nc/2, the chain method's one row per free chain, mostly under
// 6) the loop control of the general kernels costs more than the multiply-adds
// (docs/control.md, "Small factors"). Cost N^3/6 + N^2 multiply-adds; false if a pivot is
// not positive.
template <int N, int Ld>
inline bool chol_solve_fixed(Scalar* L, Scalar* dinv, Scalar* b) noexcept {
#pragma GCC unroll 16
  for (int i = 0; i < N; ++i) {
    Scalar* li = L + i * Ld;
#pragma GCC unroll 16
    for (int j = 0; j < i; ++j) {
      const Scalar* lj = L + j * Ld;
      Scalar s = li[j];
#pragma GCC unroll 16
      for (int c = 0; c < j; ++c) s -= li[c] * lj[c];
      li[j] = s * dinv[j];
    }
    Scalar s = li[i];
#pragma GCC unroll 16
    for (int c = 0; c < i; ++c) s -= li[c] * li[c];
    if (!(s > Scalar(0))) return false;
    dinv[i] = Scalar(1) / std::sqrt(s);
  }
#pragma GCC unroll 16
  for (int i = 0; i < N; ++i) {
    const Scalar* li = L + i * Ld;
    Scalar s = b[i];
#pragma GCC unroll 16
    for (int c = 0; c < i; ++c) s -= li[c] * b[c];
    b[i] = s * dinv[i];
  }
#pragma GCC unroll 16
  for (int i = N - 1; i >= 0; --i) {
    const Scalar bi = b[i] * dinv[i];
    b[i] = bi;
    const Scalar* li = L + i * Ld;
#pragma GCC unroll 16
    for (int j = 0; j < i; ++j) b[j] -= li[j] * bi;
  }
  return true;
}
template <int Ld, std::size_t... I>
inline bool chol_solve_table(int m, Scalar* L, Scalar* dinv, Scalar* b,
                             std::index_sequence<I...> /*sizes*/) noexcept {
  using Fn = bool (*)(Scalar*, Scalar*, Scalar*) noexcept;
  static constexpr Fn kTable[] = {&chol_solve_fixed<static_cast<int>(I) + 1, Ld>...};
  return kTable[m - 1](L, dinv, b);
}
// Largest size with an unrolled kernel: covers the block iterations at Nc = 20 (at most
// 10) and nearly every chain system. The kernels take code: 22.6 kB for the sizes of row
// stride 10, 40.5 kB for those of 20 (x86-64, -O3), of which one solve touches a few.
// Float builds, whose kAuto does not use the primal methods, keep the loops only.
constexpr int kUnrolledMax = kScalarIsFloat ? 0 : 12;
// Factors the m x m matrix in L (lower triangle, row stride Ld, as chol_rows) and solves
// L L' y = b in place: the unrolled kernel for m <= kUnrolledMax, else chol_rows and
// chol_solve_rows. Cost m^3/6 + m^2 multiply-adds; false if not positive definite.
template <int Ld>
inline bool chol_and_solve(Scalar* L, int m, Scalar* dinv, Scalar* b) noexcept {
  constexpr int kTop = kUnrolledMax < Ld ? kUnrolledMax : Ld;
  if (m <= 0) return true;
  if constexpr (kTop > 0) {
    if (m <= kTop)
      return chol_solve_table<Ld>(m, L, dinv, b,
                                  std::make_index_sequence<static_cast<std::size_t>(kTop)>{});
  }
  if (!chol_rows(L, Ld, m, dinv)) return false;
  chol_solve_rows(L, Ld, m, dinv, b);
  return true;
}
template <typename Derived>
inline bool all_finite(const Eigen::MatrixBase<Derived>& m) noexcept {
  for (Eigen::Index i = 0; i < m.size(); ++i)
    if (!std::isfinite(m.derived().coeff(i))) return false;
  return true;
}
}  // namespace detail

template <int Np, int Nc>
MpcStatus Mpc<Np, Nc>::configure(const ModelParams& params, const MpcWeights& weights,
                                 const MpcLimits& limits, OutputSelection selection) noexcept {
  return configure(params, weights, limits, selection, settings_);
}

template <int Np, int Nc>
MpcStatus Mpc<Np, Nc>::configure(const ModelParams& params, const MpcWeights& weights,
                                 const MpcLimits& limits, OutputSelection selection,
                                 const MpcSettings& settings) noexcept {
  const MpcStatus s = build(params, weights, limits, selection, settings);
  if (s != MpcStatus::kOk) ++diag_.configure_failures;
  return s;
}

template <int Np, int Nc>
MpcStatus Mpc<Np, Nc>::build(const ModelParams& params, const MpcWeights& w,
                             const MpcLimits& limits, OutputSelection selection,
                             const MpcSettings& settings) noexcept {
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
    F_.template block<kNy, kNx>(kNy * mm, 0) = CA;
  }
  // Phi: block (i, j) = C Ad^(i-1-j) B for j < Nc-1; the held last move sums the tail.
  Phi_.setZero();
  g_.setZero();
  for (int i = 1; i <= Np; ++i) {
    const int r0 = kNy * (i - 1);
    for (int j = 0; j < Nc - 1 && j < i; ++j)
      Phi_.template block<kNy, 1>(r0, j) = cb.col(i - 1 - j);
    Eigen::Matrix<Scalar, kNy, 1> acc = Eigen::Matrix<Scalar, kNy, 1>::Zero();
    for (int mm = 0; mm <= i - Nc; ++mm) acc += cb.col(mm);
    Phi_.template block<kNy, 1>(r0, Nc - 1) = acc;
    Eigen::Matrix<Scalar, kNy, 1> accg = Eigen::Matrix<Scalar, kNy, 1>::Zero();
    for (int mm = 0; mm < i; ++mm) accg += cg.col(mm);
    g_.template segment<kNy>(r0) = accg;
  }
  cd_ = cd;
  for (int i = 0; i < Np; ++i) {
    const Scalar sc = (i == Np - 1) ? w.q_terminal_scale : Scalar(1);
    qdiag_(kNy * i + 0) = w.q_r * sc;
    qdiag_(kNy * i + 1) = w.q_psi * sc;
    qdiag_(kNy * i + 2) = w.q_e * sc;
  }

  // E = Phi' Q Phi + R I; Hs = 2 E.
  MatNc E = MatNc::Zero();
  for (int a = 0; a < Nc; ++a)
    for (int b = a; b < Nc; ++b) {
      Scalar s = Scalar(0);
      for (int r = 0; r < kNY; ++r) s += Phi_(r, a) * qdiag_(r) * Phi_(r, b);
      E(a, b) = s;
      E(b, a) = s;
    }
  E.diagonal().array() += w.R;
  H_ = Scalar(2) * E;
  // Cholesky Hs = L L', L^-1 and Hs^-1 = L^-T L^-1 by plain loops: Eigen's blocked
  // triangular solve and GEMM take a heap workspace where alloca is missing (bare metal).
  MatNc L = MatNc::Zero();
  for (int j = 0; j < Nc; ++j) {
    Scalar d = H_(j, j);
    for (int k = 0; k < j; ++k) d -= L(j, k) * L(j, k);
    if (!(d > Scalar(0)) || !std::isfinite(d)) return MpcStatus::kHessianNotPositiveDefinite;
    L(j, j) = std::sqrt(d);
    for (int i = j + 1; i < Nc; ++i) {
      Scalar v = H_(i, j);
      for (int k = 0; k < j; ++k) v -= L(i, k) * L(j, k);
      L(i, j) = v / L(j, j);
    }
  }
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
      const Scalar pq = Scalar(2) * Phi_(r, a) * qdiag_(r);
      if (pq == Scalar(0)) continue;
      Sx_.row(a) += pq * F_.row(r);
      Sd_(a) += pq * g_(r);
      const int i = r / kNy, o = r % kNy;  // output o of step i+1
      for (int c = 0; c <= i; ++c) Sp_(a, c) += pq * cd(o, i - c);
    }
  }
  // Explicit gain row: first row of E^-1 Phi'Q = first row of 2 Hs^-1 Phi'Q.
  for (int r = 0; r < kNY; ++r) {
    Scalar s = Scalar(0);
    for (int a = 0; a < Nc; ++a) s += Hinv_(0, a) * Phi_(r, a);
    gain_row_(r) = Scalar(2) * s * qdiag_(r);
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
  for (int i = 0; i < kM; ++i) {
    VecNc ni = VecNc::Zero(), hn;
    caxpy(i, Scalar(1), ni);
    hn.noalias() = Hinv_ * ni;
    HN_.col(i) = hn;
    for (int j = 0; j < kM; ++j) P_(i, j) = cdot(j, hn);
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
  prev_q_ = 0;
  prev_u_valid_ = false;
  return MpcStatus::kOk;
}

template <int Np, int Nc>
MpcStatus Mpc<Np, Nc>::update_speed(Scalar speed_mps, bool& recomputed) noexcept {
  recomputed = false;
  if (!configured_) return MpcStatus::kNotConfigured;
  if (!std::isfinite(speed_mps)) {
    ++diag_.speed_invalid;
    return MpcStatus::kSpeedInvalid;
  }
  const Scalar v = std::clamp(speed_mps, kMinSpeed_mps, kMaxSpeed_mps);
  const bool clamped = v != speed_mps;
  if (clamped) ++diag_.speed_clamped;
  // At a range bound, recompute as soon as the clamped speed differs at all, so a gain
  // for another speed is never kept just because the step was not exceeded.
  const Scalar diff = std::abs(v - params_.speed_mps);
  if (diff > settings_.speed_step_mps || (clamped && diff > Scalar(0))) {
    ModelParams p = params_;
    p.speed_mps = v;
    const MpcStatus s = configure(p, weights_, limits_, selection_, settings_);
    if (s != MpcStatus::kOk) return s;
    recomputed = true;
    ++diag_.speed_recomputes;
  }
  return clamped ? MpcStatus::kSpeedClamped : MpcStatus::kOk;
}

template <int Np, int Nc>
Scalar Mpc<Np, Nc>::explicit_control(const MpcInput<Np>& in) const noexcept {
  if (!configured_) return Scalar(0);
  return -(gain_x_.dot(in.x0) + gain_p_.dot(in.risk) + gain_d_ * in.drift_mps);
}

template <int Np, int Nc>
void Mpc<Np, Nc>::predict(const StateVec& x0, const VecNc& U, const VecNp& risk, Scalar drift_mps,
                          StatePred& x_pred) const noexcept {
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
Scalar Mpc<Np, Nc>::cost(const MpcInput<Np>& in, const VecNc& U) const noexcept {
  Scalar J = weights_.R * U.squaredNorm();
  for (int i = 0; i < kNY; ++i) {
    Scalar y = F_.row(i).dot(in.x0) + Phi_.row(i).dot(U) + g_(i) * in.drift_mps;
    const int st = i / kNy, o = i % kNy;
    for (int c = 0; c <= st; ++c) y += cd_(o, st - c) * in.risk(c);
    J += qdiag_(i) * y * y;
  }
  return J;
}

template <int Np, int Nc>
Scalar Mpc<Np, Nc>::primal_violation(const VecNc& U) const noexcept {
  Scalar v = Scalar(0);
  const int m = num_constraints();
  for (int j = 0; j < m; ++j) v = std::max(v, cb(j) - cdot(j, U));
  return v;
}

// Sequential clamping: u_k into the intersection of the amplitude box and the rate box
// around u_(k-1). Always non-empty because u_(k-1) lies in the amplitude box.
template <int Np, int Nc>
void Mpc<Np, Nc>::make_feasible(VecNc& U) const noexcept {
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

template <int Np, int Nc>
void Mpc<Np, Nc>::add_constraint(int j, VecNc& d) noexcept {
  // Rotate d(q+1..n-1) into d(q); the same rotations on J's columns keep J' N = [R; 0].
  for (int i = Nc - 1; i > q_; --i) {
    const Scalar a = d(i - 1), b = d(i);
    if (b == Scalar(0)) continue;
    const Scalar h = std::sqrt(a * a + b * b);
    const Scalar c = a / h, s = b / h;
    d(i - 1) = h;
    d(i) = Scalar(0);
    for (int k = 0; k < Nc; ++k) {
      const Scalar t1 = J_(k, i - 1), t2 = J_(k, i);
      J_(k, i - 1) = c * t1 + s * t2;
      J_(k, i) = -s * t1 + c * t2;
    }
  }
  for (int i = 0; i <= q_; ++i) R_(i, q_) = d(i);
  active_[q_] = j;
  ++q_;
}

template <int Np, int Nc>
void Mpc<Np, Nc>::drop_constraint(int l) noexcept {
  for (int k = l; k < q_ - 1; ++k) {
    active_[k] = active_[k + 1];
    u_[k] = u_[k + 1];
    for (int i = 0; i <= k + 1; ++i) R_(i, k) = R_(i, k + 1);
  }
  // R is now upper Hessenberg from column l: restore it with row rotations.
  for (int k = l; k < q_ - 1; ++k) {
    const Scalar a = R_(k, k), b = R_(k + 1, k);
    if (b == Scalar(0)) continue;
    const Scalar h = std::sqrt(a * a + b * b);
    const Scalar c = a / h, s = b / h;
    R_(k, k) = h;
    R_(k + 1, k) = Scalar(0);
    for (int col = k + 1; col < q_ - 1; ++col) {
      const Scalar t1 = R_(k, col), t2 = R_(k + 1, col);
      R_(k, col) = c * t1 + s * t2;
      R_(k + 1, col) = -s * t1 + c * t2;
    }
    for (int r = 0; r < Nc; ++r) {
      const Scalar t1 = J_(r, k), t2 = J_(r, k + 1);
      J_(r, k) = c * t1 + s * t2;
      J_(r, k + 1) = -s * t1 + c * t2;
    }
  }
  --q_;
  for (int i = 0; i < Nc; ++i) R_(i, q_) = Scalar(0);
}

// The previous tick's active set shifted by one move (the plan moves one step ahead);
// the last move is held, so its constraints stay. The old first move's rate bound
// becomes the new first move's box (where the rate bound is folded in).
template <int Np, int Nc>
void Mpc<Np, Nc>::shifted_guess(int& count, int* ids) const noexcept {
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
bool Mpc<Np, Nc>::solve_dual_active_set(const VecNc& u_unc, VecNc& x, int& iterations,
                                        const int* guess, int guess_count) noexcept {
  const Scalar eps = std::numeric_limits<Scalar>::epsilon();
  const Scalar feas_tol = kScalarIsFloat ? Scalar(1e-6) : Scalar(1e-12);
  const int m = num_constraints();
  J_ = J0_;
  R_.setZero();
  q_ = 0;
  x = u_unc;
  const int cap = iterations + cap_;  // kAuto's rescue: a fresh cap after the primal method
  VecNc d, z;
  Scalar r[kNcU] = {};

  if (guess_count > 0) {
    for (int t = 0; t < guess_count; ++t) {
      if (q_ >= Nc) break;
      jtn(guess[t], J_, d);
      const Scalar dn = d.squaredNorm();
      Scalar tail = Scalar(0);
      for (int i = q_; i < Nc; ++i) tail += d(i) * d(i);
      if (tail <= Scalar(64) * eps * dn) continue;  // dependent on the ones already in
      add_constraint(guess[t], d);
    }
    // Equality-constrained optimum on the guess; drop guesses with negative multipliers
    // until the pair (x, u) is dual feasible, which is where Goldfarb-Idnani may start.
    while (q_ > 0) {
      Scalar v[kNcU] = {};
      for (int i = 0; i < q_; ++i) {  // R' v = b_A - N_A' x_unc
        Scalar s = cb(active_[i]) - cdot(active_[i], u_unc);
        for (int k = 0; k < i; ++k) s -= R_(k, i) * v[k];
        v[i] = s / R_(i, i);
      }
      int worst = -1;
      Scalar worst_val = Scalar(0);
      for (int i = q_ - 1; i >= 0; --i) {  // R lambda = v
        Scalar s = v[i];
        for (int k = i + 1; k < q_; ++k) s -= R_(i, k) * u_[k];
        u_[i] = s / R_(i, i);
        if (u_[i] < worst_val) {
          worst_val = u_[i];
          worst = i;
        }
      }
      if (worst < 0) {
        x = u_unc;
        for (int i = 0; i < q_; ++i) x += J_.col(i) * v[i];
        break;
      }
      drop_constraint(worst);
      ++iterations;
    }
    if (q_ == 0) x = u_unc;
  }

  for (;;) {
    // Step 1: the most violated constraint.
    int p = -1;
    Scalar sp = -feas_tol;
    for (int j = 0; j < m; ++j) {
      const Scalar s = cdot(j, x) - cb(j);
      if (s < sp) {
        sp = s;
        p = j;
      }
    }
    if (p < 0) return true;
    Scalar up = Scalar(0);
    // Step 2: move until p is active, dropping blocking constraints on the way.
    for (;;) {
      if (iterations >= cap) return false;
      ++iterations;
      jtn(p, J_, d);
      z.setZero();
      Scalar zz = Scalar(0);
      for (int i = q_; i < Nc; ++i) {
        z += J_.col(i) * d(i);
        zz += d(i) * d(i);
      }
      for (int i = q_ - 1; i >= 0; --i) {
        Scalar s = d(i);
        for (int k = i + 1; k < q_; ++k) s -= R_(i, k) * r[k];
        r[i] = s / R_(i, i);
      }
      Scalar t1 = std::numeric_limits<Scalar>::infinity();
      int l = -1;
      for (int i = 0; i < q_; ++i) {
        if (r[i] > Scalar(0)) {
          const Scalar ratio = u_[i] / r[i];
          if (ratio < t1) {
            t1 = ratio;
            l = i;
          }
        }
      }
      const bool dependent = zz <= Scalar(64) * eps * d.squaredNorm();
      // max(0, .): rounding may leave p barely satisfied after a partial step.
      const Scalar t2 =
          dependent ? std::numeric_limits<Scalar>::infinity() : std::max(Scalar(0), -sp / zz);
      if (dependent && l < 0) {
        ++diag_.infeasible_detected;
        return false;
      }
      if (dependent) {  // dual step only
        for (int i = 0; i < q_; ++i) u_[i] -= t1 * r[i];
        up += t1;
        u_[l] = Scalar(0);
        drop_constraint(l);
        continue;
      }
      const Scalar t = std::min(t1, t2);
      x += t * z;
      for (int i = 0; i < q_; ++i) u_[i] -= t * r[i];
      up += t;
      if (t2 <= t1) {
        u_[q_] = up;
        add_constraint(p, d);
        break;
      }
      u_[l] = Scalar(0);
      drop_constraint(l);
      sp = cdot(p, x) - cb(p);
    }
  }
}

// v <- Lc^-1 v (dot form over the factor's contiguous rows).
template <int Np, int Nc>
void Mpc<Np, Nc>::range_forward(Scalar* v) const noexcept {
  for (int i = 0; i < q_; ++i) v[i] = (v[i] - detail::dot_n(&Lc_(i, 0), v, i)) / Lc_(i, i);
}

// v <- Lc^-T v (axpy form: row i of Lc updates v[0..i) once v[i] is known).
template <int Np, int Nc>
void Mpc<Np, Nc>::range_backward(Scalar* v) const noexcept {
  Scalar* __restrict out = v;  // the factor and v never overlap
  for (int i = q_ - 1; i >= 0; --i) {
    const Scalar vi = out[i] / Lc_(i, i);
    out[i] = vi;
    const Scalar* __restrict row = &Lc_(i, 0);
    for (int k = 0; k < i; ++k) out[k] -= vi * row[k];
  }
}

template <int Np, int Nc>
void Mpc<Np, Nc>::range_append(int p, const Scalar* l, Scalar delta) noexcept {
  for (int i = 0; i < q_; ++i) Lc_(q_, i) = l[i];
  Lc_(q_, q_) = std::sqrt(delta);
  active_[q_] = p;
  ++q_;
}

// Removes active constraint i: the rows below move up one, and the trailing block takes
// back the removed column by a rank-one Cholesky update (O((q - i)^2), no square root of
// a difference, so it cannot lose positive definiteness).
template <int Np, int Nc>
void Mpc<Np, Nc>::range_drop(int i) noexcept {
  const int t = q_ - 1 - i;
  Scalar w[kNcU] = {};
  for (int a = 0; a < t; ++a) w[a] = Lc_(i + 1 + a, i);
  for (int r = i; r < q_ - 1; ++r) {
    for (int c = 0; c < i; ++c) Lc_(r, c) = Lc_(r + 1, c);
    for (int c = i; c <= r; ++c) Lc_(r, c) = Lc_(r + 1, c + 1);
    active_[r] = active_[r + 1];
    u_[r] = u_[r + 1];
  }
  for (int a = 0; a < t; ++a) {
    const int k = i + a;
    const Scalar lkk = Lc_(k, k);
    const Scalar rr = std::sqrt(lkk * lkk + w[a] * w[a]);
    const Scalar c = rr / lkk, s = w[a] / lkk;
    Lc_(k, k) = rr;
    for (int b = a + 1; b < t; ++b) {
      const Scalar v = (Lc_(i + b, k) + s * w[b]) / c;
      Lc_(i + b, k) = v;
      w[b] = c * w[b] - s * v;
    }
  }
  --q_;
  for (int c = 0; c <= q_; ++c) Lc_(q_, c) = Scalar(0);
}

// Goldfarb-Idnani in range-space form. The active constraints' dual matrix
// S = N_A' Hs^-1 N_A = Lc Lc' is read from P_ and factored incrementally; adding p costs
// two triangular solves with P(A, p) (which give both the new factor row and the
// multiplier direction r = S^-1 N_A' Hs^-1 n_p) and the primal direction
// z = Hs^-1 n_p - Hs^-1 N_A r from the precomputed columns HN_.
template <int Np, int Nc>
bool Mpc<Np, Nc>::solve_dual_range(const VecNc& u_unc, VecNc& x, int& iterations, const int* guess,
                                   int guess_count) noexcept {
  const Scalar eps = std::numeric_limits<Scalar>::epsilon();
  const Scalar feas_tol = kScalarIsFloat ? Scalar(1e-6) : Scalar(1e-12);
  const Scalar dep_tol = Scalar(64) * eps;
  const int m = num_constraints();
  const int cap = iterations + cap_;
  q_ = 0;
  x = u_unc;
  Scalar l[kNcU] = {}, r[kNcU] = {};
  auto solve_l = [&](int p) {  // l = Lc^-1 P(A, p), returns P(p, p) - l'l
    for (int i = 0; i < q_; ++i) l[i] = P_(active_[i], p);
    range_forward(l);
    return P_(p, p) - detail::dot_n(l, l, q_);
  };

  if (guess_count > 0) {
    for (int t = 0; t < guess_count && q_ < Nc; ++t) {
      const int g = guess[t];
      const Scalar delta = solve_l(g);
      if (delta <= dep_tol * P_(g, g)) continue;  // dependent on the ones already in
      range_append(g, l, delta);
    }
    // Equality-constrained optimum on the guess; drop the most negative multiplier until
    // dual feasible, which is where Goldfarb-Idnani may start.
    while (q_ > 0) {
      for (int i = 0; i < q_; ++i) u_[i] = cb(active_[i]) - cdot(active_[i], u_unc);
      range_forward(u_);  // S lambda = b_A - N_A' u_unc
      range_backward(u_);
      int worst = -1;
      Scalar worst_val = Scalar(0);
      for (int i = 0; i < q_; ++i) {
        if (u_[i] < worst_val) {
          worst_val = u_[i];
          worst = i;
        }
      }
      if (worst < 0) break;
      range_drop(worst);
      ++iterations;
    }
    for (int i = 0; i < q_; ++i) x += u_[i] * HN_.col(active_[i]);
  }

  for (;;) {
    // Step 1: the most violated inactive constraint (slacks straight from x). Active ones
    // are skipped: x accumulates steps, so they hold only to rounding (the QR form keeps
    // its steps orthogonal to them; this form does not).
    bool on[kMU] = {};
    for (int i = 0; i < q_; ++i) on[active_[i]] = true;
    int p = -1;
    Scalar sp = -feas_tol;
    for (int k = 0; k < Nc; ++k) {
      const Scalar lo = amp_lo(k), hi = amp_hi(k);
      const Scalar s_lo = x(k) - lo, s_hi = hi - x(k);
      if (s_lo < sp && !on[2 * k]) {
        sp = s_lo;
        p = 2 * k;
      }
      if (s_hi < sp && !on[2 * k + 1]) {
        sp = s_hi;
        p = 2 * k + 1;
      }
    }
    if (m > 2 * Nc) {
      for (int k = 1; k < Nc; ++k) {
        const Scalar dx = x(k) - x(k - 1);
        const Scalar s_lo = dx + dmax_, s_hi = dmax_ - dx;
        const int j = 2 * Nc + 2 * (k - 1);
        if (s_lo < sp && !on[j]) {
          sp = s_lo;
          p = j;
        }
        if (s_hi < sp && !on[j + 1]) {
          sp = s_hi;
          p = j + 1;
        }
      }
    }
    if (p < 0) {
      // The optimum from its multipliers, then one step of iterative refinement on the
      // active bounds (S dl = b_A - N_A' x): large multipliers at cond(Hs) ~ 1e5 leave
      // ~1e-10 rad otherwise. Cost O(q^2 + Nc q).
      x = u_unc;
      for (int i = 0; i < q_; ++i) x += u_[i] * HN_.col(active_[i]);
      for (int i = 0; i < q_; ++i) r[i] = cb(active_[i]) - cdot(active_[i], x);
      range_forward(r);
      range_backward(r);
      for (int i = 0; i < q_; ++i) {
        x += r[i] * HN_.col(active_[i]);
        u_[i] = std::max(Scalar(0), u_[i] + r[i]);
      }
      return true;
    }
    Scalar up = Scalar(0);
    // Step 2: move until p is active, dropping blocking constraints on the way.
    for (;;) {
      if (iterations >= cap) return false;
      ++iterations;
      const Scalar delta = solve_l(p);
      for (int i = 0; i < q_; ++i) r[i] = l[i];
      range_backward(r);  // r = Lc^-T l
      Scalar t1 = std::numeric_limits<Scalar>::infinity();
      int lidx = -1;
      for (int i = 0; i < q_; ++i) {
        if (r[i] > Scalar(0)) {
          const Scalar ratio = u_[i] / r[i];
          if (ratio < t1) {
            t1 = ratio;
            lidx = i;
          }
        }
      }
      const bool dependent = delta <= dep_tol * P_(p, p);
      if (dependent && lidx < 0) {
        ++diag_.infeasible_detected;
        return false;
      }
      // max(0, .): rounding may leave p barely satisfied after a partial step.
      const Scalar t2 =
          dependent ? std::numeric_limits<Scalar>::infinity() : std::max(Scalar(0), -sp / delta);
      const Scalar t = std::min(t1, t2);
      if (!dependent) {
        VecNc z = HN_.col(p);
        for (int i = 0; i < q_; ++i) z -= r[i] * HN_.col(active_[i]);
        x += t * z;
      }
      for (int i = 0; i < q_; ++i) u_[i] -= t * r[i];
      up += t;
      if (!dependent && t2 <= t1) {
        u_[q_] = up;
        range_append(p, l, delta);
        break;
      }
      u_[lidx] = Scalar(0);
      range_drop(lidx);
      sp = cdot(p, x) - cb(p);
    }
  }
}

template <int Np, int Nc>
void Mpc<Np, Nc>::primal_start(const VecNc& target, VecNc& x) noexcept {
  // Sequential clamping of target; what clamps a move enters the working set (an
  // amplitude bound pins the move, a rate bound links it to the previous one).
  const Scalar snap = kScalarIsFloat ? Scalar(1e-6) : Scalar(1e-10);
  for (int k = 0; k < Nc; ++k) {
    Scalar lo = amp_lo(k), hi = amp_hi(k);
    bool lo_rate = false, hi_rate = false;
    if (rate_on_ && k > 0) {
      if (x(k - 1) - dmax_ > lo) {
        lo = x(k - 1) - dmax_;
        lo_rate = true;
      }
      if (x(k - 1) + dmax_ < hi) {
        hi = x(k - 1) + dmax_;
        hi_rate = true;
      }
    }
    const Scalar v = std::isfinite(target(k)) ? target(k) : Scalar(0);
    amp_[k] = 0;
    rt_[k] = 0;
    if (v <= lo + snap) {
      x(k) = lo;
      (lo_rate ? rt_[k] : amp_[k]) = -1;
    } else if (v >= hi - snap) {
      x(k) = hi;
      (hi_rate ? rt_[k] : amp_[k]) = 1;
    } else {
      x(k) = v;
    }
  }
}

// Start point for the primal method. The unconstrained optimum of a saturated problem is
// a large pulse and counter-pulse (|u| >> umax), so clamping it pins most moves on the
// wrong side; the saturated optimum instead holds the first move's side and switches at
// most near the end of the horizon. Candidates, each made feasible by sequential clamping,
// the cheapest by the QP cost wins: the clamped optimum, the first move's side held
// throughout and that side until the last sign change of the unconstrained optimum (cold),
// or the previous plan shifted one move ahead (warm: from one tick to the next it is
// nearly always the best, and the two saturated shapes cost more to evaluate than the
// changes they would save; measured in docs/control.md). Cost 3 (Nc^2 + Nc) cold, 2 warm;
// with amplitude bounds only, two of the cold costs take O(Nc).
template <int Np, int Nc>
void Mpc<Np, Nc>::primal_cold_start(const VecNc& f, const VecNc& u_unc, VecNc& x,
                                    const VecNc* shifted, bool x_clamped) noexcept {
  if (!x_clamped) primal_start(u_unc, x);
  auto cost_of = [&](const VecNc& v) {
    VecNc hv;
    hv.noalias() = H_ * v;
    return Scalar(0.5) * v.dot(hv) + f.dot(v);
  };
  Scalar best = cost_of(x);
  const Scalar big = Scalar(4) * umax_;
  const Scalar s0 = u_unc(0) >= Scalar(0) ? big : -big;
  int last_change = Nc;
  for (int k = Nc - 1; k >= 1; --k) {
    if ((u_unc(k) >= Scalar(0)) != (u_unc(k - 1) >= Scalar(0))) {
      last_change = k;
      break;
    }
  }
  VecNc t, cand;
  std::int8_t amp_best[kNcU], rt_best[kNcU];
  for (int variant = shifted != nullptr ? 2 : 0; variant < 3; ++variant) {
    if (variant == 0) {
      t.setConstant(s0);
    } else if (variant == 1) {
      if (last_change == Nc || last_change <= 1) continue;
      for (int k = 0; k < Nc; ++k) t(k) = k < last_change ? s0 : -s0;
    } else {
      if (shifted == nullptr) continue;
      t = *shifted;
    }
    for (int k = 0; k < Nc; ++k) {
      amp_best[k] = amp_[k];
      rt_best[k] = rt_[k];
    }
    primal_start(t, cand);
    Scalar c;
    if (!rate_on_ && variant < 2) {
      // Amplitude bounds only: the clamped shape is +-umax on each side of one switch, so
      // Hs cand is a combination of two column prefix sums of Hs (no product).
      const int k1 = variant == 0 ? Nc : last_change;
      const Scalar su = s0 > Scalar(0) ? umax_ : -umax_;
      VecNc hv = su * (Scalar(2) * Hcum_.col(k1) - Hcum_.col(Nc));
      c = Scalar(0.5) * cand.dot(hv) + f.dot(cand);
    } else {
      c = cost_of(cand);
    }
    if (c < best) {
      best = c;
      x = cand;
    } else {
      for (int k = 0; k < Nc; ++k) {
        amp_[k] = amp_best[k];
        rt_[k] = rt_best[k];
      }
    }
  }
}

// kAuto's choice between the primal and the dual method, and the primal start point.
// The primal method refactors its reduced Hessian (one row per free chain) per change, so
// it wins where most moves end on a bound; the dual method starts from the unconstrained
// optimum and wins where few do. The predictor is the share of moves that sequential
// clamping of the unconstrained optimum (cold) or the previous plan (warm) puts on a
// bound: 60 % or more selects the primal method (measured split, docs/control.md).
template <int Np, int Nc>
bool Mpc<Np, Nc>::primal_pick(const VecNc& f, const VecNc& u_unc, VecNc& x) noexcept {
  const bool warm = settings_.warm_start && prev_u_valid_;
  VecNc shifted;
  if (warm) {
    for (int k = 0; k + 1 < Nc; ++k) shifted(k) = prev_U_(k + 1);
    shifted(Nc - 1) = prev_U_(Nc - 1);
  }
  if (settings_.method != SolverMethod::kAuto || !rate_on_) {
    // Amplitude bounds only, the block iterations make the primal method the cheaper one
    // on every measured set and horizon (docs/control.md).
    primal_cold_start(f, u_unc, x, warm ? &shifted : nullptr, false);
    return true;
  }
  primal_start(warm ? shifted : u_unc, x);
  int on_bound = 0;
  for (int k = 0; k < Nc; ++k)
    if (amp_[k] != 0 || rt_[k] != 0) ++on_bound;
  if (5 * on_bound < 3 * Nc) return false;
  primal_cold_start(f, u_unc, x, warm ? &shifted : nullptr, !warm);
  return true;
}

// Amplitude bounds only, where every move is its own chain: primal-dual active-set
// iterations (Hintermueller, Ito and Kunisch 2003; semismooth Newton on the box) from the
// primal start; "block" because they change many bounds at once. Each solves the QP with
// the working set as equalities, in whichever form is smaller (Hs on the free moves, or
// the precomputed Hs^-1 on the pinned ones), and then corrects at once every bound whose
// status is wrong: a free move beyond its bound enters, a pinned move whose multiplier is
// negative leaves. On the 20/20 bench states that takes 2-9 iterations where the
// one-bound-at-a-time primal method needs 15-25 changes (docs/control.md). It is not
// monotone and can cycle where Hs is not an M-matrix, so it stops after max_iterations;
// the pinned moves then go onto their bounds, which leaves a feasible point on a
// consistent working set for solve_primal_chains to finish exactly (and prove). Each
// iteration counts as one change. Cost per iteration min(m, Nc-m)^3/6 + Nc^2 flops, m the
// free moves. Needs rt_ all zero (no rate bound).
template <int Np, int Nc>
bool Mpc<Np, Nc>::primal_block(const VecNc& f, const VecNc& u_unc, VecNc& x, int& iterations,
                               int max_iterations) noexcept {
  const Scalar scale = Scalar(1) + f.cwiseAbs().maxCoeff() + h_scale_ * umax_;
  const Scalar drop_tol = (kScalarIsFloat ? Scalar(1e-5) : Scalar(1e-12)) * scale;
  int fr[kNcU] = {}, ac[kNcU] = {};
  Scalar y[kNcU] = {}, dinv[kNcU] = {};
  Scalar L[kNcU * kNcU];  // written before read (row i, columns <= i)
  VecNc g;                // only its pinned entries are used
  for (int it = 0;; ++it) {
    int m = 0, a = 0;
    for (int k = 0; k < Nc; ++k) {
      if (amp_[k] == 0) {
        fr[m++] = k;
      } else {
        ac[a++] = k;
        x(k) = amp_[k] > 0 ? amp_hi(k) : amp_lo(k);
      }
    }
    // The QP with the pinned moves fixed, in whichever form is smaller.
    if (a < m) {
      // Range space: Hs^-1 restricted to the pins, (Hs^-1)_AA nu = x_A - u_unc_A; then
      // x = u_unc + (Hs^-1)_:A nu and the gradient on the pins is nu.
      for (int i = 0; i < a; ++i) {
        for (int j = 0; j <= i; ++j) L[i * Nc + j] = Hinv_(ac[j], ac[i]);
        y[i] = x(ac[i]) - u_unc(ac[i]);
      }
      if (!detail::chol_and_solve<Nc>(L, a, dinv, y)) return false;  // cannot: Hs^-1 > 0
      // Whole-column updates: contiguous and vectorised, cheaper at these sizes than
      // gathering the free rows of Hs^-1 (the same for Hs below).
      VecNc xs = u_unc;
      for (int j = 0; j < a; ++j) xs.noalias() += y[j] * Hinv_.col(ac[j]);
      for (int i = 0; i < m; ++i) x(fr[i]) = xs(fr[i]);
      for (int i = 0; i < a; ++i) g(ac[i]) = y[i];
    } else {
      // Null space: Hs_FF x_F = -(f_F + Hs_FA x_A); then the gradient on the pins, from
      // hA = f + Hs x built up column by column.
      VecNc hA = f;
      for (int j = 0; j < a; ++j) hA.noalias() += x(ac[j]) * H_.col(ac[j]);
      for (int i = 0; i < m; ++i) {
        const int k = fr[i];
        for (int j = 0; j <= i; ++j) L[i * Nc + j] = H_(fr[j], k);
        y[i] = -hA(k);
      }
      if (!detail::chol_and_solve<Nc>(L, m, dinv, y)) return false;  // cannot happen: Hs > 0
      for (int i = 0; i < m; ++i) {
        x(fr[i]) = y[i];
        hA.noalias() += y[i] * H_.col(fr[i]);
      }
      for (int i = 0; i < a; ++i) g(ac[i]) = hA(ac[i]);
    }
    // Every wrong status at once, judged at this point.
    bool changed = false;
    for (int i = 0; i < m; ++i) {
      const int k = fr[i];
      if (x(k) > amp_hi(k)) {
        amp_[k] = 1;
        changed = true;
      } else if (x(k) < amp_lo(k)) {
        amp_[k] = -1;
        changed = true;
      }
    }
    for (int i = 0; i < a; ++i) {
      const int k = ac[i];
      if ((amp_[k] > 0 ? -g(k) : g(k)) < -drop_tol) {
        amp_[k] = 0;
        changed = true;
      }
    }
    if (!changed) {
      q_ = 0;
      for (int i = 0; i < a; ++i) {
        const int k = ac[i];
        active_[q_] = 2 * k + (amp_[k] > 0 ? 1 : 0);
        u_[q_++] = std::max(Scalar(0), amp_[k] > 0 ? -g(k) : g(k));
      }
      return true;
    }
    ++iterations;
    if (it + 1 >= max_iterations) break;
  }
  // Not settled: hand a feasible point on a consistent working set to the one-at-a-time
  // method. Pinned moves (those just pinned included) go onto their bounds; a released
  // move keeps its bound value; the other free moves were inside the box.
  for (int k = 0; k < Nc; ++k) {
    if (amp_[k] != 0) x(k) = amp_[k] > 0 ? amp_hi(k) : amp_lo(k);
  }
  return false;
}

// Primal active set on chains of rate-linked moves (docs/control.md). The working set
// holds at most one amplitude bound per chain of moves joined by active rate bounds, so
// its null space is spanned by one indicator vector per unpinned chain: the reduced
// Hessian is a sum of blocks of Hs (no factor to update, m^3/6 to factor with m the
// number of free chains) and the multipliers follow by a running sum along each chain.
// Saturated solutions leave few free chains, which is where the dual method is slowest.
// Sets x, active_, u_, q_; returns false at the cap (x then feasible, not optimal).
template <int Np, int Nc>
bool Mpc<Np, Nc>::solve_primal_chains(const VecNc& f, VecNc& x, int& iterations) noexcept {
  const Scalar scale = Scalar(1) + f.cwiseAbs().maxCoeff() + h_scale_ * umax_;
  const Scalar drop_tol = (kScalarIsFloat ? Scalar(1e-5) : Scalar(1e-12)) * scale;
  const int cap = cap_;  // shared with primal_block's iterations
  VecNc g;
  g.noalias() = H_ * x;
  g += f;
  int start[kNcU + 1] = {}, pin[kNcU] = {};
  int free_of[kNcU] = {};            // chain -> index among free chains, or -1
  int fa[kNcU] = {}, fe[kNcU] = {};  // free chain i: moves fa[i] .. fe[i] - 1
  Scalar dt[kNcU] = {}, gr[kNcU] = {}, nu[kNcU + 1] = {}, dinv[kNcU] = {};
  Scalar L[kNcU * kNcU];  // written before read (row i, columns <= i)
  // g is updated along every step; it is recomputed from x only to confirm optimality,
  // so that the certificate and the refinement step see no accumulated rounding. At the
  // start it has just been computed from x, so a start point that is already optimal is
  // confirmed without a second product.
  bool stationary = false, refining = false, fresh = true;
  int nch = 0, m = 0;
  for (bool changed = true;; changed = !stationary) {
    // Chains: start[c] .. start[c+1]-1; pin[c] the pinned move or -1. A pass that finds
    // a stationary point changes no bound: the next pass keeps the chains.
    if (changed) {
      nch = 0;
      m = 0;
      for (int k = 0; k < Nc; ++k) {
        if (k == 0 || rt_[k] == 0) {
          start[nch] = k;
          pin[nch] = -1;
          ++nch;
        }
        if (amp_[k] != 0) pin[nch - 1] = k;
      }
      start[nch] = Nc;
      for (int c = 0; c < nch; ++c) {
        if (pin[c] >= 0) {
          free_of[c] = -1;
          continue;
        }
        free_of[c] = m;
        fa[m] = start[c];
        fe[m] = start[c + 1];
        ++m;
      }
    }

    if (!stationary && m > 0) {
      // Newton step on the free chains' levels: Hr dt = -Z' g, Hr = Z' Hs Z. A chain's
      // column of Hs Z is a difference of two column prefix sums of Hs.
      for (int i = 0; i < m; ++i) {
        HZ_.col(i) = Hcum_.col(fe[i]) - Hcum_.col(fa[i]);
        Scalar sg = g(fa[i]);
        for (int k = fa[i] + 1; k < fe[i]; ++k) sg += g(k);
        gr[i] = -sg;
      }
      for (int i = 0; i < m; ++i) {
        const Scalar* hz = &HZ_(0, i);
        for (int j = 0; j <= i; ++j) {
          Scalar sh = hz[fa[j]];
          for (int k = fa[j] + 1; k < fe[j]; ++k) sh += hz[k];
          L[i * Nc + j] = sh;  // lower triangle, row i
        }
      }
      for (int i = 0; i < m; ++i) dt[i] = gr[i];
      if (!detail::chol_and_solve<Nc>(L, m, dinv, dt)) return false;  // cannot happen: Hs > 0
      // Ratio test over the bounds the step can reach: amplitude bounds of moving moves,
      // rate bounds across chain boundaries.
      Scalar alpha = Scalar(1);
      int block = -1, block_side = 0;  // block: move k (amplitude) or Nc + k (rate k)
      for (int i = 0; i < m && !refining; ++i) {
        const Scalar d = dt[i];
        if (d == Scalar(0)) continue;
        // room < alpha d, i.e. room / d < alpha, divides only for a new minimum.
        const Scalar ad = std::abs(d);
        for (int k = fa[i]; k < fe[i]; ++k) {
          const Scalar room = d > Scalar(0) ? amp_hi(k) - x(k) : x(k) - amp_lo(k);
          if (room < alpha * ad) {
            alpha = std::max(Scalar(0), room / ad);
            block = k;
            block_side = d > Scalar(0) ? 1 : -1;
          }
        }
      }
      if (rate_on_ && !refining) {
        for (int c = 1; c < nch; ++c) {
          const int k = start[c];
          const Scalar dk = free_of[c] >= 0 ? dt[free_of[c]] : Scalar(0);
          const Scalar dkm = free_of[c - 1] >= 0 ? dt[free_of[c - 1]] : Scalar(0);
          const Scalar dd = dk - dkm;
          if (dd == Scalar(0)) continue;
          const Scalar dx = x(k) - x(k - 1);
          const Scalar room = dd > Scalar(0) ? dmax_ - dx : dmax_ + dx;
          const Scalar abs_dd = std::abs(dd);
          if (room < alpha * abs_dd) {
            alpha = std::max(Scalar(0), room / abs_dd);
            block = Nc + k;
            block_side = dd > Scalar(0) ? 1 : -1;
          }
        }
      }
      for (int i = 0; i < m; ++i) {
        const Scalar s = alpha * dt[i];
        for (int k = fa[i]; k < fe[i]; ++k) x(k) += s;
        g += s * HZ_.col(i);
      }
      if (refining) return true;
      fresh = false;
      if (block >= 0) {
        if (iterations >= cap) return false;
        ++iterations;
        if (block < Nc) {
          // Snap the pinned move onto its bound (its chain moves rigidly with it).
          const int k = block;
          const Scalar b = block_side > 0 ? amp_hi(k) : amp_lo(k);
          int c = 0;
          while (start[c + 1] <= k) ++c;
          const Scalar corr = b - x(k);
          for (int i = start[c]; i < start[c + 1]; ++i) x(i) += corr;
          amp_[k] = static_cast<std::int8_t>(block_side);
        } else {
          rt_[block - Nc] = static_cast<std::int8_t>(block_side);
        }
        continue;
      }
      stationary = true;
      continue;
    }

    // Stationary on the working set: multipliers by running sums along each chain, then
    // drop the most negative one. The active set and its multipliers are recorded on the
    // confirming pass (fresh gradient) only.
    Scalar worst = -drop_tol;
    int worst_k = -1;  // move k (amplitude) or Nc + k (rate k)
    q_ = 0;
    for (int c = 0; c < nch; ++c) {
      const int a = start[c], b = start[c + 1] - 1, p = pin[c];
      nu[a] = Scalar(0);
      const int left_end = p >= 0 ? p : b;
      for (int k = a; k < left_end; ++k) nu[k + 1] = nu[k] - g(k);
      if (p >= 0) {
        nu[b + 1] = Scalar(0);
        for (int k = b; k > p; --k) nu[k] = g(k) + nu[k + 1];
        const Scalar alpha_p = g(p) - nu[p] + nu[p + 1];
        const Scalar lam = amp_[p] < 0 ? alpha_p : -alpha_p;
        if (lam < worst) {
          worst = lam;
          worst_k = p;
        }
        if (fresh) {
          active_[q_] = 2 * p + (amp_[p] > 0 ? 1 : 0);
          u_[q_++] = std::max(Scalar(0), lam);
        }
      }
      for (int k = a + 1; k <= b; ++k) {
        const Scalar lam = rt_[k] < 0 ? nu[k] : -nu[k];
        if (lam < worst) {
          worst = lam;
          worst_k = Nc + k;
        }
        if (fresh) {
          active_[q_] = 2 * Nc + 2 * (k - 1) + (rt_[k] > 0 ? 1 : 0);
          u_[q_++] = std::max(Scalar(0), lam);
        }
      }
    }
    if (worst_k < 0) {
      if (!fresh) {
        // Confirm on the gradient recomputed from x (then nothing has drifted).
        g.noalias() = H_ * x;
        g += f;
        fresh = true;
        continue;
      }
      // Optimal. One more Newton step from the fresh gradient (iterative refinement):
      // the accumulated steps leave ~cond(Hs) eps in the free levels otherwise.
      if (m == 0) return true;
      refining = true;
      stationary = false;
      continue;
    }
    if (iterations >= cap) return false;
    ++iterations;
    if (worst_k < Nc)
      amp_[worst_k] = 0;
    else
      rt_[worst_k - Nc] = 0;
    stationary = false;
  }
}

template <int Np, int Nc>
bool Mpc<Np, Nc>::solve_hildreth(const VecNc& u_unc, VecNc& x, int& iterations) noexcept {
  const int m = num_constraints();
  const Scalar tol = kScalarIsFloat ? Scalar(1e-7) : Scalar(1e-14);
  VecM w0 = VecM::Zero();
  for (int j = 0; j < m; ++j) w0(j) = cb(j) - cdot(j, u_unc);
  lambda_.setZero();
  if (settings_.warm_start) lambda_ = prev_lambda_;
  for (int j = m; j < kM; ++j) lambda_(j) = Scalar(0);
  bool converged = false;
  iterations = 0;
  for (int sweep = 0; sweep < settings_.hildreth_max_sweeps; ++sweep) {
    ++iterations;
    Scalar max_change = Scalar(0), max_l = Scalar(0);
    for (int i = 0; i < m; ++i) {
      Scalar pl = Scalar(0);
      for (int j = 0; j < m; ++j) pl += P_(i, j) * lambda_(j);
      const Scalar wi = lambda_(i) + (w0(i) - pl) / P_(i, i);
      const Scalar nl = std::max(Scalar(0), wi);
      max_change = std::max(max_change, std::abs(nl - lambda_(i)));
      lambda_(i) = nl;
      max_l = std::max(max_l, nl);
    }
    if (max_change <= tol * (Scalar(1) + max_l)) {
      converged = true;
      break;
    }
  }
  VecNc nl = VecNc::Zero();
  for (int j = 0; j < m; ++j)
    if (lambda_(j) != Scalar(0)) caxpy(j, lambda_(j), nl);
  x = u_unc;
  x.noalias() += Hinv_ * nl;
  return converged;
}

template <int Np, int Nc>
SolveStatus Mpc<Np, Nc>::solve(const MpcInput<Np>& in, MpcSolution<Nc>& out) noexcept {
  ++diag_.solves;
  out.iterations = 0;
  out.kkt_residual = Scalar(0);
  out.primal_violation = Scalar(0);
  out.certified = false;
  out.fallback = false;
  out.u_prev_clamped = false;
  out.active_count = 0;
  out.multipliers.setZero();
  if (!configured_) {
    ++diag_.not_configured_solves;
    out.U.setZero();
    out.u0_rad = Scalar(0);
    out.u0_unconstrained_rad = Scalar(0);
    out.fallback = true;
    out.status = SolveStatus::kNotConfigured;
    return out.status;
  }
  umax_ = limits_.rudder_limit_rad;
  rate_on_ = limits_.rudder_rate_limit_radps > Scalar(0);
  dmax_ = rate_on_ ? limits_.rudder_rate_limit_radps * params_.Ts_s : Scalar(0);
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
  linear_term(in, f);
  u_unc.noalias() = -(Hinv_ * f);
  out.u0_unconstrained_rad = u_unc(0);

  int iters = 0;
  bool ok;
  if (settings_.method == SolverMethod::kHildreth) {
    ok = solve_hildreth(u_unc, x, iters);
  } else if ((settings_.method == SolverMethod::kPrimalActiveSet ||
              (settings_.method == SolverMethod::kAuto && !kScalarIsFloat)) &&
             primal_pick(f, u_unc, x)) {
    ++diag_.primal_solves;
    const int block =
        std::min(settings_.block_iterations < 0 ? Nc / 2 + 2 : settings_.block_iterations, cap_);
    ok = !rate_on_ && block > 0 && primal_block(f, u_unc, x, iters, block);
    if (!ok) {
      if (!rate_on_ && block > 0) ++diag_.block_handoffs;
      ok = solve_primal_chains(f, x, iters);
    }
    if (!ok && settings_.method == SolverMethod::kAuto) {
      // Never seen in the tests; degenerate ties could make the primal method cycle. The
      // dual QR form, whose steps stay orthogonal to its active set, solves cold with a
      // fresh cap before the fallback.
      ++diag_.rescues;
      ok = solve_dual_active_set(u_unc, x, iters, nullptr, 0);
    }
  } else {
    int guess[kNcU] = {};
    int count = 0;
    if (settings_.warm_start && prev_q_ > 0) shifted_guess(count, guess);
    ok = false;
    const bool range = settings_.method == SolverMethod::kDualActiveSet ||
                       (settings_.method == SolverMethod::kAuto && !kScalarIsFloat);
    if (range) {
      ok = solve_dual_range(u_unc, x, iters, guess, count);
      if (!ok && settings_.method == SolverMethod::kAuto) {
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
  if (settings_.method != SolverMethod::kHildreth) {  // Hildreth keeps lambda_ itself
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
  grad.noalias() = H_ * x;
  grad += f;
  Scalar comp = Scalar(0), dual_inf = Scalar(0);
  int active = 0;
  for (int j = 0; j < m; ++j) {
    const Scalar lj = lambda_(j);
    if (lj != Scalar(0)) {
      caxpy(j, -lj, grad);
      ++active;
    }
    comp = std::max(comp, std::abs(lj * (cdot(j, x) - cb(j))));
    dual_inf = std::max(dual_inf, -lj);
  }
  const Scalar scale = Scalar(1) + f.cwiseAbs().maxCoeff() + h_scale_ * umax_;
  out.kkt_residual = std::max({grad.cwiseAbs().maxCoeff(), comp, dual_inf}) / scale;
  out.certified =
      out.primal_violation <= settings_.primal_tol_rad && out.kkt_residual <= settings_.kkt_tol;
  if (!out.certified) ++diag_.uncertified;
  out.multipliers = lambda_;
  out.active_count = active;
  out.U = x;
  // The returned move honours both bounds even when rounding left U slightly outside.
  out.u0_rad = std::clamp(x(0), lb0_, ub0_);
  out.status = SolveStatus::kOptimal;

  // Warm-start memory for the next tick.
  if (settings_.method == SolverMethod::kHildreth) {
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
  prev_u_valid_ = true;
  return out.status;
}

}  // namespace usv::control
