// The drift estimator on an exactly integrated kinematic track: converges to the true
// cross current, is bounded, rejects jumps.
#include <gtest/gtest.h>

#include <cmath>

#include "scalar_cast.hpp"
#include "usv/control/current_estimator.hpp"

namespace {
using namespace usv::control;

using usv::control::test::D;
using usv::control::test::S;

// e' = w sin(psi_bar) + d with psi_bar = A sin(om t) (a weaving vessel), integrated with
// 200 substeps per tick.
struct Track {
  double e = 0.5, t = 0;
  double w = 0, d = 0, amp = 0, om = 0;
  double psi(double tt) const { return amp * std::sin(om * tt); }
  double rate(double tt) const { return amp * om * std::cos(om * tt); }
  void advance(double Ts) {
    const int n = 200;
    const double h = Ts / n;
    for (int i = 0; i < n; ++i) {
      const double tm = t + 0.5 * h;
      e += h * (w * std::sin(psi(tm)) + d);
      t += h;
    }
  }
};

TEST(CurrentEstimator, ConvergesToTheCrossCurrent) {
  for (double d_true : {-0.6, -0.2, 0.3, 0.8}) {
    CurrentEstimator est;
    CurrentParams p;
    // The observer itself, every update whole (this weave turns at up to 12 deg/s; the
    // turn-rate weighting is tested below).
    p.turn_rate_scale_radps = 0;
    ASSERT_EQ(est.configure(p, S(0.08)), CurrentStatus::kOk);
    Track tr{0.5, 0, 2.0, d_true, 0.3, 0.7};
    for (int k = 0; k < 600; ++k) {  // 48 s = 16 tau
      est.update(S(tr.e), S(tr.psi(tr.t)), S(tr.rate(tr.t)), S(tr.w));
      tr.advance(0.08);
    }
    // The residual is the midpoint rule's error on a weaving heading, not a bias of the method.
    EXPECT_NEAR(D(est.drift_mps()), d_true, 0.01) << d_true;
  }
}

TEST(CurrentEstimator, IsBoundedAndRejectsJumps) {
  CurrentEstimator est;
  CurrentParams p;
  p.max_drift_mps = S(0.5);
  ASSERT_EQ(est.configure(p, S(0.08)), CurrentStatus::kOk);
  Track tr{0, 0, 1.0, 1.2, 0.0, 1.0};  // current faster than 0.7 w and than the bound
  for (int k = 0; k < 400; ++k) {
    est.update(S(tr.e), 0, 0, S(tr.w));
    tr.advance(0.08);
  }
  EXPECT_NEAR(D(est.drift_mps()), 0.5, 1e-6);
  EXPECT_GT(est.diagnostics().saturated, 0u);
  // A 3 m position jump is not a current.
  const Scalar before = est.drift_mps();
  est.update(S(tr.e + 3.0), 0, 0, S(tr.w));
  EXPECT_EQ(D(est.drift_mps()), D(before));
  EXPECT_EQ(est.diagnostics().innovations_rejected, 1u);
  // The speed bound: at 0.5 m/s the estimate cannot exceed 0.35 m/s.
  est.update(S(tr.e), 0, 0, S(0.5));
  EXPECT_LE(D(est.drift_mps()), 0.35 + 1e-6);
  // Non-finite input and low speed: no update.
  const Scalar held = est.drift_mps();
  est.update(S(NAN), 0, 0, S(2));
  est.update(S(tr.e), 0, 0, S(0.1));
  EXPECT_EQ(D(est.drift_mps()), D(held));
  est.reset();
  EXPECT_EQ(D(est.drift_mps()), 0.0);
  CurrentParams bad;
  bad.time_constant_s = 0;
  EXPECT_EQ(est.configure(bad, S(0.08)), CurrentStatus::kBadParams);
}

// A hull that sways outward in its turns (lateral velocity -k r, no current): learned as
// a current, the sway makes a drift estimate that follows the weave a tau late; weighted
// by the yaw rate, the estimate stays near zero. A current is still learned on straight
// running.
TEST(CurrentEstimator, SwayInTurnsIsNotLearnedAsACurrent) {
  constexpr double kSway_m_per_rad = 3.0;  // 0.2 m/s at 0.065 rad/s (the 3-DOF plant's order)
  const auto rms_estimate = [](double turn_rate_scale_radps) {
    CurrentEstimator est;
    CurrentParams p;
    p.time_constant_s = S(10.0);  // the firmware's
    p.turn_rate_scale_radps = S(turn_rate_scale_radps);
    EXPECT_EQ(est.configure(p, S(0.08)), CurrentStatus::kOk);
    const double w = 0.7, amp = 0.25, om = 2.0 * 3.14159265358979323846 / 28.0;
    double e = 0, t = 0, sq = 0;
    int n = 0;
    for (int k = 0; k < 3500; ++k) {  // 280 s, ten weaves
      const double psi = amp * std::sin(om * t), r = amp * om * std::cos(om * t);
      est.update(S(e), S(psi), S(r), S(w));
      const int sub = 200;
      const double h = 0.08 / sub;
      for (int i = 0; i < sub; ++i) {
        const double tm = t + 0.5 * h;
        const double rm = amp * om * std::cos(om * tm);
        e += h * (w * std::sin(amp * std::sin(om * tm)) - kSway_m_per_rad * rm);
        t += h;
      }
      if (k > 700) {
        sq += D(est.drift_mps()) * D(est.drift_mps());
        ++n;
      }
    }
    return std::sqrt(sq / n);
  };
  const double whole = rms_estimate(0.0), weighted = rms_estimate(0.0349);
  EXPECT_GT(whole, 0.03) << "the sway, learned whole, is a drift of several cm/s";
  EXPECT_LT(weighted, 0.5 * whole) << whole << " m/s RMS learned whole, " << weighted;

  // Straight running in a 0.3 m/s cross current: learned as before.
  CurrentEstimator est;
  ASSERT_EQ(est.configure(CurrentParams{}, S(0.08)), CurrentStatus::kOk);
  Track tr{0.5, 0, 2.0, 0.3, 0.0, 1.0};
  for (int k = 0; k < 600; ++k) {
    est.update(S(tr.e), 0, 0, S(tr.w));
    tr.advance(0.08);
  }
  EXPECT_NEAR(D(est.drift_mps()), 0.3, 0.01);
  CurrentParams bad;
  bad.turn_rate_scale_radps = S(-1);
  EXPECT_EQ(est.configure(bad, S(0.08)), CurrentStatus::kBadParams);
}

TEST(CurrentEstimator, DisabledGivesZero) {
  CurrentEstimator est;
  CurrentParams p;
  p.enabled = false;
  ASSERT_EQ(est.configure(p, S(0.08)), CurrentStatus::kOk);
  Track tr{0, 0, 2.0, 0.5, 0.0, 1.0};
  for (int k = 0; k < 100; ++k) {
    est.update(S(tr.e), 0, 0, S(tr.w));
    tr.advance(0.08);
  }
  EXPECT_EQ(D(est.drift_mps()), 0.0);
}

}  // namespace
