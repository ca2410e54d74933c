#pragma once
// The rudder order as PGN 127245 carries it: a whole number of 1e-4 rad and a direction.
// The last stage before the wire, so that the value a rudder unit decodes keeps the
// promise the command guard made about the number: never beyond the board's limit.
//
// Rounding: to the nearest step (an error of at most half a step, 0.003 deg, with no bias
// to either side), except where the nearest step lies beyond the limit: then the step
// toward zero (30 deg = 5235.99 steps goes out as 5235, 29.9954 deg, not as 5236, 30.00014
// deg). Rounding always toward zero would keep the limit too, but would add a bias toward
// the centre and widen the band of orders sent as 0 from half a step to a whole one.
// Direction: from the quantised value, so an order that goes out as 0 carries "no
// order" (canboat DIRECTION_RUDDER 0), never "to starboard" or "to port".
//
// Pure, O(1) (the limit's own step is found in at most a few comparisons), no heap,
// cannot fail: a non-finite order goes out as 0 (the guard never passes one), a limit
// beyond +-pi/2 (the field's range) is taken as pi/2, a negative limit as 0.
#include <cstdint>

#include "usv/n2k/messages.hpp"

namespace usv::fw {

inline constexpr double kRudderOrderStep_rad = 1e-4;  // 127245 angle order resolution

struct RudderWireOrder {
  std::int32_t steps = 0;  // the field's raw value, + = to starboard
  double angle_rad = 0.0;  // steps * 1e-4, what a decoder reads
  n2k::RudderDirectionOrder direction = n2k::RudderDirectionOrder::kNoOrder;
};

// The largest number of steps whose angle (steps * 1e-4 rad, computed as a decoder does)
// does not exceed limit_rad.
[[nodiscard]] std::int32_t rudder_limit_steps(double limit_rad) noexcept;

// cmd_rad as sent within +-limit_rad (the rules above).
[[nodiscard]] RudderWireOrder rudder_wire_order(double cmd_rad, double limit_rad) noexcept;

}  // namespace usv::fw
