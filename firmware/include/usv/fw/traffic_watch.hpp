#pragma once
// The lookout: the traffic stage (traffic.hpp) as the tick runs it. It configures the target
// table and the COLREG unit from the board and the mission (the board's [colreg] with the
// mission's keys in place of its own; the safety domain keeps the COLREG clearance between
// hulls; our own MMSI, so our transponder's echo is no target), and each tick gives the
// stage our own ship from the upstream stages' state: the position estimate, the ground
// velocity and the heading the encounters are judged by. It copies the stage's counters
// into the firmware's diagnostics, and raises the colreg-insufficient alarm while a decided
// course does not clear its target (no alteration searched does: the course steered is the
// largest one, or the stand-on vessel's last resort; slowing down is left to the operator).
//
//   TrafficWatch watch(board, mission, diag, log, alarms);
//   if (!watch.check(why, sizeof why)) refuse();     // init: [colreg] of board and mission
//   watch.set_datum(datum);
//   watch.tick(now_us, inputs, estimate, resume);    // each tick, after NavEstimate::advance
//                                                    // (resume: Steering::rejoin_course_rad)
//   if (watch.avoidance_course(course)) ...          // TRACK gives way on this course
//
// Owns the Traffic stage and the COLREG parameters; keeps references to the diagnostics,
// the logger and the alarms (all must outlive it). No heap; nothing fails after check().
// Cost: tick() is Traffic::tick's plus O(1).
#include <cstddef>
#include <cstdint>
#include <limits>

#include "usv/control/colreg.hpp"
#include "usv/control/geodesy.hpp"
#include "usv/fw/ais_targets.hpp"
#include "usv/fw/alarm_log.hpp"
#include "usv/fw/board_config.hpp"
#include "usv/fw/diagnostics.hpp"
#include "usv/fw/mission_config.hpp"
#include "usv/fw/nav_estimate.hpp"
#include "usv/fw/sensor_inputs.hpp"
#include "usv/fw/telemetry.hpp"
#include "usv/fw/traffic.hpp"

namespace usv::fw {

// Our own ship as the traffic stage wants it at now_us.
struct OwnShipNow {
  OwnShip own{};  // valid: a datum and a position fix were had (then x, y are the estimate's)
  // The compass heading, fresh and true; else the course over ground used for `own`.
  double heading_rad = 0.0;
};

// Over ground: the GNSS course and speed while fresh (and the course finite), else the
// heading at the estimate's speed (a current makes the two differ; CPA wants the ground
// track). O(1), no heap, cannot fail.
[[nodiscard]] OwnShipNow own_ship(std::uint64_t now_us, const SensorInputs& in,
                                  const NavEstimate& estimate) noexcept;

// The target table's configuration for this board and these COLREG parameters: the safety
// domain's least clearance is the COLREG one (min_cpa_m), our MMSI is the board's. O(1).
[[nodiscard]] AisTargetConfig ais_config(const BoardConfig& board,
                                         const control::ColregParams& colreg) noexcept;

class TrafficWatch {
 public:
  TrafficWatch(const BoardConfig& board, const MissionConfig& mission, FirmwareDiagnostics& diag,
               Logger& log, AlarmLog& alarms) noexcept;

  // The loaders checked each key of board and mission in its range; with the board's keys in
  // place of the ones the mission does not give they must still fit together
  // (control::validate: the alteration limits). False with a one-line reason in why
  // (NUL-terminated, truncated). O(1).
  [[nodiscard]] bool check(char* why, std::size_t why_len) const noexcept;

  void set_datum(const control::GeodeticDatum& datum) noexcept { traffic_.set_datum(datum); }

  // Once per tick after the navigation estimate: the stage's tick with own_ship(now_us, ...)
  // and resume_course_rad (Traffic::tick: the course steered after a release, NaN: the
  // course had), then its counters into diag.ais / diag.colreg and the colreg-insufficient
  // alarm: raised while any decision's course does not clear its target, cleared when none.
  void tick(std::uint64_t now_us, const SensorInputs& in, const NavEstimate& estimate,
            double resume_course_rad = std::numeric_limits<double>::quiet_NaN()) noexcept;

  // Traffic::avoidance_course: the COLREG course while an encounter asks us to alter.
  [[nodiscard]] bool avoidance_course(double& course_rad) const noexcept {
    return traffic_.avoidance_course(course_rad);
  }

  [[nodiscard]] const control::ColregParams& colreg() const noexcept { return colreg_; }
  // The stage itself, for the frame dispatch (its AIS frames) and the obstacle list.
  [[nodiscard]] Traffic& traffic() noexcept { return traffic_; }
  [[nodiscard]] const Traffic& traffic() const noexcept { return traffic_; }

 private:
  control::ColregParams colreg_;  // before traffic_: its configuration is made from these
  Traffic traffic_;
  FirmwareDiagnostics& diag_;
  Logger& log_;
  AlarmLog& alarms_;
};

}  // namespace usv::fw
