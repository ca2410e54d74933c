// run_lockstep on a host slower than the tick: the simulator waits for every tick, so
// what the autopilot sends must not depend on how long the host took for it.
#include <csignal>
#include <cstdint>
#include <vector>

#include "harness.hpp"
#include "usv/fw/runners.hpp"

namespace usv::fw::test::lockstep_runner_test {
namespace {

// A host clock that moves on by 1 us at every reading, and by slow_us at one of them: the
// tick around that reading appears to take that long, as when the host is preempted.
class StallingClock final : public hal::MonotonicClock {
 public:
  StallingClock(std::uint64_t slow_reading, std::uint64_t slow_us)
      : slow_reading_(slow_reading), slow_us_(slow_us) {}
  [[nodiscard]] std::uint64_t now_us() const noexcept override {
    t_us_ += ++readings_ == slow_reading_ ? slow_us_ : 1u;
    return t_us_;
  }
  void sleep_until_us(std::uint64_t deadline_us) noexcept override {
    if (deadline_us > t_us_) t_us_ = deadline_us;
  }

 private:
  std::uint64_t slow_reading_;
  std::uint64_t slow_us_;
  mutable std::uint64_t readings_ = 0;
  mutable std::uint64_t t_us_ = 0;
};

struct LockstepRun {
  std::vector<std::uint32_t> ids;  // every frame the autopilot sent, in order
  RunSummary summary;
  std::uint64_t overruns = 0;
  bool overrun_alarm = false;
};

LockstepRun run_with_a_stall(std::uint64_t stall_us, std::uint32_t stall_tick,
                             std::uint32_t ticks) {
  LockstepRun out;
  Harness h(false);
  LockstepBus bus(h.ap_bus, h.board->proprietary_manufacturer_code);
  Autopilot ap(*h.board, *h.mission, bus, h.log);
  char why[256] = {};
  EXPECT_EQ(ap.init(why, sizeof why), AutopilotStatus::kOk) << why;
  n2k::ProprietaryConfig cfg;
  cfg.manufacturer_code = h.board->proprietary_manufacturer_code;
  for (std::uint32_t k = 0; k < ticks; ++k) {
    n2k::LockstepClock c;
    c.tick = k;
    c.tick_period_us = static_cast<std::uint32_t>(kTickPeriodUs);
    hal::CanFrame f;
    EXPECT_EQ(n2k::encode(c, cfg, 90, f), n2k::EncodeStatus::kOk);
    h.send_frame(f);
  }
  // The runner reads the clock once before the first tick, then at each tick's beginning
  // and end: the stall ends with stall_tick.
  StallingClock host(std::uint64_t{3} + 2u * stall_tick, stall_us);
  const volatile std::sig_atomic_t stop = 0;
  RunLimits lim;
  lim.max_ticks = ticks;
  out.summary = run_lockstep(ap, bus, host, stop, nullptr, lim);
  hal::CanFrame f;
  while (h.peer.receive(f) == hal::CanStatus::kOk) out.ids.push_back(f.id);
  out.overruns = ap.diagnostics().overruns;
  out.overrun_alarm = ap.alarms().active(Alarm::kOverrun);
  return out;
}

TEST(LockstepRunner, AHostSlowerThanTheTickChangesNothingTheAutopilotSends) {
  constexpr std::uint32_t kTicks = 40;  // past the claim hold-off and several status periods
  const LockstepRun steady = run_with_a_stall(0, 0, kTicks);
  ASSERT_EQ(steady.summary.stats.ticks, kTicks);
  EXPECT_LT(steady.summary.stats.max_compute_us, kTickPeriodUs);
  ASSERT_FALSE(steady.ids.empty());
  // Status frames go out every few ticks: stalls at consecutive ticks fall between them.
  for (const std::uint32_t at : {18u, 19u, 20u}) {
    SCOPED_TRACE(at);
    const LockstepRun stalled = run_with_a_stall(3 * kTickPeriodUs, at, kTicks);
    ASSERT_EQ(stalled.summary.stats.ticks, kTicks);
    // The stall was seen: one tick took three periods of the host's time ...
    EXPECT_GE(stalled.summary.stats.max_compute_us, 3 * kTickPeriodUs);
    // ... and it is no overrun: no count, no alarm, no status frame of its own.
    EXPECT_EQ(stalled.summary.stats.overruns, 0u);
    EXPECT_EQ(stalled.overruns, 0u);
    EXPECT_FALSE(stalled.overrun_alarm);
    EXPECT_EQ(stalled.ids, steady.ids);
  }
}

}  // namespace
}  // namespace usv::fw::test::lockstep_runner_test
