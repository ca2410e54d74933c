#pragma once
// Goldfarb-Idnani's dual active set in null-space (QR) form: J = L^-T, the QR factor of
// J' N updated by Givens rotations. kAuto's rescue, the float build's method and a cross-check.
// (Included by usv/control/mpc.hpp; do not include directly.)

namespace usv::control {

template <int Np, int Nc>
void MpcWorkspace<Np, Nc>::add_constraint(int j, VecNc& d) noexcept {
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
void MpcWorkspace<Np, Nc>::drop_constraint(int l) noexcept {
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

template <int Np, int Nc>
bool MpcWorkspace<Np, Nc>::solve_dual_active_set(const VecNc& u_unc, VecNc& x, int& iterations,
                                                 const int* guess, int guess_count) noexcept {
  const Scalar eps = std::numeric_limits<Scalar>::epsilon();
  const Scalar feas_tol = kScalarIsFloat ? Scalar(1e-6) : Scalar(1e-12);
  const int m = num_constraints();
  J_ = c_->J0_;
  R_.setZero();
  q_ = 0;
  x = u_unc;
  const int cap = iterations + c_->cap_;  // kAuto's rescue: a fresh cap after the primal method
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

}  // namespace usv::control
