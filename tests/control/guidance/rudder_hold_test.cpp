// TurnBackHold: a smooth order passes untouched, a noisy one stops reversing, a real
// turn-back goes through (at once when large, after the confirmation when small).
#include "usv/control/rudder_hold.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

namespace usv::control {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;
// A scaled move is sent + gain * (order - sent): the order to rounding, not bit for bit.
constexpr Scalar kTol = Scalar(1e-6);

// Reversals with the simulator's definition, written again here: the angle turns back by
// more than `h` from its last extreme (the first direction taken is no reversal).
int reversals(const std::vector<double>& a, double h) {
  if (a.empty()) return 0;
  int dir = 0, n = 0;
  double lo = a[0], hi = a[0], ext = a[0];
  for (const double v : a) {
    if (dir == 0) {
      lo = std::fmin(lo, v);
      hi = std::fmax(hi, v);
      if (v > lo + h) dir = 1;
      if (v < hi - h) dir = -1;
      ext = v;
    } else if (dir * (v - ext) > 0) {
      ext = v;
    } else if (std::fabs(v - ext) > h) {
      ++n;
      dir = -dir;
      ext = v;
    }
  }
  return n;
}

TurnBackHold configured(const TurnBackHoldParams& p = TurnBackHoldParams{}) {
  TurnBackHold h;
  EXPECT_EQ(h.configure(p), TurnBackHoldStatus::kOk);
  return h;
}

TEST(TurnBackHold, RefusesParametersOutOfRange) {
  TurnBackHold h;
  TurnBackHoldParams p;
  p.Ts_s = 0;
  EXPECT_EQ(h.configure(p), TurnBackHoldStatus::kBadParams);
  p = TurnBackHoldParams{};
  p.confirm_ticks = 0;
  EXPECT_EQ(h.configure(p), TurnBackHoldStatus::kBadParams);
  p = TurnBackHoldParams{};
  p.band_max_rad = -1;
  EXPECT_EQ(h.configure(p), TurnBackHoldStatus::kBadParams);
  p = TurnBackHoldParams{};
  p.jitter_tau_s = std::numeric_limits<Scalar>::quiet_NaN();
  EXPECT_EQ(h.configure(p), TurnBackHoldStatus::kBadParams);
  p = TurnBackHoldParams{};
  p.small_move_gain = Scalar(1.5);
  EXPECT_EQ(h.configure(p), TurnBackHoldStatus::kBadParams);
  EXPECT_EQ(h.configure(TurnBackHoldParams{}), TurnBackHoldStatus::kOk);
}

// A clean run's order is smooth: a slow 5 deg sine (20 s period) comes out within a
// hundredth of a degree-scale of itself, and with its own reversals.
TEST(TurnBackHold, SmoothOrderPassesAlmostUntouched) {
  TurnBackHold h = configured();
  std::vector<double> in, out;
  double worst = 0;
  for (int k = 0; k < 1000; ++k) {
    const double t = 0.08 * k;
    const double u = 5.0 * kDeg * std::sin(2.0 * 3.14159265358979323846 * t / 20.0);
    const double y = static_cast<double>(h.step(static_cast<Scalar>(u)));
    in.push_back(u / kDeg);
    out.push_back(y / kDeg);
    worst = std::fmax(worst, std::fabs(y - u));
  }
  EXPECT_LT(worst, 0.1 * kDeg);
  EXPECT_EQ(reversals(out, 0.5), reversals(in, 0.5));
  EXPECT_LT(static_cast<double>(h.band_rad()), 0.05 * kDeg);
}

// Noise around a slow correction: the raw order reverses most ticks, the held one seldom,
// and still follows the correction.
TEST(TurnBackHold, NoisyOrderStopsReversing) {
  TurnBackHold h = configured();
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.6 * kDeg);
  std::vector<double> in, out;
  double err_sq = 0;
  int n = 0;
  for (int k = 0; k < 1500; ++k) {
    const double t = 0.08 * k;
    const double slow = 4.0 * kDeg * std::sin(2.0 * 3.14159265358979323846 * t / 30.0);
    const double u = slow + noise(rng);
    const double y = static_cast<double>(h.step(static_cast<Scalar>(u)));
    in.push_back(u / kDeg);
    out.push_back(y / kDeg);
    if (k > 200) {
      err_sq += (y - slow) * (y - slow);
      ++n;
    }
  }
  const int rin = reversals(in, 0.5), rout = reversals(out, 0.5);
  EXPECT_GT(rin, 300);
  EXPECT_LT(rout * 10, rin) << rin << " raw reversals, " << rout << " held";
  // Still the slow correction, within a degree and a half RMS.
  EXPECT_LT(std::sqrt(err_sq / n), 1.5 * kDeg);
  EXPECT_GT(h.diagnostics().held_ticks, 0u);
}

// After noise has widened the band: a small turn-back that persists is sent on the
// confirm_ticks-th tick it is asked for; a turn-back beyond the band at once.
TEST(TurnBackHold, PersistentTurnBackIsSentAfterConfirmation) {
  TurnBackHoldParams p;
  p.small_move_gain = 1;  // exact values below
  TurnBackHold h = configured(p);
  // Alternating +-1 deg: second differences of 4 deg, the band at its 3 deg bound.
  for (int k = 0; k < 400; ++k) (void)h.step(static_cast<Scalar>((k % 2 == 0 ? 1.0 : -1.0) * kDeg));
  ASSERT_NEAR(static_cast<double>(h.band_rad()), static_cast<double>(p.band_max_rad), 1e-9);
  // Asking for 2 deg until it is sent (a held turn-back if the noise left the rudder
  // falling) sets the direction up.
  const Scalar up = static_cast<Scalar>(2.0 * kDeg);
  int asked = 1;
  while (std::fabs(h.step(up) - up) > kTol && asked <= p.confirm_ticks) ++asked;
  ASSERT_LE(asked, p.confirm_ticks);
  // A turn-back to 1 deg, asked for on every tick: held for confirm_ticks - 1 ticks.
  const Scalar back = static_cast<Scalar>(1.0 * kDeg);
  const std::uint32_t confirmed_before = h.diagnostics().confirmed;
  const std::uint32_t large_before = h.diagnostics().passed_large;
  for (int k = 1; k < p.confirm_ticks; ++k) EXPECT_NEAR(h.step(back), up, kTol) << "tick " << k;
  EXPECT_NEAR(h.step(back), back, kTol);
  // Continuing down is not a turn-back: sent at once.
  EXPECT_NEAR(h.step(static_cast<Scalar>(0.5 * kDeg)), static_cast<Scalar>(0.5 * kDeg), kTol);
  // Turning back up by more than the band: at once.
  const Scalar big = static_cast<Scalar>(4.0 * kDeg);
  EXPECT_NEAR(h.step(big), big, kTol);
  EXPECT_EQ(h.diagnostics().passed_large, large_before + 1);
  EXPECT_EQ(h.diagnostics().confirmed, confirmed_before + 1);
}

TEST(TurnBackHold, NonFiniteOrderPassesThroughAndChangesNothing) {
  TurnBackHold h = configured();
  (void)h.step(static_cast<Scalar>(0.01));
  (void)h.step(static_cast<Scalar>(0.02));
  const Scalar nan = std::numeric_limits<Scalar>::quiet_NaN();
  EXPECT_TRUE(std::isnan(h.step(nan)));
  EXPECT_EQ(h.step(static_cast<Scalar>(0.03)), static_cast<Scalar>(0.03));
}

TEST(TurnBackHold, ResetForgetsTheDirectionAndTheBand) {
  TurnBackHoldParams p;
  p.small_move_gain = 1;
  TurnBackHold h = configured(p);
  for (int k = 0; k < 400; ++k) (void)h.step(static_cast<Scalar>((k % 2 == 0 ? 1.0 : -1.0) * kDeg));
  ASSERT_GT(static_cast<double>(h.band_rad()), 1.0 * kDeg);
  h.reset();
  EXPECT_EQ(static_cast<double>(h.band_rad()), 0.0);
  // Fresh: the first orders pass, and with no band a turn-back is sent at once.
  EXPECT_EQ(h.step(static_cast<Scalar>(2.0 * kDeg)), static_cast<Scalar>(2.0 * kDeg));
  EXPECT_EQ(h.step(static_cast<Scalar>(3.0 * kDeg)), static_cast<Scalar>(3.0 * kDeg));
  EXPECT_EQ(h.step(static_cast<Scalar>(4.0 * kDeg)), static_cast<Scalar>(4.0 * kDeg));
  EXPECT_EQ(h.step(static_cast<Scalar>(3.5 * kDeg)), static_cast<Scalar>(3.5 * kDeg));
}

}  // namespace
}  // namespace usv::control
