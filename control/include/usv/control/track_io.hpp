#pragma once
// The track controller's configuration, input and output types, without the controller:
// what the firmware's stages pass around and report (NavInput in, TrackOutput out), at a
// fraction of track_controller.hpp's compile cost (the MPC's templates and their explicit
// instantiation declarations). track_controller.hpp includes it.
#include <array>
#include <cmath>
#include <cstdint>

#include "usv/control/current_estimator.hpp"
#include "usv/control/guidance.hpp"
#include "usv/control/model.hpp"
#include "usv/control/mpc_types.hpp"
#include "usv/control/obstacle.hpp"
#include "usv/control/risk.hpp"
#include "usv/control/scalar.hpp"

namespace usv::control {

// How the drift estimate d_hat reaches the MPC.
enum class CurrentCompensation : std::uint8_t {
  kCrabAngle,   // heading error measured from the crab heading psi_SF + asin(-d/w) (default)
  kDriftInput,  // d_hat given to the model as the known input d of e' = w psi_bar + d
  kOff,         // no compensation (only the U_sum integrator acts)
};

struct TrackControllerConfig {
  ModelParams model{};  // model.speed_mps: the initial scheduling speed
  MpcWeights weights{};
  MpcLimits limits{};
  OutputSelection output = OutputSelection::kTrackOffset;
  MpcSettings mpc_settings{};
  GuidanceParams guidance{};
  RiskParams risk{};
  CurrentParams current{};
  CurrentCompensation current_mode = CurrentCompensation::kCrabAngle;
  // Capture band (m, >= 0; 0: none): the MPC's solve is given the cross-track error to the
  // risk-shifted path bounded to +-capture_m, so that far off the path it approaches along
  // the intercept it takes from capture_m instead of an ever steeper one, which a hull
  // slower than the model overshoots. The risk state's integral of e gets the same bounded
  // error (no wind-up while far off); the drift estimate and the risk rollout (where the
  // vessel will be) the real one. The firmware sets tuning::kCapture_m.
  Scalar capture_m = 0;
};

// One tick of navigation data, local frame (see angles.hpp).
struct NavInput {
  Scalar x_m = 0, y_m = 0;     // position (east, north)
  Scalar heading_rad = 0;      // compass heading
  Scalar yaw_rate_radps = 0;   // + = turning to starboard
  Scalar speed_mps = 0;        // surge speed (through the water)
  Scalar rudder_prev_rad = 0;  // measured (or last commanded) rudder: the rate bound's start
  int obstacle_count = 0;      // valid entries of obstacles (clamped to kMaxObstacles)
  std::array<Obstacle, kMaxObstacles> obstacles{};
};

enum class TrackStatus : std::uint8_t {
  kOk = 0,
  kObstacleRejected,  // command computed; one or more invalid obstacles were ignored
  kSolverFallback,    // command is the solver's feasible fallback (cap hit), not the optimum
  kInvalidInput,      // non-finite / negative nav input: the previous command is held
  kNoPath,            // no route or line set: the previous command is held
  kNotConfigured,     // configure() never succeeded: rudder 0
  kInternalError,     // model/solver state unusable (should not happen): previous command held
};

[[nodiscard]] constexpr const char* to_string(TrackStatus s) noexcept {
  switch (s) {
    case TrackStatus::kOk:
      return "ok";
    case TrackStatus::kObstacleRejected:
      return "invalid obstacle ignored";
    case TrackStatus::kSolverFallback:
      return "solver iteration cap: feasible fallback command";
    case TrackStatus::kInvalidInput:
      return "invalid navigation input: command held";
    case TrackStatus::kNoPath:
      return "no route or heading line: command held";
    case TrackStatus::kNotConfigured:
      return "controller not configured";
    case TrackStatus::kInternalError:
      return "internal error: command held";
  }
  return "unknown";
}

// True when the command was computed by the controller from this tick's data (possibly as the
// solver's feasible fallback); false when it is a held/zero command.
[[nodiscard]] constexpr bool command_computed(TrackStatus s) noexcept {
  return s == TrackStatus::kOk || s == TrackStatus::kObstacleRejected ||
         s == TrackStatus::kSolverFallback;
}

struct TrackOutput {
  Scalar rudder_cmd_rad = 0;  // always finite, within the amplitude limit
  TrackStatus status = TrackStatus::kNotConfigured;
  // Guidance
  Scalar xte_m = 0;              // e (+ = vessel to starboard of the track)
  Scalar heading_error_rad = 0;  // psi_bar = wrap_pi(psi - psi_SF)
  Scalar path_angle_rad = 0;     // psi_SF, compass [0, 2 pi)
  Scalar psi_path_rad = 0;       // heading to steer to hold the line (psi_SF + crab), compass
  Scalar along_m = 0;            // along the active leg
  Scalar dist_to_leg_end_m = 0;
  int leg_index = 0;
  bool leg_changed = false;
  bool arrived = false;
  // Current and risk
  Scalar drift_mps = 0;  // d_hat
  Scalar offset_m = 0;   // U_sum now (the lateral offset being tracked)
  Scalar risk_now = 0;   // p_0
  int obstacles_engaged = 0;
  int obstacles_rejected = 0;               // this tick
  Scalar min_obstacle_gap_m = Scalar(1e9);  // vessel centre to nearest obstacle edge now
  // Solver
  SolveStatus solve_status = SolveStatus::kNotConfigured;
  int solver_iterations = 0;
  Scalar kkt_residual = 0;
  bool certified = false;
  bool fallback = false;
  bool gain_switched = false;      // another entry of the speed table was selected this tick
  bool speed_clamped = false;      // speed outside [0.3, 5] m/s: gains for the nearest bound
  Scalar scheduled_speed_mps = 0;  // the speed the gains in use belong to (a table entry)
  int speed_entry = 0;             // index of that entry in the speed table
};

// Counters only grow.
struct TrackDiagnostics {
  std::uint32_t ticks = 0;
  std::uint32_t invalid_inputs = 0;
  std::uint32_t no_path_ticks = 0;
  std::uint32_t not_configured_ticks = 0;
  std::uint32_t solver_fallbacks = 0;
  std::uint32_t uncertified_solves = 0;
  std::uint32_t obstacles_rejected = 0;
  std::uint32_t gain_switches = 0;  // speed-table entry changes (each resets the warm start)
  std::uint32_t speed_clamped_ticks = 0;
  std::uint32_t internal_errors = 0;
  std::uint32_t leg_switches = 0;
  std::uint32_t arrivals = 0;
};

enum class TrackConfigStatus : std::uint8_t {
  kOk = 0,
  kMpcRejected,  // see mpc_status()
  kGuidanceParams,
  kRiskParams,
  kCurrentParams,
  kBadCurrentMode,
  kSpeedTableTooSmall,  // speed_step_mps needs more entries than NSpeeds (mpc_status() kOk)
};

// Default capacity of the speed table: (5 - 0.3) / 0.1 + 1 entries for the default step.
inline constexpr int kDefaultSpeedEntries = 48;

// Entries of a uniform grid over [kMinSpeed_mps, kMaxSpeed_mps] whose spacing is at most
// step_mps (both ends included). Cost O(1). step_mps <= 0 or non-finite gives 0.
[[nodiscard]] inline int speed_grid_entries(Scalar step_mps) noexcept {
  if (!(step_mps > Scalar(0)) || !std::isfinite(step_mps)) return 0;
  const double span = static_cast<double>(kMaxSpeed_mps - kMinSpeed_mps);
  // The tolerance keeps 4.7 / 0.1 = 47.000000000000004 from asking for a 49th entry.
  const double cells = std::ceil(span / static_cast<double>(step_mps) - 1e-6);
  if (cells > 1e6) return 1000001;
  return (cells < 1.0 ? 1 : static_cast<int>(cells)) + 1;
}

}  // namespace usv::control
