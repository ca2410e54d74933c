// HeadingFilter: discretisation against brute-force integration, the covariance and state
// recursion against an independent long-double Kalman filter (joint 2x2 update, not the
// filter's sequential scalar ones), the steady state against the Riccati equation, heading
// wrap, rejection of non-finite input, gating, noise reduction on a simulated noisy run
// (with the simulator's sensor-noise figures), no heap, and the closed loop with the
// TrackController on a noisy plant.
#include "usv/control/heading_filter.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>

#include "alloc_counter.hpp"
#include "closed_loop_harness.hpp"
#include "scalar_cast.hpp"

namespace {
using namespace usv::control;
using usv::control::test::deg2rad;
using LD = long double;

using usv::control::test::D;
using usv::control::test::S;
// "Taken as measured": exact up to the Scalar's rounding of the wrap.
constexpr double kExact = kScalarIsFloat ? 1e-6 : 1e-12;

PositionFilterParams position_params() { return default_position_filter_params(S(0.08)); }

// The sensor-noise scenario's figures (docs/scenarios.md) on the SL-20Y model.
HeadingFilterParams noisy_params() {
  HeadingFilterParams p;
  p.K_per_s = S(0.6463);
  p.T_s = S(1.0674);
  p.Ts_s = S(0.08);
  p.heading_sigma_rad = S(deg2rad(1.0));
  p.rate_sigma_radps = S(deg2rad(0.5));
  p.rate_walk_radps_per_rt_s = S(deg2rad(0.5));
  p.disturbance_sigma_radps = S(deg2rad(2.5));
  p.disturbance_tau_s = S(2.0);
  return p;
}

// ---- independent reference: plain arrays, long double -------------------------------
struct Ref {
  LD A[3][3], Bv[3], Qc[3][3];
};
Ref continuous(const HeadingFilterParams& p) {
  const LD K = p.K_per_s, T = p.T_s, tau = p.disturbance_tau_s;
  Ref r{};
  r.A[0][1] = 1;
  r.A[1][1] = -1 / T;
  r.A[1][2] = 1 / T;
  r.A[2][2] = -1 / tau;
  r.Bv[1] = K / T;
  r.Qc[1][1] = LD(p.rate_walk_radps_per_rt_s) * LD(p.rate_walk_radps_per_rt_s);
  r.Qc[2][2] = 2 * LD(p.disturbance_sigma_radps) * LD(p.disturbance_sigma_radps) / tau;
  return r;
}
// RK4 of z' = A z + B u over t with n steps (u held).
void integrate(const Ref& c, LD z[3], LD u, LD t, int n) {
  const LD h = t / n;
  auto f = [&](const LD* a, LD* d) {
    for (int i = 0; i < 3; ++i) {
      d[i] = c.Bv[i] * u;
      for (int j = 0; j < 3; ++j) d[i] += c.A[i][j] * a[j];
    }
  };
  for (int s = 0; s < n; ++s) {
    LD k1[3], k2[3], k3[3], k4[3], tmp[3];
    f(z, k1);
    for (int i = 0; i < 3; ++i) tmp[i] = z[i] + h / 2 * k1[i];
    f(tmp, k2);
    for (int i = 0; i < 3; ++i) tmp[i] = z[i] + h / 2 * k2[i];
    f(tmp, k3);
    for (int i = 0; i < 3; ++i) tmp[i] = z[i] + h * k3[i];
    f(tmp, k4);
    for (int i = 0; i < 3; ++i) z[i] += h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
  }
}
// Phi(t) column by column.
void transition(const Ref& c, LD t, LD Phi[3][3]) {
  for (int j = 0; j < 3; ++j) {
    LD z[3] = {0, 0, 0};
    z[j] = 1;
    integrate(c, z, 0, t, 200);
    for (int i = 0; i < 3; ++i) Phi[i][j] = z[i];
  }
}

TEST(HeadingFilter, DiscretisationMatchesBruteForceIntegration) {
  for (double tau : {0.5, 2.0, 20.0}) {
    HeadingFilterParams p = noisy_params();
    p.disturbance_tau_s = S(tau);
    HeadingFilter f;
    ASSERT_EQ(f.configure(p), HeadingFilterConfigStatus::kOk);
    const Ref c = continuous(p);
    const LD Ts = p.Ts_s;
    LD Phi[3][3];
    transition(c, Ts, Phi);
    LD z[3] = {0, 0, 0};
    integrate(c, z, 1, Ts, 2000);  // response to a unit rudder held over the tick
    const double tol = kScalarIsFloat ? 1e-6 : 1e-12;
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(D(f.Bd()(i)), double(z[i]), tol) << i;
      for (int j = 0; j < 3; ++j) EXPECT_NEAR(D(f.Ad()(i, j)), double(Phi[i][j]), tol) << i << j;
    }
    // Qd = int_0^Ts Phi(s) Qc Phi(s)' ds by composite Simpson over 400 intervals.
    const int n = 400;
    LD Q[3][3] = {};
    for (int k = 0; k <= n; ++k) {
      const LD s = Ts * k / n;
      const LD w = (k == 0 || k == n) ? 1 : (k % 2 ? 4 : 2);
      LD F[3][3];
      transition(c, s, F);
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
          for (int a = 0; a < 3; ++a) Q[i][j] += w * Ts / (3 * n) * F[i][a] * c.Qc[a][a] * F[j][a];
    }
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        const double scale = std::fabs(double(Q[i][i] * Q[j][j])) > 0
                                 ? std::sqrt(std::fabs(double(Q[i][i] * Q[j][j])))
                                 : 1e-30;
        EXPECT_NEAR(D(f.Qd()(i, j)) / scale, double(Q[i][j]) / scale, kScalarIsFloat ? 1e-4 : 1e-9)
            << i << j << " tau " << tau;
      }
  }
}

// Independent filter: joint 2x2 measurement update with an explicit inverse, wrap by hand.
struct RefKf {
  LD A[3][3], B[3], Q[3][3], x[3], P[3][3], R[2];
  void predict(LD u) {
    LD xn[3], AP[3][3], Pn[3][3];
    for (int i = 0; i < 3; ++i) {
      xn[i] = B[i] * u;
      for (int j = 0; j < 3; ++j) xn[i] += A[i][j] * x[j];
    }
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        AP[i][j] = 0;
        for (int k = 0; k < 3; ++k) AP[i][j] += A[i][k] * P[k][j];
      }
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        Pn[i][j] = Q[i][j];
        for (int k = 0; k < 3; ++k) Pn[i][j] += AP[i][k] * A[j][k];
      }
    for (int i = 0; i < 3; ++i) {
      x[i] = xn[i];
      for (int j = 0; j < 3; ++j) P[i][j] = Pn[i][j];
    }
  }
  void update(LD zh, LD zr) {
    const LD pi = 3.141592653589793238462643383279L;
    LD nh = zh - x[0];
    while (nh > pi) nh -= 2 * pi;
    while (nh <= -pi) nh += 2 * pi;
    const LD nu[2] = {nh, zr - x[1]};
    const LD s00 = P[0][0] + R[0], s01 = P[0][1], s10 = P[1][0], s11 = P[1][1] + R[1];
    const LD det = s00 * s11 - s01 * s10;
    const LD Si[2][2] = {{s11 / det, -s01 / det}, {-s10 / det, s00 / det}};
    LD Kg[3][2];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 2; ++j) Kg[i][j] = P[i][0] * Si[0][j] + P[i][1] * Si[1][j];
    for (int i = 0; i < 3; ++i) x[i] += Kg[i][0] * nu[0] + Kg[i][1] * nu[1];
    LD Pn[3][3];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) Pn[i][j] = P[i][j] - Kg[i][0] * P[0][j] - Kg[i][1] * P[1][j];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) P[i][j] = Pn[i][j];
  }
};

RefKf reference_from(const HeadingFilter& f, const HeadingFilterParams& p) {
  RefKf r{};
  for (int i = 0; i < 3; ++i) {
    r.B[i] = D(f.Bd()(i));
    for (int j = 0; j < 3; ++j) {
      r.A[i][j] = D(f.Ad()(i, j));  // the discretisation is checked in its own test
      r.Q[i][j] = D(f.Qd()(i, j));
      r.P[i][j] = D(f.covariance()(i, j));
    }
    r.x[i] = D(f.state()(i));
  }
  r.R[0] = LD(p.heading_sigma_rad) * LD(p.heading_sigma_rad);
  r.R[1] = LD(p.rate_sigma_radps) * LD(p.rate_sigma_radps);
  return r;
}

TEST(HeadingFilter, RecursionMatchesAnIndependentKalmanFilter) {
  const HeadingFilterParams p = noisy_params();
  HeadingFilter f;
  ASSERT_EQ(f.configure(p), HeadingFilterConfigStatus::kOk);
  HeadingEstimate e;
  ASSERT_EQ(f.step(0, S(deg2rad(355)), S(0.01), e), HeadingFilterStatus::kInitialised);
  RefKf r = reference_from(f, p);
  std::mt19937 rng(11);
  std::normal_distribution<double> n(0, 1);
  double psi = deg2rad(355);
  const double tol = kScalarIsFloat ? 2e-4 : 1e-10;
  for (int k = 0; k < 600; ++k) {
    const double u = deg2rad(20) * std::sin(0.05 * k);
    psi += 0.08 * 0.6463 * u;  // crosses north several times
    const double zh = wrap_two_pi(psi + deg2rad(1.0) * n(rng));
    const double zr = 0.6463 * u + deg2rad(0.5) * n(rng);
    ASSERT_EQ(f.step(S(u), S(zh), S(zr), e), HeadingFilterStatus::kOk) << k;
    r.predict(u);
    r.update(zh, zr);
    LD dpsi = r.x[0] - LD(D(f.state()(0)));
    const LD pi = 3.141592653589793238462643383279L;
    while (dpsi > pi) dpsi -= 2 * pi;
    while (dpsi <= -pi) dpsi += 2 * pi;
    ASSERT_NEAR(double(dpsi), 0.0, tol) << k;
    ASSERT_NEAR(D(f.state()(1)), double(r.x[1]), tol) << k;
    ASSERT_NEAR(D(f.state()(2)), double(r.x[2]), tol) << k;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        const double scale = double(std::sqrt(r.P[i][i] * r.P[j][j]));
        ASSERT_NEAR(D(f.covariance()(i, j)) / scale, double(r.P[i][j]) / scale, tol * 10)
            << k << " " << i << j;
      }
    ASSERT_GE(D(f.state()(0)), 0.0);
    ASSERT_LT(D(f.state()(0)), 2 * kPi);
  }
}

TEST(HeadingFilter, SteadyStateCovarianceSolvesTheRiccatiEquation) {
  const HeadingFilterParams p = noisy_params();
  HeadingFilter f;
  ASSERT_EQ(f.configure(p), HeadingFilterConfigStatus::kOk);
  HeadingEstimate e;
  ASSERT_EQ(f.step(0, 0, 0, e), HeadingFilterStatus::kInitialised);
  for (int k = 0; k < 3000; ++k) ASSERT_EQ(f.step(0, 0, 0, e), HeadingFilterStatus::kOk);
  // The posterior P must be a fixed point of P = M - M H'(H M H' + R)^-1 H M with
  // M = A P A' + Q (the filter form of the discrete algebraic Riccati equation), evaluated
  // by the independent reference.
  RefKf r = reference_from(f, p);
  LD P0[3][3];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) P0[i][j] = r.P[i][j];
  r.predict(0);
  r.update(0, 0);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      EXPECT_NEAR(double(r.P[i][j] / std::sqrt(P0[i][i] * P0[j][j])),
                  double(P0[i][j] / std::sqrt(P0[i][i] * P0[j][j])), kScalarIsFloat ? 1e-4 : 1e-9);
  // And it filters: the steady heading and rate sigmas are well below the sensors'.
  EXPECT_LT(D(e.heading_sigma_rad), 0.6 * deg2rad(1.0));
  EXPECT_LT(D(e.rate_sigma_radps), 0.8 * deg2rad(0.5));
  EXPECT_GT(D(e.heading_sigma_rad), 0.0);
}

TEST(HeadingFilter, ReducesNoiseOnASimulatedNoisyRun) {
  // Plant: the Nomoto hull with a Gauss-Markov yaw disturbance of 2 deg/s rudder-fixed RMS
  // (docs/scenarios.md's wave model, tau 2 s) and sensors of 1 deg / 0.5 deg/s; the rudder
  // a slow pseudo-random manoeuvre. Integrated at 10 ms by Euler-Maruyama, independently
  // of the filter's discretisation.
  const HeadingFilterParams p = noisy_params();
  HeadingFilter f;
  ASSERT_EQ(f.configure(p), HeadingFilterConfigStatus::kOk);
  std::mt19937 rng(2024);
  std::normal_distribution<double> n(0, 1);
  const double K = 0.6463, T = 1.0674, tau = 2.0, sig_r = deg2rad(2.0);
  const double sig_w = sig_r * std::sqrt((tau + T) / tau);  // docs/scenarios.md
  double psi = 1.0, r = 0, w = 0;
  double raw_h = 0, raw_r = 0, kf_h = 0, kf_r = 0, norm_h = 0;
  int count = 0;
  HeadingEstimate e;
  double u = 0;
  for (int k = 0; k < 20000; ++k) {
    if (k % 50 == 0) u = deg2rad(15) * std::sin(0.013 * k) + deg2rad(5) * n(rng);
    for (int s = 0; s < 8; ++s) {
      const double h = 0.01;
      w += -w / tau * h + sig_w * std::sqrt(2 * h / tau) * n(rng);
      const double rd = (K * u + w - r) / T;
      psi += r * h;
      r += rd * h;
    }
    const double zh = wrap_two_pi(psi + deg2rad(1.0) * n(rng));
    const double zr = r + deg2rad(0.5) * n(rng);
    const HeadingFilterStatus st = f.step(S(u), S(zh), S(zr), e);
    ASSERT_TRUE(st == HeadingFilterStatus::kOk || st == HeadingFilterStatus::kInitialised);
    if (k < 200) continue;
    const double eh = wrap_pi(D(e.heading_rad) - psi), er = D(e.yaw_rate_radps) - r;
    raw_h += std::pow(wrap_pi(zh - psi), 2);
    raw_r += std::pow(zr - r, 2);
    kf_h += eh * eh;
    kf_r += er * er;
    norm_h += eh * eh / (D(e.heading_sigma_rad) * D(e.heading_sigma_rad));
    ++count;
  }
  raw_h = std::sqrt(raw_h / count), raw_r = std::sqrt(raw_r / count);
  kf_h = std::sqrt(kf_h / count), kf_r = std::sqrt(kf_r / count);
  std::printf(
      "heading rms raw %.3f deg, filtered %.3f deg; rate rms raw %.3f deg/s, filtered "
      "%.3f deg/s\n",
      raw_h * 180 / kPi, kf_h * 180 / kPi, raw_r * 180 / kPi, kf_r * 180 / kPi);
  EXPECT_NEAR(raw_h, deg2rad(1.0), deg2rad(0.05));  // the noise is what it should be
  EXPECT_LT(kf_h, 0.6 * raw_h);
  EXPECT_LT(kf_r, 0.7 * raw_r);
  // Consistent: the errors are about what the filter's covariance says.
  const double nees = norm_h / count;
  EXPECT_GT(nees, 0.5);
  EXPECT_LT(nees, 2.0);
  EXPECT_EQ(f.diagnostics().reinitialisations, 0u);
}

TEST(HeadingFilter, HeadingWrapIsHandledAcrossNorth) {
  EXPECT_NEAR(wrap_heading_innovation(deg2rad(1.0), deg2rad(359.0)), deg2rad(2.0), 1e-12);
  EXPECT_NEAR(wrap_heading_innovation(deg2rad(359.0), deg2rad(1.0)), deg2rad(-2.0), 1e-12);
  HeadingFilterParams p = noisy_params();
  HeadingFilter f;
  ASSERT_EQ(f.configure(p), HeadingFilterConfigStatus::kOk);
  // A steady turn to starboard through north at 3 deg/s, perfect sensors.
  const double rate = deg2rad(3.0), u = rate / 0.6463;
  double psi = deg2rad(350);
  HeadingEstimate e;
  double max_err = 0;
  for (int k = 0; k < 200; ++k) {
    const HeadingFilterStatus st = f.step(S(u), S(wrap_two_pi(psi)), S(rate), e);
    ASSERT_NE(st, HeadingFilterStatus::kReinitialised) << k;
    if (k > 0) max_err = std::fmax(max_err, std::fabs(wrap_pi(D(e.heading_rad) - psi)));
    ASSERT_GE(D(e.heading_rad), 0.0);
    ASSERT_LT(D(e.heading_rad), 2 * kPi);
    psi += rate * 0.08;
  }
  EXPECT_LT(max_err, deg2rad(0.05));
  EXPECT_NEAR(D(e.yaw_rate_radps), rate, deg2rad(0.05));
}

TEST(HeadingFilter, NonFiniteInputIsRejectedAndNeverPropagates) {
  HeadingFilter f;
  HeadingEstimate e;
  EXPECT_EQ(f.step(0, 0, 0, e), HeadingFilterStatus::kNotConfigured);
  EXPECT_FALSE(e.valid);
  HeadingFilterParams p = noisy_params();
  p.max_predict_only_ticks = 3;
  ASSERT_EQ(f.configure(p), HeadingFilterConfigStatus::kOk);
  const Scalar nan = S(NAN), inf = S(INFINITY);
  // Before the first heading: nothing to offer.
  EXPECT_EQ(f.step(0, nan, 0, e), HeadingFilterStatus::kHeadingRejected);
  EXPECT_FALSE(e.valid);
  ASSERT_EQ(f.step(0, S(1.0), nan, e), HeadingFilterStatus::kInitialised);  // rate unknown: wide
  EXPECT_TRUE(e.valid);
  for (int k = 0; k < 20; ++k) ASSERT_EQ(f.step(S(0.1), S(1.0), 0, e), HeadingFilterStatus::kOk);
  for (Scalar bad : {nan, inf, -inf}) {
    const HeadingFilter::Vec3 x_before = f.state();
    EXPECT_EQ(f.step(bad, S(1.0), 0, e), HeadingFilterStatus::kInputRejected);
    EXPECT_TRUE(e.valid);
    EXPECT_EQ(f.state(), x_before);  // unchanged
    EXPECT_EQ(f.step(0, bad, 0, e), HeadingFilterStatus::kHeadingRejected);
    EXPECT_TRUE(f.state().allFinite());
    EXPECT_TRUE(f.covariance().allFinite());
    EXPECT_EQ(f.step(0, S(1.0), bad, e), HeadingFilterStatus::kRateRejected);
    EXPECT_TRUE(f.state().allFinite());
    EXPECT_TRUE(std::isfinite(D(e.heading_rad)) && std::isfinite(D(e.yaw_rate_radps)));
  }
  EXPECT_EQ(f.diagnostics().input_rejected, 3u);
  EXPECT_EQ(f.diagnostics().heading_rejected, 4u);
  EXPECT_EQ(f.diagnostics().rate_rejected, 3u);
  // Prediction alone for a bounded number of ticks, then no estimate.
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(f.step(0, nan, nan, e), HeadingFilterStatus::kPredictedOnly);
    EXPECT_TRUE(e.valid);
  }
  EXPECT_EQ(f.step(0, nan, nan, e), HeadingFilterStatus::kPredictedOnly);
  EXPECT_FALSE(e.valid);
  EXPECT_EQ(f.diagnostics().expired, 1u);
  EXPECT_EQ(f.step(0, S(2.0), 0, e), HeadingFilterStatus::kInitialised);
  EXPECT_NEAR(D(e.heading_rad), 2.0, kExact);
}

TEST(HeadingFilter, AJumpBeyondTheGateRestartsFromTheMeasurement) {
  HeadingFilter f;
  ASSERT_EQ(f.configure(noisy_params()), HeadingFilterConfigStatus::kOk);
  HeadingEstimate e;
  for (int k = 0; k < 50; ++k) (void)f.step(0, S(0.5), 0, e);
  EXPECT_EQ(f.step(0, S(0.5 + deg2rad(90)), 0, e), HeadingFilterStatus::kReinitialised);
  EXPECT_NEAR(D(e.heading_rad), 0.5 + deg2rad(90), kExact);
  EXPECT_EQ(f.step(0, S(0.5 + deg2rad(90)), S(0.6), e), HeadingFilterStatus::kReinitialised);
  EXPECT_NEAR(D(e.yaw_rate_radps), 0.6, kExact);
  EXPECT_EQ(f.diagnostics().reinitialisations, 2u);
  // Within the gate a step is filtered, not taken at once.
  HeadingFilter g;
  ASSERT_EQ(g.configure(noisy_params()), HeadingFilterConfigStatus::kOk);
  for (int k = 0; k < 200; ++k) (void)g.step(0, S(0.5), 0, e);
  EXPECT_EQ(g.step(0, S(0.5 + deg2rad(5)), 0, e), HeadingFilterStatus::kOk);
  EXPECT_GT(D(e.heading_rad), 0.5);
  EXPECT_LT(D(e.heading_rad), 0.5 + deg2rad(5) * 0.8);
}

TEST(HeadingFilter, RejectsBadParameters) {
  HeadingFilter f;
  HeadingFilterParams p = noisy_params();
  p.K_per_s = 0;
  EXPECT_EQ(f.configure(p), HeadingFilterConfigStatus::kModelInvalid);
  p = noisy_params();
  p.Ts_s = S(2);
  EXPECT_EQ(f.configure(p), HeadingFilterConfigStatus::kModelInvalid);
  p = noisy_params();
  p.T_s = S(NAN);
  EXPECT_EQ(f.configure(p), HeadingFilterConfigStatus::kModelInvalid);
  p = noisy_params();
  p.heading_sigma_rad = 0;
  EXPECT_EQ(f.configure(p), HeadingFilterConfigStatus::kNoiseInvalid);
  p = noisy_params();
  p.disturbance_sigma_radps = S(-1);
  EXPECT_EQ(f.configure(p), HeadingFilterConfigStatus::kNoiseInvalid);
  p = noisy_params();
  p.disturbance_tau_s = 0;
  EXPECT_EQ(f.configure(p), HeadingFilterConfigStatus::kNoiseInvalid);
  p = noisy_params();
  p.heading_gate_rad = 0;
  EXPECT_EQ(f.configure(p), HeadingFilterConfigStatus::kGateInvalid);
  p = noisy_params();
  p.max_predict_only_ticks = -1;
  EXPECT_EQ(f.configure(p), HeadingFilterConfigStatus::kGateInvalid);
  EXPECT_FALSE(f.configured());
  p = noisy_params();
  p.rate_walk_radps_per_rt_s = 0;
  p.disturbance_sigma_radps = 0;  // a pure model filter is allowed
  EXPECT_EQ(f.configure(p), HeadingFilterConfigStatus::kOk);
}

TEST(HeadingFilter, NoHeapInStep) {
  HeadingFilter f;
  ASSERT_EQ(f.configure(noisy_params()), HeadingFilterConfigStatus::kOk);
  HeadingEstimate e;
  Scalar acc = 0;
  usv::test::AllocScope scope;
  for (int k = 0; k < 20000; ++k) {
    const Scalar nan = S(NAN);
    const Scalar h = (k % 97 == 0) ? nan : S(std::fmod(0.01 * k, 6.28));
    (void)f.step(S(0.1 * std::sin(0.01 * k)), h, S(0.01), e);
    acc += e.heading_rad;
  }
  EXPECT_EQ(scope.allocations(), 0u);
  EXPECT_TRUE(std::isfinite(D(acc)));
}

// ---- PositionFilter ----------------------------------------------------------------

TEST(PositionFilter, RecursionMatchesAScalarReferenceAndReducesNoise) {
  // Straight run at 2 m/s on heading 30 deg in a 0.3 m/s current to the east; fixes with
  // 0.2 m noise. Reference: a per-axis long-double Kalman filter on [p, v] written out.
  const PositionFilterParams p = position_params();
  PositionFilter f;
  ASSERT_TRUE(f.configure(p));
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0, 1);
  const double hdg = deg2rad(30), w = 2.0, ce = 0.3, Ts = 0.08;
  double x = 10, y = -5;
  PositionEstimate e;
  ASSERT_EQ(f.step(S(x), S(y), S(hdg), S(w), e), PositionFilterStatus::kInitialised);
  const LD r2 = LD(D(p.position_sigma_m)) * LD(D(p.position_sigma_m));
  const LD qv = LD(D(p.velocity_walk_mps_per_rt_s)) * LD(D(p.velocity_walk_mps_per_rt_s));
  const LD qp = LD(D(p.position_walk_m_per_rt_s)) * LD(D(p.position_walk_m_per_rt_s));
  const LD vmax0 = LD(D(p.max_velocity_mps)) / 2;
  LD P[2][2] = {{r2, 0}, {0, vmax0 * vmax0}};
  LD X[2][2] = {{x, 0}, {y, 0}};  // axis: [p, v]
  double raw = 0, filt = 0;
  int cnt = 0;
  for (int k = 0; k < 3000; ++k) {
    x += Ts * (w * std::sin(hdg) + ce);
    y += Ts * (w * std::cos(hdg));
    const double zx = x + 0.2 * n(rng), zy = y + 0.2 * n(rng);
    ASSERT_EQ(f.step(S(zx), S(zy), S(hdg), S(w), e), PositionFilterStatus::kOk) << k;
    // Reference prediction and update.
    const LD Pp00 =
        P[0][0] + 2 * Ts * P[0][1] + Ts * Ts * P[1][1] + qp * Ts + qv * Ts * Ts * Ts / 3;
    const LD Pp01 = P[0][1] + Ts * P[1][1] + qv * Ts * Ts / 2;
    const LD Pp11 = P[1][1] + qv * Ts;
    const LD vel[2] = {w * std::sin(hdg), w * std::cos(hdg)};
    const double z[2] = {zx, zy};
    const LD k0 = Pp00 / (Pp00 + r2), k1 = Pp01 / (Pp00 + r2);
    for (int a = 0; a < 2; ++a) {
      X[a][0] += Ts * (vel[a] + X[a][1]);
      const LD nu = z[a] - X[a][0];
      X[a][0] += k0 * nu;
      X[a][1] += k1 * nu;
    }
    P[0][0] = (1 - k0) * Pp00;
    P[0][1] = P[1][0] = (1 - k0) * Pp01;
    P[1][1] = Pp11 - k1 * Pp01;
    const double tol = kScalarIsFloat ? 1e-2 : 1e-9;
    ASSERT_NEAR(D(e.x_m), double(X[0][0]), tol) << k;
    ASSERT_NEAR(D(e.y_m), double(X[1][0]), tol) << k;
    ASSERT_NEAR(D(e.vx_mps), double(X[0][1]), tol) << k;
    ASSERT_NEAR(D(f.covariance()(0, 0)), double(P[0][0]), tol * 1e-2) << k;
    if (k > 1000) {
      raw += (zx - x) * (zx - x);
      filt += (D(e.x_m) - x) * (D(e.x_m) - x);
      ++cnt;
    }
  }
  raw = std::sqrt(raw / cnt), filt = std::sqrt(filt / cnt);
  std::printf("position rms raw %.3f m, filtered %.3f m, current estimate %.3f m/s\n", raw, filt,
              D(e.vx_mps));
  EXPECT_LT(filt, 0.25 * raw);
  EXPECT_NEAR(D(e.vx_mps), ce, 0.05);  // the current is learnt, so no lag behind the fix
  EXPECT_NEAR(D(e.vy_mps), 0.0, 0.05);
}

TEST(PositionFilter, RejectsNonFiniteInputAndRestartsOnAJump) {
  PositionFilter f;
  PositionEstimate e;
  EXPECT_EQ(f.step(0, 0, 0, 0, e), PositionFilterStatus::kNotConfigured);
  PositionFilterParams bad = position_params();
  bad.position_sigma_m = 0;
  EXPECT_FALSE(f.configure(bad));
  ASSERT_TRUE(f.configure(position_params()));
  EXPECT_EQ(f.step(S(NAN), 0, 0, S(2), e), PositionFilterStatus::kInputRejected);
  EXPECT_FALSE(e.valid);
  ASSERT_EQ(f.step(S(1), S(2), 0, S(2), e), PositionFilterStatus::kInitialised);
  for (int k = 1; k < 20; ++k)
    ASSERT_EQ(f.step(S(1), S(2 + 0.16 * k), 0, S(2), e), PositionFilterStatus::kOk);
  const double y_before = D(e.y_m);
  for (Scalar b : {S(NAN), S(INFINITY)}) {
    EXPECT_EQ(f.step(b, S(5), 0, S(2), e), PositionFilterStatus::kInputRejected);
    EXPECT_EQ(f.step(S(1), S(5), b, S(2), e), PositionFilterStatus::kInputRejected);
    EXPECT_EQ(f.step(S(1), S(5), 0, b, e), PositionFilterStatus::kInputRejected);
    EXPECT_TRUE(e.valid);
    EXPECT_EQ(D(e.y_m), y_before);
  }
  EXPECT_EQ(f.diagnostics().input_rejected, 7u);
  EXPECT_EQ(f.step(S(40), S(2), 0, S(2), e), PositionFilterStatus::kReinitialised);
  EXPECT_EQ(D(e.x_m), 40.0);
  EXPECT_EQ(f.diagnostics().reinitialisations, 1u);
  usv::test::AllocScope scope;
  for (int k = 0; k < 5000; ++k) (void)f.step(S(40), S(2 + 0.16 * k), 0, S(2), e);
  EXPECT_EQ(scope.allocations(), 0u);
}

// The closed loop on a noisy plant: TrackController fed raw samples vs the filter's
// estimate. The filter must remove most of the small rudder reversals and keep the track.
struct NoisyRun {
  double reversals_per_min = 0;
  double rms_xte_late_m = 0;
  double max_abs_xte_late_m = 0;
};
NoisyRun noisy_closed_loop(int filtered, unsigned seed, double pos_sigma_m = 0.2,
                           double hdg_sigma_deg = 1.0, double rate_sigma_dps = 0.5) {
  using namespace usv::control::test;
  auto ctl = std::make_unique<TrackController<60, 10>>();
  TrackControllerConfig cfg = default_config(2.0);
  if (filtered > 1) cfg.current.time_constant_s = S(10);  // as firmware/src/steering.cpp
  EXPECT_EQ(ctl->configure(cfg), TrackConfigStatus::kOk);
  Waypoint w[2] = {{0, 0}, {S(300), S(300)}};
  EXPECT_EQ(ctl->set_route(w, 2), RouteStatus::kOk);
  HeadingFilter f;
  EXPECT_EQ(f.configure(default_heading_filter_params(S(0.6463), S(1.0674), S(0.08))),
            HeadingFilterConfigStatus::kOk);
  PositionFilter pf;
  EXPECT_TRUE(pf.configure(position_params()));
  PositionEstimate pe;
  NomotoPlant plant(PlantParams{});
  plant.state().x = 5;
  plant.state().y = 0;
  plant.state().psi = deg2rad(30);
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0, 1);
  NavInput in{};
  TrackOutput out;
  HeadingEstimate e;
  double prev_cmd = 0, prev_inc = 0, sum2 = 0, maxe = 0;
  int rev = 0, late = 0;
  const int ticks = 1500;  // 120 s
  for (int k = 0; k < ticks; ++k) {
    const PlantState& s = plant.state();
    const double zh = wrap_two_pi(s.psi + deg2rad(hdg_sigma_deg) * n(rng));
    const double zr = s.r + deg2rad(rate_sigma_dps) * n(rng);
    in.x_m = S(s.x + pos_sigma_m * n(rng));
    in.y_m = S(s.y + pos_sigma_m * n(rng));
    in.speed_mps = S(2.0);
    in.rudder_prev_rad = S(prev_cmd);
    if (filtered) {
      (void)f.step(S(prev_cmd), S(zh), S(zr), e);
      in.heading_rad = e.heading_rad;
      in.yaw_rate_radps = e.yaw_rate_radps;
      if (filtered > 1) {
        (void)pf.step(in.x_m, in.y_m, e.heading_rad, in.speed_mps, pe);
        in.x_m = pe.x_m;
        in.y_m = pe.y_m;
      }
    } else {
      in.heading_rad = S(zh);
      in.yaw_rate_radps = S(zr);
    }
    if (!command_computed(ctl->step(in, out))) ADD_FAILURE() << to_string(out.status);
    const double cmd = D(out.rudder_cmd_rad);
    const double inc = cmd - prev_cmd;
    if (std::fabs(inc) > deg2rad(0.5)) {
      if (prev_inc != 0 && (inc > 0) != (prev_inc > 0)) ++rev;
      prev_inc = inc;
    }
    prev_cmd = cmd;
    plant.advance(cmd, 0.08);
    if (k * 0.08 > 60) {
      // True cross-track error to the line y = x (+ = starboard = south-east of it).
      const double e_true = (s.x - s.y) / std::sqrt(2.0);
      sum2 += e_true * e_true;
      maxe = std::fmax(maxe, std::fabs(e_true));
      ++late;
    }
  }
  NoisyRun r;
  r.reversals_per_min = rev / (ticks * 0.08 / 60.0);
  r.rms_xte_late_m = std::sqrt(sum2 / late);
  r.max_abs_xte_late_m = maxe;
  return r;
}

TEST(HeadingFilter, ClosedLoopOnANoisyPlantRemovesRudderChatterAndKeepsTheTrack) {
  for (double ps : {0.0, 0.2})
    for (double hs : {0.0, 1.0}) {
      const NoisyRun a = noisy_closed_loop(0, 1, ps, hs, hs * 0.5);
      const NoisyRun b = noisy_closed_loop(1, 1, ps, hs, hs * 0.5);
      const NoisyRun c = noisy_closed_loop(2, 1, ps, hs, hs * 0.5);
      std::printf("pos %.1f hdg %.1f: raw %.1f hfilt %.1f both %.1f  xte %.3f %.3f %.3f\n", ps, hs,
                  a.reversals_per_min, b.reversals_per_min, c.reversals_per_min, a.rms_xte_late_m,
                  b.rms_xte_late_m, c.rms_xte_late_m);
    }
  for (unsigned seed : {1u, 2u, 3u}) {
    const NoisyRun raw = noisy_closed_loop(0, seed);
    const NoisyRun kf = noisy_closed_loop(2, seed);
    std::printf(
        "seed %u: reversals/min raw %.1f, filtered %.1f; late rms xte raw %.3f m, "
        "filtered %.3f m\n",
        seed, raw.reversals_per_min, kf.reversals_per_min, raw.rms_xte_late_m, kf.rms_xte_late_m);
    EXPECT_LT(kf.reversals_per_min, 0.5 * raw.reversals_per_min) << seed;
    EXPECT_LT(kf.rms_xte_late_m, 0.5) << seed;
    EXPECT_LT(kf.max_abs_xte_late_m, 1.5) << seed;
  }
}

}  // namespace
