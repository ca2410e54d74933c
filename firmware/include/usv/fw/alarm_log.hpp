#pragma once
// The autopilot's alarms as the stages raise them: the AlarmSet, one log line per
// transition, and the "status due" flag that sends the status frames with the next
// publish instead of waiting for their period (an operator sees a change at once).
// Every stage that raises an alarm gets this object; only the publisher clears the flag.
// O(1) per call, no heap, cannot fail.
#include <cstdint>

#include "usv/fw/alarms.hpp"
#include "usv/fw/modes.hpp"
#include "usv/fw/telemetry.hpp"

namespace usv::fw {

class AlarmLog {
 public:
  // The mode machine is read for the log line only.
  AlarmLog(Logger& log, const ModeMachine& modes) noexcept : log_(log), modes_(modes) {}

  // Raises or clears `a`; a change is logged and makes the status due. Returns whether
  // the alarm changed.
  bool set(Alarm a, bool on, std::uint64_t now_us) noexcept {
    if (!set_.set(a, on)) return false;
    status_due_ = true;
    log_event(log_, now_us, "alarm %s %s mode=%s", to_string(a), on ? "RAISED" : "cleared",
              to_string(modes_.mode()));
    return true;
  }
  [[nodiscard]] bool active(Alarm a) const noexcept { return set_.active(a); }
  [[nodiscard]] std::uint32_t bits() const noexcept { return set_.bits(); }
  [[nodiscard]] const AlarmSet& alarms() const noexcept { return set_; }

  // A state change the status frames should report with the next publish.
  void request_status() noexcept { status_due_ = true; }
  [[nodiscard]] bool status_due() const noexcept { return status_due_; }
  void status_sent() noexcept { status_due_ = false; }

 private:
  Logger& log_;
  const ModeMachine& modes_;
  AlarmSet set_;
  bool status_due_ = false;
};

}  // namespace usv::fw
