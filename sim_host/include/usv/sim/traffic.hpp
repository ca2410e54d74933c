#pragma once
// Traffic vessels ([[traffic]]) as the simulated world sees them: where each one is at a
// time (constant velocity between legs, in closed form, so a run repeats bit for bit
// whatever the step), how close the USV's hull comes to its hull, the ITU-R M.1371
// reporting intervals its transponder keeps, and the encounter as judged afterwards from
// the trajectory (closest point, side, ahead or astern).
#include <cstdint>
#include <string>
#include <vector>

#include "usv/sim/scenario.hpp"

namespace usv::sim {

struct TrafficState {
  double x_m = 0.0;         // hull centre, east
  double y_m = 0.0;         // north
  double course_rad = 0.0;  // compass, true = heading (no drift modelled)
  double speed_mps = 0.0;
};

// Position and velocity of `v` at t_s >= 0. O(legs), cannot fail.
[[nodiscard]] TrafficState traffic_state(const TrafficSpec& v, double t_s) noexcept;

// Clearance from the USV's hull centre at (x_m, y_m) to the target's hull, a rectangle of
// length_m x beam_m centred on its position and aligned with its course: 0 on the hull's
// edge, negative inside. O(1).
[[nodiscard]] double traffic_clearance_m(const TrafficSpec& v, const TrafficState& s, double x_m,
                                         double y_m) noexcept;

// M.1371-5 table 1 (class A, SOTDMA) and table 2 (class B "CS"): seconds between position
// reports of a vessel at `speed_mps`, `turning` (changing course), with its navigational
// status.
//   class A at anchor or moored, <= 3 kn: 180 s (> 3 kn: 10 s)
//   class A under way: 0-14 kn 10 s (turning 3.33 s), 14-23 kn 6 s (2 s), > 23 kn 2 s
//   class B: > 2 kn 30 s, <= 2 kn 180 s
// O(1).
[[nodiscard]] double ais_position_interval_s(AisClassSpec c, TrafficNavStatus nav, double speed_mps,
                                             bool turning) noexcept;
// Static (and voyage) data, both classes: every 6 minutes.
inline constexpr double kAisStaticInterval_s = 360.0;
// A class A vessel counts as "changing course" for this long after a leg change.
inline constexpr double kAisTurningWindow_s = 30.0;

// One traffic vessel's encounter with the USV, from the trajectory rows (t, x, y, heading).
struct TrafficEncounter {
  double min_distance_m = 0.0;  // centre to centre
  double min_distance_t_s = 0.0;
  double min_clearance_m = 0.0;  // USV centre to the target's hull (traffic_clearance_m)
  // Relative bearing of the target from the USV's bow at the closest point, (-180, 180]
  // degrees, + = starboard; and of the USV from the target's bow.
  double target_bearing_at_cpa_deg = 0.0;
  double usv_bearing_from_target_at_cpa_deg = 0.0;
  // Where the USV first crossed the target's course line (the line through the target
  // along its course, at that instant) from one side to the other: "ahead", "astern", or
  // "none" when it never did (starting on the line and leaving it is no crossing).
  std::string crossed;
  // The largest alteration of the USV's heading to port (positive degrees) and to
  // starboard, relative to its heading at t = 0, before the closest point.
  double max_port_alteration_deg = 0.0;
  double max_starboard_alteration_deg = 0.0;
  // Encounter type from the geometry at t = 0 (COLREG sectors), for a vessel whose closest
  // approach, both holding their velocities of t = 0, is within kEncounterCpa_m: "head_on",
  // "crossing_starboard" (target on the USV's starboard side: the USV gives way),
  // "crossing_port" (the USV stands on), "overtaking" (the USV overtakes), "overtaken",
  // "none" (opening, or passing farther off).
  std::string encounter;
};

// A vessel that would pass farther off than this (both holding their velocities) is no
// encounter: ten times the 10 m a small USV keeps from small craft.
inline constexpr double kEncounterCpa_m = 100.0;

struct TrackPoint {
  double t_s = 0.0;
  double x_m = 0.0;
  double y_m = 0.0;
  double heading_rad = 0.0;
};

// The encounter of `v` along `track` (time-ordered). O(track). An empty track gives the
// default values.
[[nodiscard]] TrafficEncounter traffic_encounter(const TrafficSpec& v,
                                                 const std::vector<TrackPoint>& track);

}  // namespace usv::sim
