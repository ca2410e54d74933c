// Nomoto identification (identify.hpp) against a plant written here, independent of the
// project's model: T r' + r = K (delta + delta0), psi' = r, a rudder servo with a slew
// limit, all integrated by RK4 at 1 ms, sampled every 0.1 s with measurement noise, and
// steered through IMO's 10/10 zig-zag.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>
#include <vector>

#include "usv/control/identify.hpp"

namespace {

using usv::control::IdentifySettings;
using usv::control::IdentifyStatus;
using usv::control::NomotoFit;
using usv::control::NomotoIdentifier;

constexpr double kDeg = 0.017453292519943295;

struct Plant {
  double K_per_s = 0.0;
  double T_s = 0.0;
  double offset_rad = 0.0;
  double slew_radps = 40.0 * kDeg;  // <= 0: instantaneous
};

struct Samples {
  std::vector<double> r, delta;  // measured, at the sample instants
};

// psi, r, servo angle; the servo follows its order at the slew limit (smoothed sign so the
// RK4 stages see a continuous right-hand side near the order).
struct State {
  double psi, r, d;
};

State deriv(const Plant& p, const State& x, double order) {
  const double err = order - x.d;
  const double dd = p.slew_radps > 0.0 ? p.slew_radps * std::tanh(err / (0.2 * kDeg)) : 0.0;
  return {x.r, (p.K_per_s * (x.d + p.offset_rad) - x.r) / p.T_s, dd};
}

Samples zigzag(const Plant& p, double duration_s, double rate_noise_radps, double rudder_noise_rad,
               unsigned seed, double amplitude_rad = 10.0 * kDeg, double h = 0.1) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> nr(0.0, rate_noise_radps);
  std::normal_distribution<double> nd(0.0, rudder_noise_rad);
  // Start in the steady turn of the offset at zero rudder.
  State x{0.0, p.K_per_s * p.offset_rad, 0.0};
  double order = amplitude_rad;
  const double psi0 = 0.0;
  const double dt = 0.001;
  const int sub = static_cast<int>(std::lround(h / dt));
  const int n = static_cast<int>(duration_s / h);
  Samples s;
  for (int k = 0; k < n; ++k) {
    // The zig-zag decides on the true heading at the sample instants.
    if (order > 0.0 && x.psi - psi0 >= 10.0 * kDeg) order = -amplitude_rad;
    if (order < 0.0 && x.psi - psi0 <= -10.0 * kDeg) order = amplitude_rad;
    if (p.slew_radps <= 0.0) x.d = order;  // an instantaneous servo: exactly ZOH
    s.r.push_back(x.r + nr(rng));
    s.delta.push_back(x.d + nd(rng));
    for (int i = 0; i < sub; ++i) {
      const State k1 = deriv(p, x, order);
      const State x2{x.psi + 0.5 * dt * k1.psi, x.r + 0.5 * dt * k1.r, x.d + 0.5 * dt * k1.d};
      const State k2 = deriv(p, x2, order);
      const State x3{x.psi + 0.5 * dt * k2.psi, x.r + 0.5 * dt * k2.r, x.d + 0.5 * dt * k2.d};
      const State k3 = deriv(p, x3, order);
      const State x4{x.psi + dt * k3.psi, x.r + dt * k3.r, x.d + dt * k3.d};
      const State k4 = deriv(p, x4, order);
      x.psi += dt / 6.0 * (k1.psi + 2.0 * k2.psi + 2.0 * k3.psi + k4.psi);
      x.r += dt / 6.0 * (k1.r + 2.0 * k2.r + 2.0 * k3.r + k4.r);
      x.d += dt / 6.0 * (k1.d + 2.0 * k2.d + 2.0 * k3.d + k4.d);
    }
  }
  return s;
}

NomotoIdentifier feed(const Samples& s) {
  NomotoIdentifier id;
  for (std::size_t k = 1; k + 1 < s.r.size(); ++k) {
    id.add(s.r[k - 1], s.r[k], s.delta[k], s.r[k + 1]);
  }
  return id;
}

struct Case {
  double K, T, offset_deg;
};

class ZigZag : public ::testing::TestWithParam<Case> {};

// Tolerances of the sea trial: K within 10 %, T within 15 %, the offset within 0.5 deg.
TEST_P(ZigZag, RecoversKTAndOffset) {
  const Case c = GetParam();
  const Plant p{c.K, c.T, c.offset_deg * kDeg};
  const Samples s = zigzag(p, 180.0, 0.2 * kDeg, 0.1 * kDeg, 7u);
  const NomotoIdentifier id = feed(s);
  IdentifySettings st;
  st.period_s = 0.1;
  const NomotoFit f = id.solve(st);
  ASSERT_EQ(f.status, IdentifyStatus::kOk) << to_string(f.status);
  EXPECT_NEAR(f.K_per_s, c.K, 0.10 * c.K);
  EXPECT_NEAR(f.T_s, c.T, 0.15 * c.T);
  EXPECT_NEAR(f.rudder_offset_rad / kDeg, c.offset_deg, 0.5);
  // The residual is the measurement noise seen through the model: about
  // 0.2 * sqrt(1 + a^2) deg/s, plus the rudder noise times b.
  EXPECT_GT(f.residual_rms_degps, 0.15);
  EXPECT_LT(f.residual_rms_degps, 0.45);
  EXPECT_GT(f.rel_std, 0.0);
  EXPECT_LT(f.rel_std, 0.2);
  // The stated 1-sigma intervals are consistent with the actual error (3 sigma, plus the
  // model error the covariance does not know about: the servo slews through about 0.5 s
  // at each reversal, so the rudder is not held over the period; 10 % of K and T).
  EXPECT_LT(std::fabs(f.K_per_s - c.K), 3.0 * f.K_std_per_s + 0.10 * c.K);
  EXPECT_LT(std::fabs(f.T_s - c.T), 3.0 * f.T_std_s + 0.10 * c.T);
}

INSTANTIATE_TEST_SUITE_P(Plants, ZigZag,
                         ::testing::Values(Case{0.4, 0.5, 2.0}, Case{1.1, 2.0, -2.0},
                                           Case{0.6463, 1.0674, 1.0}, Case{0.4, 2.0, -1.5},
                                           Case{1.1, 0.5, 0.0}));

// Without noise and with a rudder that steps only at the sample instants the ZOH model is
// exact: the fit must return the plant to many digits (the RK4 error only).
TEST(Identify, ExactOnNoiseFreeZohData) {
  const Plant p{0.7, 1.3, 1.5 * kDeg, 0.0};  // an instantaneous servo
  const Samples s = zigzag(p, 120.0, 0.0, 0.0, 1u);
  const NomotoFit f = feed(s).solve(IdentifySettings{});
  ASSERT_EQ(f.status, IdentifyStatus::kOk) << to_string(f.status);
  EXPECT_NEAR(f.K_per_s, 0.7, 0.7 * 1e-6);
  EXPECT_NEAR(f.T_s, 1.3, 1.3 * 1e-6);
  EXPECT_NEAR(f.rudder_offset_rad / kDeg, 1.5, 1e-5);
  EXPECT_LT(f.residual_rms_degps, 1e-6);
}

// The QR update and the IV sums against independent solves on the stacked data: the SVD
// of X for least squares, a QR of the stacked Z'X for the IV estimate.
TEST(Identify, MatchesIndependentSolvesOfStackedData) {
  const Plant p{0.9, 1.6, -1.0 * kDeg};
  const Samples s = zigzag(p, 90.0, 0.3 * kDeg, 0.2 * kDeg, 3u);
  const NomotoIdentifier id = feed(s);
  const NomotoFit f = id.solve(IdentifySettings{});
  ASSERT_EQ(f.status, IdentifyStatus::kOk);
  const int n = static_cast<int>(s.r.size()) - 2;
  Eigen::MatrixXd X(n, 3), Z(n, 3);
  Eigen::VectorXd y(n);
  for (int k = 0; k < n; ++k) {
    const auto uk = static_cast<std::size_t>(k) + 1;
    X.row(k) << s.r[uk], s.delta[uk], 1.0;
    Z.row(k) << s.r[uk - 1], s.delta[uk], 1.0;
    y(k) = s.r[uk + 1];
  }
  EXPECT_EQ(f.samples, n);
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(X, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd ls = svd.solve(y);
  EXPECT_NEAR(f.a_ls, ls(0), 1e-10);
  EXPECT_NEAR(f.b_ls, ls(1), 1e-10);
  EXPECT_NEAR(f.c_ls, ls(2), 1e-12);
  const Eigen::MatrixXd ZX = Z.transpose() * X;
  const Eigen::VectorXd iv = ZX.colPivHouseholderQr().solve(Z.transpose() * y);
  EXPECT_NEAR(f.a, iv(0), 1e-9);
  EXPECT_NEAR(f.b, iv(1), 1e-9);
  EXPECT_NEAR(f.c, iv(2), 1e-11);
  const double rms = std::sqrt((X * iv - y).squaredNorm() / n) / kDeg;
  EXPECT_NEAR(f.residual_rms_degps, rms, 1e-7);
  // The condition figure: the SVD of the column-scaled matrix.
  const Eigen::VectorXd cn = X.colwise().norm().transpose();
  const Eigen::MatrixXd Xs = X * cn.cwiseInverse().asDiagonal();
  const Eigen::VectorXd sv = Eigen::JacobiSVD<Eigen::MatrixXd>(Xs).singularValues();
  EXPECT_NEAR(f.condition, sv(0) / sv(2), 1e-6 * f.condition);
}

// Plain least squares is biased short on T by the rate noise; the IV estimate is not.
TEST(Identify, InstrumentRemovesErrorsInVariablesBias) {
  const Plant p{0.4, 2.0, 0.0};
  const Samples s = zigzag(p, 300.0, 0.3 * kDeg, 0.0, 11u);
  const NomotoFit f = feed(s).solve(IdentifySettings{});
  ASSERT_EQ(f.status, IdentifyStatus::kOk);
  const double T_ls = -0.1 / std::log(f.a_ls);
  EXPECT_LT(T_ls, 0.85 * 2.0);  // the bias this estimator exists for
  EXPECT_NEAR(f.T_s, 2.0, 0.1 * 2.0);
}

// The stated standard deviations against the scatter over independent noise draws. With
// white measurement noise the equation error v[k+1] - a v[k] is negatively correlated from
// row to row, which the covariance formula (white equation error) ignores: the stated
// figure is conservative, by a factor of about 8 here. It must not be optimistic.
TEST(Identify, StatedSpreadMatchesMonteCarlo) {
  const Plant p{0.6, 1.0, 0.5 * kDeg};
  double sum = 0.0, sum2 = 0.0, stated = 0.0;
  const int runs = 30;
  for (int i = 0; i < runs; ++i) {
    const Samples s = zigzag(p, 120.0, 0.3 * kDeg, 0.0, 100u + static_cast<unsigned>(i));
    const NomotoFit f = feed(s).solve(IdentifySettings{});
    ASSERT_EQ(f.status, IdentifyStatus::kOk);
    sum += f.K_per_s;
    sum2 += f.K_per_s * f.K_per_s;
    stated += f.K_std_per_s;
  }
  const double mean = sum / runs;
  const double sd = std::sqrt((sum2 - runs * mean * mean) / (runs - 1));
  stated /= runs;
  EXPECT_LT(sd, stated);
  EXPECT_GT(sd, stated / 12.0);
}

TEST(Identify, ConstantRudderIsNotExcited) {
  NomotoIdentifier id;
  std::mt19937 rng(5u);
  std::normal_distribution<double> n(0.0, 0.2 * kDeg);
  for (int k = 0; k < 1000; ++k)
    id.add(1.2 * kDeg + n(rng), 1.2 * kDeg + n(rng), 2.0 * kDeg, 1.2 * kDeg + n(rng));
  const NomotoFit f = id.solve(IdentifySettings{});
  EXPECT_EQ(f.status, IdentifyStatus::kNotExcited);
  EXPECT_NEAR(f.rudder_max_rad - f.rudder_min_rad, 0.0, 1e-15);
  EXPECT_EQ(f.samples, 1000);
}

// A rudder span above the limit but a rate that hardly varies (a boat at the dock):
// refused on the rate variation, which is stated.
TEST(Identify, RudderWithoutRateIsNotExcited) {
  NomotoIdentifier id;
  std::mt19937 rng(6u);
  std::normal_distribution<double> n(0.0, 0.05 * kDeg);
  for (int k = 0; k < 1000; ++k) {
    const double d = (k / 100 % 2 == 0 ? 15.0 : -15.0) * kDeg;
    id.add(n(rng), n(rng), d, n(rng));
  }
  const NomotoFit f = id.solve(IdentifySettings{});
  EXPECT_EQ(f.status, IdentifyStatus::kNotExcited);
  EXPECT_NEAR(f.rudder_max_rad - f.rudder_min_rad, 30.0 * kDeg, 1e-12);
  EXPECT_LT(f.rate_std_radps, 0.1 * kDeg);
}

TEST(Identify, TooFewSamples) {
  const Plant p{0.6, 1.0, 0.0};
  Samples s = zigzag(p, 5.0, 0.1 * kDeg, 0.0, 2u);  // 50 samples, 48 rows
  const NomotoFit f = feed(s).solve(IdentifySettings{});
  EXPECT_EQ(f.status, IdentifyStatus::kTooFewSamples);
  EXPECT_EQ(f.samples, 48);
  EXPECT_EQ(NomotoIdentifier{}.solve(IdentifySettings{}).status, IdentifyStatus::kTooFewSamples);
}

TEST(Identify, UnstableDataRefused) {
  // r[k+1] = 1.02 r[k] + b delta[k]: a divergent yaw (an unstable hull or a bad sensor).
  NomotoIdentifier id;
  double r = 0.0, r_prev = 0.0;
  std::mt19937 rng(9u);
  std::normal_distribution<double> n(0.0, 0.01 * kDeg);
  for (int k = 0; k < 400; ++k) {
    const double d = (k / 25 % 2 == 0 ? 5.0 : -5.0) * kDeg;
    const double rn = 1.02 * r + 0.05 * d + n(rng);
    id.add(r_prev, r, d, rn);
    r_prev = r;
    r = rn;
  }
  const NomotoFit f = id.solve(IdentifySettings{});
  EXPECT_EQ(f.status, IdentifyStatus::kUnstableFit);
  EXPECT_NEAR(f.a, 1.02, 0.01);
}

TEST(Identify, NegativeGainRefused) {
  // The rudder sign inverted (a wiring error): K < 0 is never used.
  const Plant p{0.6, 1.0, 0.0};
  Samples s = zigzag(p, 60.0, 0.1 * kDeg, 0.0, 4u);
  for (double& d : s.delta) d = -d;
  const NomotoFit f = feed(s).solve(IdentifySettings{});
  EXPECT_EQ(f.status, IdentifyStatus::kGainNotPositive);
  EXPECT_LT(f.b, 0.0);
}

TEST(Identify, PoorFitRefused) {
  const Plant p{0.6, 1.0, 0.0};
  const Samples s = zigzag(p, 120.0, 2.0 * kDeg, 0.0, 8u);
  const NomotoFit f = feed(s).solve(IdentifySettings{});
  EXPECT_EQ(f.status, IdentifyStatus::kPoorFit);
  EXPECT_GT(f.residual_rms_degps, 1.0);
}

TEST(Identify, NonFiniteRowRejected) {
  NomotoIdentifier id;
  EXPECT_FALSE(id.add(0.0, std::nan(""), 0.0, 0.0));
  EXPECT_FALSE(id.add(0.0, 0.0, std::numeric_limits<double>::infinity(), 0.0));
  EXPECT_EQ(id.rejected(), 2);
  EXPECT_EQ(id.samples(), 0);
}

TEST(Identify, SpeedSimilarity) {
  double K = 0.0, T = 0.0;
  ASSERT_TRUE(usv::control::nomoto_at_speed(0.6, 1.2, 2.0, 3.0, K, T));
  EXPECT_DOUBLE_EQ(K, 0.9);
  EXPECT_DOUBLE_EQ(T, 0.8);
  EXPECT_FALSE(usv::control::nomoto_at_speed(0.6, 1.2, 0.0, 3.0, K, T));
}

}  // namespace
