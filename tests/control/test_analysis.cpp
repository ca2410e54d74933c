// Poles, zeros (paper section 3.3, as corrected in docs/control.md) and closed-loop
// eigenvalues of the unconstrained law.
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <complex>
#include <memory>

#include "mpc_test_config.hpp"
#include "usv/control/analysis.hpp"
#include "usv/control/horizons.hpp"

namespace usv::control {
namespace {

double ftol() { return kScalarIsFloat ? 1e-5 : 1e-9; }

TEST(Analysis, OneOneOneOneHasARightHalfPlaneZeroNearXi) {
  for (double xi : {0.001, 0.01, 0.1}) {
    for (double w : {1.0, 2.0, 4.0}) {
      ModelParams p = testcfg::model(Discretisation::kEuler, w);
      p.xi_per_s = static_cast<Scalar>(xi);
      PolesZeros pz;
      ASSERT_EQ(poles_zeros(p, Row4(1, 1, 1, 1), pz), AnalysisStatus::kOk);
      // K/(Ts+1) (s^3 + s^2 + w s - xi w)/s^3: numerator K/T (s^3 + s^2 + w s - xi w).
      ASSERT_EQ(pz.num_zeros, 3);
      const double KT = static_cast<double>(p.K / p.T_s);
      EXPECT_NEAR(pz.num_coeffs[0], KT, ftol() * KT);
      EXPECT_NEAR(pz.num_coeffs[1], KT, ftol() * KT);
      EXPECT_NEAR(pz.num_coeffs[2], KT * w, ftol() * KT * w);
      EXPECT_NEAR(pz.num_coeffs[3], -KT * xi * w, 1e-6 * KT);
      int rhp = 0;
      for (int i = 0; i < pz.num_zeros; ++i) {
        // Each zero really is a root of the stated numerator (independent of the solver).
        const std::complex<double> s = pz.zeros[i];
        EXPECT_LT(std::abs(s * s * s + s * s + w * s - xi * w), 1e-6 * (1 + w));
        if (s.real() > 0) {
          ++rhp;
          EXPECT_NEAR(s.real(), xi, 0.15 * xi);  // s = xi - (s^2 + s^3)/w ~ xi (1 - xi/w)
          EXPECT_NEAR(s.imag(), 0.0, 1e-9);
        }
      }
      EXPECT_EQ(rhp, 1) << "xi " << xi << " w " << w;
      // Poles: -1/T and a triple integrator.
      int at_zero = 0, at_nomoto = 0;
      for (int i = 0; i < pz.num_poles; ++i) {
        if (std::abs(pz.poles[i]) < 1e-6) ++at_zero;
        if (std::abs(pz.poles[i] + 1.0 / static_cast<double>(p.T_s)) < 1e-6) ++at_nomoto;
      }
      EXPECT_EQ(at_zero, 3);
      EXPECT_EQ(at_nomoto, 1);
    }
  }
}

TEST(Analysis, OneOneOneZeroIsMinimumPhase) {
  for (double w : {0.5, 2.0, 5.0}) {
    const ModelParams p = testcfg::model(Discretisation::kEuler, w);
    PolesZeros pz;
    ASSERT_EQ(poles_zeros(p, Row4(1, 1, 1, 0), pz), AnalysisStatus::kOk);
    // K/(Ts+1) (s^2 + s + w)/s^2: zeros -1/2 +- j sqrt(w - 1/4).
    ASSERT_EQ(pz.num_zeros, 2);
    EXPECT_EQ(pz.num_poles, 3);  // K/(Ts+1) / s^2 after the cancellation at the origin
    EXPECT_EQ(pz.cancelled, 1);
    for (int i = 0; i < 2; ++i) {
      EXPECT_LT(pz.zeros[i].real(), 0.0);
      EXPECT_NEAR(pz.zeros[i].real(), -0.5, 1e-6);
      EXPECT_NEAR(std::abs(pz.zeros[i].imag()), std::sqrt(w - 0.25), 1e-6);
    }
  }
  PolesZeros pz;
  EXPECT_EQ(poles_zeros(testcfg::model(), Row4::Zero(), pz), AnalysisStatus::kZeroOutput);
  ModelParams bad = testcfg::model();
  bad.K = 0;
  EXPECT_EQ(poles_zeros(bad, Row4(1, 1, 1, 1), pz), AnalysisStatus::kModelInvalid);
}

template <int Np, int Nc>
void expect_stable_and_consistent(double speed) {
  auto mpc = std::make_unique<Mpc<Np, Nc>>();
  ASSERT_EQ(mpc->configure(testcfg::model(Discretisation::kZeroOrderHold, speed),
                           testcfg::weights(), testcfg::limits(true)),
            MpcStatus::kOk);
  ClosedLoopReport rep;
  ASSERT_EQ(check_closed_loop_stable(*mpc, rep), AnalysisStatus::kOk) << rep.reason;
  EXPECT_LT(rep.spectral_radius, 1.0);
  // Independent check: each eigenvalue is a root of det(lambda I - Acl), and the norm of
  // Acl^n x decays at the rate of the spectral radius.
  const Eigen::Matrix4d Acl =
      mpc->discrete_model().A.template cast<double>() -
      mpc->discrete_model().B.template cast<double>() * mpc->gain_x().template cast<double>();
  for (const auto& l : rep.eigenvalues) {
    const Eigen::Matrix4cd Mm = l * Eigen::Matrix4cd::Identity() - Acl.cast<std::complex<double>>();
    EXPECT_LT(std::abs(Mm.determinant()), 1e-8);
  }
  Eigen::Vector4d x(0.1, 0.3, 5.0, 1.0);
  for (int i = 0; i < 4000; ++i) x = Acl * x;
  EXPECT_LT(x.norm(), 5.0 * std::pow(rep.spectral_radius, 4000.0) * 1e3 + 1e-12);
}

TEST(Analysis, DefaultAndPaperHorizonsAreStableOverTheSpeedRange) {
  for (double v : {0.3, 1.0, 2.0, 4.0, 5.0}) {
    expect_stable_and_consistent<10, 10>(v);
    expect_stable_and_consistent<20, 20>(v);
    expect_stable_and_consistent<60, 10>(v);
    expect_stable_and_consistent<80, 10>(v);
  }
  auto scratch = std::make_unique<DefaultMpc>();
  ClosedLoopReport rep;
  Scalar worst = 0;
  EXPECT_EQ(check_closed_loop_stable_over_speeds(*scratch, testcfg::model(), testcfg::weights(),
                                                 testcfg::limits(true),
                                                 OutputSelection::kTrackOffset, 12, rep, worst),
            AnalysisStatus::kOk)
      << rep.reason;
}

TEST(Analysis, UnstableConfigurationIsRejectedWithAReason) {
  auto mpc = std::make_unique<Mpc<10, 10>>();
  // xi = 0: the risk state never decays and e tracks it: an eigenvalue on the unit circle.
  ModelParams p = testcfg::model();
  p.xi_per_s = 0;
  ASSERT_EQ(mpc->configure(p, testcfg::weights(), testcfg::limits(true)), MpcStatus::kOk);
  ClosedLoopReport rep;
  EXPECT_EQ(check_closed_loop_stable(*mpc, rep), AnalysisStatus::kUnstable);
  EXPECT_GE(rep.spectral_radius, 1.0 - 1e-9);
  EXPECT_STRNE(rep.reason, "stable");
  // A gain that destabilises the loop (e.g. the wrong sign) is rejected too.
  ASSERT_EQ(mpc->configure(testcfg::model(), testcfg::weights(), testcfg::limits(true)),
            MpcStatus::kOk);
  EXPECT_EQ(check_closed_loop_stable(mpc->discrete_model(), Row4(-mpc->gain_x()),
                                     OutputSelection::kTrackOffset, rep),
            AnalysisStatus::kUnstable);
  // The paper's outputs: the U_sum integrator is excluded and said so.
  ASSERT_EQ(mpc->configure(testcfg::model(), testcfg::weights(), testcfg::limits(true),
                           OutputSelection::kPaperRUpsiE),
            MpcStatus::kOk);
  EXPECT_EQ(check_closed_loop_stable(*mpc, rep), AnalysisStatus::kOk) << rep.reason;
  EXPECT_TRUE(rep.risk_mode_excluded);
  auto unconf = std::make_unique<Mpc<10, 10>>();
  EXPECT_EQ(check_closed_loop_stable(*unconf, rep), AnalysisStatus::kNotConfigured);
}

}  // namespace
}  // namespace usv::control
