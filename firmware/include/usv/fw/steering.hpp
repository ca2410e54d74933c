#pragma once
// The firmware's narrow view of the control core: one call per tick, nav input in,
// rudder command and guidance figures out. Wraps control::TrackController<Np, Nc> for the
// mission's (Np, Nc), chosen at start-up among the compiled pairs (control/horizons.hpp),
// so the Autopilot itself is not a template.
//
// Lifetime: created once by make_steering() at start-up (the only heap allocation, before
// the loop); step*() never allocate.
#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>

#include "usv/fw/board_config.hpp"
#include "usv/fw/mission_config.hpp"

namespace usv::fw {

struct SteerObstacle {
  double x_m = 0, y_m = 0;  // centre now, local frame
  double radius_m = 1;
  double vx_mps = 0, vy_mps = 0;
  double lambda0 = 5;
  double eta = 10;
  std::uint16_t id = 0;
};

inline constexpr std::size_t kMaxSteerObstacles = 16;

struct SteerInput {
  double x_m = 0, y_m = 0;  // local frame (fix or dead-reckoned)
  double heading_rad = 0;   // compass
  double yaw_rate_radps = 0;
  double speed_mps = 0;
  double rudder_prev_rad = 0;  // the command sent last tick
  std::array<SteerObstacle, kMaxSteerObstacles> obstacles{};
  std::size_t obstacle_count = 0;
};

enum class SteerStatus : std::uint8_t {
  kOk,            // certified command
  kFallback,      // solver fell back (iteration cap): command feasible but NOT certified
  kInvalidInput,  // the controller refused its input (non-finite, bad speed...)
  kNotReady,      // not configured
};

struct SteerOutput {
  double rudder_rad = 0;  // finite and within the limits when status is kOk/kFallback
  double xte_m = 0;       // + = vessel to starboard of the track
  double heading_error_rad = 0;
  double heading_to_steer_rad = 0;  // path course (compass)
  double track_course_rad = 0;      // course of the active leg / virtual path
  std::uint32_t leg = 0;
  bool arrived = false;
  // Another entry of the precomputed speed table was selected this tick (nothing is
  // rebuilt in a tick; the name is kept for the Autopilot's counter).
  bool gain_switched = false;      // the speed-table entry changed this tick
  double scheduled_speed_mps = 0;  // the speed the gains in use belong to
  // Heading filter (control/heading_filter.hpp): whether its estimate was given to the
  // controller this tick, whether it restarted (a jump beyond its gate), and the estimate.
  bool heading_filtered = false;
  bool heading_filter_restarted = false;
  double filtered_heading_rad = 0;
  double filtered_yaw_rate_radps = 0;
  std::uint32_t iterations = 0;
  double kkt_residual = 0;
  SteerStatus status = SteerStatus::kNotReady;
};

enum class SteeringInitStatus : std::uint8_t {
  kOk,
  kHorizonNotCompiled,  // (Np, Nc) not among the compiled pairs
  kModelRejected,       // the MPC refused model / weights / limits
  kRouteRejected,       // route unusable (too few / duplicate waypoints)
  kUnstable,            // the start-up closed-loop check failed
  kObstacleRejected,
};

[[nodiscard]] const char* to_string(SteeringInitStatus s) noexcept;

class Steering {
 public:
  virtual ~Steering() = default;
  Steering() = default;
  Steering(const Steering&) = delete;
  Steering& operator=(const Steering&) = delete;

  // TRACK: follow the mission route. Cost: one HeadingFilter step (heading and yaw rate,
  // ~250 flops) and one TrackController step (speed-table selection, guidance, risk along
  // the predicted motion, constrained MPC); no heap. Never fails by exception; status says.
  virtual void step_track(const SteerInput& in, SteerOutput& out) noexcept = 0;
  // HEADING_HOLD: the same MPC on a virtual straight path through the vessel along
  // heading_rad (the path is re-anchored when the held heading changes).
  virtual void step_heading_hold(const SteerInput& in, double heading_rad,
                                 SteerOutput& out) noexcept = 0;
  // Forget the warm start and predicted motion (after STANDBY, failsafe, mode change).
  virtual void reset() noexcept = 0;
  // (Np, Nc) in use.
  [[nodiscard]] virtual int np() const noexcept = 0;
  [[nodiscard]] virtual int nc() const noexcept = 0;
};

// Builds, configures (gains, solver caches) and checks the closed-loop stability of the
// controller for the mission's horizons and the board's vessel/limits. Start-up only:
// allocates the controller, costs the MPC precompute (milliseconds). On failure returns
// a status and writes a one-line reason into `why` (NUL-terminated), `out` stays empty.
[[nodiscard]] SteeringInitStatus make_steering(const BoardConfig& board,
                                               const MissionConfig& mission,
                                               std::unique_ptr<Steering>& out, char* why,
                                               std::size_t why_len);

}  // namespace usv::fw
