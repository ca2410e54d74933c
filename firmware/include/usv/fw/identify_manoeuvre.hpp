#pragma once
// The IDENTIFY mode's stage: a zig-zag manoeuvre (IMO's 10 deg / 10 deg by default: rudder
// +rudder until the heading has changed by +heading_change from where it started, then
// -rudder until -heading_change, and so on) that feeds the Nomoto identifier
// (control/identify.hpp) online, one row per tick, from the measured rate of turn and the
// rudder feedback, and fits K, T and the rudder offset at the end. It stops at once, with
// the reason, on a sensor loss, any alarm, an obstacle or traffic within the safety
// distance, too low a speed, the maximum duration, or a poor fit (docs/identification.md).
//
//   IdentifyManoeuvre m(board);
//   m.start(now_us, heading_rad);                      // on entering IDENTIFY
//   const IdentifyStep s = m.step(now_us, input);      // every tick while running
//   // s.rudder_order_rad -> the command guard; s.ended -> HEADING_HOLD, m.result()
//
// The stage owns its state; time is passed in; no heap, no I/O. Every call is O(1).
#include <array>
#include <cstddef>
#include <cstdint>

#include "usv/control/identify.hpp"
#include "usv/fw/board_config.hpp"
#include "usv/n2k/proprietary.hpp"

namespace usv::fw {

using IdentifyOutcome = n2k::IdentifyOutcome;
inline constexpr std::size_t kIdentifyOutcomes = 8;

[[nodiscard]] constexpr const char* to_string(IdentifyOutcome o) noexcept {
  switch (o) {
    case IdentifyOutcome::kIdentified:
      return "identified";
    case IdentifyOutcome::kAlarm:
      return "alarm";
    case IdentifyOutcome::kSensorLost:
      return "sensor-lost";
    case IdentifyOutcome::kObstacle:
      return "obstacle-within-safety-distance";
    case IdentifyOutcome::kTooSlow:
      return "too-slow";
    case IdentifyOutcome::kDurationExceeded:
      return "duration-exceeded";
    case IdentifyOutcome::kPoorFit:
      return "poor-fit";
    case IdentifyOutcome::kCancelled:
      return "cancelled";
  }
  return "?";
}

// What the manoeuvre reads each tick (the Autopilot fills it from its stages).
struct IdentifyInput {
  double heading_rad = 0.0;    // measured, compass
  double rate_radps = 0.0;     // measured rate of turn, + = to starboard
  double rudder_fb_rad = 0.0;  // rudder position feedback, + = to starboard
  double speed_mps = 0.0;      // speed over ground
  bool heading_fresh = false, rate_fresh = false, rudder_fresh = false, speed_fresh = false;
  std::uint32_t alarm_bits = 0;  // AlarmSet::bits()
  // Smallest margin over the obstacles (distance to the edge minus the safety distance);
  // negative = one is within its safety distance. +inf without obstacles.
  double clearance_m = 1.0e300;
};

struct IdentifyStep {
  double rudder_order_rad = 0.0;
  bool ended = false;  // this tick: the result is ready, the mode changes
};

struct IdentifyResult {
  IdentifyOutcome outcome = IdentifyOutcome::kCancelled;
  bool fitted = false;       // fit holds a solve (kIdentified, and kPoorFit after a solve)
  control::NomotoFit fit{};  // K, T, offset, residual, confidence
  double speed_mps = 0.0;    // mean speed over the rows fitted
  double duration_s = 0.0;   // from start to end
  int reversals = 0;         // rudder reversals made
  int alarm = -1;            // kAlarm: the lowest alarm bit raised (Alarm's value)
  const char* detail = "";   // kPoorFit: the identifier's status, or the limit missed
};

// Counters only grow.
struct IdentifyDiagnostics {
  std::uint64_t started = 0;
  std::array<std::uint64_t, kIdentifyOutcomes> ended{};  // by IdentifyOutcome
  std::uint64_t chain_breaks = 0;  // a tick off the period: the row chain restarted
};

class IdentifyManoeuvre {
 public:
  // The zig-zag ends (and the fit is made) after this many rudder reversals: four full
  // periods of the heading oscillation, about 50 s on the SL-20Y at 2 m/s.
  static constexpr int kReversals = 8;
  // The fit is refused above this relative standard deviation of K or T (1 sigma).
  static constexpr double kMaxRelStd = 0.2;
  // Speed below the minimum for this long aborts (one SOG sample does not).
  static constexpr std::uint64_t kSlowHoldUs = 1000000;
  // Plausible model bounds: a fit outside is reported, never used.
  static constexpr double kMaxK_per_s = 5.0;
  static constexpr double kMaxT_s = 60.0;

  // Keeps a reference: the board must outlive the stage.
  explicit IdentifyManoeuvre(const BoardConfig& board) noexcept : board_(board) {}

  // Begins a manoeuvre from heading_rad (the heading it returns to). O(1).
  void start(std::uint64_t now_us, double heading_rad) noexcept;
  // One tick while running: the abort checks, one identifier row, the zig-zag's rudder
  // order; at the last reversal the fit. After `ended` (or when not running) returns a
  // centred order with ended = false. O(1): the identifier's add(), or its solve() once.
  IdentifyStep step(std::uint64_t now_us, const IdentifyInput& in) noexcept;
  // Another command ended the manoeuvre (counted as kCancelled). O(1).
  void cancel(std::uint64_t now_us) noexcept;

  [[nodiscard]] bool running() const noexcept { return running_; }
  [[nodiscard]] double start_heading_rad() const noexcept { return psi0_rad_; }
  [[nodiscard]] const IdentifyResult& result() const noexcept { return result_; }
  [[nodiscard]] const IdentifyDiagnostics& diagnostics() const noexcept { return diag_; }
  // How many results there have been (a new one: this grew). O(1).
  [[nodiscard]] std::uint64_t results() const noexcept { return results_; }

 private:
  void end(std::uint64_t now_us, IdentifyOutcome o) noexcept;
  void fit(std::uint64_t now_us) noexcept;

  const BoardConfig& board_;
  control::NomotoIdentifier id_;
  IdentifyResult result_{};
  IdentifyDiagnostics diag_{};
  std::uint64_t results_ = 0;
  bool running_ = false;
  std::uint64_t start_us_ = 0;
  double psi0_rad_ = 0.0;
  double order_rad_ = 0.0;
  int reversals_ = 0;
  // The row chain: the last two samples (k-1, k) of rate, and the feedback at k.
  int chain_ = 0;  // samples in the chain (0, 1, 2+)
  std::uint64_t last_us_ = 0;
  double r_prev_ = 0.0, r_k_ = 0.0, fb_k_ = 0.0;
  double speed_sum_ = 0.0;
  bool slow_ = false;
  std::uint64_t slow_since_us_ = 0;
};

// The result as a board file [vessel] table to paste in (K, T at the trial's speed,
// speed_mps = that speed; offset, residual, confidence, and K, T scaled by Nomoto's
// similarity to the board's nominal speed as comments) into buf (NUL-terminated,
// truncated to n). Only for kIdentified (else an empty string). Returns the length it
// needed. O(1), no heap.
std::size_t identified_vessel_table(const IdentifyResult& r, double nominal_speed_mps, char* buf,
                                    std::size_t n) noexcept;

}  // namespace usv::fw
