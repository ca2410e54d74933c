#pragma once
// The autopilot's alarms as the stages raise them: the AlarmSet, one log line per
// transition, and the "status due" flag that sends the status frames with the next
// publish instead of waiting for their period (an operator sees a change at once).
// Every stage that raises an alarm gets this object; only the publisher clears the flag.
// The log lines are rate limited per alarm (log_limiter.hpp): an alarm that toggles on
// every frame (a sensor a faulty node spoofs, a flood) logs its first 5 transitions of a
// minute, then one summary with the count and the state it ended in; the AlarmSet and
// the status frames still see every transition.
// O(1) per call (flush: O(alarms)), no heap, cannot fail.
#include <array>
#include <cstdint>
#include <cstdio>

#include "usv/fw/alarms.hpp"
#include "usv/fw/log_limiter.hpp"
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
    // A window that is over gets its summary first, with the state before this change.
    LineBudget& b = budgets_[static_cast<std::size_t>(a)];
    summarise(a, !on, now_us);
    if (b.admit(to_string(a), log_, now_us)) {
      log_event(log_, now_us, "alarm %s %s mode=%s", to_string(a), on ? "RAISED" : "cleared",
                to_string(modes_.mode()));
    }
    return true;
  }
  // Once per tick: the summaries of the minutes that are over. O(alarms).
  void flush(std::uint64_t now_us) noexcept {
    for (std::size_t i = 0; i < kAlarmCount; ++i) {
      const auto a = static_cast<Alarm>(i);
      summarise(a, set_.active(a), now_us);
    }
  }
  // Transition lines held back by the rate limit (only grows).
  [[nodiscard]] std::uint64_t lines_held() const noexcept {
    std::uint64_t n = 0;
    for (const auto& b : budgets_) n += b.held_total();
    return n;
  }
  [[nodiscard]] bool active(Alarm a) const noexcept { return set_.active(a); }
  [[nodiscard]] std::uint32_t bits() const noexcept { return set_.bits(); }
  [[nodiscard]] const AlarmSet& alarms() const noexcept { return set_; }

  // A state change the status frames should report with the next publish.
  void request_status() noexcept { status_due_ = true; }
  [[nodiscard]] bool status_due() const noexcept { return status_due_; }
  void status_sent() noexcept { status_due_ = false; }

 private:
  void summarise(Alarm a, bool on, std::uint64_t now_us) noexcept {
    if (!budgets_[static_cast<std::size_t>(a)].due(now_us)) return;
    char kind[48];
    std::snprintf(kind, sizeof kind, "alarm %s", to_string(a));
    budgets_[static_cast<std::size_t>(a)].flush(kind, log_, now_us,
                                                on ? "now RAISED" : "now cleared");
  }

  Logger& log_;
  const ModeMachine& modes_;
  AlarmSet set_;
  bool status_due_ = false;
  std::array<LineBudget, kAlarmCount> budgets_{};
};

}  // namespace usv::fw
