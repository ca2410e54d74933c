#include "usv/sim/actuator.hpp"

#include <algorithm>
#include <cmath>

namespace usv::sim {

void RudderServo::step(double order_rad, double dt_s) noexcept {
  if (std::isfinite(order_rad)) order_rad_ = order_rad;
  const double before = angle_rad_;
  if (!jammed_ && dt_s > 0.0) {
    const double target = std::clamp(order_rad_, -p_.limit_rad, p_.limit_rad);
    const double error = target - angle_rad_;
    // A dead-band servo restarts only once the order is more than the band away, then
    // drives all the way to it (it does not stop at the band's edge).
    if (std::fabs(error) > p_.deadband_rad) moving_ = true;
    if (moving_) {
      const double max_move = p_.rate_radps * dt_s;
      angle_rad_ += std::clamp(error, -max_move, max_move);
      if (std::fabs(target - angle_rad_) <= 1e-12) moving_ = false;
    }
  }
  rate_radps_ = dt_s > 0.0 ? (angle_rad_ - before) / dt_s : 0.0;
}

}  // namespace usv::sim
