// Model validation and discretisation against independent references.
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "mpc_reference.hpp"
#include "mpc_test_config.hpp"
#include "usv/control/model.hpp"

namespace usv::control {
namespace {

using LD = long double;
using V4 = Eigen::Matrix<LD, 4, 1>;

TEST(Model, ValidateRejectsBadParameters) {
  const ModelParams good = testcfg::model();
  EXPECT_EQ(validate(good), ModelStatus::kOk);
  ModelParams p = good;
  p.K = 0;
  EXPECT_EQ(validate(p), ModelStatus::kGainNotPositive);
  p = good;
  p.T_s = -1;
  EXPECT_EQ(validate(p), ModelStatus::kTimeConstantNotPositive);
  p = good;
  p.speed_mps = Scalar(0.2);
  EXPECT_EQ(validate(p), ModelStatus::kSpeedOutOfRange);
  p.speed_mps = Scalar(5.2);
  EXPECT_EQ(validate(p), ModelStatus::kSpeedOutOfRange);
  p = good;
  p.Ts_s = 0;
  EXPECT_EQ(validate(p), ModelStatus::kSamplePeriodInvalid);
  p = good;
  p.xi_per_s = -0.1f;
  EXPECT_EQ(validate(p), ModelStatus::kXiNegative);
  p = good;
  p.risk_gain = -1;
  EXPECT_EQ(validate(p), ModelStatus::kRiskGainNegative);
  p = good;
  p.K = std::numeric_limits<Scalar>::quiet_NaN();
  EXPECT_EQ(validate(p), ModelStatus::kNonFinite);
  p = good;
  p.discretisation = static_cast<Discretisation>(7);
  EXPECT_EQ(validate(p), ModelStatus::kBadDiscretisation);
  DiscreteModel d{};
  d.A.setConstant(42);
  p = good;
  p.K = -1;
  EXPECT_EQ(discretise(p, d), ModelStatus::kGainNotPositive);
  EXPECT_EQ(d.A(0, 0), 42);  // untouched on failure
  EXPECT_STRNE(to_string(ModelStatus::kSpeedOutOfRange), "");
}

TEST(Model, ContinuousMatricesAreThePapersRows) {
  const ModelParams p = testcfg::model(Discretisation::kEuler, 3.0);
  ContinuousModel c{};
  ASSERT_EQ(continuous_model(p, c), ModelStatus::kOk);
  EXPECT_NEAR(static_cast<double>(c.A(0, 0)), static_cast<double>(-1 / p.T_s), 1e-6);
  EXPECT_NEAR(static_cast<double>(c.A(1, 0)), static_cast<double>(1), 1e-6);
  EXPECT_NEAR(static_cast<double>(c.A(2, 1)), static_cast<double>(3), 1e-6);
  EXPECT_NEAR(static_cast<double>(c.A(3, 2)), static_cast<double>(-p.xi_per_s), 1e-6);
  EXPECT_NEAR(static_cast<double>(c.B(0)), static_cast<double>(p.K / p.T_s), 1e-6);
  EXPECT_NEAR(static_cast<double>(c.D_risk(3)), static_cast<double>(3 * p.risk_gain), 1e-6);
  EXPECT_NEAR(static_cast<double>(c.G_drift(2)), static_cast<double>(1), 1e-6);
  EXPECT_EQ(c.A.col(3).cwiseAbs().sum(), 0);  // nothing reads U_sum in the dynamics
}

// x' = A x + B u + D p + G d with constant inputs, integrated by RK4 with 1000 sub-steps
// in long double (global error ~ (Ts/2000)^4: far below double rounding).
V4 rk4_reference(const ContinuousModel& c, const V4& x0, LD u, LD p, LD d, LD Ts) {
  const Eigen::Matrix<LD, 4, 4> A = c.A.cast<LD>();
  const V4 w = c.B.cast<LD>() * u + c.D_risk.cast<LD>() * p + c.G_drift.cast<LD>() * d;
  const int n = 1000;
  const LD h = Ts / n;
  V4 x = x0;
  for (int i = 0; i < n; ++i) {
    const V4 k1 = A * x + w;
    const V4 k2 = A * (x + h / 2 * k1) + w;
    const V4 k3 = A * (x + h / 2 * k2) + w;
    const V4 k4 = A * (x + h * k3) + w;
    x += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  return x;
}

TEST(Model, ZeroOrderHoldMatchesFineRk4AndEulerDoesNot) {
  testref::StateSampler s(7);
  for (double speed : {0.3, 1.0, 2.0, 5.0}) {
    for (double Ts : {0.02, 0.08, 0.5}) {
      ModelParams p = testcfg::model(Discretisation::kZeroOrderHold, speed);
      p.Ts_s = static_cast<Scalar>(Ts);
      ContinuousModel c{};
      DiscreteModel zoh{}, euler{};
      ASSERT_EQ(continuous_model(p, c), ModelStatus::kOk);
      ASSERT_EQ(discretise(p, zoh), ModelStatus::kOk);
      p.discretisation = Discretisation::kEuler;
      ASSERT_EQ(discretise(p, euler), ModelStatus::kOk);
      // Euler is exactly I + A Ts.
      const Mat4 eulerA = Mat4::Identity() + c.A * p.Ts_s;
      EXPECT_LE((euler.A - eulerA).cwiseAbs().maxCoeff(), 1e-6);
      EXPECT_LE((euler.B - c.B * p.Ts_s).cwiseAbs().maxCoeff(), 1e-7);
      double worst_zoh = 0, worst_euler = 0;
      for (int t = 0; t < 5; ++t) {
        V4 x0;
        x0 << s.uni(-0.5, 0.5), s.uni(-1, 1), s.uni(-10, 10), s.uni(-3, 3);
        const LD u = s.uni(-0.5, 0.5), pr = s.uni(-1, 1), d = s.uni(-0.5, 0.5);
        const V4 ref = rk4_reference(c, x0, u, pr, d, static_cast<LD>(p.Ts_s));
        const auto step = [&](const DiscreteModel& m) {
          return V4(m.A.cast<LD>() * x0 + m.B.cast<LD>() * u + m.D_risk.cast<LD>() * pr +
                    m.G_drift.cast<LD>() * d);
        };
        const LD scale = 1 + ref.cwiseAbs().maxCoeff();
        worst_zoh = std::max(worst_zoh,
                             static_cast<double>((step(zoh) - ref).cwiseAbs().maxCoeff() / scale));
        worst_euler = std::max(
            worst_euler, static_cast<double>((step(euler) - ref).cwiseAbs().maxCoeff() / scale));
      }
      // Float: the matrices are computed in double and rounded to float (~6e-8 relative).
      EXPECT_LE(worst_zoh, testref::tol(1e-13, 5e-7)) << "speed " << speed << " Ts " << Ts;
      // Euler's one-step error is O((A Ts)^2): visible, which is why ZOH is the default.
      EXPECT_GE(worst_euler, 1e-5 * Ts) << "speed " << speed << " Ts " << Ts;
    }
  }
}

}  // namespace
}  // namespace usv::control
