#include <gtest/gtest.h>

#include <ctime>

#include "usv/hal/manual_clock.hpp"
#include "usv/hal/posix_clock.hpp"

namespace usv::hal {
namespace {

std::uint64_t reference_monotonic_us() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::uint64_t>(ts.tv_sec) * 1000000u +
         static_cast<std::uint64_t>(ts.tv_nsec) / 1000u;
}

TEST(PosixMonotonicClock, IsOnClockMonotonicAndNeverGoesBack) {
  PosixMonotonicClock clock;
  const std::uint64_t r0 = reference_monotonic_us();
  std::uint64_t prev = clock.now_us();
  const std::uint64_t r1 = reference_monotonic_us();
  EXPECT_GE(prev, r0);
  EXPECT_LE(prev, r1);
  for (int i = 0; i < 100000; ++i) {
    const std::uint64_t t = clock.now_us();
    ASSERT_GE(t, prev);
    prev = t;
  }
  EXPECT_EQ(posix_monotonic_now_us() / 1000000u, reference_monotonic_us() / 1000000u);
}

TEST(PosixMonotonicClock, SleepUntilReachesTheDeadlineAndIsNotLate) {
  PosixMonotonicClock clock;
  for (int i = 0; i < 5; ++i) {
    const std::uint64_t deadline = clock.now_us() + 3000;
    clock.sleep_until_us(deadline);
    const std::uint64_t woke = reference_monotonic_us();
    EXPECT_GE(woke, deadline);
    EXPECT_LT(woke, deadline + 500000) << "woke far too late (even for a loaded CI machine)";
  }
  // A past deadline returns at once.
  const std::uint64_t t0 = reference_monotonic_us();
  clock.sleep_until_us(t0 > 1000000 ? t0 - 1000000 : 0);
  EXPECT_LT(reference_monotonic_us() - t0, 20000u);
}

TEST(PosixMonotonicClock, AbsoluteDeadlinesDoNotDrift) {
  PosixMonotonicClock clock;
  const std::uint64_t start = clock.now_us();
  std::uint64_t deadline = start;
  for (int i = 0; i < 20; ++i) {
    deadline += 2000;
    clock.sleep_until_us(deadline);
  }
  const std::uint64_t end = reference_monotonic_us();
  EXPECT_GE(end, start + 40000);
  // Relative sleeps would accumulate 20 wake-up latencies; absolute ones only the last.
  EXPECT_LT(end, start + 40000 + 500000);
}

TEST(ManualClock, MovesOnlyWhenToldAndNeverBackwards) {
  ManualClock clock(1000);
  EXPECT_EQ(clock.now_us(), 1000u);
  clock.advance_us(250);
  EXPECT_EQ(clock.now_us(), 1250u);
  EXPECT_TRUE(clock.set_us(5000));
  EXPECT_EQ(clock.now_us(), 5000u);
  EXPECT_FALSE(clock.set_us(4999));
  EXPECT_EQ(clock.now_us(), 5000u);
  clock.sleep_until_us(7000);  // the sleeper is the only actor: time jumps
  EXPECT_EQ(clock.now_us(), 7000u);
  clock.sleep_until_us(6000);  // past deadline: no change
  EXPECT_EQ(clock.now_us(), 7000u);
  MonotonicClock& base = clock;
  EXPECT_EQ(base.now_us(), 7000u);
}

}  // namespace
}  // namespace usv::hal
