#pragma once
// The autopilot: one object that owns the loop state and does exactly one 0.08 s tick per
// run_tick(now_us). No globals, no OS calls: the bus and the logger are passed in and time
// is an argument, so the same code runs on the board (real-time runner), against the
// simulator (lock-step runner, or in-process over a LoopbackBus with a ManualClock) and on
// a recorded log (replay runner).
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

#include "usv/control/geodesy.hpp"
#include "usv/fw/address_claim.hpp"
#include "usv/fw/alarms.hpp"
#include "usv/fw/board_config.hpp"
#include "usv/fw/bus_codec.hpp"
#include "usv/fw/diagnostics.hpp"
#include "usv/fw/mission_config.hpp"
#include "usv/fw/modes.hpp"
#include "usv/fw/scheduler.hpp"
#include "usv/fw/steering.hpp"
#include "usv/fw/telemetry.hpp"
#include "usv/hal/can_bus.hpp"
#include "usv/n2k/messages.hpp"

namespace usv::fw {

// Frames taken from the bus per tick at most. At 250 kbit/s a bus carries ~150 frames per
// 80 ms, so the cap only bites in a flood (vcan, a babbling node); the rest stays queued in
// the kernel (or is dropped and counted there), and the tick stays on time.
inline constexpr std::size_t kMaxFramesPerTick = 512;

// How receive times are taken.
enum class TimestampPolicy : std::uint8_t {
  kReceiveTime,  // the frame's timestamp_us (real-time on the board, replay from the log)
  kTickTime,     // the time of the tick that processes it (lock-step: the simulator's time)
};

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
};

class Autopilot {
 public:
  // Stores references only. Cost: O(1).
  Autopilot(const BoardConfig& board, const MissionConfig& mission, hal::CanBus& bus,
            Logger& logger, TimestampPolicy policy = TimestampPolicy::kReceiveTime) noexcept;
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

  // Lock-step support: takes frames (up to the cap) until a simulator clock frame is
  // taken; returns true and its content then. Frames taken are processed as in run_tick.
  // No heap. Cannot fail.
  [[nodiscard]] bool poll_for_clock(std::uint64_t now_us, ClockMsg& clock) noexcept;

  // Orderly stop: rudder centred (127245 angle 0), STANDBY, one last status and 127237.
  void shutdown(std::uint64_t now_us) noexcept;

  // The runner reports its timing so the status frame carries overruns / compute time.
  void note_tick_timing(const TickStats& stats) noexcept;

  [[nodiscard]] const FirmwareDiagnostics& diagnostics() const noexcept { return diag_; }
  [[nodiscard]] const TickRecord& last_tick() const noexcept { return rec_; }
  [[nodiscard]] Mode mode() const noexcept { return modes_.mode(); }
  [[nodiscard]] const AlarmSet& alarms() const noexcept { return alarms_; }
  // The address we hold or are claiming (254 = cannot claim: nothing but that is sent).
  [[nodiscard]] std::uint8_t address() const noexcept { return claimer_.address(); }
  [[nodiscard]] ClaimState claim_state() const noexcept { return claimer_.state(); }
  [[nodiscard]] double last_rudder_command_rad() const noexcept { return last_cmd_rad_; }

 private:
  struct ObstacleTrack {
    bool used = false;
    bool have_velocity = false;
    std::uint8_t id = 0;
    std::uint64_t rx_us = 0;
    double x_m = 0, y_m = 0, radius_m = 0, vx_mps = 0, vy_mps = 0;
  };

  std::uint64_t stamp(const hal::CanFrame& f, std::uint64_t now_us) const noexcept;
  // Returns true when the frame was a lock-step clock frame (filled into clock).
  bool handle_frame(const hal::CanFrame& f, std::uint64_t now_us, ClockMsg* clock) noexcept;
  // What a sensor frame's apply step made of the decoded message.
  enum class SensorTake : std::uint8_t {
    kFresh,     // stored: the quantity is fresh from this frame's time
    kRejected,  // a field it needs is missing or unusable: counted as rejected
    kIgnored,   // not for us (another rudder instance): not counted, not fresh
  };
  // The one path of every sensor PGN: trust (by source address or NAME), decode, apply (store the
  // values), then mark fresh by the timestamp policy (receive time now, or tick time at
  // the next tick through pending_bit). Defined in autopilot.cpp. O(1), no heap.
  // A role's sources, their priority, the role's timeout (the failover window derives
  // from it: SourcePriority) and the role's name (for the log).
  struct SensorRole {
    const SourceList& trusted;
    SourcePriority<kMaxTrustedSources>& priority;
    std::uint64_t timeout_us;
    const char* name;
  };
  template <typename Msg, typename Apply>
  void take_sensor(const hal::CanFrame& f, const SensorRole& role, std::uint8_t source,
                   std::uint64_t rx_us, std::uint32_t pending_bit, Freshness& fresh,
                   Apply&& apply) noexcept;
  void handle_command(const CommandMsg& c, std::uint64_t now_us) noexcept;
  void handle_address_claim(const hal::CanFrame& f, std::uint64_t now_us) noexcept;
  // A role's list trusts `sa`: listed by address, or held by a listed NAME as far as the
  // address claims seen tell. O(entries), no heap.
  [[nodiscard]] bool trusts(const SourceList& list, std::uint8_t sa) const noexcept {
    return trust_rank(list, sa) >= 0;
  }
  // The rank (file order) of the first entry of `list` that trusts `sa`, or -1. O(entries).
  [[nodiscard]] int trust_rank(const SourceList& list, std::uint8_t sa) const noexcept;
  // Logs and counts what a claim did to the trusted sources: a trusted NAME seen, moved,
  // displaced or gone; a trusted address taken by another NAME. O(roles).
  void note_trusted_claim(std::uint8_t sa, std::uint64_t their, bool had_owner,
                          std::uint64_t previous, bool had_address, std::uint8_t previous_address,
                          std::uint64_t now_us) noexcept;
  // The global request for 60928 (from the null address) sent at start.
  void send_claim_request(std::uint64_t now_us) noexcept;
  void update_freshness(std::uint64_t now_us) noexcept;
  void steer(std::uint64_t now_us) noexcept;
  double sanitise(double cmd_rad) noexcept;
  void update_alarms(std::uint64_t now_us) noexcept;
  void publish(std::uint64_t now_us) noexcept;
  // send(): every frame but the claim; held back (and counted) while the address is not
  // ours. transmit(): the bus itself.
  void send(const hal::CanFrame& f, std::uint64_t now_us) noexcept;
  void transmit(const hal::CanFrame& f, std::uint64_t now_us) noexcept;
  void send_claim(const ClaimTx& tx, std::uint64_t now_us) noexcept;
  void send_rudder(double cmd_rad, std::uint64_t now_us) noexcept;
  void send_status(std::uint64_t now_us) noexcept;
  void send_heading_track(std::uint64_t now_us) noexcept;
  void send_xte(std::uint64_t now_us) noexcept;
  void send_heartbeat(std::uint64_t now_us) noexcept;
  void set_alarm(Alarm a, bool on, std::uint64_t now_us) noexcept;
  void report_mode(const ModeChange& ch, const char* cause, std::uint64_t now_us) noexcept;
  [[nodiscard]] EngageConditions conditions(std::uint64_t now_us) const noexcept;
  void bus_result(hal::CanStatus s, std::uint64_t now_us) noexcept;

  const BoardConfig& board_;
  const MissionConfig& mission_;
  hal::CanBus& bus_;
  Logger& log_;
  TimestampPolicy policy_;
  std::unique_ptr<Steering> steering_;
  control::GeodeticDatum datum_{};
  bool datum_ok_ = false;

  AddressClaimer claimer_;
  n2k::AddressClaim claim_msg_{};  // our NAME's fields, as 60928 carries them
  bool initialised_ = false;
  bool started_ = false;
  std::uint64_t start_us_ = 0;
  std::uint64_t last_overrun_us_ = 0;

  ModeMachine modes_;
  AlarmSet alarms_;
  FirmwareDiagnostics diag_;
  TickRecord rec_;
  TickStats timing_{};

  // Sensor state (values and receive times).
  double heading_rad_ = 0, rate_radps_ = 0, cog_rad_ = 0, sog_mps_ = 0, rudder_fb_rad_ = 0;
  double fix_x_m_ = 0, fix_y_m_ = 0;  // last position fix, local frame
  std::uint32_t fix_seq_ = 0, used_fix_seq_ = 0;
  Freshness heading_, rate_, position_, speed_, rudder_fb_;
  // Which trusted source of each sensor role is in use (first in the board file's order
  // that delivers; later ones only while the earlier are silent).
  SourcePriority<kMaxTrustedSources> heading_src_, rate_src_, position_src_, speed_src_,
      rudder_src_;
  std::uint32_t pending_fresh_ = 0;  // kTickTime policy: quantities updated since last tick
  std::array<ObstacleTrack, kMaxObstacles> obstacles_{};

  // Dead reckoning
  bool dead_reckoning_ = false;
  std::uint64_t dr_since_us_ = 0;
  std::uint64_t last_tick_us_ = 0;
  bool have_last_tick_ = false;
  double est_x_m_ = 0, est_y_m_ = 0;

  // Output state
  double last_cmd_rad_ = 0;
  double last_certified_cmd_rad_ = 0;
  std::uint32_t fallback_run_ = 0;
  bool steering_active_ = false;
  SteerOutput steer_out_{};
  SteerInput steer_in_{};
  JamDetector jam_;
  LimitMonitor off_track_;
  LimitMonitor off_heading_;
  bool bus_fault_ = false;
  std::uint64_t tick_count_ = 0;
  std::uint64_t last_heartbeat_us_ = 0;
  std::uint8_t heartbeat_seq_ = 0;
  std::uint8_t fast_packet_seq_ = 0;
  std::uint8_t xte_sid_ = 0;
  std::uint8_t last_command_seq_ = 0;
  bool have_command_seq_ = false;
  bool claim_pending_ = false;  // re-claim with the next publish (bus came back)
  bool heartbeat_due_ = false;
  bool status_due_ = false;
};

}  // namespace usv::fw
