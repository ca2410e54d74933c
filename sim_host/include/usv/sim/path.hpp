#pragma once
// The simulator's own reading of the route, for the trajectory's xte_m and
// heading_error_deg columns: the signed distance to the NEAREST segment of the polyline
// (+ = vessel to starboard of the track) and heading minus that segment's course. It is
// independent of the firmware's leg switching on purpose: it is the ground truth the
// firmware is judged against.
#include <vector>

#include "usv/sim/scenario.hpp"

namespace usv::sim {

struct PathError {
  double xte_m = 0.0;
  double course_rad = 0.0;  // compass course of the nearest segment
  double along_m = 0.0;     // distance along the whole route to the foot point
  std::size_t segment = 0;
};

// O(number of segments). Needs >= 2 waypoints (the scenario loader guarantees it).
[[nodiscard]] PathError path_error(const std::vector<Waypoint>& route, double x_m,
                                   double y_m) noexcept;

// Clearance from a point to an obstacle's edge (negative inside), with the obstacle
// moved at its constant velocity to time t_s. O(1).
[[nodiscard]] double obstacle_clearance_m(const ObstacleSpec& o, double t_s, double x_m,
                                          double y_m) noexcept;

}  // namespace usv::sim
