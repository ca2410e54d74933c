#include "usv/fw/alarms.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace {

using namespace usv::fw;

TEST(Alarms, SetReportsTransitionsAndCountsRaises) {
  AlarmSet s;
  EXPECT_TRUE(s.set(Alarm::kHeadingLost, true));
  EXPECT_FALSE(s.set(Alarm::kHeadingLost, true));
  EXPECT_TRUE(s.active(Alarm::kHeadingLost));
  EXPECT_EQ(s.bits(), alarm_bit(Alarm::kHeadingLost));
  EXPECT_TRUE(s.set(Alarm::kHeadingLost, false));
  EXPECT_TRUE(s.set(Alarm::kHeadingLost, true));
  EXPECT_EQ(s.raised_count(Alarm::kHeadingLost), 2u);
  EXPECT_EQ(s.raised_count(Alarm::kRudderJam), 0u);
  for (std::size_t i = 0; i < kAlarmCount; ++i) {
    EXPECT_STRNE(to_string(static_cast<Alarm>(i)), "?");
  }
}

TEST(Freshness, TimeoutBoundary) {
  Freshness f;
  EXPECT_FALSE(f.fresh(0, 1000));
  f.accept(5000);
  EXPECT_TRUE(f.fresh(6000, 1000));
  EXPECT_FALSE(f.fresh(6001, 1000));
  f.accept(4000);  // older stamp does not move the freshness back
  EXPECT_EQ(f.last_us(), 5000u);
  EXPECT_TRUE(f.fresh(4500, 1000));
  EXPECT_EQ(f.age_us(5600), 600u);
}

// Three sources, role timeout 100 us: a later source is used only while every earlier one
// has been silent for its window, twice its own last frame interval, kept within half the
// timeout and the whole timeout; the earlier one takes over again at once.
TEST(SourcePriority, FirstDeliveringSourceWinsAndFailsOver) {
  SourcePriority<3> p;
  EXPECT_EQ(p.active(), -1);
  EXPECT_TRUE(p.admit(2, 0, 100));  // nobody delivered yet: anyone may
  EXPECT_FALSE(p.used(2, 0));       // the first use is not a switch
  EXPECT_EQ(p.active(), 2);
  EXPECT_TRUE(p.admit(0, 10, 100));
  EXPECT_TRUE(p.used(0, 10));           // the first source takes over at once
  EXPECT_EQ(p.window_us(0, 100), 50u);  // no interval yet: half the timeout
  EXPECT_FALSE(p.used(0, 30));
  EXPECT_FALSE(p.used(0, 50));  // every 20 us: window max(40, 50) = 50
  EXPECT_EQ(p.window_us(0, 100), 50u);
  EXPECT_FALSE(p.admit(1, 100, 100));  // silent for 50: still its window
  EXPECT_TRUE(p.admit(1, 101, 100));
  EXPECT_TRUE(p.used(1, 101));
  EXPECT_EQ(p.active(), 1);
  EXPECT_FALSE(p.admit(2, 150, 100));  // source 1 now delivers
  EXPECT_TRUE(p.admit(0, 150, 100));   // the first is always admitted
  EXPECT_FALSE(p.admit(3, 150, 100));  // beyond the list
  EXPECT_FALSE(p.used(3, 150));
  EXPECT_TRUE(p.used(0, 150));
  EXPECT_EQ(p.active(), 0);
}

// A source that sends every 80 us under a 100 us timeout: twice its interval would be 160,
// so the window is the whole timeout (a standby never gets in on an ordinary gap); an
// outage longer than 2 s is not taken as its interval.
TEST(SourcePriority, WindowFollowsTheSourcesOwnIntervalWithinTheTimeout) {
  SourcePriority<2> q;
  (void)q.used(0, 0);
  (void)q.used(0, 80);
  EXPECT_EQ(q.window_us(0, 100), 100u);
  EXPECT_FALSE(q.admit(1, 180, 100));
  EXPECT_TRUE(q.admit(1, 181, 100));
  EXPECT_EQ(q.window_us(0, 250), 160u);   // under a longer timeout: twice the interval
  EXPECT_EQ(q.window_us(0, 1000), 500u);  // but never under half the timeout
  (void)q.used(0, 80 + 3000000);          // back after 3 s
  EXPECT_EQ(q.window_us(0, 250), 160u);
  (void)q.used(0, 80 + 3000000 + 300);
  EXPECT_EQ(q.window_us(0, 1000), 600u);
  EXPECT_EQ(q.window_us(0, 400), 400u);
}

TEST(JamDetector, NeedsPersistentError) {
  JamDetector j(0.1, 2000000);
  EXPECT_FALSE(j.update(0, 0.3, 0.0, true));
  EXPECT_FALSE(j.update(1999999, 0.3, 0.0, true));
  EXPECT_TRUE(j.update(2000000, 0.3, 0.0, true));
  // Error shrinks below the threshold but above half: stays latched.
  EXPECT_TRUE(j.update(2100000, 0.3, 0.22, true));
  EXPECT_FALSE(j.update(2200000, 0.3, 0.28, true));
  // A transient error shorter than the hold time never raises.
  EXPECT_FALSE(j.update(3000000, 0.5, 0.0, true));
  EXPECT_FALSE(j.update(3500000, 0.5, 0.45, true));
  EXPECT_FALSE(j.update(6000000, 0.5, 0.0, true));
  EXPECT_FALSE(j.update(7000000, 0.5, 0.0, false));  // feedback lost: suspended, reset
  EXPECT_FALSE(j.update(8500000, 0.5, 0.0, true));   // timer restarted at 8.5 s
  EXPECT_TRUE(j.update(10500000, 0.5, 0.0, true));
}

TEST(LimitMonitor, HysteresisAndNaN) {
  LimitMonitor m(10.0);
  EXPECT_FALSE(m.update(9.9));
  EXPECT_TRUE(m.update(-10.5));
  EXPECT_TRUE(m.update(8.5));   // above 80 %: still raised
  EXPECT_FALSE(m.update(7.9));  // cleared
  EXPECT_TRUE(m.update(std::nan("")));
}

}  // namespace
