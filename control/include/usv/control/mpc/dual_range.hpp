#pragma once
// Goldfarb-Idnani's dual active set in range-space form: the active bounds' dual matrix
// from the cache's P, factored incrementally (Cholesky rows appended, rank-one drops).
// (Included by usv/control/mpc.hpp; do not include directly.)
#include "usv/control/mpc/kernels.hpp"

namespace usv::control {

// v <- Lc^-1 v (dot form over the factor's contiguous rows).
template <int Np, int Nc>
void MpcWorkspace<Np, Nc>::range_forward(Scalar* v) const noexcept {
  for (int i = 0; i < q_; ++i) v[i] = (v[i] - detail::dot_n(&Lc_(i, 0), v, i)) / Lc_(i, i);
}

// v <- Lc^-T v (axpy form: row i of Lc updates v[0..i) once v[i] is known).
template <int Np, int Nc>
void MpcWorkspace<Np, Nc>::range_backward(Scalar* v) const noexcept {
  Scalar* __restrict out = v;  // the factor and v never overlap
  for (int i = q_ - 1; i >= 0; --i) {
    const Scalar vi = out[i] / Lc_(i, i);
    out[i] = vi;
    const Scalar* __restrict row = &Lc_(i, 0);
    for (int k = 0; k < i; ++k) out[k] -= vi * row[k];
  }
}

template <int Np, int Nc>
void MpcWorkspace<Np, Nc>::range_append(int p, const Scalar* l, Scalar delta) noexcept {
  for (int i = 0; i < q_; ++i) Lc_(q_, i) = l[i];
  Lc_(q_, q_) = std::sqrt(delta);
  active_[q_] = p;
  ++q_;
}

// Removes active constraint i: the rows below move up one, and the trailing block takes
// back the removed column by a rank-one Cholesky update (O((q - i)^2), no square root of
// a difference, so it cannot lose positive definiteness).
template <int Np, int Nc>
void MpcWorkspace<Np, Nc>::range_drop(int i) noexcept {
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
// S = N_A' Hs^-1 N_A = Lc Lc' is read from the cache's dual matrix and factored incrementally;
// adding p costs two triangular solves with P(A, p) (which give both the new factor row and the
// multiplier direction r = S^-1 N_A' Hs^-1 n_p) and the primal direction
// z = Hs^-1 n_p - Hs^-1 N_A r from the precomputed columns Hs^-1 n_j.
template <int Np, int Nc>
bool MpcWorkspace<Np, Nc>::solve_dual_range(const VecNc& u_unc, VecNc& x, int& iterations,
                                            const int* guess, int guess_count) noexcept {
  const Scalar eps = std::numeric_limits<Scalar>::epsilon();
  const Scalar feas_tol = kScalarIsFloat ? Scalar(1e-6) : Scalar(1e-12);
  const Scalar dep_tol = Scalar(64) * eps;
  const int m = num_constraints();
  const int cap = iterations + c_->cap_;
  q_ = 0;
  x = u_unc;
  Scalar l[kNcU] = {}, r[kNcU] = {};
  auto solve_l = [&](int p) {  // l = Lc^-1 P(A, p), returns P(p, p) - l'l
    for (int i = 0; i < q_; ++i) l[i] = c_->dual_entry(active_[i], p);
    range_forward(l);
    return c_->dual_entry(p, p) - detail::dot_n(l, l, q_);
  };

  if (guess_count > 0) {
    for (int t = 0; t < guess_count && q_ < Nc; ++t) {
      const int g = guess[t];
      const Scalar delta = solve_l(g);
      if (delta <= dep_tol * c_->dual_entry(g, g)) continue;  // dependent on the ones already in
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
    for (int i = 0; i < q_; ++i) x += c_->signed_for(active_[i], u_[i]) * c_->hn_column(active_[i]);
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
      for (int i = 0; i < q_; ++i)
        x += c_->signed_for(active_[i], u_[i]) * c_->hn_column(active_[i]);
      for (int i = 0; i < q_; ++i) r[i] = cb(active_[i]) - cdot(active_[i], x);
      range_forward(r);
      range_backward(r);
      for (int i = 0; i < q_; ++i) {
        x += c_->signed_for(active_[i], r[i]) * c_->hn_column(active_[i]);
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
      const bool dependent = delta <= dep_tol * c_->dual_entry(p, p);
      if (dependent && lidx < 0) {
        ++diag_.infeasible_detected;
        return false;
      }
      // max(0, .): rounding may leave p barely satisfied after a partial step.
      const Scalar t2 =
          dependent ? std::numeric_limits<Scalar>::infinity() : std::max(Scalar(0), -sp / delta);
      const Scalar t = std::min(t1, t2);
      if (!dependent) {
        VecNc z = c_->signed_for(p, Scalar(1)) * c_->hn_column(p);
        for (int i = 0; i < q_; ++i)
          z -= c_->signed_for(active_[i], r[i]) * c_->hn_column(active_[i]);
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

}  // namespace usv::control
