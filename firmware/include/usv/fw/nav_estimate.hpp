#pragma once
// Navigation estimate, the second stage: everything the autopilot believes about where the
// vessel is and how it moves, in one place.
// - advance(): once per tick, the position: the newest fix carried forward to now on the
//   speed over ground along the course (dead reckoning while no new fix comes), and the
//   speed used (SOG while fresh, else the board's nominal speed), and the controller's
//   speed: that SOG low-passed (kControlSpeedFilter_s), since a receiver's SOG carries
//   noise of a few cm/s each fix and the MPC's gain follows its speed input tick by tick
//   (with the raw SOG the rudder reversed up to 30 times a minute in the sensor-noise runs).
// - controller_input(): the controller's state at now: heading carried forward on the
//   yaw rate and the yaw rate on the Nomoto model from their own receive times (sampled at
//   10 Hz against the 12.5 Hz tick they are 0-100 ms old), speed within the MPC's range.
// - filter(): the Kalman filters in front of the controller (control/heading_filter.hpp):
//   heading and yaw rate on the Nomoto model driven by the last command, then the position
//   along the filtered heading. Run only on the ticks the controller runs.
//
//   NavEstimate est(board);
//   est.configure(mission, why, n);           // start-up: the filters for the model
//   est.advance(now_us, inputs);              // each tick
//   control::NavInput nav;
//   est.controller_input(now_us, inputs, last_cmd_rad, nav);
//   est.filter(nav);                          // just before the controller
//   est.reset_filters();                      // whenever the controller restarts
//
// Cost: O(1) per call (filter(): ~300 flops); no heap; nothing fails (a non-finite
// sample is passed on raw, so the controller refuses it).
#include <cstddef>
#include <cstdint>

#include "usv/control/heading_filter.hpp"
#include "usv/control/track_io.hpp"
#include "usv/fw/board_config.hpp"
#include "usv/fw/mission_config.hpp"
#include "usv/fw/sensor_inputs.hpp"

namespace usv::fw {

// What the filters did on the last filter() call.
struct FilterReport {
  bool heading_filtered = false;          // the estimate replaced the raw heading and rate
  bool heading_filter_restarted = false;  // a jump beyond its gate restarted it
  double filtered_heading_rad = 0;
  double filtered_yaw_rate_radps = 0;
};

class NavEstimate {
 public:
  // The MPC's speed range: the controller input's speed is kept inside it.
  static constexpr double kMinControlSpeed_mps = 0.3;
  static constexpr double kMaxControlSpeed_mps = 5.0;
  // Time constant of the controller's speed filter: the noise of a 10 Hz SOG cut to about a
  // fifth; the hull's own speed changes take seconds.
  static constexpr double kControlSpeedFilter_s = 1.0;

  explicit NavEstimate(const BoardConfig& board) noexcept : board_(board) {}

  // Start-up: configures the filters for the controller's model (the mission's K, T and
  // sample time, the board's sensor noise). False with a one-line reason when a filter
  // refuses its parameters.
  [[nodiscard]] bool configure(const MissionConfig& mission, char* why,
                               std::size_t why_len) noexcept;

  // Once per tick, after the inputs are settled: position estimate and speed at now_us.
  void advance(std::uint64_t now_us, const SensorInputs& in) noexcept;
  [[nodiscard]] double x_m() const noexcept { return x_m_; }
  [[nodiscard]] double y_m() const noexcept { return y_m_; }
  [[nodiscard]] double speed_mps() const noexcept { return speed_mps_; }
  // The controller's speed before its range clamp: SOG low-passed while fresh (restarted
  // from the first sample after a stale or non-finite one), else the nominal speed.
  [[nodiscard]] double control_speed_mps() const noexcept { return control_speed_mps_; }

  // The controller's state input at now_us (position, heading, yaw rate, speed, the
  // rudder commanded last tick); the obstacles are not touched.
  void controller_input(std::uint64_t now_us, const SensorInputs& in, double last_cmd_rad,
                        control::NavInput& nav) const noexcept;

  // The filters, in place on nav's heading, yaw rate and position.
  void filter(control::NavInput& nav) noexcept;
  // Forget the filters' state (after STANDBY, a failsafe, a mode change).
  void reset_filters() noexcept;
  [[nodiscard]] const FilterReport& filter_report() const noexcept { return report_; }

 private:
  const BoardConfig& board_;
  // Position estimate
  double x_m_ = 0, y_m_ = 0;
  double speed_mps_ = 0;
  double control_speed_mps_ = 0;
  bool control_speed_running_ = false;  // the filter holds a SOG to continue from
  std::uint32_t used_fix_seq_ = 0;
  std::uint64_t last_tick_us_ = 0;
  bool have_last_tick_ = false;
  // Filters
  control::HeadingFilter heading_filter_{};
  control::HeadingEstimate heading_est_{};
  control::PositionFilter position_filter_{};
  control::PositionEstimate position_est_{};
  FilterReport report_{};
};

}  // namespace usv::fw
