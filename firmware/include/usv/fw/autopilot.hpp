#pragma once
// The autopilot: a short pipeline of stages that each own their state, run once every
// 0.08 s by run_tick(now_us):
//   BusPort -> SensorInputs -> NavEstimate -> TrafficWatch -> Steering (with
//   ObstacleTracks; or IdentifyMode in IDENTIFY) -> CommandGuard -> Publisher,
// with Network (address claims) beside the inputs and the mode machine and alarms as the
// supervision between them (docs/architecture.md walks the path function by function). No globals,
// no OS calls: the bus and the logger are passed in and time is an argument, so the same code runs
// on the board (real-time runner), against the simulator (lock-step runner, or in-process over a
// LoopbackBus with a ManualClock) and on a recorded log (replay runner).
//
//   BoardConfig board; MissionConfig mission;            // firmware/config loaders
//   usv::fw::Autopilot ap(board, mission, bus, logger);
//   char why[256];
//   if (ap.init(why, sizeof why) != usv::fw::AutopilotStatus::kOk) { puts(why); exit(1); }
//   ap.start(clock.now_us());                            // address claim, heartbeat
//   for (;;) ap.run_tick(now);                           // once every 80 ms
//   ap.shutdown(now);                                    // rudder centred, last status
//
// Lifetime: board, mission, bus and logger must outlive the Autopilot. init() allocates
// (the controller); start(), run_tick(), shutdown() never allocate.
// Threading: one thread calls everything.
#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>

#include "usv/control/track_io.hpp"
#include "usv/fw/address_claim.hpp"
#include "usv/fw/alarm_log.hpp"
#include "usv/fw/alarms.hpp"
#include "usv/fw/board_config.hpp"
#include "usv/fw/bus_codec.hpp"
#include "usv/fw/bus_port.hpp"
#include "usv/fw/command_guard.hpp"
#include "usv/fw/diagnostics.hpp"
#include "usv/fw/frame_router.hpp"
#include "usv/fw/identify_manoeuvre.hpp"
#include "usv/fw/identify_mode.hpp"
#include "usv/fw/mission_config.hpp"
#include "usv/fw/modes.hpp"
#include "usv/fw/nav_estimate.hpp"
#include "usv/fw/network.hpp"
#include "usv/fw/obstacles.hpp"
#include "usv/fw/publisher.hpp"
#include "usv/fw/receive_filters.hpp"
#include "usv/fw/scheduler.hpp"
#include "usv/fw/sensor_inputs.hpp"
#include "usv/fw/steering.hpp"
#include "usv/fw/supervisor.hpp"
#include "usv/fw/telemetry.hpp"
#include "usv/fw/traffic.hpp"
#include "usv/fw/traffic_watch.hpp"
#include "usv/hal/can_bus.hpp"

namespace usv::fw {

// Frames taken from the bus per tick at most. At 250 kbit/s a bus carries ~150 frames per
// 80 ms, so the cap only bites in a flood (vcan, a babbling node); the rest stays queued in
// the kernel (or is dropped and counted there), and the tick stays on time.
inline constexpr std::size_t kMaxFramesPerTick = 512;

enum class AutopilotStatus : std::uint8_t {
  kOk,
  kControllerRejected,  // the MPC / guidance refused the configuration (reason in why)
  kUnstable,            // the start-up closed-loop check failed
  kFilterRejected,      // the bus refused the acceptance filters
};

// Per-tick state, for the CSV and for tests. Filled by run_tick.
struct TickRecord {
  std::uint64_t now_us = 0;
  Mode mode = Mode::kStandby;
  std::uint32_t alarms = 0;
  double heading_rad = 0, yaw_rate_radps = 0, speed_mps = 0;
  double x_m = 0, y_m = 0;
  bool position_dead_reckoned = false;
  double xte_m = 0, heading_error_rad = 0, heading_to_steer_rad = 0;
  double rudder_cmd_rad = 0, rudder_feedback_rad = 0;
  std::uint32_t leg = 0;
  std::uint32_t iterations = 0;
  SteerStatus steer_status = SteerStatus::kNotReady;
  bool controller_ran = false;
  std::uint32_t frames = 0;     // frames taken this tick
  std::uint32_t obstacles = 0;  // obstacles given to the controller
  bool avoiding = false;        // TRACK on an avoidance leg (a COLREG alteration)
  // The heading's reference: true, or magnetic with no variation known; the variation
  // added to the last magnetic heading and where it came from.
  bool heading_true = true;
  double variation_rad = 0;
  VariationSource variation_source = VariationSource::kNone;
  bool heading_reference_unknown = false;  // the compass sent no reference (not true)
};

class Autopilot {
 public:
  // Stores references only. Cost: O(1).
  Autopilot(const BoardConfig& board, const MissionConfig& mission, hal::CanBus& bus,
            Logger& logger) noexcept;
  ~Autopilot();
  Autopilot(const Autopilot&) = delete;
  Autopilot& operator=(const Autopilot&) = delete;

  // Start-up: builds and configures the controller for the mission's horizons (gains,
  // solver caches), runs the closed-loop stability check, sets the bus acceptance filters,
  // prepares the geodetic datum. Allocates (once). Cost: milliseconds. On failure writes a
  // one-line reason into why (NUL-terminated); the Autopilot must not be started then.
  [[nodiscard]] AutopilotStatus init(char* why, std::size_t why_len);

  // Claims the address (60928). Nothing else is sent until the 250 ms claim hold-off is
  // over (the first heartbeat goes out with the first tick after it). No heap. Cannot fail
  // (send errors are counted; the claim is repeated when the bus comes back).
  void start(std::uint64_t now_us) noexcept;

  // Exactly one tick at now_us: drain up to kMaxFramesPerTick frames, update the sensor
  // state, check freshness, mode/failsafe logic, guidance + risk + MPC, send 127245, and
  // status frames on their schedule. Cost: one controller step plus O(frames); no heap.
  // Cannot fail: every fault is an alarm and a counter; the rudder command is always
  // finite and within the limits.
  void run_tick(std::uint64_t now_us) noexcept;

  // The frames queued now (up to kMaxFramesPerTick), handled at now_us, between ticks:
  // what run_tick does first. The lock-step runners call it at the previous tick's time
  // for the frames sent before a clock frame (LockstepBus). No heap. Cannot fail.
  void receive_frames(std::uint64_t now_us) noexcept;

  // Orderly stop: rudder centred (127245 angle 0), STANDBY, one last status and 127237.
  void shutdown(std::uint64_t now_us) noexcept;

  // A command given by the runner as the operator's (usv-autopilot --replay --engage):
  // decided by the mode machine as a trusted 65402 is, logged and counted the same way.
  // kHeadingHold holds the heading in use at now_us. No heap; cannot fail (a refusal is a
  // log line and commands_refused).
  void operator_command(ModeCommand command, std::uint64_t now_us) noexcept;

  // The runner reports its timing so the status frame carries overruns / compute time.
  void note_tick_timing(const TickStats& stats) noexcept;

  [[nodiscard]] const FirmwareDiagnostics& diagnostics() const noexcept { return diag_; }
  [[nodiscard]] const TickRecord& last_tick() const noexcept { return rec_; }
  [[nodiscard]] Mode mode() const noexcept { return modes_.mode(); }
  [[nodiscard]] const AlarmSet& alarms() const noexcept { return alarms_.alarms(); }
  // The address we hold or are claiming (254 = cannot claim: nothing but that is sent).
  [[nodiscard]] std::uint8_t address() const noexcept { return network_.claimer().address(); }
  [[nodiscard]] ClaimState claim_state() const noexcept { return network_.claimer().state(); }
  [[nodiscard]] double last_rudder_command_rad() const noexcept { return guard_.last_rad(); }
  // The identification manoeuvre: its last result and its counters.
  [[nodiscard]] const IdentifyManoeuvre& identify() const noexcept { return identify_.manoeuvre(); }
  // The other vessels (AIS) and their encounters, as of the last tick.
  [[nodiscard]] const Traffic& traffic() const noexcept { return traffic_.traffic(); }

 private:
  // Takes up to kMaxFramesPerTick frames, each through handle_frame. Returns how many.
  // O(frames), no heap.
  std::size_t drain(std::uint64_t now_us) noexcept;
  // One frame, to the stage it is for (FrameRouter). Its time is its receive time, or
  // now_us when it has none (timestamp_us == 0: a lock-step bus); a sensor frame without
  // a receive time is fresh from the next tick (SensorInputs::settle).
  void handle_frame(const hal::CanFrame& f, std::uint64_t now_us) noexcept;
  void handle_command(const CommandMsg& c, std::uint64_t now_us) noexcept;
  // Supervision: the sensor-loss alarms, the dead-reckoning limit, the alarms that need
  // the tick's command.
  void supervise_sensors(std::uint64_t now_us) noexcept;
  void supervise_position(std::uint64_t now_us) noexcept;
  void supervise_output(std::uint64_t now_us) noexcept;
  // The mode's rudder order through the controller (or the hold / centre actions) and the
  // command guard.
  void steer(std::uint64_t now_us) noexcept;
  // IDENTIFY: the zig-zag's order for this tick (IdentifyMode::step); at its end the mode
  // goes to HEADING_HOLD. O(1) (one identifier row, or its solve once).
  [[nodiscard]] double steer_identify(std::uint64_t now_us) noexcept;
  // IdentifyMode::clearance_m over the obstacles (mission, detections, traffic) at now_us,
  // filled into nav_ as the controller would get them. O(obstacles).
  [[nodiscard]] double identify_clearance_m(std::uint64_t now_us) noexcept;
  void publish(std::uint64_t now_us) noexcept;
  void record() noexcept;
  // The controller and the filters in front of it start afresh.
  void restart_controller() noexcept;
  void report_mode(const ModeChange& ch, const char* cause, std::uint64_t now_us) noexcept;
  [[nodiscard]] EngageConditions conditions(std::uint64_t now_us) const noexcept;
  [[nodiscard]] PublishInput publish_input() const noexcept;

  const BoardConfig& board_;
  const MissionConfig& mission_;
  Logger& log_;
  FirmwareDiagnostics diag_;
  TickRecord rec_;
  TickStats timing_{};
  ModeMachine modes_;
  AlarmLog alarms_;

  // The stages, in the order of the data path.
  Network network_;                     // address claim, the claims of others
  BusPort port_;                        // frames in and out, bus health
  SensorInputs inputs_;                 // trusted sensor values and their freshness
  NavEstimate estimate_;                // position, heading, rate, speed; the filters
  ObstacleTracks obstacles_;            // mission obstacles and detections
  TrafficWatch traffic_;                // AIS targets and their COLREG encounters
  std::unique_ptr<Steering> steering_;  // the controller
  control::NavInput nav_{};             // the controller's input, filled each steering tick
  // The controller's last output: the Steering's own, or no_output_ (before the first
  // step, or after the controller refused its path).
  SteerOutput no_output_{};
  const SteerOutput* steer_ = &no_output_;
  CommandGuard guard_;   // fallback hold, ramp, limits: the order sent
  Publisher publisher_;  // what is sent when
  FrameRouter router_;   // each received frame to its stage

  Supervisor supervisor_;  // the alarms on inputs and outputs, dead reckoning
  IdentifyMode identify_;  // the IDENTIFY mode's zig-zag, fit and report

  bool steering_active_ = false;  // the controller ran last tick (else it restarts)
  std::uint8_t last_command_seq_ = 0;
  bool have_command_seq_ = false;
  bool initialised_ = false;
  bool started_ = false;
  std::uint64_t start_us_ = 0;
  std::uint64_t tick_count_ = 0;
};

}  // namespace usv::fw
