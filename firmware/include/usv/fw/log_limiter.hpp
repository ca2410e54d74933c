#pragma once
// Rate limits for the firmware's log lines, so that a flood on the bus (untrusted frames,
// forged claims, an alarm that a hostile or faulty node toggles) cannot flood the log
// (journald on the board) or slow the tick: of each kind of line, the first
// kLogBurstLines of a minute are logged, the rest are counted, and when the minute is
// over one summary line gives the count ("<kind>: N more line(s) not logged in the 60 s
// from t=<s> (5 logged)"). A window opens with the first line of its kind, so a kind that
// is rare never waits and a lasting flood costs 6 lines a minute.
//
//   LineBudget b;                                 // one per kind, owned by the stage
//   if (b.admit("untrusted command", log, now)) log_event(log, now, "...");
//   b.flush("untrusted command", log, now);       // every tick: the summary when due
//
// Time is passed in; no globals, no heap. O(1) per call, cannot fail.
#include <array>
#include <cstddef>
#include <cstdint>

#include "usv/fw/telemetry.hpp"

namespace usv::fw {

inline constexpr std::uint32_t kLogBurstLines = 5;
inline constexpr std::uint64_t kLogWindowUs = 60000000;

class LineBudget {
 public:
  LineBudget() noexcept = default;
  // burst: the lines logged per window before the rest are counted.
  constexpr explicit LineBudget(std::uint32_t burst) noexcept : burst_(burst) {}
  // True when a line of this kind may be logged at now_us (the caller logs it); false
  // when it is counted instead. The summary of a window that is over is logged first.
  // `kind` names the lines in the summary; `state`, when given, is appended to it (the
  // state the suppressed lines would have shown last, e.g. "now RAISED").
  [[nodiscard]] bool admit(const char* kind, Logger& log, std::uint64_t now_us,
                           const char* state = nullptr) noexcept;
  // The summary line of a window that is over (when lines were held back in it); closes
  // the window. Call once per tick.
  void flush(const char* kind, Logger& log, std::uint64_t now_us,
             const char* state = nullptr) noexcept;

  // True when the open window is over (flush would close it). O(1).
  [[nodiscard]] bool due(std::uint64_t now_us) const noexcept {
    return open_ && now_us >= start_us_ + kLogWindowUs;
  }
  // Lines held back in the open window, and in all (only grows).
  [[nodiscard]] std::uint64_t held() const noexcept { return held_; }
  [[nodiscard]] std::uint64_t held_total() const noexcept { return held_total_; }
  [[nodiscard]] std::uint64_t summaries() const noexcept { return summaries_; }

 private:
  std::uint32_t burst_ = kLogBurstLines;
  bool open_ = false;
  std::uint64_t start_us_ = 0;
  std::uint32_t shown_ = 0;
  std::uint64_t held_ = 0;
  std::uint64_t held_total_ = 0;
  std::uint64_t summaries_ = 0;
};

// N kinds, named at construction (static strings) with their bursts, flushed together.
template <std::size_t N>
class LogLimiter {
 public:
  LogLimiter(const std::array<const char*, N>& kinds,
             const std::array<std::uint32_t, N>& bursts) noexcept
      : kinds_(kinds) {
    for (std::size_t k = 0; k < N; ++k) budgets_[k] = LineBudget(bursts[k]);
  }
  [[nodiscard]] bool admit(std::size_t kind, Logger& log, std::uint64_t now_us) noexcept {
    return kind < N && budgets_[kind].admit(kinds_[kind], log, now_us);
  }
  void flush(Logger& log, std::uint64_t now_us) noexcept {
    for (std::size_t k = 0; k < N; ++k) budgets_[k].flush(kinds_[k], log, now_us);
  }
  [[nodiscard]] std::uint64_t held_total() const noexcept {
    std::uint64_t n = 0;
    for (const auto& b : budgets_) n += b.held_total();
    return n;
  }

 private:
  std::array<const char*, N> kinds_;
  std::array<LineBudget, N> budgets_{};
};

}  // namespace usv::fw
