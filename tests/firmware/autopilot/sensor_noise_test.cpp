// The board's [sensor_noise] figures reach the filters in front of the controller: the same
// noisy heading samples, filtered under a board that trusts its compass (0.05 deg) and
// under one that does not (20 deg), leave a filtered heading that follows the raw noise in
// the first case and scatters far less in the second.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>

#include "harness.hpp"
#include "usv/fw/nav_estimate.hpp"

namespace usv::fw::test {
namespace {

double filtered_heading_rms_deg(const BoardConfig& board, const MissionConfig& mission,
                                double heading_noise_deg, bool& all_filtered) {
  BoardConfig b = board;
  b.heading_noise_deg = heading_noise_deg;
  NavEstimate est(b);
  char why[200] = {};
  const bool configured = est.configure(mission, why, sizeof why);
  EXPECT_TRUE(configured) << why;
  if (!configured) return 0.0;
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, control::deg_to_rad(2.0));
  const double course = std::atan2(1.0, 1.0);  // compass course of the route's leg (NE)
  const double speed = 1.5, dt = 0.08;
  double sum2 = 0.0;
  int n = 0;
  all_filtered = true;
  for (int k = 0; k < 400; ++k) {
    using control::Scalar;
    control::NavInput nav;
    const double along = speed * dt * k;
    nav.x_m = static_cast<Scalar>(along * control::east_component(course));
    nav.y_m = static_cast<Scalar>(along * control::north_component(course));
    nav.heading_rad = static_cast<Scalar>(course + noise(rng));
    nav.yaw_rate_radps = 0;
    nav.speed_mps = static_cast<Scalar>(speed);
    nav.rudder_prev_rad = 0;
    est.filter(nav);
    all_filtered = all_filtered && est.filter_report().heading_filtered;
    if (k < 50) continue;  // the filter's start-up transient
    const double e = control::wrap_pi(est.filter_report().filtered_heading_rad - course);
    sum2 += e * e;
    ++n;
  }
  return control::rad_to_deg(std::sqrt(sum2 / n));
}

TEST(SensorNoise, BoardFiguresSetTheHeadingFilter) {
  BoardConfig b;
  MissionConfig m;
  load_configs(b, m);
  bool f1 = false, f2 = false;
  const double trusting = filtered_heading_rms_deg(b, m, 0.05, f1);
  const double doubting = filtered_heading_rms_deg(b, m, 20.0, f2);
  EXPECT_TRUE(f1);
  EXPECT_TRUE(f2);
  // Trusting the compass, the estimate follows much of the 2 deg raw noise (the exact rate
  // samples, trusted at their default 0.5 deg/s, hold back the rest: about 1 deg here).
  EXPECT_GT(trusting, 0.7);
  EXPECT_LT(doubting, 0.5 * trusting);
  std::printf(
      "[ figures ] filtered heading scatter, 2 deg raw noise: %.2f deg with "
      "heading_deg = 0.05, %.2f deg with heading_deg = 20\n",
      trusting, doubting);
}

}  // namespace
}  // namespace usv::fw::test
