#pragma once
// The COLREG alteration search, pure functions of one moment: whether a candidate course
// clears a target (rule 8: it passes at the clearance and the range then opens), the
// smallest alteration on a side that does, and the stand-on vessel's last resort (17(b))
// when none does. The tracker (colreg.hpp) decides when they run. No I/O, no heap, no
// state.
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>

#include "usv/control/angles.hpp"
#include "usv/control/colreg_encounter.hpp"
#include "usv/control/cpa.hpp"
#include "usv/control/scalar.hpp"

namespace usv::control {

namespace detail {
// compute_cpa(own, target) without the range now and its rate (left 0): the same status,
// tcpa_s and dcpa_m, bit for bit (the same operations), with one hypot instead of two. For
// the candidates below, which judge only the closest approach.
[[nodiscard]] inline Cpa closest_approach(const MovingPoint& own,
                                          const MovingPoint& target) noexcept {
  Cpa c;
  const Scalar px = target.x_m - own.x_m, py = target.y_m - own.y_m;
  const Scalar vx = target.vx_mps - own.vx_mps, vy = target.vy_mps - own.vy_mps;
  if (!std::isfinite(px) || !std::isfinite(py) || !std::isfinite(vx) || !std::isfinite(vy)) {
    c.status = CpaStatus::kNonFinite;
    return c;
  }
  const Scalar pv = px * vx + py * vy;
  const Scalar vv = vx * vx + vy * vy;
  Scalar t = 0;
  if (vv > kCpaMinRelativeSpeed_mps * kCpaMinRelativeSpeed_mps) t = -pv / vv;
  if (t < Scalar(0)) t = 0;
  c.tcpa_s = t;
  c.dcpa_m = std::hypot(px + vx * t, py + vy * t);
  return c;
}

// alteration_clears at our speed `speed_mps` (the hypot of our velocity, computed once by
// the caller for all its candidates) on the course whose sine and cosine are given (the
// caller may keep them for a course it judges again).
[[nodiscard]] inline bool alteration_clears_sc(const OwnVessel& own, Scalar speed_mps,
                                               const TrafficTarget& t, Scalar sin_course,
                                               Scalar cos_course, Scalar clearance_m, bool astern,
                                               const ColregParams& p) noexcept {
  const Scalar speed = speed_mps;
  const Scalar tvx = t.motion.vx_mps, tvy = t.motion.vy_mps;
  MovingPoint m = own.motion;
  m.vx_mps = speed * sin_course;
  m.vy_mps = speed * cos_course;
  const Cpa c = closest_approach(m, t.motion);
  if (c.status != CpaStatus::kOk || !(c.dcpa_m >= clearance_m)) return false;
  if (astern) {
    // At the closest approach we are behind the target: our position relative to it has
    // a negative component along its velocity.
    const Scalar rx = (m.x_m + m.vx_mps * c.tcpa_s) - (t.motion.x_m + tvx * c.tcpa_s);
    const Scalar ry = (m.y_m + m.vy_mps * c.tcpa_s) - (t.motion.y_m + tvy * c.tcpa_s);
    if (!(rx * tvx + ry * tvy < 0)) return false;
  }
  // When the range reaches the release range K, opening: the later root of
  // |p + v t| = K (p, v the target's position and velocity relative to ours); when the
  // track never comes inside K, the closest approach itself.
  const Scalar px = t.motion.x_m - m.x_m, py = t.motion.y_m - m.y_m;
  const Scalar vx = tvx - m.vx_mps, vy = tvy - m.vy_mps;
  const Scalar vv = vx * vx + vy * vy;
  if (!(vv > kCpaMinRelativeSpeed_mps * kCpaMinRelativeSpeed_mps)) return false;
  const Scalar k = p.clear_range_factor * clearance_m;
  const Scalar pv = px * vx + py * vy;
  const Scalar disc = pv * pv - vv * (px * px + py * py - k * k);
  Scalar t_open = disc > 0 ? (std::sqrt(disc) - pv) / vv : -pv / vv;
  if (t_open < c.tcpa_s) t_open = c.tcpa_s;
  return t_open - c.tcpa_s <= p.engage_tcpa_s;
}

// The sine and cosine of the course last asked for, kept: computed again only for another
// course (compared bit for bit; a NaN course is computed every time). Cost: a compare, and
// a sine and a cosine when the course changed. Cannot fail.
class CourseTrig {
 public:
  void at(Scalar course_rad) noexcept {
    if (set_ && same_bits(course_rad, course_rad_) && course_rad == course_rad) return;
    sin_ = std::sin(course_rad);
    cos_ = std::cos(course_rad);
    course_rad_ = course_rad;
    set_ = true;
  }
  [[nodiscard]] Scalar sin() const noexcept { return sin_; }
  [[nodiscard]] Scalar cos() const noexcept { return cos_; }

 private:
  bool set_ = false;
  Scalar course_rad_ = 0, sin_ = 0, cos_ = 0;
};

// alteration_clears_sc on course_rad.
[[nodiscard]] inline bool alteration_clears_at(const OwnVessel& own, Scalar speed_mps,
                                               const TrafficTarget& t, Scalar course_rad,
                                               Scalar clearance_m, bool astern,
                                               const ColregParams& p) noexcept {
  return alteration_clears_sc(own, speed_mps, t, std::sin(course_rad), std::cos(course_rad),
                              clearance_m, astern, p);
}
}  // namespace detail

// One candidate course: true when, at our present speed on `course_rad` (compass), the
// target passes at `clearance_m` or more, for `astern` behind it, and the relative motion
// then carries it out to the release range (clear_range_factor x clearance) within
// engage_tcpa_s of the closest approach (at once when the range is opening now). The last
// condition is what a course matching the target's velocity fails: its CPA is the range now,
// which may well exceed the clearance, but the range never opens and the encounter never
// ends. Cost: one CPA evaluation and a square root (about 30 flops, no trigonometry beyond
// the course's sine and cosine; two hypot). Cannot fail; non-finite input gives false.
[[nodiscard]] inline bool alteration_clears(const OwnVessel& own, const TrafficTarget& t,
                                            Scalar course_rad, Scalar clearance_m, bool astern,
                                            const ColregParams& p) noexcept {
  return detail::alteration_clears_at(own, std::hypot(own.motion.vx_mps, own.motion.vy_mps), t,
                                      course_rad, clearance_m, astern, p);
}

// The largest alteration ever steered, whatever max_alteration_rad says: the controller
// steers the heading error wrap_pi(course - heading), whose sign for a course about 180 deg
// away depends on rounding, yaw and crab; an alteration of 180 deg to starboard can come
// out as a turn to port. 170 deg leaves 10 deg of margin, so the turn's direction is the
// side decided.
inline constexpr Scalar kMaxAlterationRad = Scalar(170.0 * kPi / 180.0);

// The largest alteration searched: max_alteration_rad, at most kMaxAlterationRad.
// Cost: a compare.
[[nodiscard]] constexpr Scalar alteration_cap_rad(const ColregParams& p) noexcept {
  return p.max_alteration_rad < kMaxAlterationRad ? p.max_alteration_rad : kMaxAlterationRad;
}

// The alteration search: the smallest alteration in [from, cap] (steps of `step`, cap =
// alteration_cap_rad) from `ref_course_rad` on `side` that clears the target
// (alteration_clears). Callers pass from = max(min_alteration, the alteration held): the
// alteration only grows. Cost: up to (cap - from) / step + 1 candidates (31 with the
// defaults), each about 30 flops, a sine, a cosine, a hypot and a square root. `sufficient`
// false: the largest alteration (the cap) returned.
[[nodiscard]] inline Scalar find_alteration(const OwnVessel& own, const TrafficTarget& t,
                                            Scalar ref_course_rad, int side, Scalar from_rad,
                                            Scalar clearance_m, bool astern, const ColregParams& p,
                                            bool& sufficient) noexcept {
  const Scalar cap = alteration_cap_rad(p);
  const Scalar speed = std::hypot(own.motion.vx_mps, own.motion.vy_mps);
  for (Scalar d = from_rad; d <= cap + Scalar(1e-6); d += p.alteration_step_rad) {
    const Scalar course = ref_course_rad + static_cast<Scalar>(side) * d;
    if (detail::alteration_clears_at(own, speed, t, course, clearance_m, astern, p)) {
      sufficient = true;
      return d;
    }
  }
  sufficient = false;
  return cap;
}

// Below this relative speed the relative motion has stopped: the range holds (release
// then asks only for the range outside the clearance and no risk on either course).
inline constexpr Scalar kSteadyRelativeSpeed_mps = Scalar(0.15);

// DCPAs within this of each other are equal for the last resort's choice.
inline constexpr Scalar kLastResortCpaTie_m = Scalar(0.5);

// The side of the stand-on vessel's action against a vessel overtaking it (rule 17(b); the
// port-turn restraint of 17(c) is for crossing vessels): of the alterations from
// `ref_course_rad` from min_alteration_rad to alteration_cap_rad on each side, the side
// with the smaller one that clears the target (alteration_clears), starboard on a tie; when
// neither side has one, the side whose candidate passes the target farthest at our present
// speed (largest DCPA), starboard within kLastResortCpaTie_m. Neither the bearing it has
// now nor the side it will pass on decides: an overtaker close astern bears on either
// quarter as our heading wanders, and a turn away from its passing side ran across the
// track of one crossing our bow from the port quarter (usv-sim: hulls 0.1 m apart, where a
// turn to starboard passed it at 42 m). Returns +1 or -1. Cost:
// up to 2 x 31 candidates with the defaults (one CPA, a sine and a cosine each), once per
// encounter. Cannot fail; non-finite input gives +1.
[[nodiscard]] inline int overtaker_action_side(const OwnVessel& own, const TrafficTarget& t,
                                               Scalar ref_course_rad, Scalar clearance_m,
                                               const ColregParams& p) noexcept {
  const Scalar cap = alteration_cap_rad(p);
  const Scalar speed = std::hypot(own.motion.vx_mps, own.motion.vy_mps);
  Scalar first_clear[2] = {-1, -1};  // starboard, port
  Scalar best_dcpa[2] = {-1, -1};
  for (int i = 0; i < 2; ++i) {
    const Scalar side = i == 0 ? Scalar(1) : Scalar(-1);
    for (Scalar d = p.min_alteration_rad; d <= cap + Scalar(1e-6); d += p.alteration_step_rad) {
      const Scalar course = ref_course_rad + side * d;
      MovingPoint m = own.motion;
      m.vx_mps = speed * std::sin(course);
      m.vy_mps = speed * std::cos(course);
      const Cpa c = detail::closest_approach(m, t.motion);
      if (c.status == CpaStatus::kOk && c.dcpa_m > best_dcpa[i]) best_dcpa[i] = c.dcpa_m;
      if (first_clear[i] < 0 &&
          detail::alteration_clears_at(own, speed, t, course, clearance_m, false, p)) {
        first_clear[i] = d;
      }
    }
  }
  if (first_clear[0] >= 0 || first_clear[1] >= 0) {
    if (first_clear[1] < 0) return +1;
    if (first_clear[0] < 0) return -1;
    return first_clear[1] < first_clear[0] ? -1 : +1;
  }
  return best_dcpa[1] > best_dcpa[0] + kLastResortCpaTie_m ? -1 : +1;
}

// For the last resort: the candidate course's DCPA, and when the range, opening, reaches
// the release range K = clear_range_factor x clearance (the later root of |p + v t| = K,
// p and v the target's position and velocity relative to ours; the closest approach when
// the track never comes inside K; infinite when the relative motion stops: on the
// target's own course at its speed the range never opens). Cost: one CPA, a square root.
struct LastResortCandidate {
  Scalar dcpa_m = -1;
  Scalar open_s = 0;
};
namespace detail {
// last_resort_candidate at our speed `speed_mps` (the hypot of our velocity, computed once
// per search by the caller).
[[nodiscard]] inline LastResortCandidate last_resort_candidate_at(
    const OwnVessel& own, Scalar speed_mps, const TrafficTarget& t, Scalar course_rad,
    Scalar clearance_m, const ColregParams& p) noexcept {
  MovingPoint m = own.motion;
  m.vx_mps = speed_mps * std::sin(course_rad);
  m.vy_mps = speed_mps * std::cos(course_rad);
  const Cpa c = closest_approach(m, t.motion);
  LastResortCandidate r;
  if (c.status != CpaStatus::kOk) return r;
  r.dcpa_m = c.dcpa_m;
  const Scalar px = t.motion.x_m - m.x_m, py = t.motion.y_m - m.y_m;
  const Scalar vx = t.motion.vx_mps - m.vx_mps, vy = t.motion.vy_mps - m.vy_mps;
  const Scalar vv = vx * vx + vy * vy;
  if (!(vv > kCpaMinRelativeSpeed_mps * kCpaMinRelativeSpeed_mps)) {
    r.open_s = std::numeric_limits<Scalar>::infinity();
    return r;
  }
  const Scalar k = p.clear_range_factor * clearance_m;
  const Scalar pv = px * vx + py * vy;
  const Scalar disc = pv * pv - vv * (px * px + py * py - k * k);
  r.open_s = disc > 0 ? (std::sqrt(disc) - pv) / vv : c.tcpa_s;
  if (r.open_s < c.tcpa_s) r.open_s = c.tcpa_s;
  return r;
}
}  // namespace detail

[[nodiscard]] inline LastResortCandidate last_resort_candidate(const OwnVessel& own,
                                                               const TrafficTarget& t,
                                                               Scalar course_rad,
                                                               Scalar clearance_m,
                                                               const ColregParams& p) noexcept {
  const Scalar speed = std::hypot(own.motion.vx_mps, own.motion.vy_mps);
  return detail::last_resort_candidate_at(own, speed, t, course_rad, clearance_m, p);
}

// Candidates the last resort keeps from its first pass for its second (the defaults have
// 71; a finer alteration_step_rad evaluates those beyond again, to the same values).
inline constexpr int kLastResortKept = 96;

// The stand-on vessel's last resort (17(b)) for a vessel on our port side, when no
// alteration up to the largest searched clears it: of the starboard alterations from
// `from_rad` (max(min_alteration, the alteration held)) up to kMaxAlterationRad (steps of
// alteration_step_rad) from `ref_course_rad`, the one whose course at our present speed
// passes the target farthest (largest DCPA). DCPAs within kLastResortCpaTie_m of the
// largest are ties, broken by the soonest opening of the range to the release range
// (last_resort_candidate), then by the smaller alteration: at close quarters every course
// on which the range opens at once, and the target's own course too, has the range now
// as its DCPA, and only the opening tells the action that ends the encounter from the one
// that keeps it. Not simply the course putting the target right astern: that opens the
// range only when we outrun it, and on a faster vessel's track just ahead of it the range
// closes (a 4 m/s vessel fine on the bow at our 1 m/s: DCPA 12 m there, 27 m at 90 deg).
// Cost: up to 71 candidates with the defaults (one CPA and a square root each, about 35
// flops, a sine, a cosine), each evaluated once and kept for the choice (kLastResortKept of
// them, on the stack). Cannot fail; non-finite input gives `from_rad`.
[[nodiscard]] inline Scalar last_resort_alteration(const OwnVessel& own, const TrafficTarget& t,
                                                   Scalar ref_course_rad, Scalar from_rad,
                                                   Scalar clearance_m,
                                                   const ColregParams& p) noexcept {
  const Scalar end = kMaxAlterationRad + Scalar(1e-6);
  const Scalar speed = std::hypot(own.motion.vx_mps, own.motion.vy_mps);
  std::array<LastResortCandidate, kLastResortKept> kept{};
  Scalar most = -1;
  int i = 0;
  for (Scalar d = from_rad; d <= end; d += p.alteration_step_rad, ++i) {
    const LastResortCandidate c =
        detail::last_resort_candidate_at(own, speed, t, ref_course_rad + d, clearance_m, p);
    if (i < kLastResortKept) kept[static_cast<std::size_t>(i)] = c;
    if (c.dcpa_m > most) most = c.dcpa_m;
  }
  Scalar best = from_rad, best_open = std::numeric_limits<Scalar>::infinity();
  bool found = false;
  i = 0;
  for (Scalar d = from_rad; d <= end; d += p.alteration_step_rad, ++i) {
    const LastResortCandidate c =
        i < kLastResortKept
            ? kept[static_cast<std::size_t>(i)]
            : detail::last_resort_candidate_at(own, speed, t, ref_course_rad + d, clearance_m, p);
    if (c.dcpa_m < 0 || c.dcpa_m < most - kLastResortCpaTie_m) continue;
    if (!found || c.open_s < best_open) {
      best = d;
      best_open = c.open_s;
      found = true;
    }
  }
  return best;
}

// The way back after an alteration (the caller's course back to its route), and the
// return course steered while it is a risk.

// Half our speed (kSteadyRelativeSpeed_mps at least): the relative speed a return course
// must give (moves_relative).
inline constexpr Scalar kWayBackRelativeSpeed = Scalar(0.5);
// The step of the return course's search.
inline constexpr Scalar kWayBackStepRad = deg_to_rad(Scalar(5));

// The way back's risk: the target is a risk on `course_rad` at our speed when the range
// closes to a DCPA under factor x clearance_m at any time ahead, not only within
// engage_tcpa_s: the way back is steered until the route is reached, and judging it within
// the engagement horizon alone released a slow vessel whose track the rejoin leg then
// crossed close ahead of it, two minutes later (usv-sim: act, release 210 m off the
// route, engage again 10 s later, the goal missed). A non-finite input is a risk.
// Cost: one CPA.
[[nodiscard]] inline bool way_back_risk(const OwnVessel& own, const TrafficTarget& t,
                                        Scalar course_rad, Scalar clearance_m,
                                        Scalar factor) noexcept {
  const Scalar speed = std::hypot(own.motion.vx_mps, own.motion.vy_mps);
  MovingPoint m = own.motion;
  m.vx_mps = speed * std::sin(course_rad);
  m.vy_mps = speed * std::cos(course_rad);
  const Cpa c = compute_cpa(m, t.motion);
  if (c.status != CpaStatus::kOk) return true;
  return c.range_rate_mps < 0 && c.dcpa_m < factor * clearance_m;
}

// True when on `course_rad` at our speed the relative motion is at least
// kWayBackRelativeSpeed x our speed (kSteadyRelativeSpeed_mps at least): on a return course
// where it stops or nearly stops (a vessel of our speed abeam, on a course a few degrees
// from ours) the way back stays a risk for minutes, the boat running beside the target
// away from its route (usv-sim: the range opening at 0.17 m/s for 150 s and the goal
// missed; with no bound at all, for ever). Cost: a sine, a cosine and two hypot.
[[nodiscard]] inline bool moves_relative(const OwnVessel& own, const TrafficTarget& t,
                                         Scalar course_rad) noexcept {
  const Scalar speed = std::hypot(own.motion.vx_mps, own.motion.vy_mps);
  const Scalar need = speed * kWayBackRelativeSpeed > kSteadyRelativeSpeed_mps
                          ? speed * kWayBackRelativeSpeed
                          : kSteadyRelativeSpeed_mps;
  return std::hypot(t.motion.vx_mps - speed * std::sin(course_rad),
                    t.motion.vy_mps - speed * std::cos(course_rad)) >= need;
}

// The return course: the course nearest `back_course_rad` on the arc from it to
// `avoid_course_rad` going round in `dir_sign` (+1 clockwise, -1 anticlockwise), in steps
// of kWayBackStepRad, that is no way-back risk at p.engage_cpa_factor and moves relative
// to the target; else the avoidance course if it is no way-back risk; else NaN.
// Cost: at most 2 pi / kWayBackStepRad + 1 CPAs (73).
[[nodiscard]] inline Scalar return_course(const OwnVessel& own, const TrafficTarget& t,
                                          Scalar back_course_rad, Scalar avoid_course_rad,
                                          int dir_sign, Scalar clearance_m,
                                          const ColregParams& p) noexcept {
  const Scalar dir = dir_sign < 0 ? Scalar(-1) : Scalar(1);
  const Scalar span = wrap_two_pi(dir * (avoid_course_rad - back_course_rad));
  for (Scalar off = 0; off < span; off += kWayBackStepRad) {
    const Scalar c = wrap_two_pi(back_course_rad + dir * off);
    if (!way_back_risk(own, t, c, clearance_m, p.engage_cpa_factor) && moves_relative(own, t, c))
      return c;
  }
  if (!way_back_risk(own, t, avoid_course_rad, clearance_m, p.engage_cpa_factor))
    return wrap_two_pi(avoid_course_rad);
  return std::numeric_limits<Scalar>::quiet_NaN();
}

}  // namespace usv::control
