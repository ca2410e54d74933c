// F, Phi, T, g, the Hessian, the linear term and the explicit gain against brute-force
// rollouts of the discrete model (long double), for every compiled horizon pair, both
// discretisations and both output selections.
#include <gtest/gtest.h>

#include <memory>

#include "mpc_reference.hpp"
#include "mpc_test_config.hpp"
#include "usv/control/horizons.hpp"

namespace usv::control {
namespace {

using testref::LD;
using testref::MatL;
using testref::VecL;

template <typename P>
class Prediction : public ::testing::Test {};
template <int A, int B>
struct Pair {
  static constexpr int np = A, nc = B;
};
using Pairs = ::testing::Types<Pair<10, 10>, Pair<20, 20>, Pair<60, 10>, Pair<80, 10>>;
TYPED_TEST_SUITE(Prediction, Pairs);

struct Case {
  Discretisation d;
  OutputSelection sel;
};
const Case kCases[] = {{Discretisation::kZeroOrderHold, OutputSelection::kTrackOffset},
                       {Discretisation::kEuler, OutputSelection::kTrackOffset},
                       {Discretisation::kZeroOrderHold, OutputSelection::kPaperRUpsiE}};

TYPED_TEST(Prediction, MatricesMatchBruteForceRollouts) {
  constexpr int Np = TypeParam::np, Nc = TypeParam::nc;
  using M = Mpc<Np, Nc>;
  auto mpc = std::make_unique<M>();
  testref::StateSampler s(11);
  for (const Case& c : kCases) {
    const ModelParams mp = testcfg::model(c.d, 2.5);
    ASSERT_EQ(mpc->configure(mp, testcfg::weights(), testcfg::limits(true), c.sel), MpcStatus::kOk);
    const testref::Problem pr = testref::make_problem(
        mpc->discrete_model(), testcfg::weights(), testcfg::limits(true), c.sel, mp.Ts_s, Np, Nc);
    MatL T(3 * Np, Np);
    mpc->fill_T(T);
    for (int t = 0; t < 10; ++t) {
      VecL x0(4), U(Nc), P(Np);
      x0 << s.uni(-0.4, 0.4), s.uni(-1, 1), s.uni(-10, 10), s.uni(-3, 3);
      for (int k = 0; k < Nc; ++k) U(k) = s.uni(-0.5, 0.5);
      for (int k = 0; k < Np; ++k) P(k) = s.uni(-1, 1);
      const LD d = s.uni(-0.5, 0.5);
      const MatL X = testref::rollout(pr, x0, U, P, d);
      const VecL Y = mpc->F().template cast<LD>() * x0 + mpc->Phi().template cast<LD>() * U +
                     T * P + mpc->drift_column().template cast<LD>() * d;
      LD worst = 0, scale = 1;
      for (int k = 0; k < Np; ++k) {
        const Eigen::Matrix<LD, 3, 1> y = pr.C * X.col(k);
        scale = std::max(scale, y.cwiseAbs().maxCoeff());
        worst = std::max(worst, (Y.template segment<3>(3 * k) - y).cwiseAbs().maxCoeff());
      }
      // Float: Np-step products of float matrices, ~Np eps relative.
      EXPECT_LE(static_cast<double>(worst / scale), testref::tol(1e-12, 2e-5));

      // predict() gives the states themselves.
      typename M::StatePred xp;
      mpc->predict(x0.cast<Scalar>(), U.cast<Scalar>(), P.cast<Scalar>(), static_cast<Scalar>(d),
                   xp);
      const LD xs = 1 + X.cwiseAbs().maxCoeff();
      EXPECT_LE(static_cast<double>((xp.template cast<LD>() - X).cwiseAbs().maxCoeff() / xs),
                testref::tol(1e-12, 2e-5));
    }
    // The risk reaches the rudder only through the implemented output e - U_sum.
    if (c.sel == OutputSelection::kTrackOffset) {
      EXPECT_GT(T.cwiseAbs().maxCoeff(), 1e-3L);
      EXPECT_GT(mpc->gain_risk().cwiseAbs().maxCoeff(), Scalar(1e-6));
    } else {
      EXPECT_EQ(T.cwiseAbs().maxCoeff(), 0.0L);  // the paper's output matrix: T = 0
      EXPECT_EQ(mpc->gain_risk().cwiseAbs().maxCoeff(), Scalar(0));
    }
  }
}

TYPED_TEST(Prediction, HessianAndLinearTermMatchTheSimulatedCost) {
  constexpr int Np = TypeParam::np, Nc = TypeParam::nc;
  using M = Mpc<Np, Nc>;
  auto mpc = std::make_unique<M>();
  testref::StateSampler s(12);
  const ModelParams mp = testcfg::model();
  ASSERT_EQ(mpc->configure(mp, testcfg::weights(), testcfg::limits(true)), MpcStatus::kOk);
  const testref::Problem pr =
      testref::make_problem(mpc->discrete_model(), testcfg::weights(), testcfg::limits(true),
                            OutputSelection::kTrackOffset, mp.Ts_s, Np, Nc);
  const MatL H = testref::hessian_from_costs(pr);
  const LD hs = H.cwiseAbs().maxCoeff();
  EXPECT_LE(
      static_cast<double>((mpc->hessian().template cast<LD>() - H).cwiseAbs().maxCoeff() / hs),
      testref::tol(1e-11, 1e-5));
  for (int t = 0; t < 10; ++t) {
    const MpcInput<Np> in = s.template sample<Np>(1.0, 0.5, true);
    const VecL f = testref::linear_from_costs(pr, H, in.x0.template cast<LD>(),
                                              in.risk.template cast<LD>(), in.drift_mps);
    typename M::VecNc fm;
    mpc->linear_term(in, fm);
    const LD fs = 1 + f.cwiseAbs().maxCoeff();
    EXPECT_LE(static_cast<double>((fm.template cast<LD>() - f).cwiseAbs().maxCoeff() / fs),
              testref::tol(1e-10, 2e-4));
    // cost() agrees with the simulated cost.
    typename M::VecNc U;
    for (int k = 0; k < Nc; ++k) U(k) = static_cast<Scalar>(s.uni(-0.5, 0.5));
    const LD Jref = testref::cost(pr, in.x0.template cast<LD>(), U.template cast<LD>(),
                                  in.risk.template cast<LD>(), in.drift_mps);
    EXPECT_NEAR(static_cast<double>(mpc->cost(in, U) / Jref), 1.0, testref::tol(1e-10, 1e-4));
  }
}

// The explicit law is the first move of the unconstrained optimum: the simulated cost's
// gradient (central differences) vanishes there, and any perturbation raises the cost.
TYPED_TEST(Prediction, ExplicitGainZeroesTheCostGradient) {
  constexpr int Np = TypeParam::np, Nc = TypeParam::nc;
  if (kScalarIsFloat && Np > 20) {
    GTEST_SKIP() << "float at Np >= 60: cond(H) ~ 1e5 leaves the explicit gain about 1e-4 "
                    "relative off the exact optimum, beyond a gradient test at float epsilon; "
                    "the double build holds it to 1e-12 (docs/control.md)";
  }
  using M = Mpc<Np, Nc>;
  auto mpc = std::make_unique<M>();
  testref::StateSampler s(13);
  const ModelParams mp = testcfg::model();
  ASSERT_EQ(mpc->configure(mp, testcfg::weights(), testcfg::limits(false)), MpcStatus::kOk);
  const testref::Problem pr =
      testref::make_problem(mpc->discrete_model(), testcfg::weights(), testcfg::limits(false),
                            OutputSelection::kTrackOffset, mp.Ts_s, Np, Nc);
  for (int t = 0; t < 5; ++t) {
    const MpcInput<Np> in = s.template sample<Np>(0.3, 0.5, true);
    typename M::VecNc f, Uu;
    mpc->linear_term(in, f);
    Uu.noalias() = -(mpc->hessian_inverse() * f);
    EXPECT_NEAR(mpc->explicit_control(in), Uu(0),
                testref::tol(1e-12, 1e-5) * (1 + std::abs(Uu(0))));
    // Same move through the gain row of eq. 20: u0 = -k (F x + T P + g d).
    MatL T(3 * Np, Np);
    mpc->fill_T(T);
    const VecL Y0 = mpc->F().template cast<LD>() * in.x0.template cast<LD>() +
                    T * in.risk.template cast<LD>() +
                    mpc->drift_column().template cast<LD>() * in.drift_mps;
    const LD u_row = -(mpc->gain_row().template cast<LD>() * Y0)(0);
    EXPECT_NEAR(static_cast<double>(u_row), Uu(0),
                testref::tol(1e-10, 1e-4) * (1 + std::abs(Uu(0))));
    const VecL U = Uu.template cast<LD>();
    const VecL x0 = in.x0.template cast<LD>(), P = in.risk.template cast<LD>();
    const LD J0 = testref::cost(pr, x0, U, P, in.drift_mps);
    const LD h = 1e-4L;
    LD gmax = 0, gscale = 0;
    for (int i = 0; i < Nc; ++i) {
      VecL up = U, dn = U;
      up(i) += h;
      dn(i) -= h;
      const LD Jp = testref::cost(pr, x0, up, P, in.drift_mps);
      const LD Jm = testref::cost(pr, x0, dn, P, in.drift_mps);
      gmax = std::max(gmax, std::abs((Jp - Jm) / (2 * h)));
      gscale = std::max(gscale, (Jp - J0) / (h * h));  // curvature scale ~ H_ii / 2
      EXPECT_GT(Jp, J0 - static_cast<LD>(testref::tol(1e-9, 1e-5)) * std::abs(J0));
      EXPECT_GT(Jm, J0 - static_cast<LD>(testref::tol(1e-9, 1e-5)) * std::abs(J0));
    }
    // |grad| relative to the curvature times a typical move (0.1 rad).
    // Float: the optimum itself is only float-accurate (cond(H) ~ 1e5).
    EXPECT_LE(static_cast<double>(gmax / (gscale * 0.1L + 1)), testref::tol(1e-9, 2e-2));
  }
}

TEST(MpcConfigure, RejectsBadConfigurationsAndKeepsThePreviousOne) {
  auto mpc = std::make_unique<Mpc<10, 10>>();
  MpcInput<10> in;
  MpcSolution<10> sol;
  EXPECT_EQ(mpc->solve(in, sol), SolveStatus::kNotConfigured);
  EXPECT_TRUE(std::isfinite(sol.u0_rad));
  EXPECT_EQ(sol.u0_rad, 0);
  ASSERT_EQ(mpc->configure(testcfg::model(), testcfg::weights(), testcfg::limits(true)),
            MpcStatus::kOk);
  const Scalar g0 = mpc->gain_x()(2);
  ModelParams bad = testcfg::model();
  bad.T_s = 0;
  EXPECT_EQ(mpc->configure(bad, testcfg::weights(), testcfg::limits(true)),
            MpcStatus::kModelInvalid);
  EXPECT_EQ(mpc->model_status(), ModelStatus::kTimeConstantNotPositive);
  MpcWeights w = testcfg::weights();
  w.R = -1;
  EXPECT_EQ(mpc->configure(testcfg::model(), w, testcfg::limits(true)), MpcStatus::kWeightsInvalid);
  MpcLimits l = testcfg::limits(true);
  l.rudder_limit_rad = 0;
  EXPECT_EQ(mpc->configure(testcfg::model(), testcfg::weights(), l), MpcStatus::kLimitsInvalid);
  MpcWeights zero{0, 0, 0, 0, 0};
  EXPECT_EQ(mpc->configure(testcfg::model(), zero, testcfg::limits(true)),
            MpcStatus::kWeightsInvalid);
  EXPECT_TRUE(mpc->configured());
  EXPECT_EQ(mpc->gain_x()(2), g0);
  EXPECT_GE(mpc->diagnostics().configure_failures, 4u);
}

TEST(MpcSpeed, GainsFollowTheSpeedAndNeverSilentlyLag) {
  auto mpc = std::make_unique<Mpc<60, 10>>();
  auto ref = std::make_unique<Mpc<60, 10>>();
  ASSERT_EQ(mpc->configure(testcfg::model(Discretisation::kZeroOrderHold, 2.0), testcfg::weights(),
                           testcfg::limits(true)),
            MpcStatus::kOk);
  bool rec = true;
  EXPECT_EQ(mpc->update_speed(Scalar(2.05), rec), MpcStatus::kOk);
  EXPECT_FALSE(rec);  // within the 0.1 m/s step
  EXPECT_EQ(mpc->configured_speed_mps(), Scalar(2.0));
  EXPECT_EQ(mpc->update_speed(Scalar(2.3), rec), MpcStatus::kOk);
  EXPECT_TRUE(rec);
  EXPECT_EQ(mpc->configured_speed_mps(), Scalar(2.3));
  ASSERT_EQ(ref->configure(testcfg::model(Discretisation::kZeroOrderHold, 2.3), testcfg::weights(),
                           testcfg::limits(true)),
            MpcStatus::kOk);
  EXPECT_LE((mpc->gain_x() - ref->gain_x()).cwiseAbs().maxCoeff(),
            Scalar(1e-6) * (1 + ref->gain_x().cwiseAbs().maxCoeff()));
  EXPECT_EQ(mpc->update_speed(Scalar(9.0), rec), MpcStatus::kSpeedClamped);
  EXPECT_TRUE(rec);
  EXPECT_EQ(mpc->configured_speed_mps(), kMaxSpeed_mps);
  EXPECT_EQ(mpc->update_speed(Scalar(0.0), rec), MpcStatus::kSpeedClamped);
  EXPECT_EQ(mpc->configured_speed_mps(), kMinSpeed_mps);
  EXPECT_EQ(mpc->update_speed(std::numeric_limits<Scalar>::quiet_NaN(), rec),
            MpcStatus::kSpeedInvalid);
  EXPECT_FALSE(rec);
  EXPECT_EQ(mpc->configured_speed_mps(), kMinSpeed_mps);
  EXPECT_GE(mpc->diagnostics().speed_recomputes, 3u);
  EXPECT_EQ(mpc->diagnostics().speed_invalid, 1u);
}

}  // namespace
}  // namespace usv::control
