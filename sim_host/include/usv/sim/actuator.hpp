#pragma once
// Rudder servo: the angle ordered over CAN is saturated at the mechanical limit and
// reached at a limited slew rate; a dead-band keeps a servo at rest still for orders
// closer than the band to where it stands (as a real hobby/industrial servo does). A jam holds
// the rudder where it is, whatever is ordered.
namespace usv::sim {

struct RudderParams {
  double limit_rad = 0.5235987755982988;   // 30 deg
  double rate_radps = 0.6981317007977318;  // 40 deg/s
  double deadband_rad = 0.0;
};

class RudderServo {
 public:
  explicit RudderServo(const RudderParams& p) noexcept : p_(p) {}

  // Advance dt_s with the order held. Non-finite orders are ignored (the servo keeps
  // its last valid order). O(1), cannot fail.
  void step(double order_rad, double dt_s) noexcept;

  void set_jammed(bool jammed) noexcept { jammed_ = jammed; }
  [[nodiscard]] bool jammed() const noexcept { return jammed_; }
  [[nodiscard]] double angle_rad() const noexcept { return angle_rad_; }
  // Mean slew rate over the last step (feeds nomoto2's T3 term).
  [[nodiscard]] double rate_radps() const noexcept { return rate_radps_; }

 private:
  RudderParams p_;
  double angle_rad_ = 0.0;
  double rate_radps_ = 0.0;
  double order_rad_ = 0.0;
  bool jammed_ = false;
  bool moving_ = false;
};

}  // namespace usv::sim
