#pragma once
// A route: up to kMaxWaypoints waypoints in the local frame (x east, y north, m), joined
// by straight legs; or a single endless virtual line (HEADING_HOLD: from a point along a
// commanded compass heading). Fixed storage, validated once when set, no heap.
#include <array>
#include <cmath>
#include <cstdint>

#include "usv/control/angles.hpp"
#include "usv/control/scalar.hpp"

namespace usv::control {

inline constexpr int kMaxWaypoints = 64;
// Two consecutive waypoints closer than this give no direction: rejected.
inline constexpr Scalar kMinLegLength_m = Scalar(0.01);

struct Waypoint {
  Scalar x_m = 0;  // east
  Scalar y_m = 0;  // north
};

enum class RouteStatus : std::uint8_t {
  kOk = 0,
  kTooFewWaypoints,    // fewer than 2 (a go-to needs the start point as the first one)
  kTooManyWaypoints,   // more than kMaxWaypoints
  kDuplicateWaypoint,  // two consecutive waypoints closer than kMinLegLength_m
  kNonFinite,          // a NaN or infinite coordinate or heading
};

[[nodiscard]] constexpr const char* to_string(RouteStatus s) noexcept {
  switch (s) {
    case RouteStatus::kOk:
      return "ok";
    case RouteStatus::kTooFewWaypoints:
      return "route needs at least 2 waypoints";
    case RouteStatus::kTooManyWaypoints:
      return "route has more than kMaxWaypoints waypoints";
    case RouteStatus::kDuplicateWaypoint:
      return "two consecutive waypoints coincide";
    case RouteStatus::kNonFinite:
      return "non-finite coordinate";
  }
  return "unknown";
}

// One straight leg: start point, unit tangent (east, north), length (infinite for a line).
struct Leg {
  Scalar x0_m = 0, y0_m = 0;
  Scalar tx = 0, ty = 1;  // unit tangent; path angle psi_SF = atan2(tx, ty) (compass)
  Scalar length_m = 0;
  bool endless = false;
};

class Route {
 public:
  // Replaces the route by `count` waypoints (legs i -> i+1). Cost: O(count). On failure the
  // previous route is kept unchanged.
  [[nodiscard]] RouteStatus set(const Waypoint* wps, int count) noexcept {
    if (wps == nullptr || count < 2) return RouteStatus::kTooFewWaypoints;
    if (count > kMaxWaypoints) return RouteStatus::kTooManyWaypoints;
    for (int i = 0; i < count; ++i)
      if (!std::isfinite(wps[i].x_m) || !std::isfinite(wps[i].y_m)) return RouteStatus::kNonFinite;
    for (int i = 0; i + 1 < count; ++i) {
      const Scalar dx = wps[i + 1].x_m - wps[i].x_m, dy = wps[i + 1].y_m - wps[i].y_m;
      if (!(std::hypot(dx, dy) >= kMinLegLength_m)) return RouteStatus::kDuplicateWaypoint;
    }
    for (int i = 0; i < count; ++i) wps_[static_cast<std::size_t>(i)] = wps[i];
    count_ = count;
    line_ = false;
    return RouteStatus::kOk;
  }

  // Replaces the route by an endless line from (x, y) along compass heading `heading_rad`
  // (HEADING_HOLD). Cost: 2 trig calls. Fails on non-finite input (route kept).
  [[nodiscard]] RouteStatus set_line(Scalar x_m, Scalar y_m, Scalar heading_rad) noexcept {
    if (!std::isfinite(x_m) || !std::isfinite(y_m) || !std::isfinite(heading_rad))
      return RouteStatus::kNonFinite;
    wps_[0] = Waypoint{x_m, y_m};
    line_heading_rad_ = wrap_two_pi(heading_rad);
    wps_[1] =
        Waypoint{x_m + east_component(line_heading_rad_), y_m + north_component(line_heading_rad_)};
    count_ = 2;
    line_ = true;
    return RouteStatus::kOk;
  }

  void clear() noexcept { count_ = 0, line_ = false; }

  [[nodiscard]] bool empty() const noexcept { return count_ < 2; }
  [[nodiscard]] bool is_line() const noexcept { return line_; }
  [[nodiscard]] int waypoint_count() const noexcept { return count_; }
  [[nodiscard]] int leg_count() const noexcept { return count_ < 2 ? 0 : count_ - 1; }
  [[nodiscard]] const Waypoint& waypoint(int i) const noexcept {
    return wps_[static_cast<std::size_t>(i)];
  }

  // Leg i (0 <= i < leg_count()). Cost: one sqrt. Precondition: valid index, route set.
  [[nodiscard]] Leg leg(int i) const noexcept {
    const Waypoint& a = waypoint(i);
    const Waypoint& b = waypoint(i + 1);
    Leg l;
    l.x0_m = a.x_m;
    l.y0_m = a.y_m;
    if (line_) {
      l.tx = east_component(line_heading_rad_);
      l.ty = north_component(line_heading_rad_);
      l.length_m = Scalar(0);
      l.endless = true;
      return l;
    }
    const Scalar dx = b.x_m - a.x_m, dy = b.y_m - a.y_m;
    const Scalar len = std::hypot(dx, dy);
    l.tx = dx / len;
    l.ty = dy / len;
    l.length_m = len;
    return l;
  }

 private:
  std::array<Waypoint, kMaxWaypoints> wps_{};
  int count_ = 0;
  bool line_ = false;
  Scalar line_heading_rad_ = 0;
};

}  // namespace usv::control
