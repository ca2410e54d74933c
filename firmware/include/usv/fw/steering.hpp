#pragma once
// Steering, the third stage: the firmware's narrow view of the control core. One
// control::TrackController<Np, Nc> for the mission's (Np, Nc), chosen at start-up among the
// compiled pairs (control/horizons.hpp), so the Autopilot itself is not a template. Its
// input is control::NavInput as the navigation estimate and the obstacle tracks fill it,
// its output control::TrackOutput with the firmware's summary of the status.
//
//   std::unique_ptr<Steering> s;
//   make_steering(board, mission, s, why, n);          // start-up: allocates, checks
//   const bool ok = avoiding   ? s->avoid(x, y, colreg_course)   // giving way
//                   : tracking ? s->rejoin(x, y)                   // the route (or back to it)
//                              : s->hold_heading(x, y, held);
//   if (ok) {
//     est.filter(nav);                                 // the navigation filters
//     const SteerOutput& out = s->step(nav);
//   }
//
// Lifetime: created once by make_steering() at start-up (the only heap allocation, before
// the loop); nothing after allocates.
#include <cstddef>
#include <cstdint>
#include <memory>

#include "usv/control/track_io.hpp"
#include "usv/fw/board_config.hpp"
#include "usv/fw/mission_config.hpp"

namespace usv::fw {

enum class SteerStatus : std::uint8_t {
  kOk,            // certified command
  kFallback,      // solver fell back (iteration cap): command feasible but NOT certified
  kInvalidInput,  // the controller refused its input or its path (non-finite, bad speed...)
  kNotReady,      // not configured
};

struct SteerOutput {
  control::TrackOutput track{};  // the controller's output (rudder, guidance, solver figures)
  SteerStatus status = SteerStatus::kNotReady;
  bool arrived = false;  // at the last waypoint of the mission route (not of a held line)
  // The leg in use (TrackOutput's index, never negative).
  [[nodiscard]] std::uint32_t leg() const noexcept {
    return static_cast<std::uint32_t>(track.leg_index < 0 ? 0 : track.leg_index);
  }
};

enum class SteeringInitStatus : std::uint8_t {
  kOk,
  kHorizonNotCompiled,  // (Np, Nc) not among the compiled pairs
  kModelRejected,       // the MPC refused model / weights / limits (or a filter its noise)
  kRouteRejected,       // route unusable (too few / duplicate waypoints)
  kUnstable,            // the start-up closed-loop check failed
  kObstacleRejected,
};

[[nodiscard]] const char* to_string(SteeringInitStatus s) noexcept;

// The vessel model the controller and the filters in front of it share: the mission's
// figures where it gives them, else the board's. O(1).
struct VesselModel {
  control::Scalar K_per_s = 0;  // Nomoto gain
  control::Scalar T_s = 0;      // Nomoto time constant
  control::Scalar Ts_s = 0;     // sample time (the tick)
};
[[nodiscard]] inline VesselModel vessel_model(const BoardConfig& board,
                                              const MissionConfig& mission) noexcept {
  const ControllerConfig& cc = mission.controller;
  return {static_cast<control::Scalar>(cc.K_per_s.value_or(board.vessel_K_per_s)),
          static_cast<control::Scalar>(cc.T_s.value_or(board.vessel_T_s)),
          static_cast<control::Scalar>(cc.Ts_s)};
}

class Steering {
 public:
  virtual ~Steering() = default;
  Steering() = default;
  Steering(const Steering&) = delete;
  Steering& operator=(const Steering&) = delete;

  // The path of this tick. TRACK: the mission route (set again when another path was in
  // use). HEADING_HOLD: a straight line through (x_m, y_m) along heading_rad, re-anchored
  // when the held heading changes. A new line (held heading, avoidance or rejoin leg)
  // follows the vessel through the turn onto it, until the heading is within 5 deg of its
  // course or past it, and is fixed there. False when the controller refuses the path (then step()
  // must not be called this tick). O(waypoints), no heap.
  [[nodiscard]] virtual bool follow_route() noexcept = 0;
  [[nodiscard]] virtual bool hold_heading(double x_m, double y_m, double heading_rad) noexcept = 0;
  // TRACK, giving way to another vessel: a temporary avoidance leg, the straight line through
  // (x_m, y_m) along the COLREG course course_rad (re-anchored when the course changes).
  // follow_route() afterwards takes the route up again on the leg it was left on, not from
  // its start. Arrival is not judged on it. O(1), no heap; false when refused.
  [[nodiscard]] virtual bool avoid(double x_m, double y_m, double course_rad) noexcept = 0;
  // TRACK, not avoiding: the route (as follow_route()); after an avoidance leg, first a
  // rejoin leg from (x_m, y_m) to the point of the route's leg kRejoinAheadFactor x the
  // cross-track distance ahead (an intercept of atan(1 / factor), 27 deg), held until the
  // route is kRejoinCaptureLead_s away at the rejoin's closing speed (speed x sin(intercept),
  // at least kRejoinCaptureMin_m), then the route on the leg it was left on (the controller
  // alone, 80 m off, circles at full rudder: its 30 m offset cap is not a way back). The
  // capture distance grows with speed because the turn onto the route does: a fixed 5 m had
  // the controller steepen the intercept to 59 deg off the route at 1 m/s, a fixed 2 m
  // overshot the route by 1.3 m at 4 m/s (usv-sim, colreg-head-on-1mps and -4mps). O(1).
  [[nodiscard]] virtual bool rejoin(double x_m, double y_m) noexcept = 0;
  // The course (compass, true, [0, 2 pi)) that rejoin(x_m, y_m) would steer if it were
  // called now, without changing anything: after an avoidance leg the rejoin leg's (the line
  // chosen when the rejoin began, or the one a rejoin from (x_m, y_m) would choose), or the
  // route leg's once the route is within the capture distance; on the route, the course of
  // the leg in use. The COLREG release is judged on it: the rejoin leg after a starboard
  // avoidance points back towards the vessel passed. NaN when no route path is in use
  // (heading hold, or before the first path). O(1), cannot fail.
  [[nodiscard]] virtual double rejoin_course_rad(double x_m, double y_m) const noexcept = 0;
  static constexpr double kRejoinAheadFactor = 2.0;
  static constexpr double kRejoinCaptureLead_s = 3.0;
  static constexpr double kRejoinCaptureMin_m = 1.0;
  // One controller step on the path chosen: speed-table selection, guidance, risk along
  // the predicted motion, constrained MPC. No heap. Never fails by exception; the status
  // says.
  virtual const SteerOutput& step(const control::NavInput& nav) noexcept = 0;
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
