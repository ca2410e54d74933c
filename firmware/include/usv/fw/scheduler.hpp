#pragma once
// Absolute-deadline tick scheduler (pure arithmetic, the clock is the caller's).
// Tick n is due at start + n * period: no drift, whatever each tick costs.
//
//   TickScheduler s(start_us, 80000);
//   for (;;) {
//     clock.sleep_until_us(s.next_due_us());
//     const TickStart t = s.begin(clock.now_us());   // counts skipped ticks, lateness
//     autopilot.run_tick(t.now_us);
//     s.end(clock.now_us());                         // counts overruns
//   }
//
// Policy when late: a tick that could not start before the next one was due is skipped
// (counted in skipped_ticks) and the newest due tick runs at once, so the rudder command
// is never more than one period old and the phase of the grid never moves.
#include <array>
#include <cstdint>

namespace usv::fw {

struct TickStart {
  std::uint64_t index = 0;    // tick number on the grid (0 = start)
  std::uint64_t due_us = 0;   // start + index * period
  std::uint64_t now_us = 0;   // when it actually started
  std::uint64_t late_us = 0;  // now - due (tick-start jitter)
  std::uint64_t skipped = 0;  // ticks skipped just before this one
};

// Histogram of tick-start lateness: 1 us bins to 2 ms, then 100 us bins to 100 ms, then
// one overflow bin. Fixed storage (~25 kB), O(1) insert, percentile O(bins).
class LatenessHistogram {
 public:
  static constexpr std::uint32_t kFineBins = 2000;   // [0, 2000) us, 1 us each
  static constexpr std::uint32_t kCoarseBins = 980;  // [2, 100) ms, 100 us each
  static constexpr std::uint32_t kBins = kFineBins + kCoarseBins + 1;

  void add(std::uint64_t late_us) noexcept;
  [[nodiscard]] std::uint64_t count() const noexcept { return count_; }
  // Upper edge (us) of the bin holding the p-quantile (0 <= p <= 1); 0 when empty.
  [[nodiscard]] std::uint64_t percentile_us(double p) const noexcept;

 private:
  std::array<std::uint64_t, kBins> bins_{};
  std::uint64_t count_ = 0;
};

struct TickStats {
  std::uint64_t ticks = 0;           // ticks run
  std::uint64_t overruns = 0;        // ticks that ended after the next tick's deadline
  std::uint64_t skipped_ticks = 0;   // due ticks never run (they were late by >= 1 period)
  std::uint64_t max_late_us = 0;     // worst tick-start lateness
  std::uint64_t max_compute_us = 0;  // worst begin()..end() time
  std::uint64_t last_compute_us = 0;
};

class TickScheduler {
 public:
  // Cost of every call: O(1); none can fail (a clock that goes backwards is treated as
  // "on time", never as a huge lateness).
  TickScheduler(std::uint64_t start_us, std::uint64_t period_us) noexcept
      : start_us_(start_us), period_us_(period_us == 0 ? 1 : period_us) {}

  [[nodiscard]] std::uint64_t next_due_us() const noexcept {
    return start_us_ + next_index_ * period_us_;
  }
  [[nodiscard]] std::uint64_t period_us() const noexcept { return period_us_; }

  // Marks the start of a tick at now_us (normally just after sleeping to next_due_us()).
  TickStart begin(std::uint64_t now_us) noexcept;
  // Marks the end of the tick begun last; returns true when it overran.
  bool end(std::uint64_t now_us) noexcept;

  [[nodiscard]] const TickStats& stats() const noexcept { return stats_; }
  [[nodiscard]] const LatenessHistogram& lateness() const noexcept { return hist_; }

 private:
  std::uint64_t start_us_;
  std::uint64_t period_us_;
  std::uint64_t next_index_ = 0;
  std::uint64_t current_index_ = 0;
  std::uint64_t begin_us_ = 0;
  TickStats stats_{};
  LatenessHistogram hist_{};
};

}  // namespace usv::fw
