// The IDENTIFY stage (identify_manoeuvre.hpp) against a plant written here: the first-order
// Nomoto model with a rudder offset, T r' + r = K (delta + delta0), and a servo slewing at
// 40 deg/s towards the stage's order, integrated at 1 ms; the stage runs every 80 ms on the
// sampled heading, rate and rudder feedback (with optional noise), as the tick gives them.
#include "usv/fw/identify_manoeuvre.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

namespace usv::fw {
namespace {

constexpr double kDeg = 0.017453292519943295;

struct Boat {
  double K = 0.5, T = 1.5, offset_rad = 0.0;
  double psi = 1.0, r = 0.0, delta = 0.0;
  void advance(double order_rad, double dt_s) {
    const int n = static_cast<int>(std::lround(dt_s / 0.001));
    for (int i = 0; i < n; ++i) {
      const double step = 40.0 * kDeg * 0.001;
      delta += std::fmax(-step, std::fmin(step, order_rad - delta));
      r += 0.001 * (K * (delta + offset_rad) - r) / T;
      psi += 0.001 * r;
    }
  }
};

BoardConfig board() {
  BoardConfig b;
  b.vessel_K_per_s = 0.3;  // what the board believed: not what the plant is
  b.vessel_T_s = 3.0;
  return b;
}

struct Trial {
  IdentifyManoeuvre m;
  Boat boat;
  std::mt19937 rng{7};
  double rate_noise = 0.0, heading_noise = 0.0;
  std::uint64_t now = 1000000;
  double order = 0.0;
  int ticks = 0;
  int max_abs_order_mismatch = 0;  // orders that were neither +rudder nor -rudder
  explicit Trial(const BoardConfig& b) : m(b) {}
  IdentifyInput input() {
    std::normal_distribution<double> nr(0.0, rate_noise > 0 ? rate_noise : 1e-12);
    std::normal_distribution<double> nh(0.0, heading_noise > 0 ? heading_noise : 1e-12);
    IdentifyInput in;
    in.heading_rad = boat.psi + nh(rng);
    in.rate_radps = boat.r + nr(rng);
    in.rudder_fb_rad = boat.delta;
    in.speed_mps = 2.0;
    in.heading_fresh = in.rate_fresh = in.rudder_fresh = in.speed_fresh = true;
    return in;
  }
  // Ticks until the stage ends (or n ticks). Returns the tick it ended at, -1 if not.
  int go(int n, void (*tweak)(int, IdentifyInput&) = nullptr) {
    for (int i = 0; i < n; ++i) {
      boat.advance(order, 0.08);
      now += 80000;
      IdentifyInput in = input();
      if (tweak != nullptr) tweak(ticks, in);
      ++ticks;
      const IdentifyStep s = m.step(now, in);
      if (s.ended) return ticks;
      order = s.rudder_order_rad;
    }
    return -1;
  }
};

TEST(IdentifyManoeuvre, ZigZagRecoversKTAndOffset) {
  const BoardConfig b = board();
  struct Case {
    double K, T, offset_deg, rate_noise_degps;
  };
  for (const Case c : {Case{0.5, 1.5, 1.5, 0.0}, Case{0.4, 2.0, -2.0, 0.2},
                       Case{1.1, 0.5, 2.0, 0.1}, Case{0.8, 1.0, 0.0, 0.3}}) {
    Trial run(b);
    run.boat.K = c.K;
    run.boat.T = c.T;
    run.boat.offset_rad = c.offset_deg * kDeg;
    run.rate_noise = c.rate_noise_degps * kDeg;
    run.m.start(run.now, run.boat.psi);
    ASSERT_TRUE(run.m.running());
    // The first execution is to starboard, at the board's rudder angle.
    const int end = run.go(3000);
    ASSERT_GT(end, 0) << "K " << c.K;
    const IdentifyResult& r = run.m.result();
    ASSERT_EQ(r.outcome, IdentifyOutcome::kIdentified) << r.detail << " K " << c.K;
    EXPECT_EQ(r.reversals, IdentifyManoeuvre::kReversals);
    EXPECT_NEAR(r.fit.K_per_s, c.K, 0.10 * c.K) << "T " << c.T;
    EXPECT_NEAR(r.fit.T_s, c.T, 0.15 * c.T) << "K " << c.K;
    EXPECT_NEAR(r.fit.rudder_offset_rad, c.offset_deg * kDeg, 0.5 * kDeg) << "K " << c.K;
    EXPECT_NEAR(r.speed_mps, 2.0, 1e-9);
    EXPECT_LT(r.fit.rel_std, IdentifyManoeuvre::kMaxRelStd);
    EXPECT_FALSE(run.m.running());
    EXPECT_EQ(run.m.diagnostics().ended[0], 1u);
  }
}

TEST(IdentifyManoeuvre, OrdersTheZigZagAndReversesAtTheHeadingChange) {
  BoardConfig b = board();
  b.identify_rudder_rad = 15.0 * kDeg;
  b.identify_heading_change_rad = 5.0 * kDeg;
  IdentifyManoeuvre m(b);
  Boat boat;
  const double psi0 = 6.2;  // near north: the change is measured through 0 / 2 pi
  boat.psi = psi0;
  std::uint64_t now = 0;
  m.start(now, psi0);
  double order = 0.0;
  double last_change = 0.0;
  int reversals = 0;
  for (int i = 0; i < 2000; ++i) {
    boat.advance(order, 0.08);
    now += 80000;
    IdentifyInput in;
    in.heading_rad = std::fmod(boat.psi, 2.0 * 3.141592653589793);
    in.rate_radps = boat.r;
    in.rudder_fb_rad = boat.delta;
    in.speed_mps = 2.0;
    in.heading_fresh = in.rate_fresh = in.rudder_fresh = in.speed_fresh = true;
    const IdentifyStep s = m.step(now, in);
    if (s.ended) break;
    const double change = boat.psi - psi0;
    if (i == 0) {
      EXPECT_DOUBLE_EQ(s.rudder_order_rad, 15.0 * kDeg);
    }
    EXPECT_DOUBLE_EQ(std::fabs(s.rudder_order_rad), 15.0 * kDeg);
    if (order != 0.0 && s.rudder_order_rad != order) {
      ++reversals;
      // Reversed on the first sample past the change, never before.
      if (s.rudder_order_rad < 0.0) {
        EXPECT_GE(change, 5.0 * kDeg);
        EXPECT_LT(last_change, 5.0 * kDeg);
      } else {
        EXPECT_LE(change, -5.0 * kDeg);
        EXPECT_GT(last_change, -5.0 * kDeg);
      }
    }
    last_change = change;
    order = s.rudder_order_rad;
  }
  EXPECT_EQ(reversals, IdentifyManoeuvre::kReversals - 1);  // the last one ends it
  EXPECT_EQ(m.result().outcome, IdentifyOutcome::kIdentified);
}

void lose_rudder(int t, IdentifyInput& in) {
  if (t >= 100) in.rudder_fresh = false;
}
void alarm_at_100(int t, IdentifyInput& in) {
  if (t >= 100) in.alarm_bits = 1u << 6;  // rudder-jam
}
void obstacle_at_100(int t, IdentifyInput& in) {
  if (t >= 100) in.clearance_m = -0.5;
}
void slow_from_100(int t, IdentifyInput& in) {
  if (t >= 100) in.speed_mps = 0.5;
}
void slow_briefly(int t, IdentifyInput& in) {
  if (t >= 100 && t < 106) in.speed_mps = 0.5;  // 0.48 s: not an abort
}

TEST(IdentifyManoeuvre, AbortsWithTheReason) {
  const BoardConfig b = board();
  struct Case {
    void (*tweak)(int, IdentifyInput&);
    IdentifyOutcome outcome;
    int end_tick;  // the tick it must end at
  };
  // Slow: below the minimum from tick 100 (t = 8.0 s), aborted once 1 s has passed.
  for (const Case c : {Case{lose_rudder, IdentifyOutcome::kSensorLost, 101},
                       Case{alarm_at_100, IdentifyOutcome::kAlarm, 101},
                       Case{obstacle_at_100, IdentifyOutcome::kObstacle, 101},
                       Case{slow_from_100, IdentifyOutcome::kTooSlow, 101 + 12 + 1}}) {
    Trial run(b);
    run.m.start(run.now, run.boat.psi);
    EXPECT_EQ(run.go(3000, c.tweak), c.end_tick) << to_string(c.outcome);
    EXPECT_EQ(run.m.result().outcome, c.outcome);
    EXPECT_FALSE(run.m.result().fitted);
    EXPECT_EQ(run.m.diagnostics().ended[static_cast<std::size_t>(c.outcome)], 1u);
    if (c.outcome == IdentifyOutcome::kAlarm) {
      EXPECT_EQ(run.m.result().alarm, 6);
    }
    // Ended: the stage orders nothing more and does not end twice.
    IdentifyInput in = run.input();
    const IdentifyStep s = run.m.step(run.now + 80000, in);
    EXPECT_FALSE(s.ended);
    EXPECT_EQ(s.rudder_order_rad, 0.0);
    EXPECT_EQ(run.m.results(), 1u);
  }
  Trial brief(b);
  brief.m.start(brief.now, brief.boat.psi);
  EXPECT_GT(brief.go(3000, slow_briefly), 0);
  EXPECT_EQ(brief.m.result().outcome, IdentifyOutcome::kIdentified);
}

TEST(IdentifyManoeuvre, DurationExceededWhenTheBoatDoesNotTurnEnough) {
  BoardConfig b = board();
  b.identify_max_duration_us = 20000000;
  Trial run(b);
  run.boat.K = 0.01;  // 0.1 deg/s at 10 deg of rudder: 10 deg takes 100 s
  run.m.start(run.now, run.boat.psi);
  const int end = run.go(3000);
  EXPECT_EQ(end, 251);  // the first tick past 20 s
  EXPECT_EQ(run.m.result().outcome, IdentifyOutcome::kDurationExceeded);
  EXPECT_EQ(run.m.result().reversals, 0);
}

TEST(IdentifyManoeuvre, PoorFitIsReportedNeverIdentified) {
  const BoardConfig b = board();
  Trial run(b);
  run.rate_noise = 8.0 * kDeg;  // a rate sensor that is mostly noise
  run.m.start(run.now, run.boat.psi);
  ASSERT_GT(run.go(3000), 0);
  const IdentifyResult& r = run.m.result();
  EXPECT_EQ(r.outcome, IdentifyOutcome::kPoorFit);
  EXPECT_TRUE(r.fitted);
  EXPECT_GT(std::strlen(r.detail), 0u);
  char table[1024];
  EXPECT_EQ(identified_vessel_table(r, 2.0, table, sizeof table), 0u);
  EXPECT_STREQ(table, "");
}

TEST(IdentifyManoeuvre, CancelAndChainBreak) {
  const BoardConfig b = board();
  Trial run(b);
  run.m.start(run.now, run.boat.psi);
  ASSERT_EQ(run.go(50), -1);
  run.now += 80000;  // a skipped tick: the next row would span two periods
  ASSERT_EQ(run.go(1), -1);
  EXPECT_EQ(run.m.diagnostics().chain_breaks, 1u);
  run.m.cancel(run.now);
  EXPECT_FALSE(run.m.running());
  EXPECT_EQ(run.m.result().outcome, IdentifyOutcome::kCancelled);
  run.m.cancel(run.now);  // not running: nothing
  EXPECT_EQ(run.m.diagnostics().ended[static_cast<std::size_t>(IdentifyOutcome::kCancelled)], 1u);
}

TEST(IdentifyManoeuvre, VesselTableInBoardFileSyntax) {
  const BoardConfig b = board();
  Trial run(b);
  run.boat.K = 0.5;
  run.boat.T = 1.5;
  run.m.start(run.now, run.boat.psi);
  ASSERT_GT(run.go(3000), 0);
  const IdentifyResult& r = run.m.result();
  ASSERT_EQ(r.outcome, IdentifyOutcome::kIdentified);
  char table[1024];
  ASSERT_GT(identified_vessel_table(r, 3.0, table, sizeof table), 0u);
  EXPECT_NE(std::strstr(table, "[vessel]\n"), nullptr);
  double K = 0, T = 0, U = 0;
  const char* k = std::strstr(table, "\nK = ");
  const char* t = std::strstr(table, "\nT = ");
  const char* u = std::strstr(table, "\nspeed_mps = ");
  ASSERT_TRUE(k && t && u);
  ASSERT_EQ(std::sscanf(k, "\nK = %lf", &K), 1);
  ASSERT_EQ(std::sscanf(t, "\nT = %lf", &T), 1);
  ASSERT_EQ(std::sscanf(u, "\nspeed_mps = %lf", &U), 1);
  EXPECT_NEAR(K, r.fit.K_per_s, 1e-4);
  EXPECT_NEAR(T, r.fit.T_s, 1e-4);
  EXPECT_NEAR(U, 2.0, 1e-2);
  // Nomoto's similarity to the board's 3 m/s: K x 1.5, T / 1.5.
  char want[64];
  std::snprintf(want, sizeof want, "K = %.4f, T = %.4f there", r.fit.K_per_s * 1.5,
                r.fit.T_s / 1.5);
  EXPECT_NE(std::strstr(table, want), nullptr) << table;
}

}  // namespace
}  // namespace usv::fw
