#pragma once
// The IDENTIFY mode around its manoeuvre (identify_manoeuvre.hpp): what an IDENTIFY command
// needs besides a heading (fresh rudder feedback, a fresh speed at or above [identify]
// min_speed_mps, open water, no alarm), the manoeuvre's input each tick from the sensor
// inputs, the obstacles' clearance it is judged by, and the report of every result that
// ends (a log line; the [vessel] table to paste in; 65405). It counts the refused commands by
// their reason and copies the manoeuvre's counters into the firmware's diagnostics whenever
// they change. The mode changes stay the mode machine's (the Autopilot makes them).
//
//   IdentifyMode id(board, publisher, diag, log);
//   // an IDENTIFY command:
//   const double psi = id.conditions(now, inputs, clearance, alarm_bits, cond);
//   const ModeChange ch = modes.command(ModeCommand::kIdentify, psi, cond);
//   id.commanded(ch, now, psi);
//   // every tick in IDENTIFY:
//   const IdentifyStep s = id.step(now, inputs, alarm_bits, clearance);
//   if (s.ended) modes.identify_ended(id.manoeuvre().start_heading_rad());
//   // any mode change from IDENTIFY: id.left(now)
//
// Owns the manoeuvre; keeps references to the board, the publisher, the diagnostics and the
// logger (all must outlive it). No heap, no I/O but through the logger and the publisher;
// nothing fails. Cost: O(1) per call (the manoeuvre's), clearance_m O(obstacles).
#include <cstdint>

#include "usv/control/track_io.hpp"
#include "usv/fw/board_config.hpp"
#include "usv/fw/diagnostics.hpp"
#include "usv/fw/identify_manoeuvre.hpp"
#include "usv/fw/modes.hpp"
#include "usv/fw/publisher.hpp"
#include "usv/fw/sensor_inputs.hpp"
#include "usv/fw/telemetry.hpp"

namespace usv::fw {

class IdentifyMode {
 public:
  IdentifyMode(const BoardConfig& board, Publisher& publisher, FirmwareDiagnostics& diag,
               Logger& log) noexcept
      : board_(board), publisher_(publisher), diag_(diag), log_(log), manoeuvre_(board) {}

  // The smallest margin of nav's obstacles around (x_m, y_m): the distance to each edge
  // minus max(lambda0 x radius, [identify] clearance_m). Negative: one is within its safety
  // distance; 1e300 without obstacles. O(nav.obstacle_count).
  [[nodiscard]] double clearance_m(const control::NavInput& nav, double x_m,
                                   double y_m) const noexcept;

  // The IDENTIFY conditions into `cond` (rudder_feedback_ok, speed_ok, open_water, no_alarm)
  // at now_us, from the inputs, the clearance (clearance_m) and AlarmSet::bits(). Returns the
  // heading the manoeuvre returns to: the present one. O(1).
  double conditions(std::uint64_t now_us, const SensorInputs& in, double clearance_m,
                    std::uint32_t alarm_bits, EngageConditions& cond) const noexcept;

  // The mode machine's answer to an IDENTIFY command: entering IDENTIFY starts the manoeuvre
  // from heading_rad; a refusal is counted by its reason. O(1).
  void commanded(const ModeChange& ch, std::uint64_t now_us, double heading_rad) noexcept;

  // The mode left IDENTIFY (another command, a fallback): a running manoeuvre is cancelled
  // and reported. O(1).
  void left(std::uint64_t now_us) noexcept;

  // One tick in IDENTIFY: the manoeuvre's step on the inputs at now_us; a result that ends
  // this tick is reported. The caller changes the mode when the step has `ended`. O(1).
  IdentifyStep step(std::uint64_t now_us, const SensorInputs& in, std::uint32_t alarm_bits,
                    double clearance_m) noexcept;

  [[nodiscard]] const IdentifyManoeuvre& manoeuvre() const noexcept { return manoeuvre_; }

 private:
  // The last result: its log line, the [vessel] table (kIdentified), 65405.
  void report(std::uint64_t now_us) noexcept;
  void count_refusal(ModeReason reason) noexcept;
  void copy_counters() noexcept;

  const BoardConfig& board_;
  Publisher& publisher_;
  FirmwareDiagnostics& diag_;
  Logger& log_;
  IdentifyManoeuvre manoeuvre_;
};

}  // namespace usv::fw
