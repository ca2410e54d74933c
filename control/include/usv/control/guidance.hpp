#pragma once
// Serret-Frenet guidance on a Route: projection on the active leg (closest point, path
// angle psi_SF as a compass angle, signed cross-track error, heading error
// psi_bar = wrap_pi(psi - psi_SF)), leg switching and arrival. Conventions in angles.hpp:
// e > 0 when the vessel is to starboard of the track, so e' = w sin(psi_bar) holds.
#include <cmath>
#include <cstdint>

#include "usv/control/angles.hpp"
#include "usv/control/route.hpp"
#include "usv/control/scalar.hpp"

namespace usv::control {

struct GuidanceParams {
  // Switch to the next leg when this close to the active leg's end (m, >= 0). The other
  // switching condition (the along-track distance exceeds the leg length) catches a vessel
  // that passes the waypoint wide.
  Scalar acceptance_radius_m = Scalar(3.0);
  // Arrival at the last waypoint: within this radius (m, > 0) or past the end of the last leg.
  Scalar arrival_radius_m = Scalar(2.0);
};

// The Serret-Frenet frame of the vessel on one leg.
struct PathFrame {
  Scalar psi_sf_rad = 0;                    // path angle, compass, [0, 2 pi)
  Scalar xte_m = 0;                         // signed cross-track error e (+ = vessel to starboard)
  Scalar along_m = 0;                       // along-track distance from the leg start
  Scalar heading_error_rad = 0;             // psi_bar = wrap_pi(psi - psi_SF), (-pi, pi]
  Scalar closest_x_m = 0, closest_y_m = 0;  // the SF origin X_d on the (extended) leg
};

// Projects (x, y, heading) on leg `l` (the leg extended as a line at both ends). Cost: one
// atan2, one fmod. No failure modes (finite input gives finite output).
[[nodiscard]] inline PathFrame project_on_leg(const Leg& l, Scalar x_m, Scalar y_m,
                                              Scalar heading_rad) noexcept {
  PathFrame f;
  const Scalar dx = x_m - l.x0_m, dy = y_m - l.y0_m;
  f.along_m = dx * l.tx + dy * l.ty;
  // Starboard normal of the tangent (tx, ty) is (ty, -tx): heading + 90 deg.
  f.xte_m = dx * l.ty - dy * l.tx;
  f.psi_sf_rad = wrap_two_pi(std::atan2(l.tx, l.ty));
  f.heading_error_rad = wrap_pi(heading_rad - f.psi_sf_rad);
  f.closest_x_m = l.x0_m + f.along_m * l.tx;
  f.closest_y_m = l.y0_m + f.along_m * l.ty;
  return f;
}

enum class GuidanceStatus : std::uint8_t {
  kOk = 0,
  kNoRoute,    // no route set
  kNonFinite,  // position or heading not finite
  kBadParams,  // negative acceptance radius or non-positive arrival radius
};

struct GuidanceState {
  PathFrame frame{};
  Leg leg{};
  int leg_index = 0;
  Scalar dist_to_leg_end_m = 0;  // from the vessel to the active leg's end (0 for a line)
  bool leg_changed = false;      // the active leg changed in this update
  bool arrived = false;          // latched once the last waypoint is reached
};

class Guidance {
 public:
  // Cost: trivial. Fails (params kept) if acceptance < 0 or arrival <= 0 or non-finite.
  [[nodiscard]] GuidanceStatus set_params(const GuidanceParams& p) noexcept {
    if (!(p.acceptance_radius_m >= Scalar(0)) || !(p.arrival_radius_m > Scalar(0)) ||
        !std::isfinite(p.acceptance_radius_m) || !std::isfinite(p.arrival_radius_m))
      return GuidanceStatus::kBadParams;
    params_ = p;
    return GuidanceStatus::kOk;
  }

  // New waypoint route; starts on leg 0, not arrived. Cost: O(count). Previous route kept on
  // failure.
  [[nodiscard]] RouteStatus set_route(const Waypoint* wps, int count) noexcept {
    const RouteStatus s = route_.set(wps, count);
    if (s == RouteStatus::kOk) restart();
    return s;
  }
  // Virtual straight line for HEADING_HOLD (never switches, never arrives).
  [[nodiscard]] RouteStatus set_line(Scalar x_m, Scalar y_m, Scalar heading_rad) noexcept {
    const RouteStatus s = route_.set_line(x_m, y_m, heading_rad);
    if (s == RouteStatus::kOk) restart();
    return s;
  }
  // Back to leg 0 and not arrived; the route is kept.
  void restart() noexcept {
    leg_ = 0;
    arrived_ = false;
  }
  // On leg `leg` (clamped to the route's legs) and not arrived: a route taken up again where
  // it was left (after an avoidance leg). Cost: O(1).
  void resume_at(int leg) noexcept {
    restart();
    const int last = route_.leg_count() - 1;
    leg_ = leg < 0 ? 0 : (leg > last ? (last < 0 ? 0 : last) : leg);
  }
  void clear() noexcept {
    route_.clear();
    restart();
  }

  // One guidance update: projects on the active leg and switches legs while the vessel is
  // within the acceptance radius of the leg end or past it (at most leg_count() switches per
  // call; several in one call when waypoints are closer than the acceptance radius). On the
  // last leg, arrival is latched within the arrival radius or past the end; after arrival the
  // last leg stays active (its extension is tracked). Cost: O(1) per leg switched, a few trig
  // calls. Fails (out untouched) without a route or on non-finite input.
  [[nodiscard]] GuidanceStatus update(Scalar x_m, Scalar y_m, Scalar heading_rad,
                                      GuidanceState& out) noexcept {
    if (route_.empty()) return GuidanceStatus::kNoRoute;
    if (!std::isfinite(x_m) || !std::isfinite(y_m) || !std::isfinite(heading_rad))
      return GuidanceStatus::kNonFinite;
    const int last = route_.leg_count() - 1;
    bool changed = false;
    Leg l = route_.leg(leg_);
    PathFrame f = project_on_leg(l, x_m, y_m, heading_rad);
    Scalar dist_end = l.endless ? Scalar(0) : end_distance(l, x_m, y_m);
    while (!l.endless && leg_ < last &&
           (dist_end <= params_.acceptance_radius_m || f.along_m >= l.length_m)) {
      ++leg_;
      changed = true;
      l = route_.leg(leg_);
      f = project_on_leg(l, x_m, y_m, heading_rad);
      dist_end = end_distance(l, x_m, y_m);
    }
    if (!l.endless && leg_ == last &&
        (dist_end <= params_.arrival_radius_m || f.along_m >= l.length_m))
      arrived_ = true;
    out.frame = f;
    out.leg = l;
    out.leg_index = leg_;
    out.dist_to_leg_end_m = dist_end;
    out.leg_changed = changed;
    out.arrived = arrived_;
    return GuidanceStatus::kOk;
  }

  [[nodiscard]] const Route& route() const noexcept { return route_; }
  [[nodiscard]] int active_leg() const noexcept { return leg_; }
  [[nodiscard]] bool arrived() const noexcept { return arrived_; }
  [[nodiscard]] const GuidanceParams& params() const noexcept { return params_; }

 private:
  static Scalar end_distance(const Leg& l, Scalar x_m, Scalar y_m) noexcept {
    return std::hypot(x_m - (l.x0_m + l.length_m * l.tx), y_m - (l.y0_m + l.length_m * l.ty));
  }

  Route route_{};
  GuidanceParams params_{};
  int leg_ = 0;
  bool arrived_ = false;
};

}  // namespace usv::control
