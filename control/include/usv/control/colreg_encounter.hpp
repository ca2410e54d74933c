#pragma once
// The collision regulations (COLREG 1972, rules 13-17): the encounter types and roles, the
// parameters of the COLREG unit, and the encounter as the geometry makes it, pure
// functions of one moment (the tracker in colreg.hpp holds the decisions over time). No
// I/O, no heap.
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
#include <cmath>
#include <cstdint>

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

}  // namespace usv::control
