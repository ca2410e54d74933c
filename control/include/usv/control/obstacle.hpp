#pragma once
// Circular obstacles (the paper's risk areas C_obs, section 3.1) with a constant-velocity
// prediction, and their validation. No heap.
#include <cmath>
#include <cstdint>

#include "usv/control/scalar.hpp"

namespace usv::control {

inline constexpr int kMaxObstacles = 16;

struct Obstacle {
  // Identifies the obstacle across ticks: the side chosen to pass it is remembered per id
  // (a new id, or an id that disappears, starts afresh).
  std::uint32_t id = 0;
  Scalar x_m = 0, y_m = 0;        // centre now, local frame (east, north)
  Scalar radius_m = 1;            // a (> 0)
  Scalar vx_mps = 0, vy_mps = 0;  // ground velocity (east, north)
  Scalar lambda0 = 5;             // safety coefficient: influence distance d0 = lambda0 * a
  Scalar eta = 10;                // repulsive potential gain (>= 0)
  // The side to pass it on when it engages, decided elsewhere (the COLREG decision of an AIS
  // target): 0 = free (the side rule's choose_side), +1 = alter to starboard (it passes on
  // our port side), -1 = to port. Any other value counts by its sign. While it is non-zero
  // it overrides the side held for the obstacle, so a decision that changes (a stand-on
  // vessel starting to act) is followed.
  std::int8_t side_hint = 0;
};

enum class ObstacleStatus : std::uint8_t {
  kOk = 0,
  kNonFinite,  // a NaN or infinite field
  kRadiusNotPositive,
  kLambdaNotPositive,
  kEtaNegative,
};

[[nodiscard]] constexpr const char* to_string(ObstacleStatus s) noexcept {
  switch (s) {
    case ObstacleStatus::kOk:
      return "ok";
    case ObstacleStatus::kNonFinite:
      return "obstacle field not finite";
    case ObstacleStatus::kRadiusNotPositive:
      return "obstacle radius <= 0";
    case ObstacleStatus::kLambdaNotPositive:
      return "obstacle lambda0 <= 0";
    case ObstacleStatus::kEtaNegative:
      return "obstacle eta < 0";
  }
  return "unknown";
}

// Cost: a few compares. Returns the first problem found.
[[nodiscard]] inline ObstacleStatus validate(const Obstacle& o) noexcept {
  if (!std::isfinite(o.x_m) || !std::isfinite(o.y_m) || !std::isfinite(o.radius_m) ||
      !std::isfinite(o.vx_mps) || !std::isfinite(o.vy_mps) || !std::isfinite(o.lambda0) ||
      !std::isfinite(o.eta))
    return ObstacleStatus::kNonFinite;
  if (!(o.radius_m > Scalar(0))) return ObstacleStatus::kRadiusNotPositive;
  if (!(o.lambda0 > Scalar(0))) return ObstacleStatus::kLambdaNotPositive;
  if (!(o.eta >= Scalar(0))) return ObstacleStatus::kEtaNegative;
  return ObstacleStatus::kOk;
}

// Influence distance d0 = lambda0 * a (paper section 3.1), m.
[[nodiscard]] inline Scalar influence_distance_m(const Obstacle& o) noexcept {
  return o.lambda0 * o.radius_m;
}

// Centre predicted t_s seconds ahead at constant velocity.
inline void predicted_centre(const Obstacle& o, Scalar t_s, Scalar& x_m, Scalar& y_m) noexcept {
  x_m = o.x_m + o.vx_mps * t_s;
  y_m = o.y_m + o.vy_mps * t_s;
}

}  // namespace usv::control
