// Potential fields (eqs. 8-11) against finite differences of the potentials, the side rule
// and the risk sequence along a predicted motion (checked against a direct evaluation).
#include "usv/control/risk.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace {
using namespace usv::control;

Scalar S(double v) { return static_cast<Scalar>(v); }
double D(Scalar v) { return static_cast<double>(v); }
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

}  // namespace
