#pragma once
// Configurations shared by the MPC tests and benches.
#include "usv/control/angles.hpp"
#include "usv/control/model.hpp"
#include "usv/control/mpc.hpp"

namespace usv::control::testcfg {

inline ModelParams model(Discretisation d = Discretisation::kZeroOrderHold,
                         double speed_mps = 2.0) {
  ModelParams p = sl20y_default_model();
  p.discretisation = d;
  p.speed_mps = static_cast<Scalar>(speed_mps);
  return p;
}
// The prototype's weights (paper scenario 2: Q = 200 I, R = 1, H = 1).
inline MpcWeights weights() { return MpcWeights{200, 200, 200, 1, 1}; }
// +-30 deg (paper eq. 21) and, optionally, a 30 deg/s servo rate (2.4 deg per 0.08 s tick).
inline MpcLimits limits(bool rate) {
  return MpcLimits{deg_to_rad(Scalar(30)), rate ? deg_to_rad(Scalar(30)) : Scalar(0)};
}

}  // namespace usv::control::testcfg

#include <cmath>
#include <random>
#include <vector>

namespace usv::control::testcfg {

// A closed-loop input sequence: the discrete model itself as the plant, driven by the
// constrained MPC (its own solve), from a 12 m offset with a heading error, a risk bump
// (an obstacle pushing to starboard for 4 s) and a steady drift, plus small process noise.
// Returns the inputs the solver saw at each tick (to replay in tests and benches).
template <int Np, int Nc>
std::vector<MpcInput<Np>> closed_loop_inputs(Mpc<Np, Nc>& mpc, int ticks, unsigned seed = 5) {
  std::vector<MpcInput<Np>> seq;
  seq.reserve(static_cast<size_t>(ticks));
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  StateVec x;
  x << 0, Scalar(0.6), Scalar(12), 0;
  Scalar u_prev = 0;
  MpcSolution<Nc> sol;
  const DiscreteModel& m = mpc.discrete_model();
  for (int t = 0; t < ticks; ++t) {
    MpcInput<Np> in;
    in.x0 = x;
    for (int k = 0; k < Np; ++k) {
      const int tk = t + k;
      in.risk(k) = (tk > 150 && tk < 200) ? Scalar(0.8) : Scalar(0);
    }
    in.drift_mps = Scalar(0.2);
    in.u_prev_rad = u_prev;
    seq.push_back(in);
    (void)mpc.solve(in, sol);
    u_prev = sol.u0_rad;
    StateVec xn = m.A * x + m.B * sol.u0_rad + m.D_risk * in.risk(0) + m.G_drift * in.drift_mps;
    xn(0) += static_cast<Scalar>(0.002 * noise(rng));
    xn(2) += static_cast<Scalar>(0.01 * noise(rng));
    x = xn;
  }
  return seq;
}

}  // namespace usv::control::testcfg
