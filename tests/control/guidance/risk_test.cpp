// Potential fields (eqs. 8-11) against finite differences of the potentials, the side rule
// and the risk sequence along a predicted motion (checked against a direct evaluation).
#include "usv/control/risk.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <type_traits>
#include <utility>

#include "scalar_cast.hpp"

namespace {
using namespace usv::control;

using usv::control::test::D;
using usv::control::test::S;
// Near the obstacle edge rho ~ 1/gap^3 amplifies the float rounding of the predicted
// positions (accumulated along the horizon): 1e-3 relative in float, 1e-5 in double.
const double kRelTol = kScalarIsFloat ? 1e-3 : 1e-5;

// The potentials in long double, independently of the code under test.
long double u_rep_ref(long double eta, long double a, long double d0, long double d) {
  const long double gap = d - a;
  if (gap > d0) return 0.0L;
  const long double k = 1.0L / gap - 1.0L / d0;
  return 0.5L * eta * k * k;
}

Obstacle make_obstacle(double x, double y, double r, double lambda0, double eta,
                       std::uint32_t id = 1) {
  Obstacle o;
  o.id = id;
  o.x_m = S(x), o.y_m = S(y), o.radius_m = S(r), o.lambda0 = S(lambda0), o.eta = S(eta);
  return o;
}

TEST(PotentialField, RepulsiveMagnitudeIsMinusTheDerivativeOfThePotential) {
  const Obstacle o = make_obstacle(30, 30, 2.5, 8, 12);  // scenario 2: d0 = 20 m
  const long double a = 2.5L, d0 = 20.0L, eta = 12.0L;
  for (double gap = 0.2; gap < 19.9; gap *= 1.3) {
    const long double d = a + gap, h = 1e-6L * d;
    const long double fd = -(u_rep_ref(eta, a, d0, d + h) - u_rep_ref(eta, a, d0, d - h)) / (2 * h);
    const double rho = D(repulsive_force_magnitude(o, S(static_cast<double>(d))));
    EXPECT_NEAR(rho, static_cast<double>(fd), (kScalarIsFloat ? 1e-5 : 1e-9) * (1 + std::fabs(rho)))
        << gap;
    EXPECT_NEAR(
        D(repulsive_potential(o, S(static_cast<double>(d)))),
        static_cast<double>(u_rep_ref(eta, a, d0, d)),
        (kScalarIsFloat ? 1e-5 : 1e-12) * (1 + static_cast<double>(u_rep_ref(eta, a, d0, d))));
    EXPECT_GT(rho, 0.0);
  }
}

TEST(PotentialField, ForceVectorIsMinusTheGradientOfThePotential) {
  const Obstacle o = make_obstacle(-3, 4, 1.5, 5, 10);  // d0 = 7.5 m
  const double pts[][2] = {{0, 0}, {-1, 8}, {2.5, 2}, {-7, 3}, {-3, -1.2}};
  for (const auto& p : pts) {
    Scalar fx = 0, fy = 0;
    repulsive_force(o, S(p[0]), S(p[1]), 0, fx, fy);
    const long double h = 1e-6L;
    auto U = [&](long double x, long double y) {
      return u_rep_ref(10.0L, 1.5L, 7.5L, std::hypot(x + 3.0L, y - 4.0L));
    };
    const long double gx = (U(p[0] + h, p[1]) - U(p[0] - h, p[1])) / (2 * h);
    const long double gy = (U(p[0], p[1] + h) - U(p[0], p[1] - h)) / (2 * h);
    const double tol = kScalarIsFloat ? 1e-4 : 1e-7;
    EXPECT_NEAR(D(fx), -static_cast<double>(gx), tol * (1 + std::fabs(D(fx))));
    EXPECT_NEAR(D(fy), -static_cast<double>(gy), tol * (1 + std::fabs(D(fy))));
  }
}

TEST(PotentialField, VanishesContinuouslyAtTheInfluenceDistanceAndIsCappedAtTheEdge) {
  const Obstacle o = make_obstacle(0, 0, 2, 5, 10);  // d0 = 10
  EXPECT_EQ(D(repulsive_force_magnitude(o, S(2 + 10.001))), 0.0);
  EXPECT_EQ(D(repulsive_potential(o, S(2 + 10.001))), 0.0);
  EXPECT_NEAR(D(repulsive_force_magnitude(o, S(2 + 9.9999))), 0.0, 1e-5);
  EXPECT_NEAR(D(repulsive_potential(o, S(2 + 9.9999))), 0.0, 1e-9);
  // At or inside the edge: finite and equal to the value at the minimum gap.
  const double cap = D(repulsive_force_magnitude(o, S(2) + kDefaultMinGap_m));
  EXPECT_TRUE(std::isfinite(cap));
  EXPECT_EQ(D(repulsive_force_magnitude(o, S(2))), cap);
  EXPECT_EQ(D(repulsive_force_magnitude(o, S(0.5))), cap);
  Scalar fx = 1, fy = 1;
  repulsive_force(o, 0, 0, 0, fx, fy);  // at the centre: no direction, no force
  EXPECT_EQ(D(fx), 0.0);
  EXPECT_EQ(D(fy), 0.0);
}

TEST(PotentialField, AttractionIsMinusTheDerivative) {
  for (double e = -5; e <= 5; e += 0.7) {
    const double h = 1e-3;
    const double fd =
        -(D(attractive_potential(S(0.1), S(e + h))) - D(attractive_potential(S(0.1), S(e - h)))) /
        (2 * h);
    EXPECT_NEAR(D(attractive_force(S(0.1), S(e))), fd, kScalarIsFloat ? 1e-3 : 1e-9);
  }
}

TEST(PotentialField, LateralComponentSignInTheSerretFrenetFrame) {
  Leg east;  // eastbound: starboard is south
  east.tx = 1, east.ty = 0, east.length_m = 100;
  // Obstacle north (port) of the vessel pushes it south: positive lateral (towards +e).
  const Obstacle o = make_obstacle(10, 3, 1, 5, 10);
  Scalar fx = 0, fy = 0;
  repulsive_force(o, S(10), 0, 0, fx, fy);
  EXPECT_GT(D(lateral_component(east, fx, fy)), 0.0);
  repulsive_force(o, S(10), S(6), 0, fx, fy);
  EXPECT_LT(D(lateral_component(east, fx, fy)), 0.0);
  // Dead ahead: no lateral component at all (the deadlock the side rule resolves).
  const Obstacle ahead = make_obstacle(12, 0, 1, 5, 10);
  repulsive_force(ahead, S(8), 0, 0, fx, fy);
  EXPECT_EQ(D(lateral_component(east, fx, fy)), 0.0);
  EXPECT_LT(D(fx), 0.0);
}

TEST(SideRule, ChoosesStarboardNearThePathElseAwayFromTheObstacle) {
  EXPECT_EQ(choose_side(S(0.0), S(0.5)), +1);
  EXPECT_EQ(choose_side(S(0.49), S(0.5)), +1);
  EXPECT_EQ(choose_side(S(-0.49), S(0.5)), +1);
  EXPECT_EQ(choose_side(S(0.6), S(0.5)), -1);   // obstacle to starboard: pass it to port
  EXPECT_EQ(choose_side(S(-0.6), S(0.5)), +1);  // obstacle to port: pass it to starboard
}

TEST(SideRule, AHintForcesTheSideFromEngagementAndIsFollowedWhenItChanges) {
  SideRule r;
  r.begin_tick();
  SideRule::Slot* s = r.find_or_add(9);
  ASSERT_NE(s, nullptr);
  // Offset to starboard: the free rule would pass it to port (-1); the hint says starboard.
  EXPECT_TRUE(r.update(*s, true, true, S(2), S(0.5), 3, +1));
  EXPECT_EQ(s->sigma, +1);
  r.end_tick();
  r.begin_tick();
  s = r.find_or_add(9);
  EXPECT_TRUE(r.update(*s, true, true, S(2), S(0.5), 3, 0));  // hint withdrawn: side held
  EXPECT_EQ(s->sigma, +1);
  r.end_tick();
  r.begin_tick();
  s = r.find_or_add(9);
  EXPECT_TRUE(r.update(*s, true, true, S(-2), S(0.5), 3, -5));  // by its sign
  EXPECT_EQ(s->sigma, -1);
  r.end_tick();
  // Without a hint, the same first offset gives the free rule's side.
  SideRule free_rule;
  free_rule.begin_tick();
  SideRule::Slot* f = free_rule.find_or_add(9);
  ASSERT_NE(f, nullptr);
  EXPECT_TRUE(free_rule.update(*f, true, true, S(2), S(0.5), 3));
  EXPECT_EQ(f->sigma, -1);
}

// The lookup with a hint finds the slot the plain search finds, whatever the hint (right,
// another obstacle's slot, a free one, out of range), and leaves the slots as it does.
TEST(SideRule, TheHintedLookupFindsWhatThePlainSearchFinds) {
  std::mt19937 rng(5);
  SideRule hinted, plain;
  for (int tick = 0; tick < 300; ++tick) {
    hinted.begin_tick();
    plain.begin_tick();
    const int n = static_cast<int>(rng() % (kMaxObstacles + 1));
    for (int i = 0; i < n; ++i) {
      const auto id = static_cast<std::uint32_t>(1 + rng() % 24);
      const int hint = static_cast<int>(rng() % (kMaxObstacles + 4)) - 2;
      SideRule::Slot* a = hinted.find_or_add(id, hint);
      SideRule::Slot* b = plain.find_or_add(id);
      ASSERT_EQ(a == nullptr, b == nullptr) << tick;
      if (a == nullptr) continue;
      ASSERT_EQ(hinted.index_of(*a), static_cast<int>(b - plain.slots().data())) << tick;
      const bool band = rng() % 2 == 0;
      (void)hinted.update(*a, band, band, S(0), S(0.5), 3);
      (void)plain.update(*b, band, band, S(0), S(0.5), 3);
    }
    hinted.end_tick();
    plain.end_tick();
    for (std::size_t j = 0; j < hinted.slots().size(); ++j) {
      const SideRule::Slot &a = hinted.slots()[j], &b = plain.slots()[j];
      ASSERT_TRUE(a.used == b.used && a.id == b.id && a.engaged == b.engaged &&
                  a.sigma == b.sigma && a.quiet_ticks == b.quiet_ticks)
          << tick << " slot " << j;
    }
  }
}

TEST(SideRule, HoldsTheSideWithHysteresisAndReleasesAfterQuietTicks) {
  SideRule r;
  r.begin_tick();
  SideRule::Slot* s = r.find_or_add(7);
  ASSERT_NE(s, nullptr);
  EXPECT_FALSE(r.update(*s, false, false, S(2), S(0.5), 3));  // not yet in the horizon
  r.end_tick();
  r.begin_tick();
  s = r.find_or_add(7);
  EXPECT_TRUE(r.update(*s, true, true, S(2), S(0.5), 3));
  EXPECT_EQ(s->sigma, -1);
  r.end_tick();
  // The offset flips sign (noise, own motion): the side is held.
  for (int i = 0; i < 5; ++i) {
    r.begin_tick();
    s = r.find_or_add(7);
    EXPECT_TRUE(r.update(*s, true, true, S(-2), S(0.5), 3));
    EXPECT_EQ(s->sigma, -1);
    r.end_tick();
  }
  // Out of the release band: released on the third quiet tick.
  for (int i = 0; i < 3; ++i) {
    r.begin_tick();
    s = r.find_or_add(7);
    EXPECT_EQ(r.update(*s, false, false, S(-2), S(0.5), 3), i < 2);
    r.end_tick();
  }
  EXPECT_EQ(r.diagnostics().engagements, 1u);
  EXPECT_EQ(r.diagnostics().releases, 1u);
  // A vanished id frees its slot (and its side).
  r.begin_tick();
  s = r.find_or_add(9);
  EXPECT_TRUE(r.update(*s, true, true, S(0), S(0.5), 3));
  r.end_tick();
  r.begin_tick();
  r.end_tick();
  int used = 0;
  for (const auto& sl : r.slots()) used += sl.used ? 1 : 0;
  EXPECT_EQ(used, 0);
  EXPECT_EQ(r.diagnostics().releases, 2u);
}

// A straight rollout along an eastbound leg at speed w from x = 0 (states unchanged except
// what the test sets).
template <int Np>
RiskRollout<Np> straight_rollout(double w, double e, double Ts, double D_offset) {
  RiskRollout<Np> ro;
  ro.leg.tx = 1, ro.leg.ty = 0, ro.leg.length_m = 1000;
  ro.along0_m = 0;
  ro.speed_mps = S(w);
  ro.Ts_s = S(Ts);
  ro.x0 << 0, 0, S(e), 0;
  for (int k = 0; k < Np; ++k) ro.x_pred.col(k) << 0, 0, S(e), 0;
  ro.risk_used.setZero();
  ro.risk_to_offset = S(D_offset);
  return ro;
}

TEST(RiskSequence, OnPathObstacleIsPassedToStarboardAndMatchesDirectEvaluation) {
  constexpr int Np = 60;
  RiskModel<Np> m;
  RiskParams p;
  p.clearance_margin_m = 100;  // no clip in this test
  p.max_offset_m = 1000;
  ASSERT_EQ(m.configure(p), RiskStatus::kOk);
  const double w = 2, Ts = 0.08;
  const RiskRollout<Np> ro = straight_rollout<Np>(w, 0.0, Ts, 0.0);
  Obstacle o[1] = {make_obstacle(12, 0.2, 2.5, 8, 12)};
  Eigen::Matrix<Scalar, Np, 1> risk;
  RiskSummary sum;
  ASSERT_EQ(m.compute(ro, o, 1, risk, sum), RiskStatus::kOk);
  EXPECT_EQ(sum.obstacles_engaged, 1);
  for (int k = 0; k < Np; ++k) {
    const double x = w * Ts * k;  // vessel predicted at (x, 0)
    const double d = std::hypot(x - 12, 0.2);
    const double behind = x - 12 > 2.5;
    const double expect = behind ? 0.0 : D(repulsive_force_magnitude(o[0], S(d)));
    EXPECT_NEAR(D(risk(k)), expect, kRelTol * (1 + expect)) << k;  // sigma = +1 (starboard)
    EXPECT_GE(D(risk(k)), 0.0);
  }
  EXPECT_GT(D(risk(0)), 0.0);
  EXPECT_NEAR(D(sum.current_gap_m), std::hypot(12.0, 0.2) - 2.5, 1e-4);
}

TEST(RiskSequence, MovingObstacleIsEvaluatedAtItsPredictedPositions) {
  constexpr int Np = 40;
  RiskModel<Np> m;
  RiskParams p;
  p.clearance_margin_m = 100;
  p.max_offset_m = 1000;
  ASSERT_EQ(m.configure(p), RiskStatus::kOk);
  const double w = 2, Ts = 0.08;
  const RiskRollout<Np> ro = straight_rollout<Np>(w, 0.0, Ts, 0.0);
  // Crossing from the north (port) side at 1 m/s southward, 8 m ahead, 4 m off the path.
  Obstacle o[1] = {make_obstacle(8, 4, 1, 6, 10)};
  o[0].vy_mps = S(-1.0);
  Eigen::Matrix<Scalar, Np, 1> risk;
  RiskSummary sum;
  ASSERT_EQ(m.compute(ro, o, 1, risk, sum), RiskStatus::kOk);
  ASSERT_EQ(sum.obstacles_engaged, 1);
  // Closest predicted approach: the obstacle is then within 0.5 m of the path or to port
  // -> starboard (+1).
  double nonzero = 0;
  for (int k = 0; k < Np; ++k) {
    const double t = Ts * k, x = w * t, oy = 4 - t;
    const double d = std::hypot(x - 8, oy);
    const double expect = (x - 8 > 1) ? 0.0 : D(repulsive_force_magnitude(o[0], S(d)));
    EXPECT_NEAR(D(risk(k)), expect, kRelTol * (1 + expect)) << k;
    nonzero += std::fabs(D(risk(k)));
  }
  EXPECT_GT(nonzero, 0.0);
}

TEST(RiskSequence, ObstacleOffThePathToStarboardPushesToPortAndClearOnesNotAtAll) {
  constexpr int Np = 60;
  RiskModel<Np> m;
  RiskParams p;
  ASSERT_EQ(m.configure(p), RiskStatus::kOk);
  const RiskRollout<Np> ro = straight_rollout<Np>(2, 0.0, 0.08, 0.08 * 2 * 5);
  // South of an eastbound path = starboard, 2 m off: passed to port (p < 0).
  Obstacle near[1] = {make_obstacle(6, -2, 1, 6, 10)};
  Eigen::Matrix<Scalar, Np, 1> risk;
  RiskSummary sum;
  ASSERT_EQ(m.compute(ro, near, 1, risk, sum), RiskStatus::kOk);
  EXPECT_LT(D(risk.minCoeff()), 0.0);
  EXPECT_LE(D(risk.maxCoeff()), 0.0);
  // The obstacle is at e = +2; the low clip is c - a - margin = 2 - 1 - 3 = -2 m.
  EXPECT_NEAR(D(sum.offset_low_m), -2.0, 1e-5);
  // 6 m off with a 1 m radius and a 3 m margin: already clear, no push although engaged.
  RiskModel<Np> m2;
  ASSERT_EQ(m2.configure(p), RiskStatus::kOk);
  Obstacle clear[1] = {make_obstacle(6, -6, 1, 6, 10)};
  ASSERT_EQ(m2.compute(ro, clear, 1, risk, sum), RiskStatus::kOk);
  EXPECT_EQ(sum.obstacles_engaged, 1);
  EXPECT_EQ(D(risk.cwiseAbs().maxCoeff()), 0.0);
}

TEST(RiskSequence, PredictedOffsetIsClippedBeyondTheObstacleEdge) {
  constexpr int Np = 60;
  RiskModel<Np> m;
  RiskParams p;
  p.clearance_margin_m = 2.0;
  ASSERT_EQ(m.configure(p), RiskStatus::kOk);
  const double Dk = 0.08 * 2 * 200;  // a huge k_r so the unclipped push would overshoot
  const RiskRollout<Np> ro = straight_rollout<Np>(2, 0.0, 0.08, Dk);
  Obstacle o[1] = {make_obstacle(8, 0, 1.5, 8, 12)};
  Eigen::Matrix<Scalar, Np, 1> risk;
  RiskSummary sum;
  ASSERT_EQ(m.compute(ro, o, 1, risk, sum), RiskStatus::kOk);
  EXPECT_NEAR(D(sum.offset_high_m), 0 + 1.5 + 2.0, 1e-5);
  // Independent recursion of the predicted offset with the returned risk.
  double u = 0, umax = 0;
  for (int k = 0; k < Np; ++k) {
    u += Dk * D(risk(k));
    umax = std::fmax(umax, u);
    EXPECT_GE(D(risk(k)), 0.0);
  }
  EXPECT_NEAR(umax, 3.5, 1e-4);  // reaches the clip, never passes it
  EXPECT_GT(m.diagnostics().push_clipped_steps, 0u);
}

TEST(RiskSequence, InvalidObstaclesAreIgnoredAndCountedAndBehindOnesDoNotPush) {
  constexpr int Np = 20;
  RiskModel<Np> m;
  ASSERT_EQ(m.configure(RiskParams{}), RiskStatus::kOk);
  const RiskRollout<Np> ro = straight_rollout<Np>(2, 0.0, 0.08, 0.8);
  Obstacle o[3] = {make_obstacle(5, 0, 1, 5, 10, 1), make_obstacle(5, 0, -1, 5, 10, 2),
                   make_obstacle(-4, 0, 1, 5, 10, 3)};
  o[1].radius_m = S(-1);
  Eigen::Matrix<Scalar, Np, 1> risk;
  RiskSummary sum;
  EXPECT_EQ(m.compute(ro, o, 3, risk, sum), RiskStatus::kObstacleRejected);
  EXPECT_EQ(m.diagnostics().obstacles_rejected, 1u);
  EXPECT_EQ(sum.obstacles_valid, 2);
  // Only obstacle 1 (ahead) contributes; obstacle 3 is 4 m behind the vessel.
  Obstacle only_ahead[1] = {o[0]};
  RiskModel<Np> m2;
  ASSERT_EQ(m2.configure(RiskParams{}), RiskStatus::kOk);
  Eigen::Matrix<Scalar, Np, 1> risk2;
  ASSERT_EQ(m2.compute(ro, only_ahead, 1, risk2, sum), RiskStatus::kOk);
  EXPECT_LT(D((risk - risk2).cwiseAbs().maxCoeff()), 1e-6);
  Obstacle nan_obs[1] = {make_obstacle(5, 0, 1, 5, 10)};
  nan_obs[0].vx_mps = S(NAN);
  EXPECT_EQ(validate(nan_obs[0]), ObstacleStatus::kNonFinite);
  EXPECT_EQ(m.configure(RiskParams{S(-1)}), RiskStatus::kBadParams);
}

// The risk sequence step by step, as it was computed before obstacles out of reach were
// skipped and the gap passes fused: every obstacle, every step, the potential of
// repulsive_force_magnitude. The model must give the same bits, tick after tick.
template <int Np>
struct StepByStepRisk {
  RiskParams params{};
  SideRule sides{};
  std::uint32_t clipped = 0;

  void compute(const RiskRollout<Np>& ro, const Obstacle* obs, int n,
               Eigen::Matrix<Scalar, Np, 1>& risk, RiskSummary& summary) {
    risk.setZero();
    summary = RiskSummary{};
    constexpr std::size_t kN = static_cast<std::size_t>(Np);
    Scalar s[kN], e[kN], t[kN];
    s[0] = ro.along0_m;
    e[0] = ro.x0(2);
    t[0] = 0;
    Scalar psi = ro.x0(1);
    for (int k = 1; k < Np; ++k) {
      s[k] = s[k - 1] + ro.Ts_s * ro.speed_mps * std::cos(psi);
      e[k] = ro.x_pred(2, k - 1);
      t[k] = Scalar(k) * ro.Ts_s;
      psi = ro.x_pred(1, k - 1);
    }
    static Scalar gap[kMaxObstacles][kN], ds[kMaxObstacles][kN];
    bool active[kMaxObstacles] = {};
    int sigma[kMaxObstacles] = {};
    sides.begin_tick();
    Scalar hi = 0, lo = 0;
    int engaged_count = 0;
    for (int i = 0; i < n; ++i) {
      const Obstacle& o = obs[i];
      if (validate(o) != ObstacleStatus::kOk) continue;
      ++summary.obstacles_valid;
      const Scalar d0 = influence_distance_m(o);
      Scalar min_gap = Scalar(1e9), lat_at_min = 0;
      for (int k = 0; k < Np; ++k) {
        Scalar cx = 0, cy = 0;
        predicted_centre(o, t[k], cx, cy);
        const Scalar dx = cx - ro.leg.x0_m, dy = cy - ro.leg.y0_m;
        const Scalar so = dx * ro.leg.tx + dy * ro.leg.ty;
        const Scalar co = dx * ro.leg.ty - dy * ro.leg.tx;
        ds[i][k] = s[k] - so;
        const Scalar dl = e[k] - co;
        gap[i][k] = std::sqrt(ds[i][k] * ds[i][k] + dl * dl) - o.radius_m;
        if (gap[i][k] < min_gap) {
          min_gap = gap[i][k];
          lat_at_min = co;
        }
      }
      if (gap[i][0] < summary.current_gap_m) summary.current_gap_m = gap[i][0];
      if (min_gap < summary.min_predicted_gap_m) summary.min_predicted_gap_m = min_gap;
      SideRule::Slot* slot = sides.find_or_add(o.id);
      if (slot == nullptr) continue;
      if (!sides.update(*slot, min_gap <= d0, min_gap <= Scalar(1.2) * d0, lat_at_min,
                        params.side_deadband_m, params.release_ticks, o.side_hint))
        continue;
      active[i] = true;
      sigma[i] = slot->sigma;
      ++engaged_count;
      if (slot->sigma > 0) {
        const Scalar h = lat_at_min + o.radius_m + params.clearance_margin_m;
        if (h > hi) hi = h;
        if (h > Scalar(0)) summary.push_starboard = true;
      } else {
        const Scalar l = lat_at_min - o.radius_m - params.clearance_margin_m;
        if (l < lo) lo = l;
        if (l < Scalar(0)) summary.push_port = true;
      }
    }
    sides.end_tick();
    if (hi > params.max_offset_m) hi = params.max_offset_m;
    if (lo < -params.max_offset_m) lo = -params.max_offset_m;
    summary.obstacles_engaged = engaged_count;
    summary.offset_high_m = hi;
    summary.offset_low_m = lo;
    if (engaged_count == 0) return;
    Scalar cum = 0;
    const Scalar D = ro.risk_to_offset;
    for (int k = 0; k < Np; ++k) {
      Scalar p = 0;
      for (int i = 0; i < n; ++i) {
        if (!active[i] || ds[i][k] > obs[i].radius_m) continue;  // behind the vessel
        p += Scalar(sigma[i]) *
             repulsive_force_magnitude(obs[i], gap[i][k] + obs[i].radius_m, params.min_gap_m);
      }
      const Scalar base = ro.x_pred(3, k) + D * (cum - ro.risk_used(k));
      const Scalar next = base + D * p;
      Scalar p_cut = p;
      if (D > Scalar(0)) {
        if (p > Scalar(0) && next > hi) {
          p_cut = (hi - base) / D;
          if (p_cut < Scalar(0)) p_cut = 0;
          ++clipped;
        } else if (p < Scalar(0) && next < lo) {
          p_cut = (lo - base) / D;
          if (p_cut > Scalar(0)) p_cut = 0;
          ++clipped;
        }
      }
      risk(k) = p_cut;
      cum += p_cut - ro.risk_used(k);
    }
  }
};

using ScalarBits = std::conditional_t<sizeof(Scalar) == 8, std::uint64_t, std::uint32_t>;
ScalarBits bits_of(Scalar v) {
  ScalarBits u = 0;
  std::memcpy(&u, &v, sizeof v);
  return u;
}
// Bit for bit where the build rounds every operation as written: double with
// USV_ROUNDS_AS_WRITTEN (x86-64 without FMA, the board's build with -ffp-contract=off; the
// golden records' condition). Elsewhere the compiler may fuse a*b+c into one
// multiply-add (aarch64 does by default) differently in the fused passes and in the
// step-by-step ones, and float carries 24 bits: there the two must agree to 4096 ulps of
// `scale` (1e-12 relative in double, 5e-4 in float). Each step's value is a sum over the
// obstacles' potentials, whose terms near an obstacle are far larger than the sum and are
// added in another order by the fused passes, so the error is relative to the tick's
// largest magnitude (the caller passes it, at least 1), not to each value: aarch64 with
// multiply-adds fused, in double, differed by up to about 320 ulps of a step's own value.
constexpr bool kExactArithmetic = USV_ROUNDS_AS_WRITTEN != 0 && sizeof(Scalar) == 8;
bool same_value(Scalar a, Scalar b, Scalar scale) {
  if (std::isnan(a) || std::isnan(b)) return std::isnan(a) && std::isnan(b);
  if (kExactArithmetic || std::isinf(a) || std::isinf(b)) return bits_of(a) == bits_of(b);
  scale = std::max({scale, std::abs(a), std::abs(b)});
  return std::abs(a - b) <= Scalar(4096) * std::numeric_limits<Scalar>::epsilon() * scale;
}

template <int Np>
void expect_same_as_step_by_step(unsigned seed, int ticks) {
  std::mt19937 rng(seed);
  const auto U = [&rng](double a, double b) {
    return S(std::uniform_real_distribution<double>(a, b)(rng));
  };
  RiskParams p;
  p.clearance_margin_m = U(0, 5);
  p.release_ticks = 1 + static_cast<int>(rng() % 12);
  RiskModel<Np> m;
  ASSERT_EQ(m.configure(p), RiskStatus::kOk);
  StepByStepRisk<Np> ref;
  ref.params = p;
  // A leg in any direction; obstacles scattered up to 40 m around the vessel (most out of
  // reach of the horizon, some at its edge, some in it), moving up to 3 m/s.
  const double dir = U(0, 6.283);
  RiskRollout<Np> ro;
  ro.Ts_s = S(0.08);
  ro.leg.x0_m = U(-500, 500), ro.leg.y0_m = U(-500, 500);
  ro.leg.tx = S(std::sin(dir)), ro.leg.ty = S(std::cos(dir));
  ro.leg.length_m = 1000;
  Obstacle obs[kMaxObstacles];
  for (int i = 0; i < kMaxObstacles; ++i) obs[i].id = static_cast<std::uint32_t>(i + 1);
  double along = U(0, 50);
  int checked = 0, engaged = 0;
  for (int tick = 0; tick < ticks; ++tick) {
    along += 0.3;
    const double ax = D(ro.leg.x0_m) + along * D(ro.leg.tx);
    const double ay = D(ro.leg.y0_m) + along * D(ro.leg.ty);
    for (int i = 0; i < kMaxObstacles; ++i) {
      Obstacle& o = obs[i];
      if (tick == 0 || rng() % 25 == 0) {  // a new obstacle (new id now and then)
        if (rng() % 3 == 0) o.id += 100;
        o.x_m = S(ax + D(U(-40, 40))), o.y_m = S(ay + D(U(-40, 40)));
        o.radius_m = U(0.3, 3), o.lambda0 = U(1.5, 8), o.eta = U(0, 15);
        o.vx_mps = U(-3, 3), o.vy_mps = U(-3, 3);
        o.side_hint = static_cast<std::int8_t>(static_cast<int>(rng() % 3) - 1);
      } else {
        o.x_m += o.vx_mps * S(0.08), o.y_m += o.vy_mps * S(0.08);
      }
    }
    if (rng() % 40 == 0) obs[rng() % kMaxObstacles].radius_m = S(-1);  // rejected
    if (rng() % 8 == 0) {  // two obstacles swap places in the list (the slot lookup's hint)
      const auto a = rng() % kMaxObstacles, b = rng() % kMaxObstacles;
      std::swap(obs[a], obs[b]);
    }
    ro.along0_m = S(along);
    ro.speed_mps = U(0.5, 5);
    // Now and then another step (the step times are recomputed only when it changes).
    if (rng() % 16 == 0) ro.Ts_s = rng() % 2 == 0 ? S(0.08) : U(0.02, 0.3);
    ro.x0 << U(-0.2, 0.2), U(-0.5, 0.5), U(-8, 8), U(-5, 5);
    Scalar psi = ro.x0(1), e = ro.x0(2);
    for (int k = 0; k < Np; ++k) {
      psi += U(-0.03, 0.03), e += U(-0.2, 0.2);
      ro.x_pred.col(k) << U(-0.2, 0.2), psi, e, U(-5, 5);
      ro.risk_used(k) = U(-0.5, 0.5);
    }
    if (rng() % 50 == 0) ro.x_pred(2, static_cast<int>(rng() % Np)) = S(NAN);
    ro.risk_to_offset = rng() % 4 == 0 ? S(0) : U(0, 0.5);
    const int n = static_cast<int>(rng() % (kMaxObstacles + 1));

    Eigen::Matrix<Scalar, Np, 1> got, want;
    RiskSummary gs, ws;
    (void)m.compute(ro, obs, n, got, gs);
    ref.compute(ro, obs, n, want, ws);
    Scalar scale = 1;
    for (int k = 0; k < Np; ++k)
      if (std::isfinite(want(k))) scale = std::max(scale, std::abs(want(k)));
    for (int k = 0; k < Np; ++k)
      ASSERT_TRUE(same_value(got(k), want(k), scale))
          << "tick " << tick << " step " << k << ": " << D(got(k)) << " vs " << D(want(k));
    ASSERT_EQ(gs.obstacles_valid, ws.obstacles_valid) << tick;
    ASSERT_EQ(gs.obstacles_engaged, ws.obstacles_engaged) << tick;
    ASSERT_TRUE(same_value(gs.offset_high_m, ws.offset_high_m, scale)) << tick;
    ASSERT_TRUE(same_value(gs.offset_low_m, ws.offset_low_m, scale)) << tick;
    ASSERT_TRUE(same_value(gs.min_predicted_gap_m, ws.min_predicted_gap_m, scale))
        << tick << ": " << D(gs.min_predicted_gap_m) << " vs " << D(ws.min_predicted_gap_m);
    ASSERT_TRUE(same_value(gs.current_gap_m, ws.current_gap_m, scale)) << tick;
    ASSERT_EQ(gs.push_starboard, ws.push_starboard) << tick;
    ASSERT_EQ(gs.push_port, ws.push_port) << tick;
    ASSERT_EQ(m.diagnostics().push_clipped_steps, ref.clipped) << tick;
    for (int j = 0; j < kMaxObstacles; ++j) {
      const SideRule::Slot &a = m.side_rule().slots()[static_cast<std::size_t>(j)],
                           &b = ref.sides.slots()[static_cast<std::size_t>(j)];
      ASSERT_TRUE(a.used == b.used && a.id == b.id && a.engaged == b.engaged &&
                  a.sigma == b.sigma && a.quiet_ticks == b.quiet_ticks)
          << tick << " slot " << j;
    }
    ++checked;
    engaged += gs.obstacles_engaged;
  }
  EXPECT_EQ(checked, ticks);
  // The runs must exercise engagement (and so the out-of-reach skip beside it).
  EXPECT_GT(engaged, ticks / 4);
}

TEST(RiskSequence, GivesTheStepByStepEvaluationTickAfterTick) {
  for (unsigned seed = 1; seed <= 6; ++seed) expect_same_as_step_by_step<60>(seed, 400);
  for (unsigned seed = 7; seed <= 9; ++seed) expect_same_as_step_by_step<10>(seed, 400);
  for (unsigned seed = 10; seed <= 11; ++seed) expect_same_as_step_by_step<20>(seed, 300);
}

}  // namespace
