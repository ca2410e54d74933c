// CPA / TCPA against a brute-force minimisation of the sampled distance, the closed forms of
// simple encounters, the failure modes, the safety domain formula and the risk order.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>

#include "usv/control/cpa.hpp"

namespace usv::control {
namespace {

constexpr double kTol = kScalarIsFloat ? 2e-3 : 1e-9;

// Small deterministic generator (no <random> distribution differences between libraries).
struct Lcg {
  std::uint64_t s = 0x9E3779B97F4A7C15ull;
  double uniform(double lo, double hi) {
    s = s * 6364136223846793005ull + 1442695040888963407ull;
    return lo + (hi - lo) * static_cast<double>(s >> 11) / static_cast<double>(1ull << 53);
  }
};

MovingPoint mp(double x, double y, double vx, double vy) {
  return MovingPoint{static_cast<Scalar>(x), static_cast<Scalar>(y), static_cast<Scalar>(vx),
                     static_cast<Scalar>(vy)};
}

double distance_at(const MovingPoint& a, const MovingPoint& b, double t) {
  const double dx = (double(b.x_m) + double(b.vx_mps) * t) - (double(a.x_m) + double(a.vx_mps) * t);
  const double dy = (double(b.y_m) + double(b.vy_mps) * t) - (double(a.y_m) + double(a.vy_mps) * t);
  return std::hypot(dx, dy);
}

TEST(Cpa, MatchesBruteForceMinimumOfSampledDistance) {
  Lcg rng;
  constexpr int kCases = 2000;
  constexpr int kSamples = 4000;
  for (int k = 0; k < kCases; ++k) {
    const MovingPoint own =
        mp(rng.uniform(-500, 500), rng.uniform(-500, 500), rng.uniform(-5, 5), rng.uniform(-5, 5));
    const MovingPoint tgt = mp(rng.uniform(-3000, 3000), rng.uniform(-3000, 3000),
                               rng.uniform(-12, 12), rng.uniform(-12, 12));
    const double horizon = rng.uniform(10, 600);
    const Cpa c = compute_cpa(own, tgt, static_cast<Scalar>(horizon));
    ASSERT_EQ(c.status, CpaStatus::kOk);
    double best = std::numeric_limits<double>::infinity();
    double best_t = 0;
    const double dt = horizon / kSamples;
    for (int i = 0; i <= kSamples; ++i) {
      const double t = i * dt;
      const double d = distance_at(own, tgt, t);
      if (d < best) {
        best = d;
        best_t = t;
      }
    }
    const double rel_speed =
        std::hypot(double(tgt.vx_mps - own.vx_mps), double(tgt.vy_mps - own.vy_mps));
    // The analytic minimum is never above the sampled one, and the sampled one is within
    // half a sample step of relative motion of it.
    const double scale = 1 + best;
    EXPECT_LE(double(c.dcpa_m), best + kTol * scale) << "case " << k;
    EXPECT_GE(double(c.dcpa_m), best - rel_speed * dt * 0.5 - kTol * scale) << "case " << k;
    // DCPA is the distance at TCPA, and TCPA lies within the horizon near the sampled argmin.
    EXPECT_NEAR(double(c.dcpa_m), distance_at(own, tgt, double(c.tcpa_s)), kTol * scale);
    EXPECT_GE(double(c.tcpa_s), 0.0);
    EXPECT_LE(double(c.tcpa_s), horizon * (1 + 1e-6));
    if (rel_speed > 0.1 && std::fabs(double(c.tcpa_s) - best_t) > 2 * dt) {
      // Only a flat minimum (distance nearly constant) may put them apart.
      EXPECT_NEAR(distance_at(own, tgt, best_t), double(c.dcpa_m), 1e-3 * scale) << "case " << k;
    }
  }
}

TEST(Cpa, HeadOnClosedForm) {
  // Own north at 2 m/s, target 1000 m ahead and 10 m to starboard, south at 3 m/s.
  const Cpa c = compute_cpa(mp(0, 0, 0, 2), mp(10, 1000, 0, -3));
  EXPECT_NEAR(double(c.tcpa_s), 200.0, 200 * kTol);
  EXPECT_NEAR(double(c.dcpa_m), 10.0, 1e3 * kTol);
  EXPECT_NEAR(double(c.range_m), std::hypot(10.0, 1000.0), 1e3 * kTol);
  EXPECT_LT(double(c.range_rate_mps), 0.0);
}

TEST(Cpa, OpeningRangeHasTcpaZeroAndDcpaTheRangeNow) {
  const Cpa c = compute_cpa(mp(0, 0, 0, 2), mp(30, -40, 0, -3));
  EXPECT_EQ(double(c.tcpa_s), 0.0);
  EXPECT_NEAR(double(c.dcpa_m), 50.0, 50 * kTol);
  EXPECT_GT(double(c.range_rate_mps), 0.0);
}

TEST(Cpa, SameVelocityKeepsTheRange) {
  const Cpa c = compute_cpa(mp(0, 0, 1, 2), mp(30, 40, 1, 2));
  EXPECT_EQ(double(c.tcpa_s), 0.0);
  EXPECT_NEAR(double(c.dcpa_m), 50.0, 50 * kTol);
  EXPECT_NEAR(double(c.range_rate_mps), 0.0, kTol);
}

TEST(Cpa, HorizonClampsTheClosestApproach) {
  const Cpa c = compute_cpa(mp(0, 0, 0, 0), mp(0, 1000, 0, -1), Scalar(100));
  EXPECT_NEAR(double(c.tcpa_s), 100.0, 100 * kTol);
  EXPECT_NEAR(double(c.dcpa_m), 900.0, 1e3 * kTol);
}

TEST(Cpa, NonFiniteInputGivesTheWorstCase) {
  const Scalar nan = std::numeric_limits<Scalar>::quiet_NaN();
  const Scalar inf = std::numeric_limits<Scalar>::infinity();
  MovingPoint t = mp(100, 100, 1, 1);
  t.x_m = nan;
  Cpa c = compute_cpa(mp(0, 0, 0, 1), t);
  EXPECT_EQ(c.status, CpaStatus::kNonFinite);
  EXPECT_EQ(double(c.dcpa_m), 0.0);
  EXPECT_EQ(double(c.tcpa_s), 0.0);
  t = mp(100, 100, inf, 1);
  EXPECT_EQ(compute_cpa(mp(0, 0, 0, 1), t).status, CpaStatus::kNonFinite);
  EXPECT_EQ(compute_cpa(mp(0, 0, 0, 1), mp(1, 1, 0, 0), Scalar(-1)).status, CpaStatus::kNonFinite);
  EXPECT_EQ(compute_cpa(mp(0, 0, 0, 1), mp(1, 1, 0, 0), nan).status, CpaStatus::kNonFinite);
  EXPECT_EQ(double(traffic_risk(c, 30, 120)), 1.0);
}

TEST(SafetyDomain, FormulaWithAndWithoutAntennaOffsets) {
  DomainParams p;
  p.min_clearance_m = 20;
  p.speed_margin_s = 3;
  HullSize h;
  h.length_m = 30;
  h.beam_m = 8;
  // Offsets unknown: the farthest a corner can be from an antenna on board.
  EXPECT_NEAR(double(safety_domain_radius_m(h, 4, p)), 20 + std::hypot(30.0, 8.0) + 12, 1e-4);
  // Antenna 10 m from the bow and 2 m from the starboard side: farthest corner 20 m aft,
  // 6 m to port.
  h.have_offsets = true;
  h.ref_from_bow_m = 10;
  h.ref_from_starboard_m = 2;
  EXPECT_NEAR(double(safety_domain_radius_m(h, 0, p)), 20 + std::hypot(20.0, 6.0), 1e-4);
  // Bad numbers count as zero.
  h = HullSize{};
  h.length_m = std::numeric_limits<Scalar>::quiet_NaN();
  h.beam_m = -3;
  EXPECT_NEAR(double(safety_domain_radius_m(h, -1, p)), 20.0, 1e-6);
}

TEST(TrafficRisk, GrowsAsTheMissShrinksAndTheApproachNears) {
  const Scalar r = 30, horizon = 120;
  const Cpa far_miss = compute_cpa(mp(0, 0, 0, 2), mp(200, 600, 0, -2));
  const Cpa near_miss = compute_cpa(mp(0, 0, 0, 2), mp(40, 600, 0, -2));
  const Cpa near_soon = compute_cpa(mp(0, 0, 0, 2), mp(40, 200, 0, -2));
  const Cpa inside = compute_cpa(mp(0, 0, 0, 2), mp(10, 10, 0, 2));
  const Cpa opening = compute_cpa(mp(0, 0, 0, 2), mp(0, -100, 0, -2));
  EXPECT_LT(traffic_risk(far_miss, r, horizon), traffic_risk(near_miss, r, horizon));
  EXPECT_LT(traffic_risk(near_miss, r, horizon), traffic_risk(near_soon, r, horizon));
  EXPECT_EQ(double(traffic_risk(inside, r, horizon)), 1.0);
  EXPECT_NEAR(double(traffic_risk(opening, r, horizon)), 30.0 / 100.0, 1e-4);
  EXPECT_EQ(double(traffic_risk(near_miss, 0, horizon)), 1.0);
}

}  // namespace
}  // namespace usv::control
