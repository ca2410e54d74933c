// The simulated world: determinism, noise statistics, latency, faults.
#include "usv/sim/world.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace usv::sim {
namespace {

Scenario base() {
  Scenario sc;
  sc.name = "w";
  sc.duration_s = 100.0;
  sc.route.waypoints = {{0.0, 0.0}, {0.0, 100.0}};
  return sc;
}

TEST(World, SameSeedSameRunDifferentSeedDifferentRun) {
  Scenario sc = base();
  sc.environment.heading_noise_rad = 0.02;
  sc.environment.wave_yaw_rate_radps = 0.03;
  World a(sc, 10000), b(sc, 10000);
  sc.seed = 2;
  World c(sc, 10000);
  bool differs = false;
  for (int i = 0; i < 500; ++i) {
    a.set_rudder_order(0.1);
    b.set_rudder_order(0.1);
    c.set_rudder_order(0.1);
    a.step();
    b.step();
    c.step();
    const Measurements ma = a.measure(), mb = b.measure(), mc = c.measure();
    ASSERT_EQ(ma.heading_rad, mb.heading_rad);
    ASSERT_EQ(a.state()[kX], b.state()[kX]);
    differs = differs || ma.heading_rad != mc.heading_rad;
  }
  EXPECT_TRUE(differs);
}

TEST(World, WaveDisturbanceHasTheRequestedRmsYawRate) {
  Scenario sc = base();
  sc.environment.wave_yaw_rate_radps = 0.05;
  World w(sc, 10000);
  double sum_sq = 0;
  const int n = 200000;  // 2000 s, ~1000 correlation times
  for (int i = 0; i < n; ++i) {
    w.step();
    sum_sq += w.state()[kR] * w.state()[kR];
  }
  EXPECT_NEAR(std::sqrt(sum_sq / n), 0.05, 0.005);
}

TEST(World, HeadingNoiseStatistics) {
  Scenario sc = base();
  sc.environment.heading_noise_rad = 0.01;
  sc.start.heading_rad = 1.0;
  World w(sc, 10000);
  double s = 0, s2 = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    const double e = w.measure().heading_rad - 1.0;
    s += e;
    s2 += e * e;
  }
  EXPECT_NEAR(s / n, 0.0, 0.0005);
  EXPECT_NEAR(std::sqrt(s2 / n), 0.01, 0.0005);
}

// The GNSS velocity's noise: each axis of the velocity that COG and SOG are taken from has
// the requested sigma and no bias, against the same world without it; the other sensors'
// streams are untouched by it (the heading the same bits in both).
TEST(World, VelocityNoiseStatistics) {
  Scenario sc = base();
  sc.environment.heading_noise_rad = 0.01;
  sc.start.heading_rad = 1.0;
  World clean(sc, 10000);
  sc.environment.velocity_noise_mps = 0.1;
  World noisy(sc, 10000);
  double se = 0, sn = 0, se2 = 0, sn2 = 0, sen = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    const Measurements a = clean.measure(), b = noisy.measure();
    ASSERT_EQ(a.heading_rad, b.heading_rad);
    const double de = b.sog_mps * std::sin(b.cog_rad) - a.sog_mps * std::sin(a.cog_rad);
    const double dn = b.sog_mps * std::cos(b.cog_rad) - a.sog_mps * std::cos(a.cog_rad);
    se += de;
    sn += dn;
    se2 += de * de;
    sn2 += dn * dn;
    sen += de * dn;
  }
  EXPECT_NEAR(se / n, 0.0, 0.005);
  EXPECT_NEAR(sn / n, 0.0, 0.005);
  EXPECT_NEAR(std::sqrt(se2 / n), 0.1, 0.005);
  EXPECT_NEAR(std::sqrt(sn2 / n), 0.1, 0.005);
  EXPECT_NEAR(sen / n, 0.0, 0.0005);  // the axes independent
}

TEST(World, LatencyDelaysTheMeasurement) {
  Scenario sc = base();
  sc.environment.sensor_latency_s = 0.2;
  World w(sc, 10000);
  std::vector<double> truth;
  for (int i = 0; i < 100; ++i) {
    w.set_rudder_order(0.3);
    w.step();
    truth.push_back(w.heading_rad());
    if (i >= 20) {
      ASSERT_NEAR(w.measure().heading_rad, truth[static_cast<std::size_t>(i - 20)], 1e-12);
    }
  }
}

TEST(World, FaultWindows) {
  Scenario sc = base();
  sc.faults.push_back({FaultKind::kHeadingStop, 0.5, 1.0});
  sc.faults.push_back({FaultKind::kPositionFreeze, 0.2, 0.6});
  sc.faults.push_back({FaultKind::kRudderJam, 0.3, 0.8});
  World w(sc, 10000);
  double frozen_y = 0.0;
  for (int i = 1; i <= 120; ++i) {
    w.set_rudder_order(0.4);
    const double rudder_before = w.rudder_rad();
    w.step();
    const double t = w.now_s();
    const Measurements m = w.measure();
    EXPECT_EQ(m.heading_ok, !(t >= 0.5 - 1e-9 && t < 1.0 - 1e-9)) << t;
    if (i == 20) frozen_y = m.y_m;
    if (t > 0.2 && t < 0.59) {
      EXPECT_EQ(m.y_m, frozen_y) << t;
    }
    if (t > 0.65) {
      EXPECT_NEAR(m.y_m, w.state()[kY], 1e-12);
    }
    if (t > 0.305 && t < 0.795) {
      EXPECT_EQ(w.rudder_rad(), rudder_before) << "jammed at " << t;
    }
  }
  EXPECT_NEAR(w.rudder_rad(), 0.4, 1e-12);  // released and reached the order
}

TEST(World, ClearanceIsTrackedEveryStep) {
  Scenario sc = base();
  sc.obstacles.push_back(ObstacleSpec{3.0, 10.0, 2.0, 5.0, 1.0, 0.001, 0.0, 0.0});
  World w(sc, 10000);
  for (int i = 0; i < 1000; ++i) w.step();  // straight north along x = 0
  EXPECT_NEAR(w.min_clearance_m(), 2.0, 1e-6);
}

}  // namespace
}  // namespace usv::sim
