#include "usv/sim/path.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace usv::sim {

PathError path_error(const std::vector<Waypoint>& route, double x_m, double y_m) noexcept {
  PathError best;
  double best_d = std::numeric_limits<double>::infinity();
  double along_start = 0.0;
  for (std::size_t i = 0; i + 1 < route.size(); ++i) {
    const Waypoint& a = route[i];
    const Waypoint& b = route[i + 1];
    const double dx = b.x_m - a.x_m;
    const double dy = b.y_m - a.y_m;
    const double len = std::hypot(dx, dy);
    const double tx = dx / len;
    const double ty = dy / len;
    const double px = x_m - a.x_m;
    const double py = y_m - a.y_m;
    const double s = std::clamp(px * tx + py * ty, 0.0, len);
    const double d = std::hypot(px - s * tx, py - s * ty);
    // Strictly smaller: at a corner the earlier leg keeps the vessel until the later one is
    // actually nearer.
    if (d < best_d - 1e-12) {
      best_d = d;
      best.segment = i;
      // Starboard of a track with unit direction (tx, ty) is (ty, -tx) in east-north.
      best.xte_m = px * ty - py * tx;
      best.course_rad = std::atan2(tx, ty);
      best.along_m = along_start + s;
      if (best.course_rad < 0.0) best.course_rad += 2.0 * 3.14159265358979323846;
    }
    along_start += len;
  }
  return best;
}

double obstacle_clearance_m(const ObstacleSpec& o, double t_s, double x_m, double y_m) noexcept {
  const double cx = o.x_m + o.vx_mps * t_s;
  const double cy = o.y_m + o.vy_mps * t_s;
  return std::hypot(x_m - cx, y_m - cy) - 0.5 * o.diameter_m;
}

}  // namespace usv::sim
