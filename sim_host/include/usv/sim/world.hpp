#pragma once
// The simulated world on the far side of the bus: the vessel (plant + rudder servo), the
// water (current, filtered yaw disturbance), the sensors (noise, latency, faults by time
// window) and the obstacles. Time is an integer number of microseconds advanced in fixed
// integration steps, so a run repeats bit for bit for a given scenario and seed.
#include <cstdint>
#include <deque>
#include <vector>

#include "usv/sim/actuator.hpp"
#include "usv/sim/plant.hpp"
#include "usv/sim/rng.hpp"
#include "usv/sim/scenario.hpp"

namespace usv::sim {

// What the sensors report (already noisy, late and possibly frozen). Flags false = the
// sensor is silent (a *_stop fault).
struct Measurements {
  double heading_rad = 0.0;  // compass, [0, 2 pi)
  double yaw_rate_radps = 0.0;
  double x_m = 0.0;
  double y_m = 0.0;
  double cog_rad = 0.0;
  double sog_mps = 0.0;
  double rudder_rad = 0.0;
  bool heading_ok = true;
  bool rate_ok = true;
  bool position_ok = true;
  bool cogsog_ok = true;
  bool rudder_ok = true;
  bool obstacles_ok = true;
};

class World {
 public:
  // step_us: integration step (10,000 us or finer; must divide the 80,000 us tick).
  // Allocates the latency history (start-up only).
  World(const Scenario& scenario, std::uint64_t step_us);

  // The latest rudder order received over the bus (rad, + starboard). O(1).
  void set_rudder_order(double order_rad) noexcept { order_rad_ = order_rad; }

  // One integration step: faults, servo, disturbance, RK4, bookkeeping. O(obstacles).
  void step();

  // Sensor outputs at the current time. Draws noise (so call it once per frame sent, in a
  // fixed order, to stay deterministic). O(1).
  [[nodiscard]] Measurements measure();

  [[nodiscard]] std::uint64_t now_us() const noexcept { return now_us_; }
  [[nodiscard]] double now_s() const noexcept { return static_cast<double>(now_us_) * 1e-6; }
  [[nodiscard]] const PlantState& state() const noexcept { return x_; }
  [[nodiscard]] double heading_rad() const noexcept;  // wrapped to [0, 2 pi)
  [[nodiscard]] double rudder_rad() const noexcept { return servo_.angle_rad(); }
  [[nodiscard]] double rudder_order_rad() const noexcept { return order_rad_; }
  // Minimum over every integration step so far of the clearance to any obstacle edge;
  // +inf without obstacles.
  [[nodiscard]] double min_clearance_m() const noexcept { return min_clearance_m_; }
  [[nodiscard]] bool fault_active(FaultKind k) const noexcept;
  [[nodiscard]] const Scenario& scenario() const noexcept { return sc_; }
  // Per [[traffic]] vessel, the minimum over every integration step so far of the
  // clearance from the USV's centre to its hull (traffic_clearance_m).
  [[nodiscard]] const std::vector<double>& traffic_min_clearance_m() const noexcept {
    return traffic_min_clearance_m_;
  }
  // Obstacle centre at the current time (constant velocity from t = 0).
  void obstacle_position(std::size_t i, double& x_m, double& y_m) const noexcept;

 private:
  struct Sample {
    PlantState x;
    double rudder_rad;
  };
  [[nodiscard]] const Sample& delayed() const noexcept;
  [[nodiscard]] bool fault_active_at(FaultKind k, std::uint64_t t_us) const noexcept;
  void update_clearance() noexcept;

  Scenario sc_;
  PlantParams plant_;
  RudderServo servo_;
  PlantState x_{};
  std::uint64_t step_us_;
  std::uint64_t now_us_ = 0;
  double order_rad_ = 0.0;
  double current_e_mps_ = 0.0;
  double current_n_mps_ = 0.0;
  double wave_ = 0.0;        // yaw disturbance state (rad/s, in K-delta units)
  double wave_sigma_ = 0.0;  // its stationary standard deviation
  double wave_a_ = 0.0;      // exp(-dt / tau)
  Rng rng_wave_;
  Rng rng_heading_;
  Rng rng_rate_;
  Rng rng_position_;
  Rng rng_velocity_;
  std::deque<Sample> history_;  // newest at the back; length = latency steps + 1
  std::size_t latency_steps_ = 0;
  double min_clearance_m_;
  std::vector<double> traffic_min_clearance_m_;
  // Frozen values (captured when a *_freeze window opens).
  bool heading_frozen_ = false;
  bool rate_frozen_ = false;
  bool position_frozen_ = false;
  Measurements frozen_{};
};

}  // namespace usv::sim
