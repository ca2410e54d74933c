#include "usv/sim/traffic.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "usv/control/angles.hpp"

namespace usv::sim {

namespace {
constexpr double kKnot_mps = 1852.0 / 3600.0;

double wrap_deg(double rad) noexcept { return control::rad_to_deg(control::wrap_pi(rad)); }

// Bearing of (tx, ty) seen from (ox, oy) relative to heading h: (-pi, pi], + starboard.
double relative_bearing(double ox, double oy, double h, double tx, double ty) noexcept {
  return control::wrap_pi(std::atan2(tx - ox, ty - oy) - h);
}
}  // namespace

TrafficState traffic_state(const TrafficSpec& v, double t_s) noexcept {
  TrafficState s;
  s.x_m = v.x_m;
  s.y_m = v.y_m;
  s.course_rad = v.course_rad;
  s.speed_mps = v.speed_mps;
  double from = 0.0;
  for (const TrafficLeg& leg : v.legs) {
    if (leg.t_s > t_s) break;
    const double dt = leg.t_s - from;
    s.x_m += s.speed_mps * std::sin(s.course_rad) * dt;
    s.y_m += s.speed_mps * std::cos(s.course_rad) * dt;
    s.course_rad = leg.course_rad;
    s.speed_mps = leg.speed_mps;
    from = leg.t_s;
  }
  const double dt = t_s - from;
  s.x_m += s.speed_mps * std::sin(s.course_rad) * dt;
  s.y_m += s.speed_mps * std::cos(s.course_rad) * dt;
  return s;
}

double traffic_clearance_m(const TrafficSpec& v, const TrafficState& s, double x_m,
                           double y_m) noexcept {
  const double dx = x_m - s.x_m;
  const double dy = y_m - s.y_m;
  const double along = dx * std::sin(s.course_rad) + dy * std::cos(s.course_rad);
  const double across = dx * std::cos(s.course_rad) - dy * std::sin(s.course_rad);
  const double ea = std::fabs(along) - 0.5 * v.length_m;
  const double ec = std::fabs(across) - 0.5 * v.beam_m;
  if (ea <= 0.0 && ec <= 0.0) return std::max(ea, ec);  // inside: distance to the nearest side
  return std::hypot(std::max(ea, 0.0), std::max(ec, 0.0));
}

double ais_position_interval_s(AisClassSpec c, TrafficNavStatus nav, double speed_mps,
                               bool turning) noexcept {
  const double kn = speed_mps / kKnot_mps;
  if (c == AisClassSpec::kB) return kn > 2.0 ? 30.0 : 180.0;
  if (nav != TrafficNavStatus::kUnderWay) return kn > 3.0 ? 10.0 : 180.0;
  if (kn > 23.0) return 2.0;
  if (kn > 14.0) return turning ? 2.0 : 6.0;
  return turning ? 10.0 / 3.0 : 10.0;
}

TrafficEncounter traffic_encounter(const TrafficSpec& v, const std::vector<TrackPoint>& track) {
  TrafficEncounter e;
  e.crossed = "none";
  e.encounter = "none";
  if (track.empty()) return e;
  e.min_distance_m = std::numeric_limits<double>::infinity();
  e.min_clearance_m = std::numeric_limits<double>::infinity();
  // The side of the target's course line the USV was last seen on (+1 starboard of the
  // target, -1 port, 0 not yet off the line): a crossing is a change from one side to the
  // other, not a start on the line or a departure from it.
  int side = 0;
  bool crossed = false;
  for (const TrackPoint& p : track) {
    const TrafficState s = traffic_state(v, p.t_s);
    const double d = std::hypot(p.x_m - s.x_m, p.y_m - s.y_m);
    e.min_clearance_m = std::min(e.min_clearance_m, traffic_clearance_m(v, s, p.x_m, p.y_m));
    if (d < e.min_distance_m) {
      e.min_distance_m = d;
      e.min_distance_t_s = p.t_s;
      e.target_bearing_at_cpa_deg =
          control::rad_to_deg(relative_bearing(p.x_m, p.y_m, p.heading_rad, s.x_m, s.y_m));
      e.usv_bearing_from_target_at_cpa_deg =
          control::rad_to_deg(relative_bearing(s.x_m, s.y_m, s.course_rad, p.x_m, p.y_m));
    }
    const double dx = p.x_m - s.x_m;
    const double dy = p.y_m - s.y_m;
    const double lateral = dx * std::cos(s.course_rad) - dy * std::sin(s.course_rad);
    const int now_side = lateral > 0.0 ? 1 : (lateral < 0.0 ? -1 : 0);
    if (!crossed && now_side != 0 && side != 0 && now_side != side) {
      const double along = dx * std::sin(s.course_rad) + dy * std::cos(s.course_rad);
      e.crossed = along > 0.0 ? "ahead" : "astern";
      crossed = true;
    }
    if (now_side != 0) side = now_side;
  }
  const double h0 = track.front().heading_rad;
  for (const TrackPoint& p : track) {
    if (p.t_s > e.min_distance_t_s) break;
    const double alt = wrap_deg(p.heading_rad - h0);
    e.max_starboard_alteration_deg = std::max(e.max_starboard_alteration_deg, alt);
    e.max_port_alteration_deg = std::max(e.max_port_alteration_deg, -alt);
  }
  // The encounter as the geometry at t = 0 makes it (the USV's velocity from its first
  // two points, or its heading at 2 m/s when there is one point only).
  const TrackPoint& a = track.front();
  double uvx = 2.0 * std::sin(a.heading_rad);
  double uvy = 2.0 * std::cos(a.heading_rad);
  if (track.size() > 1 && track[1].t_s > a.t_s) {
    uvx = (track[1].x_m - a.x_m) / (track[1].t_s - a.t_s);
    uvy = (track[1].y_m - a.y_m) / (track[1].t_s - a.t_s);
  }
  const TrafficState s = traffic_state(v, a.t_s);
  const double tvx = s.speed_mps * std::sin(s.course_rad);
  const double tvy = s.speed_mps * std::cos(s.course_rad);
  const double rx = s.x_m - a.x_m;
  const double ry = s.y_m - a.y_m;
  const double rvx = tvx - uvx;
  const double rvy = tvy - uvy;
  const double closing = -(rx * rvx + ry * rvy);  // > 0: the range shrinks
  const double rb =
      control::rad_to_deg(relative_bearing(a.x_m, a.y_m, a.heading_rad, s.x_m, s.y_m));
  const double rbu =
      control::rad_to_deg(relative_bearing(s.x_m, s.y_m, s.course_rad, a.x_m, a.y_m));
  const double usv_speed = std::hypot(uvx, uvy);
  // Closest approach if both held their velocities of t = 0.
  const double rv2 = rvx * rvx + rvy * rvy;
  const double t_cpa = rv2 > 0.0 ? closing / rv2 : 0.0;
  const double cpa0 = std::hypot(rx + rvx * t_cpa, ry + rvy * t_cpa);
  if (closing <= 0.0 || cpa0 > kEncounterCpa_m) {
    e.encounter = "none";
  } else if (std::fabs(rb) <= 10.0 && std::fabs(rbu) <= 10.0) {
    e.encounter = "head_on";  // rule 14: each sees the other ahead
  } else if (std::fabs(rbu) > 112.5 && usv_speed > s.speed_mps) {
    e.encounter = "overtaking";  // rule 13: the USV comes up from abaft the target's beam
  } else if (std::fabs(rb) > 112.5 && s.speed_mps > usv_speed) {
    e.encounter = "overtaken";
  } else if (rb > 0.0) {
    e.encounter = "crossing_starboard";  // rule 15: the USV gives way
  } else {
    e.encounter = "crossing_port";  // rule 17: the USV stands on
  }
  return e;
}

}  // namespace usv::sim
