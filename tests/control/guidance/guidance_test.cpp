// Guidance geometry on hand-computed cases: projection, signs, wrap-around at +-pi, leg
// switching (acceptance radius and passing the end), arrival, the heading-hold line and
// the route's error values; the angle wrap's shortcut against std::fmod, bit for bit.
#include "usv/control/guidance.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <type_traits>
#include <vector>

#include "scalar_cast.hpp"
#include "usv/control/angles.hpp"
#include "usv/control/scalar.hpp"

namespace {
using namespace usv::control;

constexpr double kPiD = 3.14159265358979323846;
const double kTol = kScalarIsFloat ? 2e-5 : 1e-12;

using usv::control::test::D;
using usv::control::test::S;
Scalar rad(double d) { return S(d * kPiD / 180.0); }

// fmod_two_pi skips std::fmod for |a| < 4 pi; wrap_pi and wrap_two_pi use it. Each must
// give std::fmod's bits (and the wraps those of their std::fmod form) for every input: the
// boundaries +-2 pi and +-4 pi and their neighbours, +-0, random angles out to +-40 pi,
// large values, infinities and NaN. In double and in float.
template <typename T>
std::vector<T> wrap_samples() {
  const T two_pi = static_cast<T>(2.0 * kPiD);
  const T inf = std::numeric_limits<T>::infinity();
  std::vector<T> v = {T(0),
                      -T(0),
                      inf,
                      -inf,
                      std::numeric_limits<T>::quiet_NaN(),
                      T(1e30),
                      T(-1e30),
                      std::numeric_limits<T>::denorm_min(),
                      static_cast<T>(kPiD)};
  for (const T edge :
       {two_pi, two_pi + two_pi, static_cast<T>(kPiD), T(3) * static_cast<T>(kPiD)}) {
    for (const T e : {edge, -edge}) {
      T lo = e, hi = e;
      for (int k = 0; k < 4; ++k) {
        v.push_back(lo);
        v.push_back(hi);
        lo = std::nextafter(lo, -inf);
        hi = std::nextafter(hi, inf);
      }
    }
  }
  std::mt19937 rng(20261221);
  std::uniform_real_distribution<double> u(-40 * kPiD, 40 * kPiD);
  for (int k = 0; k < 20000; ++k) v.push_back(static_cast<T>(u(rng)));
  return v;
}

using usv::control::same_bits;

template <typename T>
void expect_wraps_as_fmod() {
  const T two_pi = static_cast<T>(2.0 * kPiD), pi = static_cast<T>(kPiD);
  int checked = 0;
  for (const T a : wrap_samples<T>()) {
    const T f = std::fmod(a, two_pi);
    EXPECT_TRUE(same_bits(fmod_two_pi(a), f) || (std::isnan(f) && std::isnan(fmod_two_pi(a)))) << a;
    T w = std::fmod(a + pi, two_pi);
    if (w <= T(0)) w += two_pi;
    w -= pi;
    EXPECT_TRUE(same_bits(wrap_pi(a), w) || (std::isnan(w) && std::isnan(wrap_pi(a)))) << a;
    T w2 = f;
    if (w2 < T(0)) w2 += two_pi;
    if (w2 >= two_pi) w2 -= two_pi;
    EXPECT_TRUE(same_bits(wrap_two_pi(a), w2) || (std::isnan(w2) && std::isnan(wrap_two_pi(a))))
        << a;
    ++checked;
  }
  EXPECT_GT(checked, 20000);
}

TEST(Angles, WrapsGiveStdFmodsBitsInDoubleAndFloat) {
  expect_wraps_as_fmod<double>();
  expect_wraps_as_fmod<float>();
}

TEST(Guidance, ProjectionOnAnEastboundLeg) {
  Leg l;
  l.x0_m = 0, l.y0_m = 0, l.tx = 1, l.ty = 0, l.length_m = 10;
  // South of an eastbound track is its starboard side: e = +2.
  const PathFrame f = project_on_leg(l, S(5), S(-2), rad(100));
  EXPECT_NEAR(D(f.psi_sf_rad), kPiD / 2, kTol);
  EXPECT_NEAR(D(f.xte_m), 2.0, kTol);
  EXPECT_NEAR(D(f.along_m), 5.0, kTol);
  EXPECT_NEAR(D(f.heading_error_rad), 10.0 * kPiD / 180.0, 4 * kTol);
  EXPECT_NEAR(D(f.closest_x_m), 5.0, kTol);
  EXPECT_NEAR(D(f.closest_y_m), 0.0, kTol);
}

TEST(Guidance, ProjectionOnADiagonalLegHandComputed) {
  // Leg from (1, 1) towards north-east (45 deg). Point (4, 2): relative (3, 1);
  // along = (3 + 1)/sqrt 2 = 2.828427, e = (3 - 1)/sqrt 2 = +1.414214 (south-east = starboard).
  Waypoint w[2] = {{S(1), S(1)}, {S(11), S(11)}};
  Route r;
  ASSERT_EQ(r.set(w, 2), RouteStatus::kOk);
  const PathFrame f = project_on_leg(r.leg(0), S(4), S(2), rad(30));
  EXPECT_NEAR(D(f.psi_sf_rad), kPiD / 4, 4 * kTol);
  EXPECT_NEAR(D(f.along_m), 4.0 / std::sqrt(2.0), 4 * kTol);
  EXPECT_NEAR(D(f.xte_m), 2.0 / std::sqrt(2.0), 4 * kTol);
  EXPECT_NEAR(D(f.heading_error_rad), -15.0 * kPiD / 180.0, 4 * kTol);
  EXPECT_NEAR(D(r.leg(0).length_m), 10.0 * std::sqrt(2.0), 1e3 * kTol);
}

TEST(Guidance, HeadingErrorWrapsAroundPi) {
  Leg north;  // psi_SF = 0
  north.tx = 0, north.ty = 1, north.length_m = 100;
  // Heading 350 deg on a north track: -10 deg, not +350.
  EXPECT_NEAR(D(project_on_leg(north, 0, 0, rad(350)).heading_error_rad), -10 * kPiD / 180,
              4 * kTol);
  // Just past the back: 180.5 deg -> -179.5 deg; 179.5 deg stays +179.5.
  EXPECT_NEAR(D(project_on_leg(north, 0, 0, rad(180.5)).heading_error_rad), -179.5 * kPiD / 180,
              8 * kTol);
  EXPECT_NEAR(D(project_on_leg(north, 0, 0, rad(179.5)).heading_error_rad), 179.5 * kPiD / 180,
              8 * kTol);
  Leg south;  // psi_SF = pi
  south.tx = 0, south.ty = -1, south.length_m = 100;
  const PathFrame s = project_on_leg(south, S(-1), S(-5), rad(-179));
  EXPECT_NEAR(D(s.psi_sf_rad), kPiD, 4 * kTol);
  EXPECT_NEAR(D(s.heading_error_rad), 1 * kPiD / 180, 8 * kTol);
  EXPECT_NEAR(D(s.xte_m), 1.0, kTol);  // west of a southbound track = starboard
  EXPECT_NEAR(D(s.along_m), 5.0, kTol);
  const PathFrame s2 = project_on_leg(south, 0, 0, rad(179));
  EXPECT_NEAR(D(s2.heading_error_rad), -1 * kPiD / 180, 8 * kTol);
}

TEST(Guidance, CrossTrackRateIsSpeedTimesSinHeadingError) {
  // e' = w sin(psi_bar): finite difference of the projection of a moving point.
  Leg l;
  l.x0_m = S(3), l.y0_m = S(-2);
  l.tx = S(std::sin(1.1)), l.ty = S(std::cos(1.1)), l.length_m = 100;
  for (double h_deg = -170; h_deg <= 180; h_deg += 37) {
    const double h = h_deg * kPiD / 180, w = 2.0, dt = kScalarIsFloat ? 1e-2 : 1e-5;
    const PathFrame a = project_on_leg(l, S(5), S(4), S(h));
    const PathFrame b =
        project_on_leg(l, S(5 + w * dt * std::sin(h)), S(4 + w * dt * std::cos(h)), S(h));
    const double rate = (D(b.xte_m) - D(a.xte_m)) / dt;
    EXPECT_NEAR(rate, w * std::sin(D(a.heading_error_rad)), kScalarIsFloat ? 5e-3 : 1e-6) << h_deg;
  }
}

TEST(Guidance, SwitchesLegWithinAcceptanceRadius) {
  Waypoint w[3] = {{0, 0}, {S(10), 0}, {S(10), S(10)}};
  Guidance g;
  ASSERT_EQ(g.set_params({S(1.0), S(1.0)}), GuidanceStatus::kOk);
  ASSERT_EQ(g.set_route(w, 3), RouteStatus::kOk);
  GuidanceState s;
  ASSERT_EQ(g.update(S(5), S(0.3), rad(90), s), GuidanceStatus::kOk);
  EXPECT_EQ(s.leg_index, 0);
  EXPECT_FALSE(s.leg_changed);
  EXPECT_NEAR(D(s.dist_to_leg_end_m), std::hypot(5.0, 0.3), 1e3 * kTol);
  // 0.54 m from (10, 0): inside the 1 m radius although along (9.5) < 10.
  ASSERT_EQ(g.update(S(9.5), S(0.2), rad(90), s), GuidanceStatus::kOk);
  EXPECT_EQ(s.leg_index, 1);
  EXPECT_TRUE(s.leg_changed);
  // Now on the northbound leg from (10, 0): the vessel at x = 9.5 is west = port: e = -0.5.
  EXPECT_NEAR(D(s.frame.xte_m), -0.5, 10 * kTol);
  EXPECT_NEAR(D(s.frame.along_m), 0.2, 10 * kTol);
  EXPECT_NEAR(D(s.frame.psi_sf_rad), 0.0, kTol);
  EXPECT_NEAR(D(s.frame.heading_error_rad), kPiD / 2, 4 * kTol);
  ASSERT_EQ(g.update(S(9.6), S(0.3), rad(80), s), GuidanceStatus::kOk);
  EXPECT_FALSE(s.leg_changed);
}

TEST(Guidance, SwitchesLegWhenPassingTheEndWide) {
  Waypoint w[3] = {{0, 0}, {S(10), 0}, {S(10), S(10)}};
  Guidance g;
  ASSERT_EQ(g.set_params({S(1.0), S(1.0)}), GuidanceStatus::kOk);
  ASSERT_EQ(g.set_route(w, 3), RouteStatus::kOk);
  GuidanceState s;
  ASSERT_EQ(g.update(S(9.9), S(-4), rad(90), s), GuidanceStatus::kOk);
  EXPECT_EQ(s.leg_index, 0);
  EXPECT_NEAR(D(s.frame.xte_m), 4.0, 10 * kTol);
  // Along 10.1 > 10 with the waypoint 4 m away: switched by the along-track rule.
  ASSERT_EQ(g.update(S(10.1), S(-4), rad(90), s), GuidanceStatus::kOk);
  EXPECT_EQ(s.leg_index, 1);
  EXPECT_NEAR(D(s.frame.xte_m), 0.1, 10 * kTol);
  EXPECT_NEAR(D(s.frame.along_m), -4.0, 10 * kTol);
  EXPECT_FALSE(s.arrived);
}

TEST(Guidance, SeveralSwitchesInOneUpdateAndArrival) {
  // Waypoints 0.5 m apart near the corner: one update passes all of them.
  Waypoint w[5] = {{0, 0}, {S(10), 0}, {S(10.5), 0}, {S(11), 0}, {S(11), S(20)}};
  Guidance g;
  ASSERT_EQ(g.set_params({S(2.0), S(1.5)}), GuidanceStatus::kOk);
  ASSERT_EQ(g.set_route(w, 5), RouteStatus::kOk);
  GuidanceState s;
  ASSERT_EQ(g.update(S(9.5), 0, rad(90), s), GuidanceStatus::kOk);
  EXPECT_EQ(s.leg_index, 3);
  EXPECT_FALSE(s.arrived);
  ASSERT_EQ(g.update(S(11.2), S(17.0), rad(0), s), GuidanceStatus::kOk);
  EXPECT_FALSE(s.arrived);  // 3 m from the end
  ASSERT_EQ(g.update(S(11.2), S(18.7), rad(0), s), GuidanceStatus::kOk);
  EXPECT_TRUE(s.arrived);  // 1.3 m < 1.5 m
  EXPECT_EQ(s.leg_index, 3);
  // Latched: moving away does not clear it; the last leg stays active (extension tracked).
  ASSERT_EQ(g.update(S(14), S(25), rad(0), s), GuidanceStatus::kOk);
  EXPECT_TRUE(s.arrived);
  EXPECT_NEAR(D(s.frame.xte_m), 3.0, 10 * kTol);
  g.restart();
  ASSERT_EQ(g.update(S(1), S(1), rad(90), s), GuidanceStatus::kOk);
  EXPECT_FALSE(s.arrived);
  EXPECT_EQ(s.leg_index, 0);
}

TEST(Guidance, ArrivalByPassingTheEndOfTheLastLeg) {
  Waypoint w[2] = {{0, 0}, {0, S(50)}};
  Guidance g;
  ASSERT_EQ(g.set_params({S(2.0), S(1.0)}), GuidanceStatus::kOk);
  ASSERT_EQ(g.set_route(w, 2), RouteStatus::kOk);
  GuidanceState s;
  ASSERT_EQ(g.update(S(3), S(49.9), rad(0), s), GuidanceStatus::kOk);
  EXPECT_FALSE(s.arrived);
  ASSERT_EQ(g.update(S(3), S(50.1), rad(0), s), GuidanceStatus::kOk);
  EXPECT_TRUE(s.arrived);
}

TEST(Guidance, HeadingHoldLineNeverSwitchesNorArrives) {
  Guidance g;
  ASSERT_EQ(g.set_line(S(100), S(-50), rad(225)), RouteStatus::kOk);
  GuidanceState s;
  // 10 km down the line and 2 m to its north-west (starboard of a south-west course is
  // north-west): e = +2.
  const double d = 10000, ux = -std::sqrt(0.5), uy = -std::sqrt(0.5);
  ASSERT_EQ(g.update(S(100 + d * ux - 2 * std::sqrt(0.5)), S(-50 + d * uy + 2 * std::sqrt(0.5)),
                     rad(225), s),
            GuidanceStatus::kOk);
  EXPECT_EQ(s.leg_index, 0);
  EXPECT_FALSE(s.arrived);
  EXPECT_TRUE(s.leg.endless);
  EXPECT_NEAR(D(s.frame.along_m), d, kScalarIsFloat ? 2e-2 : 1e-9);
  EXPECT_NEAR(D(s.frame.xte_m), 2.0, kScalarIsFloat ? 2e-2 : 1e-9);
  EXPECT_NEAR(D(s.frame.psi_sf_rad), 225 * kPiD / 180, 1e2 * kTol);
  EXPECT_NEAR(D(s.frame.heading_error_rad), 0.0, 1e2 * kTol);
}

TEST(Guidance, RouteErrorsAreValuesAndKeepThePreviousRoute) {
  Guidance g;
  GuidanceState s;
  EXPECT_EQ(g.update(0, 0, 0, s), GuidanceStatus::kNoRoute);
  Waypoint good[3] = {{0, 0}, {S(10), 0}, {S(10), S(10)}};
  ASSERT_EQ(g.set_route(good, 3), RouteStatus::kOk);
  EXPECT_EQ(g.set_route(good, 0), RouteStatus::kTooFewWaypoints);
  EXPECT_EQ(g.set_route(good, 1), RouteStatus::kTooFewWaypoints);
  EXPECT_EQ(g.set_route(nullptr, 3), RouteStatus::kTooFewWaypoints);
  Waypoint many[kMaxWaypoints + 1];
  for (int i = 0; i <= kMaxWaypoints; ++i) many[i] = {S(i), 0};
  EXPECT_EQ(g.set_route(many, kMaxWaypoints + 1), RouteStatus::kTooManyWaypoints);
  EXPECT_EQ(g.set_route(many, kMaxWaypoints), RouteStatus::kOk);
  ASSERT_EQ(g.set_route(good, 3), RouteStatus::kOk);
  Waypoint dup[3] = {{0, 0}, {S(10), 0}, {S(10.001), 0}};
  EXPECT_EQ(g.set_route(dup, 3), RouteStatus::kDuplicateWaypoint);
  Waypoint nan[2] = {{0, 0}, {S(NAN), 0}};
  EXPECT_EQ(g.set_route(nan, 2), RouteStatus::kNonFinite);
  EXPECT_EQ(g.set_line(0, 0, S(INFINITY)), RouteStatus::kNonFinite);
  EXPECT_EQ(g.route().waypoint_count(), 3);  // the good route survived
  EXPECT_EQ(g.update(S(NAN), 0, 0, s), GuidanceStatus::kNonFinite);
  EXPECT_EQ(g.set_params({S(-1), S(1)}), GuidanceStatus::kBadParams);
  EXPECT_EQ(g.set_params({S(1), S(0)}), GuidanceStatus::kBadParams);
  EXPECT_STRNE(to_string(RouteStatus::kDuplicateWaypoint), "unknown");
}

}  // namespace
