#include "usv/fw/alarms.hpp"

#include <cmath>

namespace usv::fw {

bool JamDetector::update(std::uint64_t now_us, double command_rad, double feedback_rad,
                         bool feedback_fresh) noexcept {
  if (!feedback_fresh || !std::isfinite(feedback_rad) || !std::isfinite(command_rad)) {
    timing_ = false;
    jammed_ = false;
    return jammed_;
  }
  const double err = std::fabs(command_rad - feedback_rad);
  if (err > error_rad_) {
    if (!timing_) {
      timing_ = true;
      since_us_ = now_us;
    }
    if (now_us - since_us_ >= hold_us_) jammed_ = true;
  } else {
    timing_ = false;
    if (err < 0.5 * error_rad_) jammed_ = false;
  }
  return jammed_;
}

bool LimitMonitor::update(double value) noexcept {
  if (!std::isfinite(value)) {
    over_ = true;
    return over_;
  }
  const double a = std::fabs(value);
  if (a > limit_) {
    over_ = true;
  } else if (a < clear_) {
    over_ = false;
  }
  return over_;
}

}  // namespace usv::fw
