#pragma once
// The three ways to drive Autopilot::run_tick, all on the same Autopilot:
//   run_realtime  absolute deadlines on the monotonic clock (tick n at start + n * 80 ms),
//                 overruns and skipped ticks counted (TickScheduler)
//   run_lockstep  one tick per simulator clock frame (LockstepBus); now = the clock
//                 frame's time; compute times measured, no overruns (no deadline: the
//                 simulator waits for each tick)
//   run_replay    (replay.hpp) offline on a candump -L log
// The runners block until `stop` becomes non-zero (a signal handler sets it) and then
// call Autopilot::shutdown. No heap inside the loops; the observer is called after every
// tick (CSV, watchdog) and must not allocate either.
#include <csignal>
#include <cstdint>
#include <cstdio>

#include "usv/fw/autopilot.hpp"
#include "usv/fw/lockstep_bus.hpp"
#include "usv/fw/scheduler.hpp"
#include "usv/hal/can_bus.hpp"
#include "usv/hal/clock.hpp"

namespace usv::fw {

class TickObserver {
 public:
  virtual ~TickObserver() = default;
  TickObserver() = default;
  TickObserver(const TickObserver&) = delete;
  TickObserver& operator=(const TickObserver&) = delete;
  // After each tick. Cost: the observer's; must not block for long.
  virtual void after_tick(const Autopilot& ap, const TickStart& t) noexcept = 0;
};

struct RunLimits {
  std::uint64_t max_ticks = 0;  // 0 = until stop (tests and measure-jitter use a limit)
  // Lock-step: give up (return) after this long without a clock frame; 0 = never.
  std::uint64_t lockstep_idle_timeout_us = 0;
};

struct RunSummary {
  TickStats stats{};
  // Tick-start lateness percentiles (real-time runner; 1 us bins below 2 ms).
  std::uint64_t late_p50_us = 0, late_p90_us = 0, late_p99_us = 0, late_p999_us = 0;
  bool idle_timeout = false;  // lock-step only
};

// Real-time loop. Cost per tick: one run_tick plus the observer; sleeps in between.
// Cannot fail; the summary carries the timing statistics (also in the status frame).
RunSummary run_realtime(Autopilot& ap, hal::MonotonicClock& clock,
                        const volatile std::sig_atomic_t& stop, TickObserver* observer,
                        const RunLimits& limits = {}) noexcept;

// Lock-step loop: waits on the bus (at most 50 ms at a time, so `stop` is seen), hands the
// frames sent before each clock frame to the autopilot at the previous tick's time, then
// runs one tick at the clock frame's time. `ap` must have been built on `bus`. Cannot fail.
RunSummary run_lockstep(Autopilot& ap, LockstepBus& bus, hal::MonotonicClock& clock,
                        const volatile std::sig_atomic_t& stop, TickObserver* observer,
                        const RunLimits& limits = {}) noexcept;

// Per-tick CSV (board loop.csv_path or --csv, and the replay's ticks.csv). The header is
// written by open(); one row per tick. Uses a fixed stdio buffer set at open(), so rows
// do not allocate.
class CsvWriter final : public TickObserver {
 public:
  CsvWriter() = default;
  ~CsvWriter() override;
  // Opens (truncates) path. Start-up only. Returns false with errno set on failure.
  [[nodiscard]] bool open(const char* path);
  void after_tick(const Autopilot& ap, const TickStart& t) noexcept override;
  void write_row(const Autopilot& ap, const TickStart& t, bool with_timing) noexcept;
  void close() noexcept;
  // Columns, for docs and tests.
  static const char* header() noexcept;

 private:
  std::FILE* f_ = nullptr;
  char buf_[1 << 16] = {};
};

// Chains two observers (either may be null).
class ObserverPair final : public TickObserver {
 public:
  ObserverPair(TickObserver* a, TickObserver* b) noexcept : a_(a), b_(b) {}
  void after_tick(const Autopilot& ap, const TickStart& t) noexcept override {
    if (a_ != nullptr) a_->after_tick(ap, t);
    if (b_ != nullptr) b_->after_tick(ap, t);
  }

 private:
  TickObserver* a_;
  TickObserver* b_;
};

}  // namespace usv::fw
