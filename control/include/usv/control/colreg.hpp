#pragma once
// The collision regulations (COLREG 1972, rules 8 and 13-17) for one power-driven vessel,
// ours, against other vessels: which encounter each one is, our role in it, the side to
// pass on and the course alteration to make. Decided per target when a risk of collision
// first appears and held until the target is past and clear, so the decision never flips
// between sides while the encounter lasts. Pure: no I/O, no heap, time passed in.
//
// The encounter types, the parameters and the geometry are in colreg_encounter.hpp, the
// alteration search in colreg_search.hpp; this header holds the decision and the tracker
// (the per-target state over time).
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
#include "usv/control/colreg_encounter.hpp"
#include "usv/control/colreg_search.hpp"
#include "usv/control/cpa.hpp"
#include "usv/control/scalar.hpp"

namespace usv::control {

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
  // Past the target on the way back to the route: course_rad is the return course, the
  // nearest to the way back that is no risk of collision with this target.
  bool returning = false;
  Cpa cpa;  // on our present velocity
  // The relative bearing and aspect (encounter_geometry) the side was chosen with: when the
  // encounter began, or when the stand-on vessel began to act. Zero without an encounter.
  // (Only then is it computed: held, the side is not judged again.)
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

// Per-target COLREG state over time (the hysteresis): up to Capacity targets, keyed by id.
// Context: one thread. Construction allocates nothing; step() allocates nothing.
// KeepHeldTrig: the sine and cosine of each target's held alteration course are kept from
// step to step (the decisions are the same bits either way; false is the reference the
// tests compare with).
template <int Capacity = 32, bool KeepHeldTrig = true>
class ColregTracker {
 public:
  static_assert(Capacity > 0, "capacity must be positive");

  // `params` must be valid (validate()); the tracker copies them.
  explicit ColregTracker(const ColregParams& params = ColregParams{}) noexcept : p_(params) {}

  // Decides for targets[0..n) at now_s (seconds, any origin, non-decreasing) into
  // out[0..n). A target not in this call's list is forgotten (its encounter released).
  // Cost: per target a CPA (two hypot) and its slot's lookup, O(1) while the targets keep
  // their places in the list from step to step, O(Capacity) otherwise; an atan2 when its
  // encounter begins or the stand-on vessel acts; plus, per giving-way or acting target,
  // one candidate evaluation while its held alteration still clears it or is the largest
  // searched (the held course's sine and cosine computed only when it changes), and one alteration
  // search (31 candidates with the defaults) otherwise: when the encounter begins, and when the
  // held course no longer clears. Failures: a target with a non-finite field is decided kNone and
  // counted; n beyond Capacity is decided without memory (engaged afresh each call) and counted in
  // table_full.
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
    step(now_s, own, targets, nullptr, n, out, resume_course_rad);
  }

  // The same with each target's CPA on our present velocity given: cpas[i] must be
  // compute_cpa(own.motion, targets[i].motion) (a caller that ranked the targets by it this
  // step has it), and the decisions are then the same bits as step()'s, without computing
  // it again (two hypot a target). cpas null: computed here.
  void step(Scalar now_s, const OwnVessel& own, const TrafficTarget* targets, const Cpa* cpas,
            int n, ColregDecision* out,
            Scalar resume_course_rad = std::numeric_limits<Scalar>::quiet_NaN()) noexcept {
    resume_course_rad_ = resume_course_rad;
    own_course_rad_ = wrap_two_pi(own.heading_rad);
    own_speed_known_ = false;
    for (Slot& s : slots_) s.seen = false;
    diag_.insufficient_now = 0;
    for (int i = 0; i < n; ++i) {
      const TrafficTarget& t = targets[i];
      decide(now_s, own, t, i, cpas != nullptr ? cpas[i] : compute_cpa(own.motion, t.motion),
             out[i]);
    }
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
    EncounterGeometry geometry{};  // the geometry `side` was chosen with
    Scalar ref_course_rad = 0;
    Scalar alteration_rad = 0;  // held: it only grows while the encounter lasts (rule 8)
    bool clearing = false;
    bool fell_short = false;  // a decision of this encounter did not clear the target
    Scalar clear_since_s = 0;
    // Past the target, on the way back: the course steered instead of the alteration, the
    // nearest to the way back that is no risk of collision with the target (return_course).
    bool returning = false;
    Scalar return_course_rad = 0;
    // The way round from the way back towards the alteration that the return searches
    // (+1 clockwise, -1 anticlockwise), chosen when the return begins and held: the way back
    // (a rejoin leg) swings from one side of the route to the other as the boat crosses it,
    // and a direction chosen afresh each time (the shorter arc) sent the return course
    // from west to east and back, the boat turning circles.
    int return_dir = 0;
    // Steering the way back itself: it is then left only when its DCPA falls under the
    // clearance, not under the engagement's engage_cpa_factor x clearance that let us onto
    // it (at the margin, turning onto the way back and off it again alternated every few
    // seconds: the relative geometry moves as the boat turns).
    bool on_way_back = false;
    // Past (the test of the range opening, above) since past_since_s: the return begins
    // only once that has held for clear_hold_s, when the alteration used to be released. Begun
    // at once, the turn back to port after a head-on passing started before the closest
    // approach, with the vessel still on our port bow.
    bool past = false;
    Scalar past_since_s = 0;
    Scalar way_back_since_s = 0;  // on the way back since
    // The held course last judged and its sine and cosine (KeepHeldTrig).
    detail::CourseTrig held_trig{};
  };

  // The slot of target `id`, the i-th of the step: first the slot the i-th target of the last
  // step had (the ranked list changes little from one step to the next), checked, so only
  // a slot holding `id` is ever taken from it (a used slot's id is unique: one is made only
  // when no used slot holds the id); else the search below.
  Slot* slot_for(std::uint32_t id, int i) noexcept {
    const bool hinted = i < Capacity;
    if (hinted) {
      const int h = hint_[static_cast<std::size_t>(i)];
      if (h >= 0) {
        Slot& s = slots_[static_cast<std::size_t>(h)];
        if (s.used && s.id == id) return &s;
      }
    }
    Slot* s = slot_for(id);
    if (hinted) {
      hint_[static_cast<std::size_t>(i)] = s != nullptr ? static_cast<int>(s - slots_.data()) : -1;
    }
    return s;
  }

  // detail::alteration_clears_at on the held course `course_rad` of slot s: with
  // KeepHeldTrig its sine and cosine computed only when it is not the course the slot last
  // judged (compared bit for bit). The held course stays the same from step to step while
  // its alteration still clears, and the same argument gives the same sine and cosine.
  bool held_course_clears(const OwnVessel& own, const TrafficTarget& t, Slot& s, Scalar course_rad,
                          Scalar clearance_m, bool astern) noexcept {
    if constexpr (KeepHeldTrig) {
      s.held_trig.at(course_rad);
      return detail::alteration_clears_sc(own, own_speed(own), t, s.held_trig.sin(),
                                          s.held_trig.cos(), clearance_m, astern, p_);
    } else {
      return detail::alteration_clears_at(own, own_speed(own), t, course_rad, clearance_m, astern,
                                          p_);
    }
  }

  // hypot(own velocity), once per step and only if asked for.
  Scalar own_speed(const OwnVessel& own) noexcept {
    if (!own_speed_known_) {
      own_speed_mps_ = std::hypot(own.motion.vx_mps, own.motion.vy_mps);
      own_speed_known_ = true;
    }
    return own_speed_mps_;
  }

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
    s.ref_course_rad = own_speed(own) > Scalar(0.05)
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

  // Into d (written in place: no copy of the decision). `cpa`: compute_cpa(own.motion,
  // t.motion) (step's).
  void decide(Scalar now_s, const OwnVessel& own, const TrafficTarget& t, int i, const Cpa& cpa,
              ColregDecision& d) noexcept {
    d = ColregDecision{};
    d.id = t.id;
    d.course_rad = own_course_rad_;
    if (!finite(t)) {
      ++diag_.invalid_targets;
      d.cpa.status = CpaStatus::kNonFinite;
      return;
    }
    const Scalar clearance = t.clearance_m > p_.min_cpa_m ? t.clearance_m : p_.min_cpa_m;
    d.cpa = cpa;
    Slot* s = slot_for(t.id, i);
    if (s == nullptr) {
      ++diag_.table_full;
      spare_ = Slot{};
      s = &spare_;
    }
    s->seen = true;
    // The geometry only where a side is chosen (here and at the stand-on action): no atan2
    // for the other targets, nor for an encounter held.
    if (s->encounter == Encounter::kNone) {
      if (collision_risk(d.cpa, clearance, p_)) {
        s->geometry = encounter_geometry(own, t);
        engage(*s, own, t, s->geometry);
      }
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
      // (The relative speed's hypot last: only when the rest does not decide.)
      bool clear = d.cpa.range_rate_mps > 0 && d.cpa.range_m > p_.clear_range_factor * clearance;
      if (!clear) {
        clear = d.cpa.range_m > clearance && !collision_risk(d.cpa, clearance, p_) &&
                std::hypot(t.motion.vx_mps - own.motion.vx_mps,
                           t.motion.vy_mps - own.motion.vy_mps) < kSteadyRelativeSpeed_mps;
      }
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
        const Scalar speed = own_speed(own);
        const Scalar along = tspeed > p_.stationary_speed_mps
                                 ? speed *
                                       (std::sin(s->ref_course_rad) * t.motion.vx_mps +
                                        std::cos(s->ref_course_rad) * t.motion.vy_mps) /
                                       tspeed
                                 : speed;
        clear = astern || (tspeed > p_.stationary_speed_mps && along <= tspeed);
      }
      // Altering: not released while the course steered after the release
      // (resume_course_rad, else the course we had) would be a risk of collision again (the
      // stand-on vessel that turned away from a vessel on its port side at equal speed has
      // it abeam, opening, long before the target has crossed ahead of its route; the rejoin
      // leg after a starboard alteration points back towards it).
      //
      // While that way back is a risk, the course steered is the nearest to it that is not,
      // between it and the alteration (return_course): the return begins once the target
      // has been past for clear_hold_s (when the alteration used to be released), and
      // passes it at the clearance (astern of it, or ahead at the clearance) instead of
      // holding the alteration until the way back's closest approach leaves the engagement
      // horizon and then crossing its track close ahead of it (usv-sim: 9 of the review's
      // 92 runs missed their goal that way and now reach it). Once begun, the return lasts
      // while such a course exists (turning back closes the range on the target passed,
      // which the test above would read as not clear).
      const bool altering =
          s->role == ColregRole::kGiveWay || s->role == ColregRole::kStandOnActing;
      if (!clear) {
        s->past = false;
      } else if (!s->past) {
        s->past = true;
        s->past_since_s = now_s;
      }
      const bool past_held = s->past && now_s - s->past_since_s >= p_.clear_hold_s;
      if (altering && !past_held && !s->returning) clear = false;  // the alteration is held
      if (altering && (past_held || s->returning)) {
        const Scalar back_course =
            std::isfinite(resume_course_rad_) ? resume_course_rad_ : s->ref_course_rad;
        const Scalar avoid = s->ref_course_rad + static_cast<Scalar>(s->side) * s->alteration_rad;
        if (!s->returning) s->return_dir = wrap_pi(avoid - back_course) < 0 ? -1 : +1;
        const Scalar factor = s->on_way_back ? Scalar(1) : p_.engage_cpa_factor;
        const bool was_on_way_back = s->on_way_back;
        s->on_way_back = !way_back_risk(own, t, back_course, clearance, factor);
        // On it from the first step of the return: counted from being past.
        if (s->on_way_back && !was_on_way_back)
          s->way_back_since_s = s->returning ? now_s : s->past_since_s;
        if (s->on_way_back) {
          // Released once our own motion is no risk either (still turning onto the way
          // back, the bow can sweep across the target), clear_hold_s after the later of
          // being past and being on the way back: a way back clear from the start is
          // released when the alteration used to be.
          clear = !collision_risk(d.cpa, clearance, p_);
          if (clear && !s->clearing) {
            s->clearing = true;
            s->clear_since_s =
                s->past_since_s > s->way_back_since_s ? s->past_since_s : s->way_back_since_s;
          }
          s->returning = true;
          s->return_course_rad = wrap_two_pi(back_course);
        } else {
          clear = false;
          const Scalar c = return_course(own, t, back_course, avoid, s->return_dir, clearance, p_);
          s->returning = std::isfinite(c);
          if (s->returning) s->return_course_rad = c;
        }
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
      // 17(c): to starboard for a vessel on our port side; from an overtaker, to the side
      // whose alterations pass it better (overtaker_action_side). Judged by the bearing it
      // has now, a vessel close astern bears on either quarter as our heading wanders (the
      // MPC's own avoidance of its domain turns us), and the action went to starboard across
      // the bow of one passing to starboard (usv-sim: hulls 2.7 m into each other).
      s->geometry = encounter_geometry(own, t);
      s->side = s->geometry.relative_bearing_rad > p_.side_deadband_rad ? -1 : +1;
      if (s->encounter == Encounter::kBeingOvertaken)
        s->side = overtaker_action_side(own, t, s->ref_course_rad, clearance, p_);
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
    d.geometry = s->geometry;
    if (s->returning &&
        (s->role == ColregRole::kGiveWay || s->role == ColregRole::kStandOnActing)) {
      d.alteration_rad = s->alteration_rad;
      d.alteration_sufficient = true;  // the return course is no risk by its choice
      d.returning = true;
      d.course_rad = s->return_course_rad;
    } else if (s->role == ColregRole::kGiveWay || s->role == ColregRole::kStandOnActing) {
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
          held_course_clears(own, t, *s, s->ref_course_rad + side * held, clearance, astern)) {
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
        sufficient = detail::alteration_clears_at(own, own_speed(own), t,
                                                  s->ref_course_rad + side * s->alteration_rad,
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
  }

  ColregParams p_;
  Scalar resume_course_rad_ = 0;  // of the step in progress
  Scalar own_course_rad_ = 0;     // wrap_two_pi(own.heading_rad) of the step in progress
  Scalar own_speed_mps_ = 0;      // own_speed() of the step in progress, once known
  bool own_speed_known_ = false;
  std::array<Slot, static_cast<std::size_t>(Capacity)> slots_{};
  // hint_[i]: the slot the i-th target of the last step had (-1: none); a guess, checked.
  std::array<int, static_cast<std::size_t>(Capacity)> hint_ = make_hints();
  Slot spare_{};  // a target decided without memory (no free slot), afresh each time

  static constexpr std::array<int, static_cast<std::size_t>(Capacity)> make_hints() noexcept {
    std::array<int, static_cast<std::size_t>(Capacity)> h{};
    for (int& x : h) x = -1;
    return h;
  }
  ColregDiagnostics diag_{};
};

// The course to steer when more than one encounter is in force: decisions[first]'s course
// (the caller's choice: the highest-ranked encounter that asks us to alter) when it clears
// every engaged target, else the course steered last tick (`held_rad`, NaN: none) when that
// does, else the course nearest to decisions[first]'s that does, else the one that passes
// the targets best. Alone, each decision clears only its own target, and two can ask for
// opposite turns: a head-on vessel (starboard) met while overtaking one on our starboard
// bow (port); the higher-ranked course alone ran into the other vessel (usv-sim, generated
// two-vessel encounters: hulls 2.9 m into each other).
//
// A candidate (decisions[first]'s course +- k alteration_step_rad, up to kMaxAlterationRad
// each way) must respect the side of every decision that alters for a head-on or crossing
// encounter: no turn to port of the course we had when it began (rules 14, 15 and 17(c)).
// Overtaking, being overtaken and stationary allow either side, and a decision holding our
// course sets none (its reference would be our heading, and a side judged from the heading
// ratchets: the course crept to starboard tick by tick, round in circles), nor does one on
// its way back (returning). A candidate clears a target we alter for as alteration_clears
// does (behind a crossing give-way target); one we hold for, when it passes it at the
// clearance or its closest approach is beyond engage_tcpa_s. Among candidates clearing all, the one
// nearest to decisions[first]'s course (starboard first); when none does, the one whose smallest
// DCPA over the targets, as a share of each one's clearance, is largest (ties within 1 % to the
// nearer).
//
// The held course also keeps the course from hopping between near-equal candidates as the
// geometry moves, and keeps a decision that becomes first from being taken blind: it was
// kept up to date for a course we did not steer (its alteration grown to the cap while we
// steered another's), and taken at once it ran across the bow of the vessel we were
// overtaking, 4 m off. So with one encounter engaged: its decision's course when it is the
// course steered last (or none was: the tracker's search and last resort judge a single
// encounter), or when it clears its target; else the held course if that does, else the
// search below (the decision's last resort, from an alteration grown while we steered
// another course, held us at 170 deg onto a slow vessel's track: hulls 2.2 m into each
// other).
//
// `judge_first` false judges the held course before decisions[first]'s and keeps it when it
// is allowed and clears (the caller goes back to the decision's own now and then: a pass
// over every engaged target is not free), and `search` false skips the search (the caller runs it
// now and then: it is the dear part); when neither course judged clears, the held one (if allowed,
// else the first decision's) is returned. `all_clear`: whether the course returned clears every
// engaged target. `first` out of range gives own.heading_rad. Cost: the sides (no trigonometry),
// then one pass over the engaged targets for the course (about 35 flops each), a second for the
// held course; a search, up to 69 candidates, each a pass that stops at a failing target once the
// candidate cannot be the best (16 targets: at most about 40 k flops). Cannot fail; non-finite
// input gives the first decision's course.
[[nodiscard]] inline Scalar joint_avoidance_course(const OwnVessel& own,
                                                   const TrafficTarget* targets,
                                                   const ColregDecision* decisions, int n,
                                                   int first, Scalar held_rad, bool judge_first,
                                                   bool search, const ColregParams& p,
                                                   bool& all_clear) noexcept {
  all_clear = true;
  if (first < 0 || first >= n) return own.heading_rad;
  const Scalar base = decisions[first].course_rad;
  int engaged = 0;
  for (int i = 0; i < n; ++i) engaged += decisions[i].encounter != Encounter::kNone ? 1 : 0;
  const bool changed = std::isfinite(held_rad) && !same_bits(held_rad, base);
  if (engaged < 2 && !changed) return base;
  const Scalar speed = std::hypot(own.motion.vx_mps, own.motion.vy_mps);
  // Whether `course` respects every side asked (no CPA: cheap, so first).
  const auto allowed = [&](Scalar course) {
    for (int i = 0; i < n; ++i) {
      const ColregDecision& d = decisions[i];
      if (d.encounter != Encounter::kHeadOn && d.encounter != Encounter::kCrossingGiveWay &&
          d.encounter != Encounter::kCrossingStandOn)
        continue;
      if (!(d.role == ColregRole::kGiveWay || d.role == ColregRole::kStandOnActing) || d.returning)
        continue;
      // From the course we had when the encounter began.
      const Scalar ref = d.course_rad - static_cast<Scalar>(d.side) * d.alteration_rad;
      if (wrap_pi(course - ref) < Scalar(-1e-6)) return false;
    }
    return true;
  };
  // Whether `course` clears every engaged target, and its smallest DCPA as a share of each
  // one's clearance; the pass stops at a target it fails once that share is at or below
  // `bound` (it can then be neither chosen nor the best).
  const auto judge = [&](Scalar course, Scalar bound, Scalar& worst_share) {
    worst_share = std::numeric_limits<Scalar>::infinity();
    bool clears = true;
    const Scalar s = std::sin(course), c = std::cos(course);
    for (int i = 0; i < n; ++i) {
      const ColregDecision& d = decisions[i];
      if (d.encounter == Encounter::kNone) continue;
      const TrafficTarget& t = targets[i];
      const bool alters = d.role == ColregRole::kGiveWay || d.role == ColregRole::kStandOnActing;
      const Scalar clearance = t.clearance_m > p.min_cpa_m ? t.clearance_m : p.min_cpa_m;
      // Judging a course alone (no bound), a target we alter for needs no share.
      if (alters && !std::isfinite(bound)) {
        if (!detail::alteration_clears_sc(own, speed, t, s, c, clearance,
                                          d.encounter == Encounter::kCrossingGiveWay, p))
          return false;
        continue;
      }
      MovingPoint m = own.motion;
      m.vx_mps = speed * s;
      m.vy_mps = speed * c;
      const Cpa cpa = detail::closest_approach(m, t.motion);
      const Scalar share = cpa.status == CpaStatus::kOk ? cpa.dcpa_m / clearance : Scalar(0);
      if (share < worst_share) worst_share = share;
      const bool ok =
          alters ? detail::alteration_clears_sc(own, speed, t, s, c, clearance,
                                                d.encounter == Encounter::kCrossingGiveWay, p)
                 : share >= Scalar(1) || cpa.tcpa_s > p.engage_tcpa_s;
      if (!ok) clears = false;
      if (!clears && worst_share <= bound) return false;
    }
    return clears;
  };
  const Scalar inf = std::numeric_limits<Scalar>::infinity();
  Scalar share = 0;
  if (!std::isfinite(base)) return base;
  const bool held_allowed = std::isfinite(held_rad) && allowed(held_rad);
  if (!judge_first && held_allowed && judge(held_rad, inf, share)) return held_rad;
  if (allowed(base) && judge(base, inf, share)) return base;
  if (judge_first && held_allowed && judge(held_rad, inf, share)) return held_rad;
  if (!search) {
    all_clear = false;
    return held_allowed ? held_rad : base;
  }
  Scalar best = held_allowed ? held_rad : base, best_share = -1;
  for (Scalar a = p.alteration_step_rad; a <= kMaxAlterationRad + Scalar(1e-6);
       a += p.alteration_step_rad) {
    for (const Scalar side : {Scalar(1), Scalar(-1)}) {
      const Scalar course = wrap_two_pi(base + side * a);
      if (!allowed(course)) continue;
      if (judge(course, best_share + Scalar(0.01), share)) return course;
      if (share > best_share + Scalar(0.01)) {
        best_share = share;
        best = course;
      }
    }
  }
  all_clear = false;
  return best;
}

}  // namespace usv::control
