// The log rate limiter under a simulated flood: the first lines of a kind in a minute,
// then one summary per minute whose count is exactly the number of lines held back (the
// expectation computed from the flood's own timetable), a bounded total, and a rare kind
// that never waits. AlarmLog: an alarm toggled on every frame logs 5 transitions and one
// summary with the state it ended in, while the AlarmSet sees every transition.
#include "usv/fw/log_limiter.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "capture_logger.hpp"
#include "usv/fw/alarm_log.hpp"
#include "usv/fw/modes.hpp"

namespace usv::fw {
namespace {

using CaptureLogger = test::Lines;

// The summaries' "N more line(s)" counts, in order.
std::vector<unsigned long long> summary_counts(const std::vector<std::string>& lines,
                                               const std::string& kind) {
  std::vector<unsigned long long> out;
  const std::string key = " " + kind + ": ";
  for (const auto& l : lines) {
    const auto at = l.find(key);
    if (at == std::string::npos || l.find("more line(s) not logged") == std::string::npos) continue;
    out.push_back(std::stoull(l.substr(at + key.size())));
  }
  return out;
}

TEST(LogLimiter, FloodGivesTheFirstLinesThenAnExactSummaryPerMinute) {
  CaptureLogger log;
  LineBudget b;
  const std::uint64_t t0 = 5000000;
  const std::uint64_t every_us = 10000;  // 100 lines a second for 3 minutes
  const std::uint64_t n = 18000;
  const std::uint64_t tick_us = 80000;
  std::uint64_t logged = 0;
  std::uint64_t next_tick = t0;
  for (std::uint64_t i = 0; i < n; ++i) {
    const std::uint64_t t = t0 + i * every_us;
    while (next_tick < t) {  // ticks between the lines
      b.flush("flood", log, next_tick);
      next_tick += tick_us;
    }
    if (b.admit("flood", log, t)) {
      ++logged;
      log.line("flood line");
    }
  }
  for (; next_tick <= t0 + n * every_us + kLogWindowUs; next_tick += tick_us) {
    b.flush("flood", log, next_tick);
  }
  // Independent count: lines per 60 s window from the first line, minus the burst.
  std::vector<unsigned long long> expected;
  for (std::uint64_t w = 0; w * kLogWindowUs < n * every_us; ++w) {
    std::uint64_t in = 0;
    for (std::uint64_t i = 0; i < n; ++i) {
      const std::uint64_t dt = i * every_us;
      if (dt >= w * kLogWindowUs && dt < (w + 1) * kLogWindowUs) ++in;
    }
    expected.push_back(in - kLogBurstLines);
  }
  ASSERT_EQ(expected.size(), 3u);
  EXPECT_EQ(summary_counts(log.lines, "flood"), expected);
  EXPECT_EQ(logged, 3u * kLogBurstLines);
  EXPECT_EQ(log.lines.size(), 3u * (kLogBurstLines + 1));
  EXPECT_EQ(b.held_total(), n - 3u * kLogBurstLines);
  EXPECT_EQ(b.summaries(), 3u);
  // The summary names its window.
  EXPECT_NE(log.lines[kLogBurstLines].find("in the 60 s from t=5.000000 (5 logged)"),
            std::string::npos)
      << log.lines[kLogBurstLines];
}

TEST(LogLimiter, RareLinesNeverWaitAndNeedNoSummary) {
  CaptureLogger log;
  LineBudget b;
  int logged = 0;
  for (std::uint64_t t = 0; t < 600000000; t += 30000000) {  // one line every 30 s
    if (b.admit("rare", log, t)) ++logged;
    b.flush("rare", log, t + 80000);
  }
  EXPECT_EQ(logged, 20);
  EXPECT_TRUE(log.lines.empty());  // the caller logs the lines; no summary was needed
  EXPECT_EQ(b.held_total(), 0u);
}

TEST(LogLimiter, KindsAreCountedApart) {
  CaptureLogger log;
  LogLimiter<2> l({"a", "b"}, {2, 3});
  int a = 0, b = 0;
  for (std::uint64_t i = 0; i < 100; ++i) {
    if (l.admit(0, log, i * 1000)) ++a;
    if (l.admit(1, log, i * 1000)) ++b;
  }
  EXPECT_FALSE(l.admit(2, log, 0));  // no such kind
  EXPECT_EQ(a, 2);
  EXPECT_EQ(b, 3);
  l.flush(log, kLogWindowUs);
  EXPECT_EQ(summary_counts(log.lines, "a"), std::vector<unsigned long long>{98});
  EXPECT_EQ(summary_counts(log.lines, "b"), std::vector<unsigned long long>{97});
  EXPECT_EQ(l.held_total(), 98u + 97u);
}

TEST(AlarmLogLimit, ToggledAlarmLogsFiveTransitionsAndASummaryWithItsState) {
  CaptureLogger log;
  ModeMachine modes;
  AlarmLog alarms(log, modes);
  const std::uint64_t t0 = 1000000;
  // 1001 transitions in 60 s (raised on even frames): ends RAISED.
  for (std::uint64_t i = 0; i <= 1000; ++i) {
    EXPECT_TRUE(alarms.set(Alarm::kOffHeading, i % 2 == 0, t0 + i * 50000));
  }
  EXPECT_EQ(alarms.alarms().raised_count(Alarm::kOffHeading), 501u);
  EXPECT_EQ(log.lines.size(), kLogBurstLines);
  // Another alarm is not held back by this one.
  alarms.set(Alarm::kSpeedLost, true, t0 + 100);
  EXPECT_EQ(log.lines.size(), kLogBurstLines + 1);
  alarms.flush(t0 + kLogWindowUs - 1);
  EXPECT_EQ(log.lines.size(), kLogBurstLines + 1);
  alarms.flush(t0 + kLogWindowUs);
  ASSERT_EQ(log.lines.size(), kLogBurstLines + 2);
  EXPECT_EQ(summary_counts(log.lines, "alarm off-heading"),
            std::vector<unsigned long long>{1001 - kLogBurstLines});
  EXPECT_NE(log.lines.back().find("; now RAISED"), std::string::npos) << log.lines.back();
  EXPECT_EQ(alarms.lines_held(), 1001u - kLogBurstLines);
  // A transition after the window is logged again.
  EXPECT_TRUE(alarms.set(Alarm::kOffHeading, false, t0 + kLogWindowUs + 1));
  EXPECT_NE(log.lines.back().find("alarm off-heading cleared"), std::string::npos);
}

}  // namespace
}  // namespace usv::fw
