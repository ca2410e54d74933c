#pragma once
// Independent references for the MPC tests, in long double: brute-force rollouts of the
// discrete model, the cost of a move sequence by simulation, the QP's Hessian and linear
// term recovered from those costs (so nothing of Mpc's F / Phi / T is reused), a KKT
// checker, and an exhaustive active-set enumeration for small Nc.
#include <Eigen/Dense>
#include <cmath>
#include <random>
#include <vector>

#include "usv/control/model.hpp"
#include "usv/control/mpc.hpp"

namespace usv::control::testref {

using LD = long double;
using MatL = Eigen::Matrix<LD, Eigen::Dynamic, Eigen::Dynamic>;
using VecL = Eigen::Matrix<LD, Eigen::Dynamic, 1>;

// Tolerance helper: float builds get looser bounds (stated in each test).
inline constexpr double tol(double dbl, double flt) { return kScalarIsFloat ? flt : dbl; }

struct Problem {
  int np = 0, nc = 0;
  Eigen::Matrix<LD, 4, 4> A;
  Eigen::Matrix<LD, 4, 1> B, D, G;
  Eigen::Matrix<LD, 3, 4> C;
  LD q[3] = {0, 0, 0};
  LD q_terminal = 1;
  LD R = 0;
  LD umax = 0, dmax = 0;  // dmax <= 0: no rate bound
};

inline Problem make_problem(const DiscreteModel& m, const MpcWeights& w, const MpcLimits& lim,
                            OutputSelection sel, Scalar Ts, int np, int nc) {
  Problem p;
  p.np = np;
  p.nc = nc;
  p.A = m.A.cast<LD>();
  p.B = m.B.cast<LD>();
  p.D = m.D_risk.cast<LD>();
  p.G = m.G_drift.cast<LD>();
  p.C.setZero();
  p.C(0, 0) = 1;
  p.C(1, 1) = 1;
  p.C(2, 2) = 1;
  if (sel == OutputSelection::kTrackOffset) p.C(2, 3) = -1;
  p.q[0] = w.q_r;
  p.q[1] = w.q_psi;
  p.q[2] = w.q_e;
  p.q_terminal = w.q_terminal_scale;
  p.R = w.R;
  p.umax = lim.rudder_limit_rad;
  p.dmax = lim.rudder_rate_limit_radps > 0
               ? static_cast<LD>(lim.rudder_rate_limit_radps) * static_cast<LD>(Ts)
               : LD(-1);
  return p;
}

// States x(1..Np) by direct simulation (moves held after Nc).
inline MatL rollout(const Problem& p, const VecL& x0, const VecL& U, const VecL& risk, LD drift) {
  MatL X(4, p.np);
  Eigen::Matrix<LD, 4, 1> x = x0;
  for (int k = 0; k < p.np; ++k) {
    const LD u = U(k < p.nc ? k : p.nc - 1);
    Eigen::Matrix<LD, 4, 1> xn = p.A * x + p.B * u + p.D * risk(k) + p.G * drift;
    x = xn;
    X.col(k) = x;
  }
  return X;
}

// J = sum_i y_i' Q y_i + R |U|^2 by simulation.
inline LD cost(const Problem& p, const VecL& x0, const VecL& U, const VecL& risk, LD drift) {
  const MatL X = rollout(p, x0, U, risk, drift);
  LD J = p.R * U.squaredNorm();
  for (int k = 0; k < p.np; ++k) {
    const Eigen::Matrix<LD, 3, 1> y = p.C * X.col(k);
    const LD sc = (k == p.np - 1) ? p.q_terminal : LD(1);
    for (int o = 0; o < 3; ++o) J += sc * p.q[o] * y(o) * y(o);
  }
  return J;
}

// Hessian of J (exact for a quadratic: second differences with unit steps).
inline MatL hessian_from_costs(const Problem& p) {
  const VecL x0 = VecL::Zero(4), risk = VecL::Zero(p.np);
  const int n = p.nc;
  MatL H(n, n);
  const LD J0 = cost(p, x0, VecL::Zero(n), risk, 0);
  VecL Ji(n);
  for (int i = 0; i < n; ++i) {
    VecL e = VecL::Zero(n);
    e(i) = 1;
    Ji(i) = cost(p, x0, e, risk, 0);
  }
  for (int i = 0; i < n; ++i)
    for (int j = i; j < n; ++j) {
      VecL e = VecL::Zero(n);
      e(i) += 1;
      e(j) += 1;
      const LD Jij = cost(p, x0, e, risk, 0);
      // J(2 e_i) - 2 J(e_i) + J(0) = H_ii; J(e_i + e_j) - J(e_i) - J(e_j) + J(0) = H_ij.
      H(i, j) = (i == j) ? Jij - 2 * Ji(i) + J0 : Jij - Ji(i) - Ji(j) + J0;
      H(j, i) = H(i, j);
    }
  return H;
}

// Linear term f of J(U) = 1/2 U'HU + f'U + c: f_i = J(e_i) - J(0) - H_ii / 2.
inline VecL linear_from_costs(const Problem& p, const MatL& H, const VecL& x0, const VecL& risk,
                              LD drift) {
  const int n = p.nc;
  const LD J0 = cost(p, x0, VecL::Zero(n), risk, drift);
  VecL f(n);
  for (int i = 0; i < n; ++i) {
    VecL e = VecL::Zero(n);
    e(i) = 1;
    f(i) = cost(p, x0, e, risk, drift) - J0 - H(i, i) / 2;
  }
  return f;
}

// One-sided constraints n_j' U >= b_j in the order of MpcSolution::multipliers.
struct Constraints {
  MatL N;  // n x m
  VecL b;
};
inline Constraints constraints(const Problem& p, LD u_prev) {
  const int n = p.nc;
  const bool rate = p.dmax > 0;
  const int m = rate ? 4 * n - 2 : 2 * n;
  Constraints c;
  c.N = MatL::Zero(n, m);
  c.b = VecL::Zero(m);
  for (int k = 0; k < n; ++k) {
    LD lb = -p.umax, ub = p.umax;
    if (k == 0 && rate) {
      const LD up = std::clamp(u_prev, -p.umax, p.umax);
      lb = std::max(lb, up - p.dmax);
      ub = std::min(ub, up + p.dmax);
    }
    c.N(k, 2 * k) = 1;
    c.b(2 * k) = lb;
    c.N(k, 2 * k + 1) = -1;
    c.b(2 * k + 1) = -ub;
  }
  if (rate)
    for (int k = 1; k < n; ++k) {
      const int j = 2 * n + 2 * (k - 1);
      c.N(k, j) = 1;
      c.N(k - 1, j) = -1;
      c.b(j) = -p.dmax;
      c.N(k, j + 1) = -1;
      c.N(k - 1, j + 1) = 1;
      c.b(j + 1) = -p.dmax;
    }
  return c;
}

struct KKT {
  LD stationarity = 0;  // |H U + f - N lambda|_inf / (1 + |f|_inf + |H|_max umax)
  LD primal = 0;        // max violation
  LD dual = 0;          // max(-lambda)
  LD complementarity = 0;
};
inline KKT kkt(const MatL& H, const VecL& f, const Constraints& c, const VecL& U,
               const VecL& lambda, LD umax) {
  KKT k;
  const VecL g = H * U + f - c.N * lambda;
  const LD scale = 1 + f.cwiseAbs().maxCoeff() + H.cwiseAbs().maxCoeff() * umax;
  k.stationarity = g.cwiseAbs().maxCoeff() / scale;
  const VecL s = c.N.transpose() * U - c.b;
  for (int j = 0; j < s.size(); ++j) {
    k.primal = std::max(k.primal, -s(j));
    k.dual = std::max(k.dual, -lambda(j));
    k.complementarity = std::max(k.complementarity, std::abs(lambda(j) * s(j)) / scale);
  }
  return k;
}

// Exhaustive active-set enumeration: every choice of {inactive, lower, upper} per
// two-sided constraint; keeps the equality-constrained optimum that is primal and dual
// feasible (the unique KKT point of the strictly convex QP). Cost 3^(m/2) small solves.
inline bool enumerate_qp(const MatL& H, const VecL& f, const Constraints& c, VecL& U_best) {
  const int n = static_cast<int>(H.rows());
  const int pairs = static_cast<int>(c.b.size()) / 2;
  long total = 1;
  for (int i = 0; i < pairs; ++i) total *= 3;
  LD best = std::numeric_limits<LD>::infinity();
  bool found = false;
  std::vector<int> act;
  for (long code = 0; code < total; ++code) {
    act.clear();
    long t = code;
    for (int i = 0; i < pairs; ++i) {
      const int s = static_cast<int>(t % 3);
      t /= 3;
      if (s) act.push_back(2 * i + (s - 1));
    }
    const int q = static_cast<int>(act.size());
    if (q > n) continue;
    MatL K = MatL::Zero(n + q, n + q);
    VecL rhs(n + q);
    K.topLeftCorner(n, n) = H;
    rhs.head(n) = -f;
    for (int a = 0; a < q; ++a) {
      K.block(0, n + a, n, 1) = -c.N.col(act[static_cast<size_t>(a)]);
      K.block(n + a, 0, 1, n) = c.N.col(act[static_cast<size_t>(a)]).transpose();
      rhs(n + a) = c.b(act[static_cast<size_t>(a)]);
    }
    Eigen::FullPivLU<MatL> lu(K);
    if (lu.rank() < n + q) continue;
    const VecL sol = lu.solve(rhs);
    const VecL U = sol.head(n);
    bool ok = true;
    for (int a = 0; a < q && ok; ++a)
      if (sol(n + a) < -1e-12L) ok = false;
    const VecL s = c.N.transpose() * U - c.b;
    for (int j = 0; j < s.size() && ok; ++j)
      if (s(j) < -1e-12L) ok = false;
    if (!ok) continue;
    const LD J = 0.5L * U.dot(H * U) + f.dot(U);
    if (J < best) {
      best = J;
      U_best = U;
      found = true;
    }
  }
  return found;
}

// Random test states: wide enough that many bounds are active.
struct StateSampler {
  std::mt19937_64 rng;
  explicit StateSampler(unsigned long seed) : rng(seed) {}
  double uni(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); }
  template <int Np>
  MpcInput<Np> sample(double spread, double umax, bool with_risk) {
    MpcInput<Np> in;
    in.x0 << static_cast<Scalar>(uni(-0.4, 0.4) * spread),
        static_cast<Scalar>(uni(-1.2, 1.2) * spread), static_cast<Scalar>(uni(-15, 15) * spread),
        static_cast<Scalar>(uni(-4, 4) * spread);
    for (int k = 0; k < Np; ++k)
      in.risk(k) = with_risk ? static_cast<Scalar>(uni(-1, 1)) : Scalar(0);
    in.drift_mps = static_cast<Scalar>(uni(-0.4, 0.4));
    in.u_prev_rad = static_cast<Scalar>(uni(-umax, umax));
    return in;
  }
};

inline VecL to_ld(const Eigen::Ref<const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>>& v) {
  return v.cast<LD>();
}

}  // namespace usv::control::testref
