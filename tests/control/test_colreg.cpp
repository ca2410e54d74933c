// The COLREG unit: each encounter type from its geometry, the sector limits, the held
// decision (no flip-flop on noisy geometry), the release once past and clear, the stand-on
// action threshold, rule 8's minimum alteration, the rule 17(c) invariant over random
// geometries, parameter validation, and closed-loop kinematic runs of each encounter at
// 1, 2 and 4 m/s judged by the distance kept and the side passed.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <type_traits>

#include "usv/control/colreg.hpp"
#include "usv/control/scalar.hpp"

namespace usv::control {
namespace {

constexpr double kDeg = kPi / 180.0;

Scalar S(double v) { return static_cast<Scalar>(v); }

OwnVessel own_at(double x, double y, double course_deg, double speed) {
  OwnVessel o;
  o.motion = MovingPoint{S(x), S(y), S(speed * std::sin(course_deg * kDeg)),
                         S(speed * std::cos(course_deg * kDeg))};
  o.heading_rad = S(course_deg * kDeg);
  return o;
}

TrafficTarget target_at(std::uint32_t id, double x, double y, double course_deg, double speed,
                        double clearance = 20) {
  TrafficTarget t;
  t.id = id;
  t.motion = MovingPoint{S(x), S(y), S(speed * std::sin(course_deg * kDeg)),
                         S(speed * std::cos(course_deg * kDeg))};
  t.heading_rad = S(std::fmod(course_deg + 360.0, 360.0) * kDeg);
  t.clearance_m = S(clearance);
  return t;
}

// A target on a collision course with us (at the origin, heading north at own_speed): the
// two meet at (0, own_speed * t_meet) after t_meet seconds.
TrafficTarget collision(std::uint32_t id, double own_speed, double course_deg, double speed,
                        double t_meet = 100) {
  const double mx = 0, my = own_speed * t_meet;
  return target_at(id, mx - speed * std::sin(course_deg * kDeg) * t_meet,
                   my - speed * std::cos(course_deg * kDeg) * t_meet, course_deg, speed);
}

ColregDecision decide_once(const OwnVessel& own, const TrafficTarget& t,
                           const ColregParams& p = ColregParams{}) {
  ColregTracker<> tr(p);
  ColregDecision d;
  tr.step(0, own, &t, 1, &d);
  return d;
}

TEST(Colreg, DefaultsAreValidAndEachBadParameterIsNamed) {
  EXPECT_EQ(validate(ColregParams{}), ColregParamStatus::kOk);
  const auto bad = [](auto edit) {
    ColregParams p;
    edit(p);
    return validate(p);
  };
  EXPECT_EQ(bad([](ColregParams& p) { p.min_cpa_m = 0; }), ColregParamStatus::kMinCpaNotPositive);
  EXPECT_EQ(bad([](ColregParams& p) { p.min_cpa_m = std::numeric_limits<Scalar>::quiet_NaN(); }),
            ColregParamStatus::kNonFinite);
  EXPECT_EQ(bad([](ColregParams& p) { p.engage_cpa_factor = S(0.9); }),
            ColregParamStatus::kEngageInvalid);
  EXPECT_EQ(bad([](ColregParams& p) { p.engage_tcpa_s = 0; }), ColregParamStatus::kEngageInvalid);
  EXPECT_EQ(bad([](ColregParams& p) { p.head_on_sector_rad = 0; }),
            ColregParamStatus::kSectorsInvalid);
  EXPECT_EQ(bad([](ColregParams& p) { p.overtaking_sector_rad = S(80 * kDeg); }),
            ColregParamStatus::kSectorsInvalid);
  EXPECT_EQ(bad([](ColregParams& p) { p.min_alteration_rad = S(100 * kDeg); }),
            ColregParamStatus::kAlterationInvalid);
  EXPECT_EQ(bad([](ColregParams& p) { p.alteration_step_rad = 0; }),
            ColregParamStatus::kAlterationInvalid);
  EXPECT_EQ(bad([](ColregParams& p) { p.stand_on_act_tcpa_s = -1; }),
            ColregParamStatus::kStandOnInvalid);
  EXPECT_EQ(bad([](ColregParams& p) { p.clear_range_factor = S(0.5); }),
            ColregParamStatus::kClearInvalid);
  EXPECT_EQ(bad([](ColregParams& p) { p.side_deadband_rad = S(-0.1); }),
            ColregParamStatus::kDeadbandInvalid);
  EXPECT_EQ(bad([](ColregParams& p) { p.stationary_speed_mps = -1; }),
            ColregParamStatus::kStationaryInvalid);
}

TEST(Colreg, HeadOnAltersToStarboardAtLeastTheApparentMinimum) {
  const OwnVessel own = own_at(0, 0, 0, 2);
  const ColregDecision d = decide_once(own, target_at(1, 5, 600, 180, 3));
  EXPECT_EQ(d.encounter, Encounter::kHeadOn);
  EXPECT_EQ(d.role, ColregRole::kGiveWay);
  EXPECT_EQ(d.side, +1);
  EXPECT_GE(double(d.alteration_rad), 30 * kDeg - 1e-6);
  EXPECT_TRUE(d.alteration_sufficient);
  EXPECT_NEAR(double(d.course_rad), double(d.alteration_rad), 1e-5);
}

TEST(Colreg, HeadOnSectorLimit) {
  const OwnVessel own = own_at(0, 0, 0, 2);
  const ColregParams p;
  // Target 1000 m away heading straight at us (aspect 0), at relative bearings 9 and 11 deg:
  // just inside and outside the 10 deg half width.
  const auto at_bearing = [&](double b) {
    return target_at(1, 1000 * std::sin(b * kDeg), 1000 * std::cos(b * kDeg), b + 180, 3);
  };
  EXPECT_EQ(classify_encounter(own, at_bearing(9), p), Encounter::kHeadOn);
  EXPECT_EQ(classify_encounter(own, at_bearing(11), p), Encounter::kCrossingGiveWay);
  EXPECT_EQ(classify_encounter(own, at_bearing(-9), p), Encounter::kHeadOn);
  EXPECT_EQ(classify_encounter(own, at_bearing(-11), p), Encounter::kCrossingStandOn);
  // Dead ahead but its heading 12 deg off reciprocal: its aspect is out of the sector.
  EXPECT_EQ(classify_encounter(own, target_at(1, 0, 1000, 192, 3), p), Encounter::kCrossingStandOn);
}

TEST(Colreg, CrossingFromStarboardGivesWayAndPassesAstern) {
  const OwnVessel own = own_at(0, 0, 0, 2);
  // Target 45 deg on our starboard bow, heading west, on a collision course.
  const TrafficTarget t = collision(7, 2, 270, 2);
  const ColregDecision d = decide_once(own, t);
  EXPECT_EQ(d.encounter, Encounter::kCrossingGiveWay);
  EXPECT_EQ(d.role, ColregRole::kGiveWay);
  EXPECT_EQ(d.side, +1);
  EXPECT_TRUE(d.alteration_sufficient);
  // On the chosen course, at the closest approach we are behind the target.
  MovingPoint m = own.motion;
  m.vx_mps = S(2) * std::sin(d.course_rad);
  m.vy_mps = S(2) * std::cos(d.course_rad);
  const Cpa c = compute_cpa(m, t.motion);
  EXPECT_GE(double(c.dcpa_m), 20.0 - 1e-3);
  const double rx =
      double(m.x_m + m.vx_mps * c.tcpa_s) - double(t.motion.x_m + t.motion.vx_mps * c.tcpa_s);
  EXPECT_GT(rx, 0.0);  // the target heads west: astern of it is to its east
}

TEST(Colreg, CrossingFromPortStandsOnThenActsToStarboardOnlyAtTheThreshold) {
  ColregParams p;
  ColregTracker<> tr(p);
  // Target 45 deg on our port bow heading east, collision course, 2 m/s each.
  OwnVessel own = own_at(0, 0, 0, 2);
  TrafficTarget t = collision(9, 2, 90, 2);
  ColregDecision d;
  tr.step(0, own, &t, 1, &d);
  EXPECT_EQ(d.encounter, Encounter::kCrossingStandOn);
  EXPECT_EQ(d.role, ColregRole::kStandOn);
  EXPECT_EQ(d.side, 0);
  EXPECT_EQ(double(d.alteration_rad), 0.0);
  EXPECT_NEAR(double(d.course_rad), 0.0, 1e-6);
  // The give-way vessel does nothing: step both along their courses. The stand-on vessel
  // holds until TCPA drops below 30 s, then acts to starboard.
  double acted_at_tcpa = -1;
  for (int k = 1; k <= 150; ++k) {
    const Scalar dt = 1;
    own.motion.x_m += own.motion.vx_mps * dt;
    own.motion.y_m += own.motion.vy_mps * dt;
    t.motion.x_m += t.motion.vx_mps * dt;
    t.motion.y_m += t.motion.vy_mps * dt;
    tr.step(S(k), own, &t, 1, &d);
    if (d.role == ColregRole::kStandOnActing) {
      acted_at_tcpa = double(d.cpa.tcpa_s);
      break;
    }
    EXPECT_EQ(d.role, ColregRole::kStandOn) << k;
  }
  ASSERT_GT(acted_at_tcpa, 0.0);
  EXPECT_LT(acted_at_tcpa, 30.0);
  EXPECT_GT(acted_at_tcpa, 28.0);
  EXPECT_EQ(d.side, +1);
  EXPECT_GE(double(d.alteration_rad), 30 * kDeg - 1e-6);
  EXPECT_EQ(tr.diagnostics().stand_on_actions, 1u);
}

TEST(Colreg, OvertakingKeepsClearOnTheSideAwayFromTheTarget) {
  const OwnVessel own = own_at(0, 0, 0, 3);
  // Target 300 m ahead, slower, on the same course.
  ColregDecision d = decide_once(own, target_at(2, 3, 200, 0, 1));
  EXPECT_EQ(d.encounter, Encounter::kOvertaking);
  EXPECT_EQ(d.role, ColregRole::kGiveWay);
  EXPECT_EQ(d.side, +1);  // within the dead band about dead ahead: starboard
  // Target ahead but 8 deg to starboard: pass it leaving it to starboard (alter to port).
  d = decide_once(own, target_at(2, 28, 200, 0, 1));
  EXPECT_EQ(d.encounter, Encounter::kOvertaking);
  EXPECT_EQ(d.side, -1);
  d = decide_once(own, target_at(2, -28, 200, 0, 1));
  EXPECT_EQ(d.side, +1);
}

TEST(Colreg, OvertakingSectorLimitIs22Point5AbaftTheBeam) {
  const OwnVessel own = own_at(0, 0, 0, 4);
  // Target dead ahead heading h: we are at 180 - h on its bow. Overtaking needs us more
  // than 112.5 deg from its bow, i.e. h within 67.5 deg of our course.
  const ColregParams p;
  EXPECT_EQ(classify_encounter(own, target_at(3, 0, 300, 66, 1.5), p), Encounter::kOvertaking);
  EXPECT_EQ(classify_encounter(own, target_at(3, 0, 300, -66, 1.5), p), Encounter::kOvertaking);
  EXPECT_NE(classify_encounter(own, target_at(3, 0, 300, 69, 1.5), p), Encounter::kOvertaking);
  // Being overtaken: the target in our stern sector (|beta| > 112.5 deg).
  const auto behind = [](double b) {
    return target_at(4, 300 * std::sin(b * kDeg), 300 * std::cos(b * kDeg), 0, 6);
  };
  EXPECT_EQ(classify_encounter(own, behind(114), p), Encounter::kBeingOvertaken);
  EXPECT_NE(classify_encounter(own, behind(111), p), Encounter::kBeingOvertaken);
}

TEST(Colreg, BeingOvertakenStandsOn) {
  const OwnVessel own = own_at(0, 0, 0, 1);
  const ColregDecision d = decide_once(own, target_at(4, 2, -250, 0, 4));
  EXPECT_EQ(d.encounter, Encounter::kBeingOvertaken);
  EXPECT_EQ(d.role, ColregRole::kStandOn);
  EXPECT_EQ(d.side, 0);
}

// The stand-on action against an overtaker does not take its side from the bearing: a
// vessel overtaking 8 m to starboard of our track, close astern, with our heading 35 deg to
// port of the course we had (the MPC's avoidance of its domain turns us so), so that it now
// bears on our port quarter. Judged by its bearing the action went to starboard, across its
// bow; the port alterations pass it (overtaker_action_side).
TEST(Colreg, StandOnActionAgainstAnOvertakerIsNotSidedByItsBearing) {
  for (const double heading_deg : {-35.0, 0.0, 20.0}) {
    ColregTracker<> tr;
    // Engaged far astern on our course north at 1 m/s; it comes up at 1.8 m/s.
    TrafficTarget t = target_at(9, 8, -47, 0, 1.8, 30);
    ColregDecision d;
    tr.step(0, own_at(0, 0, 0, 1), &t, 1, &d);
    ASSERT_EQ(d.encounter, Encounter::kBeingOvertaken);
    ASSERT_EQ(d.role, ColregRole::kStandOn);
    // 30 s on: 23 m astern, 10 m to starboard of us; TCPA under 30 s.
    t.motion.y_m = S(-47 + 1.8 * 30);
    const OwnVessel own = own_at(-2, 30, heading_deg, 1);
    const double beta = std::atan2(10.0, -23.0) / kDeg - heading_deg;
    tr.step(30, own, &t, 1, &d);
    ASSERT_EQ(d.role, ColregRole::kStandOnActing) << heading_deg;
    EXPECT_EQ(d.side, -1) << "heading " << heading_deg << " deg, target bearing " << beta
                          << " deg: a vessel passing to starboard is passed by turning to port";
    EXPECT_LT(double(wrap_pi(d.course_rad - own.heading_rad)), 0.0) << heading_deg;
  }
  // Passing to port of our track, our heading 20 deg to starboard: to starboard.
  ColregTracker<> tr;
  TrafficTarget t = target_at(10, -8, -47, 0, 1.8, 30);
  ColregDecision d;
  tr.step(0, own_at(0, 0, 0, 1), &t, 1, &d);
  t.motion.y_m = S(-47 + 1.8 * 30);
  tr.step(30, own_at(2, 30, 20, 1), &t, 1, &d);
  ASSERT_EQ(d.role, ColregRole::kStandOnActing);
  EXPECT_EQ(d.side, +1);
}

TEST(Colreg, PrivilegedVesselOnOurPortSideIsGivenWayToStarboard) {
  const OwnVessel own = own_at(0, 0, 0, 2);
  TrafficTarget t = collision(9, 2, 90, 2);
  t.privileged = true;  // e.g. a sailing vessel (rule 18)
  const ColregDecision d = decide_once(own, t);
  EXPECT_EQ(d.encounter, Encounter::kCrossingStandOn);
  EXPECT_EQ(d.role, ColregRole::kGiveWay);
  EXPECT_EQ(d.side, +1);
  // An overtaking vessel keeps clear whatever it is: we still stand on.
  TrafficTarget o = target_at(4, 2, -250, 0, 4);
  o.privileged = true;
  EXPECT_EQ(decide_once(own_at(0, 0, 0, 1), o).role, ColregRole::kStandOn);
}

TEST(Colreg, NoRiskNoEncounter) {
  const OwnVessel own = own_at(0, 0, 0, 2);
  // Passing 300 m off, and an opening target.
  EXPECT_EQ(decide_once(own, target_at(5, 300, 600, 180, 3)).encounter, Encounter::kNone);
  EXPECT_EQ(decide_once(own, target_at(5, 0, -100, 180, 3)).encounter, Encounter::kNone);
}

// A target whose reported position and course jitter across the head-on / crossing
// boundary (relative bearing 8..12 deg): the first decision is held throughout.
TEST(Colreg, DecisionIsHeldOnNoisyGeometryUntilPastAndClear) {
  ColregTracker<> tr;
  std::uint64_t s = 12345;
  const auto noise = [&s]() {
    s = s * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<double>(s >> 11) / static_cast<double>(1ull << 53) - 0.5;
  };
  OwnVessel own = own_at(0, 0, 0, 2);
  // Relative bearing 10.8 deg, aspect -7.2 deg: on the head-on sector's edge.
  TrafficTarget truth = collision(11, 2, 198, 3);
  ColregDecision d;
  tr.step(0, own, &truth, 1, &d);
  const Encounter first = d.encounter;
  const int first_side = d.side;
  ASSERT_NE(first, Encounter::kNone);
  bool released = false;
  double last_alteration = 0;
  for (int k = 1; k < 600; ++k) {
    const Scalar dt = 1;
    // We steer the decided course (instantly) and the target holds its course.
    const Scalar course = d.role == ColregRole::kGiveWay ? d.course_rad : Scalar(0);
    own.motion.vx_mps = S(2) * std::sin(course);
    own.motion.vy_mps = S(2) * std::cos(course);
    own.heading_rad = course;
    own.motion.x_m += own.motion.vx_mps * dt;
    own.motion.y_m += own.motion.vy_mps * dt;
    truth.motion.x_m += truth.motion.vx_mps * dt;
    truth.motion.y_m += truth.motion.vy_mps * dt;
    TrafficTarget seen = truth;
    seen.motion.x_m += S(15 * noise());
    seen.motion.y_m += S(15 * noise());
    seen.heading_rad = truth.heading_rad + S(6 * kDeg * noise());
    tr.step(S(k), own, &seen, 1, &d);
    if (d.encounter == Encounter::kNone) {
      released = true;
      break;
    }
    EXPECT_EQ(d.encounter, first) << k;
    EXPECT_EQ(d.side, first_side) << k;
    EXPECT_GE(double(d.alteration_rad), last_alteration - 1e-9) << k;
    last_alteration = double(d.alteration_rad);
  }
  EXPECT_TRUE(released);
  EXPECT_EQ(tr.diagnostics().engagements, 1u);
  EXPECT_EQ(tr.diagnostics().releases, 1u);
}

TEST(Colreg, ReleaseWaitsForTheClearHoldTime) {
  ColregParams p;
  p.clear_hold_s = 5;
  ColregTracker<> tr(p);
  OwnVessel own = own_at(0, 0, 0, 2);
  TrafficTarget t = target_at(12, 5, 600, 180, 3);
  ColregDecision d;
  tr.step(0, own, &t, 1, &d);
  ASSERT_EQ(d.encounter, Encounter::kHeadOn);
  // Jump to the target well past and opening: still held for 5 s, then released.
  t = target_at(12, 60, -200, 180, 3);
  tr.step(10, own, &t, 1, &d);
  EXPECT_EQ(d.encounter, Encounter::kHeadOn);
  tr.step(14, own, &t, 1, &d);
  EXPECT_EQ(d.encounter, Encounter::kHeadOn);
  tr.step(15, own, &t, 1, &d);
  EXPECT_EQ(d.encounter, Encounter::kNone);
  EXPECT_EQ(d.role, ColregRole::kNone);
}

// A target that settles on our avoidance course at our speed, 36 m off (outside its
// 31.5 m domain, inside the 47 m release range), keeps the range where it is: the range
// never opens. With no risk on our course nor on the course we had, the encounter must
// still end (the review's usv-sim run held the avoidance course for ever and missed its
// goal).
TEST(Colreg, ATargetSteadyOnOurAvoidanceCourseIsReleased) {
  const double clearance = 31.5;
  ColregTracker<> tr;
  OwnVessel own = own_at(0, 0, 0, 1);
  TrafficTarget t = target_at(10, 0, 200, 180, 1, clearance);
  ColregDecision d;
  tr.step(0, own, &t, 1, &d);
  ASSERT_EQ(d.encounter, Encounter::kHeadOn);
  const double a = double(d.course_rad);  // the avoidance course, to starboard
  ASSERT_GT(a, 0.0);
  ASSERT_LT(a, kPi);
  // On the avoidance course, the target 36 m to starboard abeam, on the same course and
  // speed. Resuming north from here moves away from it.
  own = own_at(0, 100, a / kDeg, 1);
  const double bx = std::sin(a + kPi / 2), by = std::cos(a + kPi / 2);
  t = target_at(10, 36 * bx, 100 + 36 * by, a / kDeg, 1, clearance);
  bool released = false;
  for (int k = 1; k <= 40 && !released; ++k) {
    const double dt = 0.5;
    own.motion.x_m += own.motion.vx_mps * S(dt);
    own.motion.y_m += own.motion.vy_mps * S(dt);
    t.motion.x_m += t.motion.vx_mps * S(dt);
    t.motion.y_m += t.motion.vy_mps * S(dt);
    tr.step(S(k * dt), own, &t, 1, &d);
    released = d.encounter == Encounter::kNone;
  }
  EXPECT_TRUE(released) << "held for ever on a steady range of 36 m";
  EXPECT_EQ(tr.diagnostics().releases, 1u);
}

// A steady range inside the clearance is not clear: the same target 25 m off.
TEST(Colreg, ATargetSteadyInsideTheClearanceIsNotReleased) {
  const double clearance = 31.5;
  ColregTracker<> tr;
  OwnVessel own = own_at(0, 0, 0, 1);
  TrafficTarget t = target_at(10, 0, 200, 180, 1, clearance);
  ColregDecision d;
  tr.step(0, own, &t, 1, &d);
  const double a = double(d.course_rad);
  own = own_at(0, 100, a / kDeg, 1);
  t = target_at(10, 25 * std::sin(a + kPi / 2), 100 + 25 * std::cos(a + kPi / 2), a / kDeg, 1,
                clearance);
  for (int k = 1; k <= 40; ++k) tr.step(S(k), own, &t, 1, &d);
  EXPECT_NE(d.encounter, Encounter::kNone);
}

TEST(Colreg, OvertakingIsReleasedOnlyOnceTheTargetIsInTheSternSectorOfTheOldCourse) {
  ColregTracker<> tr;
  ColregDecision d;
  // A slow vessel 40 m ahead on our course: overtaking, engaged with the course north.
  const TrafficTarget ahead = target_at(5, 0, 40, 0, 0.8);
  tr.step(0, own_at(0, 0, 0, 2), &ahead, 1, &d);
  ASSERT_EQ(d.encounter, Encounter::kOvertaking);
  // On the avoidance leg, abeam of it 43 m off and opening (beyond 1.5 x 20 m): the range
  // opens, but it is not past; held however long that lasts.
  const TrafficTarget abeam = target_at(5, 0, 76, 0, 0.8);
  for (int i = 1; i <= 20; ++i) tr.step(S(i), own_at(43, 75, 30, 2), &abeam, 1, &d);
  EXPECT_EQ(d.encounter, Encounter::kOvertaking);
  EXPECT_EQ(tr.diagnostics().releases, 0u);
  // Well ahead of it (the target 120 deg from the old course, beyond the 112.5 deg sector):
  // released after the hold.
  const TrafficTarget astern = target_at(5, 0, 75, 0, 0.8);
  for (int i = 21; i <= 30; ++i) tr.step(S(i), own_at(43, 100, 30, 2), &astern, 1, &d);
  EXPECT_EQ(d.encounter, Encounter::kNone);
  EXPECT_EQ(tr.diagnostics().releases, 1u);
}

// An overtaken vessel that speeds up beyond our speed is never brought into the stern
// sector of our old course: the overtaking encounter must end once the range opens past
// the release range and there is nothing left to overtake (before: held for ever).
TEST(Colreg, AnOvertakenVesselThatOutrunsUsIsReleased) {
  ColregTracker<> tr;
  OwnVessel own = own_at(0, 0, 0, 2);
  TrafficTarget t = target_at(11, 2, 100, 0, 0.5);
  ColregDecision d;
  tr.step(0, own, &t, 1, &d);
  ASSERT_EQ(d.encounter, Encounter::kOvertaking);
  // It now makes 3 m/s on the same course, 60 m ahead and 10 m to starboard of us.
  own = own_at(0, 40, 0, 2);
  t = target_at(11, 10, 100, 0, 3);
  bool released = false;
  for (int k = 1; k <= 40 && !released; ++k) {
    own.motion.y_m += own.motion.vy_mps * S(0.5);
    t.motion.y_m += t.motion.vy_mps * S(0.5);
    tr.step(S(k * 0.5), own, &t, 1, &d);
    released = d.encounter == Encounter::kNone;
  }
  EXPECT_TRUE(released);
}

TEST(Colreg, ATargetLeavingTheListIsForgotten) {
  ColregTracker<> tr;
  const OwnVessel own = own_at(0, 0, 0, 2);
  const TrafficTarget t = target_at(13, 5, 600, 180, 3);
  ColregDecision d;
  tr.step(0, own, &t, 1, &d);
  tr.step(1, own, &t, 0, &d);
  EXPECT_EQ(tr.diagnostics().releases, 1u);
}

TEST(Colreg, NonFiniteTargetIsDecidedNoneAndCounted) {
  ColregTracker<> tr;
  TrafficTarget t = target_at(14, 5, 600, 180, 3);
  t.motion.vx_mps = std::numeric_limits<Scalar>::quiet_NaN();
  ColregDecision d;
  tr.step(0, own_at(0, 0, 0, 2), &t, 1, &d);
  EXPECT_EQ(d.encounter, Encounter::kNone);
  EXPECT_EQ(tr.diagnostics().invalid_targets, 1u);
}

TEST(Colreg, MoreTargetsThanSlotsAreStillDecided) {
  ColregTracker<2> tr;
  const OwnVessel own = own_at(0, 0, 0, 2);
  const TrafficTarget ts[3] = {collision(1, 2, 180, 3), collision(2, 2, 270, 2),
                               collision(3, 2, 90, 2)};
  ColregDecision d[3];
  tr.step(0, own, ts, 3, d);
  EXPECT_EQ(d[2].encounter, Encounter::kCrossingStandOn);
  EXPECT_EQ(tr.diagnostics().table_full, 1u);
}

// Rule 17(c) as an invariant: over random encounters, no decision turns to port for a
// target on our port side.
TEST(Colreg, NeverAPortTurnForAVesselOnOurPortSide) {
  std::uint64_t s = 99;
  const auto u = [&s](double lo, double hi) {
    s = s * 6364136223846793005ull + 1442695040888963407ull;
    return lo + (hi - lo) * static_cast<double>(s >> 11) / static_cast<double>(1ull << 53);
  };
  int decided = 0;
  for (int k = 0; k < 5000; ++k) {
    // A target on (or near) a collision course: it reaches a point near our track after
    // t_meet seconds.
    const double c = u(0, 360), v = u(0.5, 5), t_meet = u(20, 110);
    const OwnVessel own = own_at(0, 0, c, v);
    const double mx = v * t_meet * std::sin(c * kDeg) + u(-25, 25);
    const double my = v * t_meet * std::cos(c * kDeg) + u(-25, 25);
    const double tc = u(0, 360), tv = u(0, 8);
    const TrafficTarget t = target_at(1, mx - tv * t_meet * std::sin(tc * kDeg),
                                      my - tv * t_meet * std::cos(tc * kDeg), tc, tv);
    TrafficTarget arr[1] = {t};
    ColregTracker<> tr;
    ColregDecision d;
    tr.step(0, own, arr, 1, &d);
    // Also after the stand-on vessel's action point: move both to 20 s before the CPA.
    if (d.role == ColregRole::kStandOn && d.cpa.tcpa_s > 20) {
      const Scalar dt = d.cpa.tcpa_s - 20;
      OwnVessel o2 = own;
      o2.motion.x_m += own.motion.vx_mps * dt;
      o2.motion.y_m += own.motion.vy_mps * dt;
      arr[0].motion.x_m += t.motion.vx_mps * dt;
      arr[0].motion.y_m += t.motion.vy_mps * dt;
      tr.step(dt, o2, arr, 1, &d);
    }
    if (d.side != 0) ++decided;
    // Rule 17(c) is about crossing vessels: the action against an overtaker may go to
    // either side (overtaker_action_side).
    if (d.side < 0 && d.encounter != Encounter::kBeingOvertaken) {
      EXPECT_GT(double(d.geometry.relative_bearing_rad), 0.0) << "case " << k;
    }
  }
  EXPECT_GT(decided, 2000);
}

// The stand-on vessel's last resort against a faster vessel fine on the port bow: we head
// north at 1 m/s, an 8 x 3 m vessel at 4.05 m/s on 165 deg (15 deg off reciprocal), from
// (-62.5, 299.2), domain 20 + hypot(8, 3) + 3 x 4.05 = 40.7 m. When we act (TCPA < 30 s) no
// alteration up to 90 deg clears it. The course that puts it right astern (168.5 deg)
// lies near its track just ahead of it: it closes at 3 m/s to a DCPA of 12 m, where 90 deg
// passes it at 27 m. The course decided must pass it at least as far as the best of the
// 30-90 deg candidates, each judged independently by its own CPA (within the 0.5 m the
// choice counts as a tie).
TEST(Colreg, LastResortPassesAFasterVesselAtLeastAsFarAsTheBestSearchedAlteration) {
  const double clearance = 20 + std::hypot(8.0, 3.0) + 3 * 4.05;
  ColregTracker<> tr;
  OwnVessel own = own_at(0, 0, 0, 1);
  TrafficTarget t = target_at(6, -62.48, 299.17, 165, 4.05, clearance);
  ColregDecision d;
  tr.step(0, own, &t, 1, &d);
  ASSERT_EQ(d.role, ColregRole::kStandOn);
  // 32 s later, both on their courses: TCPA about 29 s.
  own.motion.y_m += 32;
  t.motion.x_m += t.motion.vx_mps * 32;
  t.motion.y_m += t.motion.vy_mps * 32;
  tr.step(32, own, &t, 1, &d);
  ASSERT_EQ(d.role, ColregRole::kStandOnActing);
  EXPECT_EQ(d.side, +1);
  const auto dcpa_on = [&](double course_rad) {
    MovingPoint m = own.motion;
    m.vx_mps = S(std::sin(course_rad));
    m.vy_mps = S(std::cos(course_rad));
    return double(compute_cpa(m, t.motion).dcpa_m);
  };
  double best = 0;
  for (int a = 30; a <= 90; a += 2) best = std::max(best, dcpa_on(a * kDeg));
  EXPECT_GT(best, 25.0);                   // the independent reference: 90 deg, 27 m
  EXPECT_LT(dcpa_on(168.5 * kDeg), 15.0);  // right astern of it: near its track
  EXPECT_GE(dcpa_on(double(d.course_rad)), best - double(kLastResortCpaTie_m) - 0.01)
      << "course " << double(d.course_rad) / kDeg << " deg";
  EXPECT_GE(double(d.alteration_rad), 30 * kDeg - 1e-4);
  EXPECT_LE(double(d.alteration_rad), 170 * kDeg + 1e-4);
  EXPECT_FALSE(d.alteration_sufficient);  // nothing reaches the 40.7 m domain
}

// However large max_alteration_rad is set (validate accepts up to 180 deg), no alteration
// steered exceeds 170 deg: for a course 180 deg away the sign of the heading error, and so
// the turn's direction, is left to rounding. A vessel 25 m dead ahead coming at us at
// 2 m/s, its domain 40 m: nothing clears it, the search returns its largest.
// The last resort evaluates each candidate once and keeps kLastResortKept of them for its
// choice; the choice must be the one of evaluating every candidate afresh for both passes
// (the reference below, from last_resort_candidate alone), bit for bit, also with a step
// fine enough that candidates beyond those kept are evaluated again.
Scalar last_resort_reference(const OwnVessel& own, const TrafficTarget& t, Scalar ref, Scalar from,
                             Scalar clearance, const ColregParams& p) {
  const Scalar end = kMaxAlterationRad + S(1e-6);
  Scalar most = -1;
  for (Scalar d = from; d <= end; d += p.alteration_step_rad) {
    const Scalar c = last_resort_candidate(own, t, ref + d, clearance, p).dcpa_m;
    if (c > most) most = c;
  }
  Scalar best = from, best_open = std::numeric_limits<Scalar>::infinity();
  bool found = false;
  for (Scalar d = from; d <= end; d += p.alteration_step_rad) {
    const LastResortCandidate c = last_resort_candidate(own, t, ref + d, clearance, p);
    if (c.dcpa_m < 0 || c.dcpa_m < most - kLastResortCpaTie_m) continue;
    if (!found || c.open_s < best_open) {
      best = d;
      best_open = c.open_s;
      found = true;
    }
  }
  return best;
}

TEST(Colreg, LastResortChoosesAsIfEveryCandidateWereEvaluatedTwice) {
  std::uint64_t state = 0x9E3779B97F4A7C15ull;
  const auto u = [&state]() {  // uniform in [-1, 1), a fixed sequence
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<double>(state >> 11) / static_cast<double>(1ull << 52) - 1.0;
  };
  int differing = 0, beyond_kept = 0;
  for (int k = 0; k < 4000; ++k) {
    ColregParams p;
    if (k % 4 == 0) p.alteration_step_rad = S(0.5 * kDeg);  // 281 candidates from 30 deg
    const OwnVessel own = own_at(100 * u(), 100 * u(), 180 * u(), 0.5 + 2 * std::fabs(u()));
    TrafficTarget t = target_at(1, 100 * u(), 100 * u(), 180 * u(), 4 * std::fabs(u()), 20);
    if (k % 9 == 0) t.motion.vx_mps = own.motion.vx_mps, t.motion.vy_mps = own.motion.vy_mps;
    const Scalar ref = S(3 * u()), from = S((30 + 60 * std::fabs(u())) * kDeg);
    const Scalar clearance = S(20 + 20 * std::fabs(u()));
    const Scalar got = last_resort_alteration(own, t, ref, from, clearance, p);
    const Scalar want = last_resort_reference(own, t, ref, from, clearance, p);
    if (!(got == want)) ++differing;
    if ((kMaxAlterationRad - from) / p.alteration_step_rad > S(kLastResortKept)) ++beyond_kept;
  }
  EXPECT_EQ(differing, 0);
  EXPECT_GT(beyond_kept, 100);  // the recomputed candidates are exercised
}

TEST(Colreg, NoAlterationBeyond170DegreesWhateverTheMaximum) {
  ColregParams p;
  p.max_alteration_rad = S(kPi);
  ASSERT_EQ(validate(p), ColregParamStatus::kOk);
  const ColregDecision d = decide_once(own_at(0, 0, 0, 1), target_at(7, 0, 25, 180, 2, 40), p);
  ASSERT_EQ(d.role, ColregRole::kGiveWay);
  EXPECT_FALSE(d.alteration_sufficient);
  EXPECT_LE(double(d.alteration_rad), 170 * kDeg + 1e-4);
  EXPECT_GE(double(d.alteration_rad), 160 * kDeg);
}

// alteration_sufficient says whether the course steered clears the target. A head-on
// encounter is decided with an alteration above the minimum; the target then manoeuvres
// onto a collision course with our altered course, where a smaller alteration (the
// minimum) would clear it. The held alteration stays (rule 8: it only grows), so the
// course steered does not clear: the decision must say so, and the diagnostics count it,
// once per encounter and as a level for the latest step.
TEST(Colreg, AlterationSufficientJudgesTheCourseSteered) {
  const ColregParams p;
  ColregTracker<> tr(p);
  const OwnVessel own = own_at(0, 0, 0, 2);
  TrafficTarget t = target_at(8, 0, 120, 180, 3, 40);
  ColregDecision d;
  tr.step(0, own, &t, 1, &d);
  ASSERT_EQ(d.role, ColregRole::kGiveWay);
  ASSERT_TRUE(d.alteration_sufficient);
  const double held = double(d.alteration_rad);
  ASSERT_GT(held, double(p.min_alteration_rad) + 3 * kDeg);
  EXPECT_EQ(tr.diagnostics().insufficient_now, 0u);
  // The target, now 200 m away on the bearing of our altered course, heads straight for
  // us at 0.5 m/s.
  const double b = held;  // compass bearing of the altered course (reference course north)
  t = target_at(8, 200 * std::sin(b), 200 * std::cos(b), b / kDeg + 180, 0.5, 40);
  // The independent reference: the held course does not clear it, the minimum does.
  ASSERT_FALSE(alteration_clears(own, t, S(held), S(40), false, p));
  ASSERT_TRUE(alteration_clears(own, t, p.min_alteration_rad, S(40), false, p));
  tr.step(1, own, &t, 1, &d);
  EXPECT_GE(double(d.alteration_rad), held - 1e-6);  // the alteration never shrinks
  EXPECT_EQ(bool(d.alteration_sufficient), alteration_clears(own, t, d.course_rad, S(40), false, p))
      << "course " << double(d.course_rad) / kDeg << " deg";
  EXPECT_EQ(tr.diagnostics().insufficient_now, d.alteration_sufficient ? 0u : 1u);
}

// A decision that does not clear is counted: as a level for the latest step (for an
// alarm), once per encounter, and per decision. A vessel 25 m dead ahead coming at us at
// 2 m/s, its domain 40 m: nothing clears it.
TEST(Colreg, AnInsufficientDecisionIsCounted) {
  ColregTracker<> tr;
  const OwnVessel own = own_at(0, 0, 0, 1);
  TrafficTarget t[2] = {target_at(7, 0, 25, 180, 2, 40), target_at(9, 500, 0, 0, 1)};
  ColregDecision d[2];
  tr.step(0, own, t, 2, d);
  ASSERT_FALSE(d[0].alteration_sufficient);
  EXPECT_EQ(d[1].encounter, Encounter::kNone);
  EXPECT_EQ(tr.diagnostics().insufficient_now, 1u);
  EXPECT_EQ(tr.diagnostics().insufficient_encounters, 1u);
  tr.step(1, own, t, 2, d);
  EXPECT_EQ(tr.diagnostics().insufficient_now, 1u);
  EXPECT_EQ(tr.diagnostics().insufficient_encounters, 1u);  // the same encounter
  EXPECT_EQ(tr.diagnostics().insufficient, 2u);
  tr.step(2, own, &t[1], 1, d);  // the close vessel gone
  EXPECT_EQ(tr.diagnostics().insufficient_now, 0u);
}

// Closed loop on constant-velocity kinematics: we turn towards the decided course at
// 10 deg/s and steer back to our route course (north) once released; the target holds
// its course. Each encounter type at 1, 2 and 4 m/s keeps the clearance (within the
// turn's lag) and passes on the side the rule asks.
struct PassResult {
  double min_range = 1e9;
  bool passed_astern = false;  // for a crossing target: we crossed its track behind it
  bool port_to_port = false;   // for a head-on target: it passed on our port side
  Encounter encounter = Encounter::kNone;
  int first_side = 0;       // the first side decided
  int side_changes = 0;     // a decided side replaced by another while the encounter lasts
  double acted_range = -1;  // the range when we first altered
};

PassResult simulate(double own_speed, TrafficTarget t) {
  ColregTracker<> tr;
  OwnVessel own = own_at(0, 0, 0, own_speed);
  Scalar course = 0;
  PassResult r;
  int last_side = 0;
  const Scalar dt = S(0.5);
  for (int k = 0; k < 1200; ++k) {
    ColregDecision d;
    tr.step(S(k) * dt, own, &t, 1, &d);
    if (r.encounter == Encounter::kNone) r.encounter = d.encounter;
    if (d.side != 0) {
      if (r.first_side == 0) r.first_side = d.side;
      if (last_side != 0 && d.side != last_side) ++r.side_changes;
    }
    last_side = d.encounter == Encounter::kNone ? 0 : (d.side != 0 ? d.side : last_side);
    const bool altering = d.role == ColregRole::kGiveWay || d.role == ColregRole::kStandOnActing;
    if (altering && r.acted_range < 0) r.acted_range = double(d.cpa.range_m);
    const Scalar want = altering ? d.course_rad : Scalar(0);
    const Scalar err = wrap_pi(want - course);
    const Scalar step = S(10 * kDeg) * dt;
    course += err > step ? step : (err < -step ? -step : err);
    own.heading_rad = wrap_two_pi(course);
    own.motion.vx_mps = S(own_speed) * std::sin(course);
    own.motion.vy_mps = S(own_speed) * std::cos(course);
    own.motion.x_m += own.motion.vx_mps * dt;
    own.motion.y_m += own.motion.vy_mps * dt;
    t.motion.x_m += t.motion.vx_mps * dt;
    t.motion.y_m += t.motion.vy_mps * dt;
    const double rx = double(own.motion.x_m - t.motion.x_m),
                 ry = double(own.motion.y_m - t.motion.y_m);
    r.min_range = std::min(r.min_range, std::hypot(rx, ry));
    // Crossing the target's track line: which side of the target are we on along its way?
    const double tvx = double(t.motion.vx_mps), tvy = double(t.motion.vy_mps);
    if (std::fabs(rx * tvy - ry * tvx) < std::hypot(tvx, tvy) * 2 && rx * tvx + ry * tvy < 0)
      r.passed_astern = true;
    // Port to port: when abeam of each other, the target is on our port side.
    const double fwdx = std::sin(double(course)), fwdy = std::cos(double(course));
    const double along = -rx * fwdx - ry * fwdy;    // target ahead of us > 0
    const double lateral = -rx * fwdy + ry * fwdx;  // target to starboard > 0
    if (std::fabs(along) < 5 && std::hypot(rx, ry) < 1000) r.port_to_port = lateral < 0;
  }
  return r;
}

// The stand-on vessel's action at close quarters, in the geometry of the simulator's
// colreg-crossing-port-stand-on-1mps: we head north at 1 m/s from the origin, an 8 x 3 m
// vessel heads east at 1 m/s from 100 m west and 100 m north (a collision at (0, 100) after
// 100 s), its safety domain 20 + hypot(8, 3) + 1 x 3 = 31.5 m. When TCPA falls below 30 s
// the range is 42 m, and of the alterations to starboard up to 90 deg only 90 deg itself,
// the target's own course and speed, keeps the domain: on it the relative motion stops, so
// the range stays 42 m, never opens and the encounter never ends. The action must instead
// open the range, be released once resuming north is no risk, and not act again for the
// same vessel on the way back (no turn after turn).
TEST(ColregClosedLoop, StandOnActionAtEqualSpeedsOpensTheRangeAndEnds) {
  const double clearance = 20 + std::hypot(8.0, 3.0) + 1.0 * 3.0;
  ColregTracker<> tr;
  OwnVessel own = own_at(0, 0, 0, 1);
  TrafficTarget t = target_at(4, -100, 100, 90, 1, clearance);
  Scalar course = 0;
  const Scalar dt = S(0.5);
  double min_range = 1e9, acted_range = -1, max_stbd_deg = 0, max_port_deg = 0;
  double released_at = -1;
  bool altered_after_release = false;
  for (int k = 0; k < 1200; ++k) {
    ColregDecision d;
    tr.step(S(k) * dt, own, &t, 1, &d);
    const bool acting = d.role == ColregRole::kStandOnActing;
    if (acting && acted_range < 0) {
      acted_range = double(d.cpa.range_m);
      // The course decided: the range must open on it (independently: relative velocity
      // against the line of sight), not stay where it is.
      const double cvx = std::sin(double(d.course_rad)), cvy = std::cos(double(d.course_rad));
      const double rvx = double(t.motion.vx_mps) - cvx, rvy = double(t.motion.vy_mps) - cvy;
      const double px = double(t.motion.x_m - own.motion.x_m),
                   py = double(t.motion.y_m - own.motion.y_m);
      EXPECT_GT((px * rvx + py * rvy) / std::hypot(px, py), 0.2)
          << "the stand-on action's course does not open the range (course "
          << double(d.course_rad) / kDeg << " deg)";
    }
    if (released_at < 0 && acted_range > 0 && d.encounter == Encounter::kNone)
      released_at = double(S(k) * dt);
    const bool altering = d.role == ColregRole::kGiveWay || acting;
    if (altering && released_at >= 0) altered_after_release = true;
    const Scalar want = altering ? d.course_rad : Scalar(0);
    const Scalar err = wrap_pi(want - course);
    const Scalar step = S(10 * kDeg) * dt;
    course += err > step ? step : (err < -step ? -step : err);
    if (released_at < 0) {
      const double a = double(wrap_pi(course)) / kDeg;
      max_stbd_deg = std::max(max_stbd_deg, a);
      max_port_deg = std::max(max_port_deg, -a);
    }
    own.heading_rad = wrap_two_pi(course);
    own.motion.vx_mps = std::sin(course);
    own.motion.vy_mps = std::cos(course);
    own.motion.x_m += own.motion.vx_mps * dt;
    own.motion.y_m += own.motion.vy_mps * dt;
    t.motion.x_m += t.motion.vx_mps * dt;
    t.motion.y_m += t.motion.vy_mps * dt;
    min_range =
        std::min(min_range,
                 double(std::hypot(own.motion.x_m - t.motion.x_m, own.motion.y_m - t.motion.y_m)));
  }
  ASSERT_GT(acted_range, 0.0) << "never acted";
  EXPECT_NEAR(acted_range, 42.4, 1.5);  // TCPA 30 s at a closing speed of 1.41 m/s
  EXPECT_GT(released_at, 0.0) << "the encounter never ended";
  EXPECT_FALSE(altered_after_release) << "acted again for the same vessel after the release";
  EXPECT_EQ(tr.diagnostics().stand_on_actions, 1u);
  EXPECT_GE(min_range, 31.0);
  EXPECT_EQ(max_port_deg, 0.0) << "turned to port for a vessel on our port side";
  EXPECT_GT(max_stbd_deg, 90.0);  // beyond the target's own course: the range opens
  // Back on the route's course at the end.
  EXPECT_NEAR(double(wrap_pi(course)), 0.0, 1e-3);
}

// A vessel overtaking us close on our starboard quarter: we head north at 2 m/s, it heads
// north at 2.6 m/s from 15 m to starboard and 100 m astern, passing at 15 m, inside its
// 8 x 3 m vessel's domain (20 + hypot(8, 3) + 3 x 2.6 = 36.3 m). The stand-on action
// (at 23 m, TCPA 30 s) turns away from it, to port; half way through that turn the target
// passes dead astern and is then on our port side. The side must stay the one chosen:
// re-judged then, it reverses the turn into a starboard turn across its bow (the range
// fell from 23 to 17.6 m here, 0.6 m hull to hull in usv-sim). Held, the range only opens
// from the moment we act.
// The way back after an alteration is not the course we had: the caller rejoins its route
// on a leg aimed kRejoinAhead x the cross-track distance ahead (the firmware's Steering),
// which after a starboard alteration points back towards the vessel passed. A kinematic
// run of the usv-sim reproduction (us 0.75 m/s north on the route x = 0, a vessel from port
// at 0.35 m/s on 60 deg): the decided course is steered while altering, the rejoin leg
// otherwise, and the rejoin's course is passed as the resume course. Every release of an
// encounter we altered for must leave that course free of a risk of collision; judged on the
// course we had instead (no resume course), a release comes while the rejoin leg is one.
struct RejoinRun {
  int altering_releases = 0;
  int released_into_risk = 0;  // releases with the rejoin course a risk of collision
  int engagements = 0;
  bool rejoined = false;   // back on the route and at its end
  double min_range = 1e9;  // centre to centre, metres
  double max_off_m = 0;    // the farthest from the route
};
RejoinRun run_with_rejoin(bool pass_resume_course) {
  constexpr double kRejoinAhead = 2.0, kSpeed = 0.75, kDt = 0.5;
  const ColregParams p;
  ColregTracker<> tr(p);
  double x = 0, y = 0;
  TrafficTarget t = target_at(7, -8.14, 61.3, 60, 0.35, 25);  // a 25 m domain: it acts
  const auto rejoin_course = [&](double px, double py) {
    if (std::fabs(px) <= 1.0) return 0.0;  // on the route: its course
    return std::atan2(-px, std::fmin(198.0, py + kRejoinAhead * std::fabs(px)) - py);
  };
  RejoinRun r;
  bool altering = false;
  double course = 0;
  for (int k = 0; k < 2000 && y < 198; ++k) {
    const double now = k * kDt;
    const double back = rejoin_course(x, y);
    OwnVessel own = own_at(x, y, course / kDeg, kSpeed);
    ColregDecision d;
    tr.step(S(now), own, &t, 1, &d,
            pass_resume_course ? S(wrap_two_pi(back)) : std::numeric_limits<Scalar>::quiet_NaN());
    const bool alter_now = d.role == ColregRole::kGiveWay || d.role == ColregRole::kStandOnActing;
    if (altering && d.encounter == Encounter::kNone) {
      ++r.altering_releases;
      const OwnVessel b = own_at(x, y, back / kDeg, kSpeed);
      if (collision_risk(compute_cpa(b.motion, t.motion), S(25), p)) ++r.released_into_risk;
    }
    altering = alter_now;
    course = alter_now ? static_cast<double>(d.course_rad) : back;
    x += kSpeed * std::sin(course) * kDt;
    y += kSpeed * std::cos(course) * kDt;
    t.motion.x_m += t.motion.vx_mps * S(kDt);
    t.motion.y_m += t.motion.vy_mps * S(kDt);
    r.min_range = std::fmin(r.min_range, std::hypot(static_cast<double>(t.motion.x_m) - x,
                                                    static_cast<double>(t.motion.y_m) - y));
    r.max_off_m = std::fmax(r.max_off_m, std::fabs(x));
  }
  r.rejoined = y >= 198 && std::fabs(x) < 5;
  r.engagements = static_cast<int>(tr.diagnostics().engagements);
  return r;
}

TEST(Colreg, ReleaseIsRefusedWhileTheRejoinCourseIsARisk) {
  const RejoinRun judged_on_rejoin = run_with_rejoin(true);
  EXPECT_GE(judged_on_rejoin.altering_releases, 1);
  EXPECT_EQ(judged_on_rejoin.released_into_risk, 0);
  // The geometry does exercise it: judged on the course we had, the stand-on vessel's
  // alteration is released while the rejoin leg closes on the vessel passed.
  const RejoinRun judged_on_course_had = run_with_rejoin(false);
  EXPECT_GE(judged_on_course_had.released_into_risk, 1);
}

// Once past, the way back (the rejoin leg) crosses the slow vessel's track close ahead of
// it: holding the alteration until that stops being a risk within the engagement horizon
// took the boat 210 m off its route and then engaged the vessel again. The return steers
// the course nearest the way back that passes the vessel, from as soon as it is past.
TEST(Colreg, TheReturnPassesTheVesselPassedAndRejoinsWithoutEngagingItAgain) {
  const RejoinRun r = run_with_rejoin(true);
  EXPECT_EQ(r.engagements, 1) << "the vessel passed was engaged again";
  EXPECT_TRUE(r.rejoined) << "not back on the route by its end";
  EXPECT_GE(r.min_range, 25.0) << "inside the vessel's domain";
  EXPECT_LT(r.max_off_m, 100.0) << "the return took the boat far from its route";
}

TEST(ColregClosedLoop, TheSideChosenIsHeldWhenTheTargetPassesAstern) {
  const PassResult r =
      simulate(2.0, target_at(5, 15, -100, 0, 2.6, 20 + std::hypot(8.0, 3.0) + 3 * 2.6));
  EXPECT_EQ(r.encounter, Encounter::kBeingOvertaken);
  EXPECT_EQ(r.first_side, -1);  // away from a vessel on our starboard side
  EXPECT_EQ(r.side_changes, 0) << "the turn side flipped mid-action";
  ASSERT_GT(r.acted_range, 0.0) << "never acted";
  EXPECT_GE(r.min_range, r.acted_range - 0.5) << "the action closed the range";
}

// A faster vessel overtaking from the port quarter that crosses our bow (usv-sim: we at
// 4 m/s north, a 6.7 m vessel at 4.94 m/s on 15 deg from 75 m west, 50 m south). Turning
// away from the side it passes on (starboard) took us to port across its track: hulls
// 0.1 m apart. The action must keep it outside the minimum clearance, and act at all.
TEST(ColregClosedLoop, StandOnActionAgainstAnOvertakerCrossingOurBowKeepsClear) {
  const double clearance = 20 + std::hypot(6.7, 2.2) + 3 * 4.94;
  const PassResult r = simulate(4.0, target_at(12, -75, -50, 15, 4.94, clearance));
  EXPECT_EQ(r.encounter, Encounter::kBeingOvertaken);
  ASSERT_GT(r.acted_range, 0.0) << "never acted";
  EXPECT_GE(r.min_range, 20.0);
  EXPECT_EQ(r.side_changes, 0);
}

// Two vessels (usv-sim, a generated case): we at 2 m/s north overtake a slow vessel 56 m
// ahead (0.77 m/s on 353 deg, 11.9 m) while a head-on vessel comes down our track from
// 225 m (1.53 m/s, 17.8 m). Overtaking asks for a turn to port (the slow vessel is on our
// starboard bow), head-on for one to starboard. In usv-sim, steering the higher-ranked
// decision's course alone ran into the head-on vessel (hulls 2.9 m into each other); here,
// kinematic (the course turned at 10 deg/s), the head-on course clears both, and once the
// head-on vessel is past, the overtaking decision's course, grown to 90 deg to port while
// we steered the other, crosses the slow vessel's bow (4 m). With joint_avoidance_course
// (the course steered kept while it clears both) both stay clear. The decisions' own
// courses alone are run too, so the test shows what it guards against.
struct TwoVesselRun {
  double min_range[2] = {1e9, 1e9};
  int joint_ticks = 0;
};
TwoVesselRun run_two_vessels(bool joint) {
  const ColregParams p;
  ColregTracker<> tr(p);
  OwnVessel own = own_at(0, 0, 0, 2);
  // The head-on vessel ranked first, as the firmware ranked it.
  TrafficTarget t[2] = {target_at(22, -1, 225, 180, 1.53, 20 + std::hypot(17.8, 5.9) + 3 * 1.53),
                        target_at(21, 5, 56, 353, 0.77, 20 + std::hypot(11.9, 4.0) + 3 * 0.77)};
  ColregDecision d[2];
  Scalar course = 0, held = std::numeric_limits<Scalar>::quiet_NaN();
  TwoVesselRun r;
  const Scalar dt = S(0.5);
  for (int k = 0; k < 400; ++k) {
    tr.step(S(k) * dt, own, t, 2, d);
    int first = -1;
    for (int i = 0; i < 2 && first < 0; ++i)
      if (d[i].role == ColregRole::kGiveWay || d[i].role == ColregRole::kStandOnActing) first = i;
    Scalar want = 0;
    if (first >= 0) {
      bool all_clear = true;
      want = joint ? joint_avoidance_course(own, t, d, 2, first, held, true, true, p, all_clear)
                   : d[first].course_rad;
      if (!same_bits(want, d[first].course_rad)) ++r.joint_ticks;
    }
    held = first >= 0 ? want : std::numeric_limits<Scalar>::quiet_NaN();
    const Scalar err = wrap_pi(want - course);
    const Scalar step = S(10 * kDeg) * dt;
    course += err > step ? step : (err < -step ? -step : err);
    own.heading_rad = wrap_two_pi(course);
    own.motion.vx_mps = S(2) * std::sin(course);
    own.motion.vy_mps = S(2) * std::cos(course);
    own.motion.x_m += own.motion.vx_mps * dt;
    own.motion.y_m += own.motion.vy_mps * dt;
    for (int i = 0; i < 2; ++i) {
      t[i].motion.x_m += t[i].motion.vx_mps * dt;
      t[i].motion.y_m += t[i].motion.vy_mps * dt;
      r.min_range[i] = std::min(
          r.min_range[i],
          double(std::hypot(own.motion.x_m - t[i].motion.x_m, own.motion.y_m - t[i].motion.y_m)));
    }
  }
  return r;
}

TEST(ColregClosedLoop, TwoEncountersAskingOppositeTurnsAreBothCleared) {
  const TwoVesselRun alone = run_two_vessels(false);
  const TwoVesselRun joint = run_two_vessels(true);
  EXPECT_LT(std::min(alone.min_range[0], alone.min_range[1]), 20.0)
      << "the geometry no longer needs the joint course";
  EXPECT_GT(joint.joint_ticks, 0);
  EXPECT_GE(joint.min_range[0], 20.0) << "the head-on vessel";
  EXPECT_GE(joint.min_range[1], 20.0) << "the vessel overtaken";
}

// The joint course: the first decision's own where it clears every engaged target (and
// with one engaged, always); never to port of a head-on or crossing decision's reference;
// a held course kept while it clears.
TEST(Colreg, JointCourseIsTheFirstDecisionsWhereThatClearsAll) {
  const ColregParams p;
  ColregTracker<> tr(p);
  const OwnVessel own = own_at(0, 0, 0, 2);
  TrafficTarget t[2] = {target_at(31, 0, 200, 180, 2), target_at(32, 600, 600, 270, 1)};
  ColregDecision d[2];
  tr.step(0, own, t, 2, d);
  ASSERT_EQ(d[0].encounter, Encounter::kHeadOn);
  ASSERT_EQ(d[1].encounter, Encounter::kNone);
  bool all_clear = false;
  const Scalar nan = std::numeric_limits<Scalar>::quiet_NaN();
  EXPECT_TRUE(same_bits(joint_avoidance_course(own, t, d, 2, 0, nan, true, true, p, all_clear),
                        d[0].course_rad));
  EXPECT_TRUE(all_clear);
  // A second vessel that the head-on course (30 deg to starboard) runs into: from 45 deg
  // on our starboard bow, crossing to port, so that a turn to starboard meets it.
  TrafficTarget u[2] = {target_at(31, 0, 200, 180, 2), target_at(33, 60, 104, 300, 1)};
  ColregTracker<> tr2(p);
  tr2.step(0, own, u, 2, d);
  ASSERT_NE(d[1].encounter, Encounter::kNone);
  const Scalar c = joint_avoidance_course(own, u, d, 2, 0, nan, true, true, p, all_clear);
  // Not to port of the head-on decision's reference (north).
  EXPECT_GE(double(wrap_pi(c)), 0.0);
  if (all_clear) {
    for (const TrafficTarget& x : u) {
      OwnVessel o = own;
      o.motion.vx_mps = S(2) * std::sin(c);
      o.motion.vy_mps = S(2) * std::cos(c);
      EXPECT_GE(double(compute_cpa(o.motion, x.motion, S(1e9)).dcpa_m), 20.0 - 1e-6) << x.id;
    }
    // Held: kept while it clears.
    EXPECT_TRUE(same_bits(joint_avoidance_course(own, u, d, 2, 0, c, true, true, p, all_clear), c));
  }
}

TEST(ColregClosedLoop, EachEncounterAtOneTwoAndFourMetresPerSecond) {
  for (const double v : {1.0, 2.0, 4.0}) {
    // Head-on, slightly to starboard (the awkward case: a starboard turn must still clear).
    const double tgt_v = 3;
    const double t_meet = 150;
    PassResult r = simulate(v, target_at(1, 5, (v + tgt_v) * t_meet, 180, tgt_v));
    EXPECT_EQ(r.encounter, Encounter::kHeadOn) << v;
    EXPECT_GE(r.min_range, 18.0) << "head-on at " << v;
    EXPECT_TRUE(r.port_to_port) << "head-on at " << v;
    // Crossing from starboard on a collision course: meet at (0, v * t_meet).
    r = simulate(v, target_at(2, tgt_v * t_meet, v * t_meet, 270, tgt_v));
    EXPECT_EQ(r.encounter, Encounter::kCrossingGiveWay) << v;
    EXPECT_GE(r.min_range, 18.0) << "crossing at " << v;
    EXPECT_TRUE(r.passed_astern) << "crossing at " << v;
    // Overtaking a target at a quarter of our speed, 100 m ahead.
    r = simulate(v, target_at(3, 2, 100 + 0.0, 0, v / 4));
    EXPECT_EQ(r.encounter, Encounter::kOvertaking) << v;
    EXPECT_GE(r.min_range, 18.0) << "overtaking at " << v;
    EXPECT_EQ(r.side_changes, 0) << "overtaking at " << v;
  }
}

// The tracker finds a target's held state first in the slot the same rank had at the last
// step (checked against the id), and takes the caller's CPAs when given them. Neither may
// change a decision: twelve vessels about us for 300 steps, engaging, altering, returning
// and released, our course that of the first alteration decided; one tracker is given
// them in a fixed order and computes the CPAs, the other in an order shuffled every step,
// with two of them dropped for a while and back, and the CPAs given. Every decision, by
// id, and the diagnostics are the same bits. A slot taken from the last step's rank
// without the id check (or a free slot's hint followed) gives another target's state.
using usv::control::same_bits;

bool same_decision(const ColregDecision& a, const ColregDecision& b) {
  return a.id == b.id && a.encounter == b.encounter && a.role == b.role && a.side == b.side &&
         same_bits(a.alteration_rad, b.alteration_rad) && same_bits(a.course_rad, b.course_rad) &&
         a.alteration_sufficient == b.alteration_sufficient && a.returning == b.returning &&
         a.cpa.status == b.cpa.status && same_bits(a.cpa.range_m, b.cpa.range_m) &&
         same_bits(a.cpa.range_rate_mps, b.cpa.range_rate_mps) &&
         same_bits(a.cpa.tcpa_s, b.cpa.tcpa_s) && same_bits(a.cpa.dcpa_m, b.cpa.dcpa_m) &&
         same_bits(a.geometry.relative_bearing_rad, b.geometry.relative_bearing_rad) &&
         same_bits(a.geometry.aspect_rad, b.geometry.aspect_rad);
}

// Twelve vessels for the tracker's bit-for-bit tests: two in three on a collision course
// from all round the compass, the rest passing clear.
constexpr int kFleetSize = 12;
std::array<TrafficTarget, kFleetSize> twelve_vessels(double own_v) {
  std::array<TrafficTarget, kFleetSize> fleet{};
  for (int k = 0; k < kFleetSize; ++k) {
    const double course = 30.0 * k + 7;
    fleet[static_cast<std::size_t>(k)] =
        k % 3 == 2 ? target_at(static_cast<std::uint32_t>(100 + k), 40.0 * k - 200, 300 - 25.0 * k,
                               course, 1.5)
                   : collision(static_cast<std::uint32_t>(100 + k), own_v, course, 1 + 0.2 * k,
                               60 + 8 * k);
  }
  return fleet;
}

// Moves our vessel on by dt and turns it to the first alteration decided (kinematic: the
// velocity turns at once), counting the steps that altered.
void steer_first_alteration(OwnVessel& own, double own_v, double dt, const ColregDecision* out,
                            int n, int& altering_steps) {
  double course = 0;
  for (int i = 0; i < n; ++i) {
    if (out[i].role == ColregRole::kGiveWay || out[i].role == ColregRole::kStandOnActing) {
      course = static_cast<double>(out[i].course_rad) / kDeg;
      ++altering_steps;
      break;
    }
  }
  own.motion.x_m += S(own.motion.vx_mps * dt);
  own.motion.y_m += S(own.motion.vy_mps * dt);
  own = own_at(static_cast<double>(own.motion.x_m), static_cast<double>(own.motion.y_m), course,
               own_v);
}

TEST(ColregTracker, SlotHintsAndGivenCpasLeaveEveryDecisionAsItWas) {
  constexpr int kN = kFleetSize;
  const double own_v = 2;
  const std::array<TrafficTarget, kN> fleet = twelve_vessels(own_v);
  OwnVessel own = own_at(0, 0, 0, own_v);
  ColregTracker<> plain, hinted;
  std::mt19937 rng(11);
  std::array<TrafficTarget, kN> in_a{}, in_b{};
  std::array<Cpa, kN> cpas{};
  std::array<ColregDecision, kN> out_a{}, out_b{};
  const double dt = 0.5;
  int altering_steps = 0;
  for (int step = 0; step < 300; ++step) {
    const double now = step * dt;
    int n = 0;
    for (int k = 0; k < kN; ++k) {
      const bool away =
          (k == 1 && step >= 40 && step < 90) || (k == 4 && step >= 150 && step < 160);
      if (away) continue;
      TrafficTarget t = fleet[static_cast<std::size_t>(k)];
      t.motion.x_m += S(t.motion.vx_mps * now);
      t.motion.y_m += S(t.motion.vy_mps * now);
      in_a[static_cast<std::size_t>(n++)] = t;
    }
    in_b = in_a;
    std::shuffle(in_b.begin(), in_b.begin() + n, rng);
    for (int i = 0; i < n; ++i) {
      cpas[static_cast<std::size_t>(i)] =
          compute_cpa(own.motion, in_b[static_cast<std::size_t>(i)].motion);
    }
    plain.step(S(now), own, in_a.data(), n, out_a.data());
    hinted.step(S(now), own, in_b.data(), cpas.data(), n, out_b.data());
    for (int i = 0; i < n; ++i) {
      const ColregDecision& a = out_a[static_cast<std::size_t>(i)];
      int j = 0;
      while (j < n && out_b[static_cast<std::size_t>(j)].id != a.id) ++j;
      ASSERT_LT(j, n);
      ASSERT_TRUE(same_decision(a, out_b[static_cast<std::size_t>(j)]))
          << "step " << step << " id " << a.id;
    }
    steer_first_alteration(own, own_v, dt, out_a.data(), n, altering_steps);
  }
  const ColregDiagnostics &da = plain.diagnostics(), &db = hinted.diagnostics();
  EXPECT_EQ(da.engagements, db.engagements);
  EXPECT_EQ(da.releases, db.releases);
  EXPECT_EQ(da.stand_on_actions, db.stand_on_actions);
  EXPECT_EQ(da.insufficient, db.insufficient);
  // The run does exercise the tracker: encounters begun, altered for, and ended.
  EXPECT_GE(da.engagements, 6u);
  EXPECT_GE(da.releases, 3u);
  EXPECT_GT(altering_steps, 30);
}

// The kept sine and cosine are those of the course asked for, whatever was asked before:
// the same course again, another, back to the first, -0 after +0, NaN, against std::sin
// and std::cos bit for bit. Values kept for another course fail it.
TEST(ColregSearch, CourseTrigIsTheSineAndCosineOfTheCourseAskedFor) {
  detail::CourseTrig trig;
  std::mt19937 rng(3);
  const auto check = [&trig](Scalar c) {
    trig.at(c);
    EXPECT_TRUE(same_bits(trig.sin(), std::sin(c)) || (std::isnan(c) && std::isnan(trig.sin())))
        << static_cast<double>(c);
    EXPECT_TRUE(same_bits(trig.cos(), std::cos(c)) || (std::isnan(c) && std::isnan(trig.cos())))
        << static_cast<double>(c);
  };
  for (const double c : {0.5, 0.5, 1.25, 0.5, 0.0, -0.0, 0.0, 3.0, 3.0, 1e-9}) check(S(c));
  check(std::numeric_limits<Scalar>::quiet_NaN());
  check(S(0.5));
  for (int i = 0; i < 500; ++i) {
    const Scalar c = S(std::uniform_real_distribution<double>(-7, 7)(rng));
    check(c);
    if (rng() % 2 == 0) check(c);
  }
}

// The sine and cosine of each held alteration course kept from step to step
// (KeepHeldTrig) change no decision: the same twelve vessels, our course that of the
// first alteration decided (so held courses are judged again step after step, and a new
// alteration or a new encounter gives a slot another held course); the tracker computing
// them afresh every time is the reference. Every decision and the diagnostics are the
// same bits (the kept values themselves: CourseTrigIsTheSineAndCosineOfTheCourseAskedFor;
// a wrong one here would mostly be hidden by the search that follows a held course judged
// not to clear).
TEST(ColregTracker, HeldCourseTrigKeptLeavesEveryDecisionAsItWas) {
  constexpr int kN = kFleetSize;
  const double own_v = 2;
  const std::array<TrafficTarget, kN> fleet = twelve_vessels(own_v);
  OwnVessel own = own_at(0, 0, 0, own_v);
  ColregTracker<32, false> fresh;
  ColregTracker<32, true> kept;
  std::array<TrafficTarget, kN> in{};
  std::array<ColregDecision, kN> out_a{}, out_b{};
  const double dt = 0.5;
  int altering_steps = 0;
  for (int step = 0; step < 300; ++step) {
    const double now = step * dt;
    int n = 0;
    for (int k = 0; k < kN; ++k) {
      if (k == 4 && step >= 150 && step < 160) continue;  // gone a while: its slot freed
      TrafficTarget t = fleet[static_cast<std::size_t>(k)];
      t.motion.x_m += S(t.motion.vx_mps * now);
      t.motion.y_m += S(t.motion.vy_mps * now);
      in[static_cast<std::size_t>(n++)] = t;
    }
    fresh.step(S(now), own, in.data(), n, out_a.data());
    kept.step(S(now), own, in.data(), n, out_b.data());
    for (int i = 0; i < n; ++i) {
      ASSERT_TRUE(
          same_decision(out_a[static_cast<std::size_t>(i)], out_b[static_cast<std::size_t>(i)]))
          << "step " << step << " id " << out_a[static_cast<std::size_t>(i)].id;
    }
    steer_first_alteration(own, own_v, dt, out_a.data(), n, altering_steps);
  }
  const ColregDiagnostics &da = fresh.diagnostics(), &db = kept.diagnostics();
  EXPECT_EQ(da.engagements, db.engagements);
  EXPECT_EQ(da.releases, db.releases);
  EXPECT_EQ(da.stand_on_actions, db.stand_on_actions);
  EXPECT_EQ(da.insufficient, db.insufficient);
  EXPECT_GE(da.engagements, 6u);
  EXPECT_GT(altering_steps, 30);
}

// The alteration search's CPA without the range now: status, TCPA and DCPA are
// compute_cpa's bits, over random geometries, equal velocities and non-finite input.
// Bit for bit where the build rounds every operation as written (USV_ROUNDS_AS_WRITTEN:
// x86-64 without FMA, the board's build with -ffp-contract=off); where the compiler may fuse
// a*b+c into one multiply-add the two forms may fuse differently, and must agree to rounding
// of the inputs' magnitude (TCPA's error grows as the relative speed falls: range over
// speed, up to about 1e6 s here).
constexpr bool kRoundsAsWritten = USV_ROUNDS_AS_WRITTEN != 0;
bool same_to_rounding(Scalar a, Scalar b, Scalar scale) {
  if (kRoundsAsWritten || !std::isfinite(a) || !std::isfinite(b)) return same_bits(a, b);
  scale = std::max({scale, std::abs(a), std::abs(b)});
  return std::abs(a - b) <= Scalar(4096) * std::numeric_limits<Scalar>::epsilon() * scale;
}

TEST(ColregSearch, ClosestApproachIsComputeCpasTcpaAndDcpa) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> pos(-800, 800), vel(-6, 6);
  int checked = 0;
  for (int k = 0; k < 20000; ++k) {
    MovingPoint a{S(pos(rng)), S(pos(rng)), S(vel(rng)), S(vel(rng))};
    MovingPoint b{S(pos(rng)), S(pos(rng)), S(vel(rng)), S(vel(rng))};
    if (k % 10 == 1) b.vx_mps = a.vx_mps, b.vy_mps = a.vy_mps;  // the relative motion stopped
    if (k % 10 == 2) b.vx_mps = a.vx_mps + S(5e-5);             // below the minimum speed
    if (k % 97 == 3) b.x_m = std::numeric_limits<Scalar>::quiet_NaN();
    if (k % 89 == 4) a.vy_mps = std::numeric_limits<Scalar>::infinity();
    const Cpa want = compute_cpa(a, b), got = detail::closest_approach(a, b);
    ASSERT_EQ(got.status, want.status) << k;
    if (want.status != CpaStatus::kOk) continue;
    ASSERT_TRUE(same_to_rounding(got.tcpa_s, want.tcpa_s, S(1e6))) << k;
    ASSERT_TRUE(same_to_rounding(got.dcpa_m, want.dcpa_m, S(1e4))) << k;
    ++checked;
  }
  EXPECT_GT(checked, 19000);
}

// The geometry a decision gives is the one its side was chosen with (when the encounter
// began), held with the side; zero for a target with no encounter.
TEST(ColregTracker, GeometryIsTheOneTheSideWasChosenWith) {
  OwnVessel own = own_at(0, 0, 0, 2);
  ColregTracker<> tr;
  TrafficTarget t[2] = {target_at(1, 300, 300, 0, 2), collision(2, 2, 270, 2)};
  ColregDecision d[2];
  tr.step(0, own, t, 2, d);
  EXPECT_EQ(d[0].encounter, Encounter::kNone);
  EXPECT_EQ(double(d[0].geometry.relative_bearing_rad), 0.0);
  EXPECT_EQ(double(d[0].geometry.aspect_rad), 0.0);
  ASSERT_EQ(d[1].encounter, Encounter::kCrossingGiveWay);
  const EncounterGeometry g = encounter_geometry(own, t[1]);
  EXPECT_TRUE(same_bits(d[1].geometry.relative_bearing_rad, g.relative_bearing_rad));
  EXPECT_TRUE(same_bits(d[1].geometry.aspect_rad, g.aspect_rad));
  // 10 s on, both vessels moved: the encounter and its side held, and the geometry with it.
  for (TrafficTarget& x : t) {
    x.motion.x_m += 10 * x.motion.vx_mps;
    x.motion.y_m += 10 * x.motion.vy_mps;
  }
  own.motion.y_m += 20;
  own.motion.x_m += 15;  // off the collision course, on which the bearing would not change
  tr.step(10, own, t, 2, d);
  ASSERT_EQ(d[1].encounter, Encounter::kCrossingGiveWay);
  EXPECT_NE(double(encounter_geometry(own, t[1]).relative_bearing_rad),
            double(g.relative_bearing_rad));
  EXPECT_TRUE(same_bits(d[1].geometry.relative_bearing_rad, g.relative_bearing_rad));
  EXPECT_TRUE(same_bits(d[1].geometry.aspect_rad, g.aspect_rad));
}

}  // namespace
}  // namespace usv::control
