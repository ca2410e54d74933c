#include "usv/fw/rudder_order.hpp"

#include <cmath>

namespace usv::fw {
namespace {

constexpr std::int32_t kFieldMaxSteps = 15708;  // pi/2, the 127245 angle field's range

double angle_of(std::int32_t steps) noexcept {
  // As a decoder computes it: raw times the resolution.
  return static_cast<double>(steps) * kRudderOrderStep_rad;
}

}  // namespace

std::int32_t rudder_limit_steps(double limit_rad) noexcept {
  if (!(limit_rad > 0.0)) return 0;  // negative, zero or NaN
  if (limit_rad >= angle_of(kFieldMaxSteps)) return kFieldMaxSteps;
  auto s = static_cast<std::int32_t>(std::floor(limit_rad / kRudderOrderStep_rad));
  // The division and the multiplication round separately: settle on the decoder's product.
  while (s < kFieldMaxSteps && angle_of(s + 1) <= limit_rad) ++s;
  while (s > 0 && angle_of(s) > limit_rad) --s;
  return s;
}

RudderWireOrder rudder_wire_order(double cmd_rad, double limit_rad) noexcept {
  RudderWireOrder o;
  if (!std::isfinite(cmd_rad)) return o;
  const std::int32_t lim = rudder_limit_steps(limit_rad);
  const double nearest = std::round(cmd_rad / kRudderOrderStep_rad);  // half away from zero
  std::int32_t s = 0;
  if (nearest > static_cast<double>(lim)) {
    s = lim;
  } else if (nearest < -static_cast<double>(lim)) {
    s = -lim;
  } else {
    s = static_cast<std::int32_t>(nearest);
  }
  o.steps = s;
  o.angle_rad = angle_of(s);
  o.direction = s > 0   ? n2k::RudderDirectionOrder::kToStarboard
                : s < 0 ? n2k::RudderDirectionOrder::kToPort
                        : n2k::RudderDirectionOrder::kNoOrder;
  return o;
}

}  // namespace usv::fw
