#pragma once
// The collision regulations (COLREG 1972, rules 8 and 13-17) for one power-driven vessel,
// ours, against other vessels: which encounter each one is, our role in it, the side to
// pass on and the course alteration to make. Decided per target when a risk of collision
// first appears and held until the target is past and clear, so the decision never flips
// between sides while the encounter lasts. Pure: no I/O, no heap, time passed in.
//
// Geometry (compass angles, + = clockwise; local frame x east, y north):
//   relative bearing  beta  = bearing of the target from us - our heading   (+ = starboard)
//   aspect            alpha = bearing of us from the target - its heading   (+ = its starboard)
// Sector limits, from what the rules say a vessel sees (rule 21 light arcs):
//   - Overtaking (rule 13): coming up "from a direction more than 22.5 degrees abaft her
//     beam", i.e. where only the sternlight is seen: |alpha| > 90 + 22.5 = 112.5 deg.
//     Being overtaken: the target is in our stern sector, |beta| > 112.5 deg.
//   - Head-on (rule 14): "reciprocal or nearly reciprocal courses", each sees the other
//     "ahead or nearly ahead", masthead lights in line and both sidelights. The two
//     sidelights are both seen only within a few degrees of dead ahead; the rule leaves the
//     width open, and practice uses 6 to 10 deg: |beta| <= 10 and |alpha| <= 10 deg by
//     default (so courses within 20 deg of reciprocal).
//   - Crossing (rule 15): any other encounter with risk; the target on our starboard side
//     (0 < beta <= 112.5 deg) makes us the give-way vessel, on our port side (rule 17) the
//     stand-on vessel.
// Order: overtaking first (rule 13 applies "notwithstanding" the crossing and head-on
// rules), then being overtaken, head-on, crossing.
//
// Decisions:
//   head-on:          give way, alter to starboard, pass port to port (rule 14(a));
//   crossing, target to starboard: give way (rules 15, 16), alter to starboard to pass
//                     astern of it; an alteration that would still cross ahead is not
//                     accepted;
//   crossing, target to port: stand on (rule 17(a)(i)); when DCPA is below the clearance
//                     and TCPA below ColregParams::stand_on_act_tcpa_s (the give-way vessel
//                     is evidently not acting, 17(a)(ii)/(b)) act, to starboard only: never
//                     a turn to port for a vessel on our port side (17(c)). When no
//                     alteration up to the largest searched clears it (close quarters: at
//                     equal speeds only a course parallel to the target's reaches the
//                     clearance, and on it the range never opens), take the starboard
//                     alteration, up to kMaxAlterationRad, that passes it farthest (the
//                     range opening soonest among equals): the action that "best aids to
//                     avoid collision" (17(b)) when speed cannot be taken off. Not the
//                     course that puts it right astern: that opens the range only when we
//                     outrun it;
//   overtaking:       keep clear on either side (rule 13): away from the side the target
//                     is on (starboard within a dead band about dead ahead);
//   being overtaken:  stand on; act as in 17(b) at the same threshold, away from it;
//   a crossing vessel on our port side that we must keep out of the way of by rule 18
//                     (the caller says so: not under command, restricted in
//                     manoeuvrability, fishing, sailing): give way, to starboard (an
//                     overtaking vessel keeps clear whatever it is: rule 13);
//   a stationary vessel: keep clear as of an obstacle (starboard unless it lies to our
//                     starboard beyond the dead band).
// Rule 8: every alteration is at least ColregParams::min_alteration_rad ("large enough to
// be readily apparent"), made once and held until the target is past and clear, then
// released (the caller steers back to its route). An alteration is accepted only when it
// resolves the encounter: the target passes at the clearance and the range then opens to
// the release range within the engagement horizon (a course on which the relative motion
// stops or nearly stops keeps the range but never ends the encounter). Past and clear
// includes that resuming the course we had would not be a risk of collision again (else
// the return to the route re-engages the same vessel, turn after turn). Throughout, a turn
// to port is never chosen for a target on our port side, and the side once chosen is held
// until the encounter ends (the turn it began is never reversed).
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

#include "usv/control/angles.hpp"
#include "usv/control/cpa.hpp"
#include "usv/control/scalar.hpp"

namespace usv::control {

enum class Encounter : std::uint8_t {
  kNone = 0,         // no risk of collision (not engaged), or released
  kHeadOn,           // rule 14
  kCrossingGiveWay,  // rules 15, 16: the target on our starboard side
  kCrossingStandOn,  // rule 17: the target on our port side
  kOvertaking,       // rule 13: we overtake the target
  kBeingOvertaken,   // rule 13 / 17: the target overtakes us
  kStationary,       // the target is not making way: an obstacle to keep clear of
};

enum class ColregRole : std::uint8_t {
  kNone = 0,
  kGiveWay,        // we keep out of the way: alteration on `side`
  kStandOn,        // we keep course and speed
  kStandOnActing,  // stand-on vessel acting alone (17(a)(ii), 17(b))
};

[[nodiscard]] constexpr const char* to_string(Encounter e) noexcept {
  switch (e) {
    case Encounter::kNone:
      return "none";
    case Encounter::kHeadOn:
      return "head-on";
    case Encounter::kCrossingGiveWay:
      return "crossing-give-way";
    case Encounter::kCrossingStandOn:
      return "crossing-stand-on";
    case Encounter::kOvertaking:
      return "overtaking";
    case Encounter::kBeingOvertaken:
      return "being-overtaken";
    case Encounter::kStationary:
      return "stationary";
  }
  return "?";
}

struct ColregParams {
  // Clearance wanted between hulls; the clearance from a target is the larger of this and
  // the target's safety domain (TrafficTarget::clearance_m).
  Scalar min_cpa_m = 20;
  // Risk of collision: DCPA below engage_cpa_factor x clearance within engage_tcpa_s.
  Scalar engage_tcpa_s = 120;
  Scalar engage_cpa_factor = Scalar(1.5);
  Scalar head_on_sector_rad = deg_to_rad(Scalar(10));        // half width
  Scalar overtaking_sector_rad = deg_to_rad(Scalar(112.5));  // from ahead
  // Rule 8: the smallest alteration made, and the largest searched (at most
  // kMaxAlterationRad, 170 deg, whatever this says).
  Scalar min_alteration_rad = deg_to_rad(Scalar(30));
  Scalar max_alteration_rad = deg_to_rad(Scalar(90));
  Scalar alteration_step_rad = deg_to_rad(Scalar(2));
  // The stand-on vessel acts when DCPA < clearance and TCPA < this.
  Scalar stand_on_act_tcpa_s = 30;
  // Past and clear: range opening and above clear_range_factor x clearance for clear_hold_s.
  Scalar clear_range_factor = Scalar(1.5);
  Scalar clear_hold_s = 5;
  // Overtaking / stationary: a target within this of dead ahead is passed to starboard.
  Scalar side_deadband_rad = deg_to_rad(Scalar(5));
  // Below this speed a target is stationary (not making way).
  Scalar stationary_speed_mps = Scalar(0.25);
};

enum class ColregParamStatus : std::uint8_t {
  kOk = 0,
  kNonFinite,
  kMinCpaNotPositive,
  kEngageInvalid,      // engage_tcpa_s <= 0 or engage_cpa_factor < 1
  kSectorsInvalid,     // need 0 < head_on < 90 deg < overtaking < 180 deg
  kAlterationInvalid,  // need 0 < min <= max <= 180 deg, 0 < step
  kStandOnInvalid,     // stand_on_act_tcpa_s <= 0
  kClearInvalid,       // clear_range_factor < 1 or clear_hold_s < 0
  kDeadbandInvalid,    // side_deadband_rad < 0 or >= 90 deg
  kStationaryInvalid,  // stationary_speed_mps < 0
};

[[nodiscard]] constexpr const char* to_string(ColregParamStatus s) noexcept {
  switch (s) {
    case ColregParamStatus::kOk:
      return "ok";
    case ColregParamStatus::kNonFinite:
      return "a colreg parameter is not finite";
    case ColregParamStatus::kMinCpaNotPositive:
      return "min_cpa_m must be > 0";
    case ColregParamStatus::kEngageInvalid:
      return "engage_tcpa_s must be > 0 and engage_cpa_factor >= 1";
    case ColregParamStatus::kSectorsInvalid:
      return "need 0 < head_on_sector < 90 deg < overtaking_sector < 180 deg";
    case ColregParamStatus::kAlterationInvalid:
      return "need 0 < min_alteration <= max_alteration <= 180 deg and a step > 0";
    case ColregParamStatus::kStandOnInvalid:
      return "stand_on_act_tcpa_s must be > 0";
    case ColregParamStatus::kClearInvalid:
      return "clear_range_factor must be >= 1 and clear_hold_s >= 0";
    case ColregParamStatus::kDeadbandInvalid:
      return "side_deadband must be in [0, 90) deg";
    case ColregParamStatus::kStationaryInvalid:
      return "stationary_speed_mps must be >= 0";
  }
  return "?";
}

// Cost: a few compares. Returns the first problem found.
[[nodiscard]] inline ColregParamStatus validate(const ColregParams& p) noexcept {
  const Scalar v[] = {p.min_cpa_m,           p.engage_tcpa_s,         p.engage_cpa_factor,
                      p.head_on_sector_rad,  p.overtaking_sector_rad, p.min_alteration_rad,
                      p.max_alteration_rad,  p.alteration_step_rad,   p.stand_on_act_tcpa_s,
                      p.clear_range_factor,  p.clear_hold_s,          p.side_deadband_rad,
                      p.stationary_speed_mps};
  for (const Scalar x : v) {
    if (!std::isfinite(x)) return ColregParamStatus::kNonFinite;
  }
  const auto pi = static_cast<Scalar>(kPi);
  if (!(p.min_cpa_m > 0)) return ColregParamStatus::kMinCpaNotPositive;
  if (!(p.engage_tcpa_s > 0) || !(p.engage_cpa_factor >= 1))
    return ColregParamStatus::kEngageInvalid;
  if (!(p.head_on_sector_rad > 0) || !(p.head_on_sector_rad < pi / 2) ||
      !(p.overtaking_sector_rad > pi / 2) || !(p.overtaking_sector_rad < pi))
    return ColregParamStatus::kSectorsInvalid;
  if (!(p.min_alteration_rad > 0) || !(p.max_alteration_rad >= p.min_alteration_rad) ||
      !(p.max_alteration_rad <= pi) || !(p.alteration_step_rad > 0))
    return ColregParamStatus::kAlterationInvalid;
  if (!(p.stand_on_act_tcpa_s > 0)) return ColregParamStatus::kStandOnInvalid;
  if (!(p.clear_range_factor >= 1) || !(p.clear_hold_s >= 0))
    return ColregParamStatus::kClearInvalid;
  if (!(p.side_deadband_rad >= 0) || !(p.side_deadband_rad < pi / 2))
    return ColregParamStatus::kDeadbandInvalid;
  if (!(p.stationary_speed_mps >= 0)) return ColregParamStatus::kStationaryInvalid;
  return ColregParamStatus::kOk;
}

struct OwnVessel {
  MovingPoint motion;      // position and ground velocity
  Scalar heading_rad = 0;  // compass
};

struct TrafficTarget {
  std::uint32_t id = 0;  // MMSI
  MovingPoint motion;
  Scalar heading_rad = 0;   // its heading, or its COG when it sends no heading
  Scalar clearance_m = 0;   // its safety domain radius (safety_domain_radius_m)
  bool privileged = false;  // rule 18: a vessel we keep out of the way of whatever the geometry
};

struct EncounterGeometry {
  Scalar relative_bearing_rad = 0;  // beta, (-pi, pi]
  Scalar aspect_rad = 0;            // alpha, (-pi, pi]
};

// beta and alpha (see the top of this file). Cost: one atan2. Coincident positions give 0.
[[nodiscard]] inline EncounterGeometry encounter_geometry(const OwnVessel& own,
                                                          const TrafficTarget& t) noexcept {
  const Scalar dx = t.motion.x_m - own.motion.x_m, dy = t.motion.y_m - own.motion.y_m;
  const Scalar bearing = std::atan2(dx, dy);
  EncounterGeometry g;
  g.relative_bearing_rad = wrap_pi(bearing - own.heading_rad);
  g.aspect_rad = wrap_pi(bearing + static_cast<Scalar>(kPi) - t.heading_rad);
  return g;
}

// The encounter from geometry alone (the caller has established a risk of collision).
// Cost: one atan2 and a few compares; cannot fail (non-finite input gives some encounter,
// callers check their inputs).
[[nodiscard]] inline Encounter classify_encounter(const OwnVessel& own, const TrafficTarget& t,
                                                  const ColregParams& p) noexcept {
  const Scalar speed = std::hypot(t.motion.vx_mps, t.motion.vy_mps);
  if (speed < p.stationary_speed_mps) return Encounter::kStationary;
  const EncounterGeometry g = encounter_geometry(own, t);
  const Scalar b = std::fabs(g.relative_bearing_rad), a = std::fabs(g.aspect_rad);
  const Scalar o = p.overtaking_sector_rad, h = p.head_on_sector_rad;
  if (a > o && b <= o) return Encounter::kOvertaking;
  if (b > o && a <= o) return Encounter::kBeingOvertaken;
  if (b <= h && a <= h) return Encounter::kHeadOn;
  return g.relative_bearing_rad > 0 ? Encounter::kCrossingGiveWay : Encounter::kCrossingStandOn;
}

// True when `c` is a risk of collision for a target needing `clearance_m`: DCPA below
// engage_cpa_factor x clearance, closing, within engage_tcpa_s. Cost: a few compares.
[[nodiscard]] inline bool collision_risk(const Cpa& c, Scalar clearance_m,
                                         const ColregParams& p) noexcept {
  if (c.status != CpaStatus::kOk) return true;
  return c.range_rate_mps < 0 && c.tcpa_s <= p.engage_tcpa_s &&
         c.dcpa_m < p.engage_cpa_factor * clearance_m;
}

struct ColregDecision {
  std::uint32_t id = 0;
  Encounter encounter = Encounter::kNone;
  ColregRole role = ColregRole::kNone;
  // +1: alter to starboard (the target passes on our port side), -1: alter to port, 0: hold.
  int side = 0;
  // The course alteration from the course we had when the encounter began (>= the minimum
  // apparent alteration when giving way or acting, 0 otherwise), on `side`. Held: it never
  // shrinks while the encounter lasts (no succession of small alterations, rule 8(b)).
  Scalar alteration_rad = 0;
  // The course to steer: reference course + side x alteration (compass); our heading
  // when holding.
  Scalar course_rad = 0;
  // False when the course decided does not clear the target (alteration_clears): even the
  // largest alteration falls short (slow down too). It judges the course steered, the
  // alteration held, never a smaller one the search might find.
  bool alteration_sufficient = true;
  Cpa cpa;  // on our present velocity
  EncounterGeometry geometry;
};

struct ColregDiagnostics {
  std::uint32_t engagements = 0;       // encounters begun
  std::uint32_t releases = 0;          // encounters ended past and clear, or target gone
  std::uint32_t stand_on_actions = 0;  // stand-on vessel began to act
  std::uint32_t insufficient = 0;      // decisions whose course does not clear the target
  // Encounters whose decided course fell short of clearing the target at least once
  // (counted when it first does), and the targets whose decision fell short in the latest
  // step: a level the caller can raise an alarm on (slow down, call the other vessel).
  std::uint32_t insufficient_encounters = 0;
  std::uint32_t insufficient_now = 0;
  std::uint32_t table_full = 0;       // targets decided without memory (no free slot)
  std::uint32_t invalid_targets = 0;  // non-finite target input, decided as kNone
};

// One candidate course: true when, at our present speed on `course_rad` (compass), the
// target passes at `clearance_m` or more, for `astern` behind it, and the relative motion
// then carries it out to the release range (clear_range_factor x clearance) within
// engage_tcpa_s of the closest approach (at once when the range is opening now). The last
// condition is what a course matching the target's velocity fails: its CPA is the range now,
// which may well exceed the clearance, but the range never opens and the encounter never
// ends. Cost: one CPA evaluation and a square root (about 30 flops, no trigonometry beyond
// the course's sine and cosine). Cannot fail; non-finite input gives false.
[[nodiscard]] inline bool alteration_clears(const OwnVessel& own, const TrafficTarget& t,
                                            Scalar course_rad, Scalar clearance_m, bool astern,
                                            const ColregParams& p) noexcept {
  const Scalar speed = std::hypot(own.motion.vx_mps, own.motion.vy_mps);
  const Scalar tvx = t.motion.vx_mps, tvy = t.motion.vy_mps;
  MovingPoint m = own.motion;
  m.vx_mps = speed * std::sin(course_rad);
  m.vy_mps = speed * std::cos(course_rad);
  const Cpa c = compute_cpa(m, t.motion);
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
// defaults), each about 30 flops, a sine, a cosine and two square roots. `sufficient`
// false: the largest alteration (the cap) returned.
[[nodiscard]] inline Scalar find_alteration(const OwnVessel& own, const TrafficTarget& t,
                                            Scalar ref_course_rad, int side, Scalar from_rad,
                                            Scalar clearance_m, bool astern, const ColregParams& p,
                                            bool& sufficient) noexcept {
  const Scalar cap = alteration_cap_rad(p);
  for (Scalar d = from_rad; d <= cap + Scalar(1e-6); d += p.alteration_step_rad) {
    const Scalar course = ref_course_rad + static_cast<Scalar>(side) * d;
    if (alteration_clears(own, t, course, clearance_m, astern, p)) {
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

// For the last resort: the candidate course's DCPA, and when the range, opening, reaches
// the release range K = clear_range_factor x clearance (the later root of |p + v t| = K,
// p and v the target's position and velocity relative to ours; the closest approach when
// the track never comes inside K; infinite when the relative motion stops: on the
// target's own course at its speed the range never opens). Cost: one CPA, a square root.
struct LastResortCandidate {
  Scalar dcpa_m = -1;
  Scalar open_s = 0;
};
[[nodiscard]] inline LastResortCandidate last_resort_candidate(const OwnVessel& own,
                                                               const TrafficTarget& t,
                                                               Scalar course_rad,
                                                               Scalar clearance_m,
                                                               const ColregParams& p) noexcept {
  const Scalar speed = std::hypot(own.motion.vx_mps, own.motion.vy_mps);
  MovingPoint m = own.motion;
  m.vx_mps = speed * std::sin(course_rad);
  m.vy_mps = speed * std::cos(course_rad);
  const Cpa c = compute_cpa(m, t.motion);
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
// Cost: two passes over up to 71 candidates with the defaults (one CPA and a square root
// each, about 35 flops, a sine, a cosine). Cannot fail; non-finite input gives `from_rad`.
[[nodiscard]] inline Scalar last_resort_alteration(const OwnVessel& own, const TrafficTarget& t,
                                                   Scalar ref_course_rad, Scalar from_rad,
                                                   Scalar clearance_m,
                                                   const ColregParams& p) noexcept {
  const Scalar end = kMaxAlterationRad + Scalar(1e-6);
  Scalar most = -1;
  for (Scalar d = from_rad; d <= end; d += p.alteration_step_rad) {
    const LastResortCandidate c = last_resort_candidate(own, t, ref_course_rad + d, clearance_m, p);
    if (c.dcpa_m > most) most = c.dcpa_m;
  }
  Scalar best = from_rad, best_open = std::numeric_limits<Scalar>::infinity();
  bool found = false;
  for (Scalar d = from_rad; d <= end; d += p.alteration_step_rad) {
    const LastResortCandidate c = last_resort_candidate(own, t, ref_course_rad + d, clearance_m, p);
    if (c.dcpa_m < 0 || c.dcpa_m < most - kLastResortCpaTie_m) continue;
    if (!found || c.open_s < best_open) {
      best = d;
      best_open = c.open_s;
      found = true;
    }
  }
  return best;
}

// Per-target COLREG state over time (the hysteresis): up to Capacity targets, keyed by id.
// Context: one thread. Construction allocates nothing; step() allocates nothing.
template <int Capacity = 32>
class ColregTracker {
 public:
  static_assert(Capacity > 0, "capacity must be positive");

  // `params` must be valid (validate()); the tracker copies them.
  explicit ColregTracker(const ColregParams& params = ColregParams{}) noexcept : p_(params) {}

  // Decides for targets[0..n) at now_s (seconds, any origin, non-decreasing) into
  // out[0..n). A target not in this call's list is forgotten (its encounter released).
  // Cost: O(n x Capacity) lookups plus, per giving-way or acting target, one candidate
  // evaluation while its held alteration still clears it or is the largest searched, and
  // one alteration search (31 candidates with the defaults) otherwise: when the encounter
  // begins, and when the held course no longer clears. Failures: a target with a
  // non-finite field is decided kNone and counted; n beyond Capacity is decided without
  // memory (engaged afresh each call) and counted in table_full.
  //
  // resume_course_rad (compass): the course that will be steered once an alteration is
  // released (the caller's way back to its route, e.g. a rejoin leg aimed ahead on it). An
  // encounter we altered for is released only while that course is no risk of collision
  // with the target: after a starboard alteration the way back points towards the vessel
  // passed, and judging the course we had instead released a slow vessel from port that the
  // rejoin then engaged again (usv-sim: act, release, act again, the goal missed). Not
  // finite: the course we had when the encounter began is judged (a caller that resumes it).
  void step(Scalar now_s, const OwnVessel& own, const TrafficTarget* targets, int n,
            ColregDecision* out,
            Scalar resume_course_rad = std::numeric_limits<Scalar>::quiet_NaN()) noexcept {
    resume_course_rad_ = resume_course_rad;
    for (Slot& s : slots_) s.seen = false;
    diag_.insufficient_now = 0;
    for (int i = 0; i < n; ++i) out[i] = decide(now_s, own, targets[i]);
    for (Slot& s : slots_) {
      if (s.used && !s.seen) {
        s = Slot{};
        ++diag_.releases;
      }
    }
  }

  [[nodiscard]] const ColregDiagnostics& diagnostics() const noexcept { return diag_; }
  [[nodiscard]] const ColregParams& params() const noexcept { return p_; }

 private:
  struct Slot {
    bool used = false;
    bool seen = false;
    std::uint32_t id = 0;
    Encounter encounter = Encounter::kNone;
    ColregRole role = ColregRole::kNone;
    int side = 0;
    Scalar ref_course_rad = 0;
    Scalar alteration_rad = 0;  // held: it only grows while the encounter lasts (rule 8)
    bool clearing = false;
    bool fell_short = false;  // a decision of this encounter did not clear the target
    Scalar clear_since_s = 0;
  };

  Slot* slot_for(std::uint32_t id) noexcept {
    Slot* free_slot = nullptr;
    for (Slot& s : slots_) {
      if (s.used && s.id == id) return &s;
      if (!s.used && free_slot == nullptr) free_slot = &s;
    }
    if (free_slot != nullptr) {
      *free_slot = Slot{};
      free_slot->used = true;
      free_slot->id = id;
    }
    return free_slot;
  }

  static bool finite(const TrafficTarget& t) noexcept {
    return std::isfinite(t.motion.x_m) && std::isfinite(t.motion.y_m) &&
           std::isfinite(t.motion.vx_mps) && std::isfinite(t.motion.vy_mps) &&
           std::isfinite(t.heading_rad) && std::isfinite(t.clearance_m);
  }

  void engage(Slot& s, const OwnVessel& own, const TrafficTarget& t,
              const EncounterGeometry& g) noexcept {
    s.encounter = classify_encounter(own, t, p_);
    s.ref_course_rad = std::hypot(own.motion.vx_mps, own.motion.vy_mps) > Scalar(0.05)
                           ? std::atan2(own.motion.vx_mps, own.motion.vy_mps)
                           : own.heading_rad;
    s.clearing = false;
    const Scalar beta = g.relative_bearing_rad;
    const bool target_to_starboard = beta > p_.side_deadband_rad;
    switch (s.encounter) {
      case Encounter::kHeadOn:
      case Encounter::kCrossingGiveWay:
        s.role = ColregRole::kGiveWay;
        s.side = +1;
        break;
      case Encounter::kCrossingStandOn:
      case Encounter::kBeingOvertaken:
        s.role = ColregRole::kStandOn;
        s.side = 0;
        break;
      case Encounter::kOvertaking:
      case Encounter::kStationary:
        s.role = ColregRole::kGiveWay;
        s.side = target_to_starboard ? -1 : +1;
        break;
      case Encounter::kNone:
        break;
    }
    // Rule 18 makes us keep out of the way of a crossing vessel on our port side too; an
    // overtaking vessel keeps clear whatever it is (rule 13 applies notwithstanding 18).
    if (t.privileged && s.encounter == Encounter::kCrossingStandOn) {
      s.role = ColregRole::kGiveWay;
      s.side = +1;
    }
    ++diag_.engagements;
  }

  ColregDecision decide(Scalar now_s, const OwnVessel& own, const TrafficTarget& t) noexcept {
    ColregDecision d;
    d.id = t.id;
    d.course_rad = wrap_two_pi(own.heading_rad);
    if (!finite(t)) {
      ++diag_.invalid_targets;
      d.cpa.status = CpaStatus::kNonFinite;
      return d;
    }
    const Scalar clearance = t.clearance_m > p_.min_cpa_m ? t.clearance_m : p_.min_cpa_m;
    d.cpa = compute_cpa(own.motion, t.motion);
    d.geometry = encounter_geometry(own, t);
    Slot tmp;
    Slot* s = slot_for(t.id);
    if (s == nullptr) {
      ++diag_.table_full;
      s = &tmp;
    }
    s->seen = true;
    if (s->encounter == Encounter::kNone) {
      if (collision_risk(d.cpa, clearance, p_)) engage(*s, own, t, d.geometry);
    } else {
      // Past and clear: opening and well outside the clearance, for clear_hold_s. An
      // overtaking vessel is past only once the target is in the stern sector of the course
      // it had (rule 13(d): "finally past and clear"; the sector of the overtaking rule):
      // abeam of it on the avoidance leg the range opens too, and the return to the route
      // closed on it again, engaging and releasing in turn (the rudder at its limit 39 % of
      // the time; abaft the beam alone still 31 %).
      //
      // Or the relative motion has stopped with the target outside the clearance and no
      // risk of collision on our present velocity: a target that settles on our course at
      // our speed keeps the range where it is, and asking for the range to open kept the
      // encounter, and us on the avoidance course, for ever (usv-sim: a give-way vessel
      // turning late onto our 135 deg avoidance course 36 m off; the goal missed). The
      // tests below (stern sector, the course we had) still apply.
      const Scalar rel_speed =
          std::hypot(t.motion.vx_mps - own.motion.vx_mps, t.motion.vy_mps - own.motion.vy_mps);
      const bool steady = rel_speed < kSteadyRelativeSpeed_mps && d.cpa.range_m > clearance &&
                          !collision_risk(d.cpa, clearance, p_);
      bool clear =
          (d.cpa.range_rate_mps > 0 && d.cpa.range_m > p_.clear_range_factor * clearance) || steady;
      // Nor while there is still a vessel to overtake: on the course we had, at our speed,
      // we would gain on it along its course. One that turned away or is the faster one is
      // never brought into that stern sector, and waiting for it held the encounter for
      // ever (the kinematic scan: most of the encounters never released).
      if (clear && s->encounter == Encounter::kOvertaking) {
        const Scalar bearing =
            std::atan2(t.motion.x_m - own.motion.x_m, t.motion.y_m - own.motion.y_m);
        const bool astern =
            std::fabs(wrap_pi(bearing - s->ref_course_rad)) > p_.overtaking_sector_rad;
        const Scalar tspeed = std::hypot(t.motion.vx_mps, t.motion.vy_mps);
        const Scalar speed = std::hypot(own.motion.vx_mps, own.motion.vy_mps);
        const Scalar along = tspeed > p_.stationary_speed_mps
                                 ? speed *
                                       (std::sin(s->ref_course_rad) * t.motion.vx_mps +
                                        std::cos(s->ref_course_rad) * t.motion.vy_mps) /
                                       tspeed
                                 : speed;
        clear = astern || (tspeed > p_.stationary_speed_mps && along <= tspeed);
      }
      // Altering: not clear while the course steered after the release (resume_course_rad,
      // else the course we had) would be a risk of collision again (the stand-on vessel that
      // turned away from a vessel on its port side at equal speed has it abeam, opening, long
      // before the target has crossed ahead of its route; the rejoin leg after a starboard
      // alteration points back towards it). The alteration is kept meanwhile.
      if (clear && (s->role == ColregRole::kGiveWay || s->role == ColregRole::kStandOnActing)) {
        const Scalar speed = std::hypot(own.motion.vx_mps, own.motion.vy_mps);
        const Scalar back_course =
            std::isfinite(resume_course_rad_) ? resume_course_rad_ : s->ref_course_rad;
        MovingPoint back = own.motion;
        back.vx_mps = speed * std::sin(back_course);
        back.vy_mps = speed * std::cos(back_course);
        clear = !collision_risk(compute_cpa(back, t.motion), clearance, p_);
      }
      if (!clear) {
        s->clearing = false;
      } else if (!s->clearing) {
        s->clearing = true;
        s->clear_since_s = now_s;
      }
      if (s->clearing && now_s - s->clear_since_s >= p_.clear_hold_s) {
        const std::uint32_t id = s->id;
        const bool used = s->used;
        *s = Slot{};
        s->used = used;
        s->id = id;
        s->seen = true;
        ++diag_.releases;
      }
    }
    if (s->role == ColregRole::kStandOn && d.cpa.dcpa_m < clearance && d.cpa.range_rate_mps < 0 &&
        d.cpa.tcpa_s < p_.stand_on_act_tcpa_s) {
      s->role = ColregRole::kStandOnActing;
      // 17(c): to starboard for a vessel on our port side; away from an overtaker.
      s->side = d.geometry.relative_bearing_rad > p_.side_deadband_rad ? -1 : +1;
      if (s->encounter == Encounter::kCrossingStandOn) s->side = +1;
      ++diag_.stand_on_actions;
    }
    // The side is chosen once, with the geometry of that moment (engage, the stand-on
    // action: never a turn to port for a vessel then on our port side), and held for the
    // encounter. Re-judging it as the geometry changes reverses a turn half made: turning
    // to port away from a vessel overtaking on our starboard quarter brings it past dead
    // astern onto our port side, and a side re-judged then sends us back to starboard,
    // across its bow.
    d.encounter = s->encounter;
    d.role = s->role;
    d.side = s->side;
    if (s->role == ColregRole::kGiveWay || s->role == ColregRole::kStandOnActing) {
      const bool astern = s->encounter == Encounter::kCrossingGiveWay;
      const Scalar side = static_cast<Scalar>(s->side);
      const Scalar held = s->alteration_rad;
      const Scalar cap = alteration_cap_rad(p_);
      // The alteration only grows: every search starts from the one held.
      const Scalar from = held > p_.min_alteration_rad ? held : p_.min_alteration_rad;
      bool sufficient = true;
      // The search runs only when it can change the alteration: not while the held course
      // still clears the target (it would return the held alteration), nor once it is at
      // the largest searched (one candidate, the held one, says whether it still clears).
      if (held > 0 &&
          alteration_clears(own, t, s->ref_course_rad + side * held, clearance, astern, p_)) {
        sufficient = true;
      } else if (held > 0 && held >= cap - Scalar(1e-6)) {
        sufficient = false;
      } else {
        s->alteration_rad = find_alteration(own, t, s->ref_course_rad, s->side, from, clearance,
                                            astern, p_, sufficient);
      }
      if (!sufficient && s->role == ColregRole::kStandOnActing &&
          s->encounter == Encounter::kCrossingStandOn) {
        s->alteration_rad = last_resort_alteration(own, t, s->ref_course_rad, from, clearance, p_);
        sufficient = alteration_clears(own, t, s->ref_course_rad + side * s->alteration_rad,
                                       clearance, astern, p_);
      }
      d.alteration_rad = s->alteration_rad;
      d.alteration_sufficient = sufficient;
      if (!sufficient) {
        ++diag_.insufficient;
        ++diag_.insufficient_now;
        if (!s->fell_short) ++diag_.insufficient_encounters;
        s->fell_short = true;
      }
      d.course_rad =
          wrap_two_pi(s->ref_course_rad + static_cast<Scalar>(s->side) * d.alteration_rad);
    }
    return d;
  }

  ColregParams p_;
  Scalar resume_course_rad_ = 0;  // of the step in progress
  std::array<Slot, static_cast<std::size_t>(Capacity)> slots_{};
  ColregDiagnostics diag_{};
};

}  // namespace usv::control
