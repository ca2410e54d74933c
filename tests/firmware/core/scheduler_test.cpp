#include "usv/fw/scheduler.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

namespace {

using usv::fw::LatenessHistogram;
using usv::fw::TickScheduler;

constexpr std::uint64_t kP = 80000;

TEST(Scheduler, AbsoluteDeadlinesDoNotDrift) {
  TickScheduler s(1000, kP);
  // Each tick starts 300 us late and takes 5 ms: the grid must not move.
  for (std::uint64_t n = 0; n < 1000; ++n) {
    ASSERT_EQ(s.next_due_us(), 1000 + n * kP);
    const auto t = s.begin(s.next_due_us() + 300);
    EXPECT_EQ(t.index, n);
    EXPECT_EQ(t.late_us, 300u);
    EXPECT_FALSE(s.end(t.now_us + 5000));
  }
  EXPECT_EQ(s.stats().ticks, 1000u);
  EXPECT_EQ(s.stats().overruns, 0u);
  EXPECT_EQ(s.stats().skipped_ticks, 0u);
  EXPECT_EQ(s.stats().max_compute_us, 5000u);
}

TEST(Scheduler, OverrunAndSkippedTicksAreCounted) {
  TickScheduler s(0, kP);
  auto t = s.begin(0);
  EXPECT_FALSE(s.end(kP));  // ends exactly at the next deadline: not an overrun
  t = s.begin(kP);
  EXPECT_EQ(t.index, 1u);
  EXPECT_TRUE(s.end(2 * kP + 1));  // 1 us past tick 2's deadline
  // Tick 2 starts late (less than a period): runs, nothing skipped.
  t = s.begin(2 * kP + 10);
  EXPECT_EQ(t.index, 2u);
  EXPECT_EQ(t.skipped, 0u);
  EXPECT_TRUE(s.end(5 * kP + 500));  // a 240 ms stall
  // Ticks 3 and 4 passed entirely: skipped, tick 5 runs at once.
  t = s.begin(5 * kP + 600);
  EXPECT_EQ(t.index, 5u);
  EXPECT_EQ(t.skipped, 2u);
  EXPECT_EQ(t.late_us, 600u);
  EXPECT_FALSE(s.end(5 * kP + 700));
  EXPECT_EQ(s.next_due_us(), 6 * kP);
  EXPECT_EQ(s.stats().overruns, 2u);
  EXPECT_EQ(s.stats().skipped_ticks, 2u);
  EXPECT_EQ(s.stats().max_late_us, 600u);
}

TEST(Scheduler, EarlyWakeIsOnTime) {
  TickScheduler s(10 * kP, kP);
  const auto t = s.begin(10 * kP - 5);  // woke 5 us early (or the clock is coarse)
  EXPECT_EQ(t.index, 0u);
  EXPECT_EQ(t.late_us, 0u);
}

TEST(LatenessHistogram, PercentilesMatchSortedSample) {
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<std::uint64_t> fine(0, 1999);
  std::vector<std::uint64_t> v;
  LatenessHistogram h;
  for (int i = 0; i < 10000; ++i) {
    const std::uint64_t x = (i % 50 == 0) ? 2000 + fine(rng) * 10 : fine(rng);
    v.push_back(x);
    h.add(x);
  }
  std::sort(v.begin(), v.end());
  for (double p : {0.5, 0.9, 0.99, 0.999, 1.0}) {
    const auto rank = static_cast<std::size_t>(std::ceil(p * static_cast<double>(v.size())));
    const std::uint64_t exact = v[rank - 1];
    const std::uint64_t got = h.percentile_us(p);
    // The histogram returns the bin's upper edge: within one bin width above the exact value.
    const std::uint64_t width = exact < 2000 ? 1 : 100;
    EXPECT_GE(got, exact) << p;
    EXPECT_LE(got, exact + width) << p;
  }
  EXPECT_EQ(LatenessHistogram{}.percentile_us(0.5), 0u);
}

}  // namespace
