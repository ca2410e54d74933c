// The rudder order on the wire (Publisher::rudder -> 127245), read back with the tests'
// own field reader and canboat's meaning of the fields (angle order = raw x 1e-4 rad;
// direction order, canboat DIRECTION_RUDDER: 0 no order, 1 move to starboard, 2 move to
// port): never beyond the board's limit, within one step of the order, on the nearest
// step unless that crosses the limit, and "no order" when the angle goes out as 0.
#include "usv/fw/rudder_order.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "../../nmea2000/reference_decoder.hpp"
#include "stage_fixtures.hpp"
#include "usv/control/angles.hpp"
#include "usv/fw/publisher.hpp"
#include "usv/hal/loopback_bus.hpp"
#include "usv/hal/manual_clock.hpp"
#include "usv/n2k/can_id.hpp"
#include "usv/n2k/pgns.hpp"

namespace usv::fw::test::rudder_order_test {
namespace {

struct Wire {
  std::int64_t raw = 0;
  std::int64_t direction = -1;
  double angle_rad() const { return static_cast<double>(raw) * 1e-4; }
};

// A publisher with the given limit over a loopback bus; send() returns the 127245 read.
struct Rig : PublisherRig {
  explicit Rig(double deg) : limit_deg(deg) {
    board.rudder_limit_rad = control::deg_to_rad(deg);
    (void)claims.start(0);
    claims.update(kClaimHoldOffUs);
  }
  double limit_deg;

  Wire send(double cmd_rad) {
    pub.rudder(cmd_rad, 1000000);
    Wire w;
    hal::CanFrame f;
    int n = 0;
    while (peer.receive(f) == hal::CanStatus::kOk) {
      if (n2k::parse_id(f.id).pgn != n2k::pgn::kRudder) continue;
      const n2k::ref::Layout& l = n2k::ref::layout(127245);
      w.raw = n2k::ref::field(l, f.data.data(), f.len, "angle_order");
      w.direction = n2k::ref::field(l, f.data.data(), f.len, "direction");
      ++n;
    }
    EXPECT_EQ(n, 1);
    return w;
  }
};

void check(Rig& r, double cmd_rad) {
  const double limit_rad = r.board.rudder_limit_rad;
  const Wire w = r.send(cmd_rad);
  const double sent = w.angle_rad();
  EXPECT_LE(std::fabs(sent), limit_rad) << "cmd " << cmd_rad << " raw " << w.raw;
  EXPECT_LE(std::fabs(control::rad_to_deg(sent)), r.limit_deg + 1e-9) << "cmd " << cmd_rad;
  EXPECT_LT(std::fabs(sent - cmd_rad), 1e-4 + 1e-12) << "cmd " << cmd_rad;
  // The nearest step, unless that one is beyond the limit.
  const double nearest = std::round(cmd_rad * 1e4);
  if (std::fabs(nearest * 1e-4) <= limit_rad) {
    EXPECT_EQ(static_cast<double>(w.raw), nearest) << "cmd " << cmd_rad;
  } else {
    EXPECT_EQ(std::llabs(w.raw), std::llabs(static_cast<long long>(nearest)) - 1) << cmd_rad;
  }
  EXPECT_EQ(w.direction, w.raw > 0 ? 1 : (w.raw < 0 ? 2 : 0)) << "cmd " << cmd_rad;
}

TEST(RudderOrder, AtTheLimitTheStepGoesTowardZero) {
  Rig r30(30.0);
  // 30 deg = 5235.988 steps: 5236 would be 30.00014 deg.
  EXPECT_EQ(r30.send(control::deg_to_rad(30.0)).raw, 5235);
  EXPECT_EQ(r30.send(-control::deg_to_rad(30.0)).raw, -5235);
  EXPECT_EQ(r30.send(-control::deg_to_rad(30.0)).direction, 2);
  Rig r1(1.0);
  // 1 deg = 174.53 steps: 175 would be 1.0027 deg.
  EXPECT_EQ(r1.send(control::deg_to_rad(1.0)).raw, 174);
  EXPECT_EQ(r1.send(control::deg_to_rad(1.0)).direction, 1);
  // Below the limit: the nearest step (174.4 -> 174, 174.5 -> 175 is beyond: 174).
  EXPECT_EQ(r1.send(0.01744).raw, 174);
  EXPECT_EQ(r1.send(0.0172).raw, 172);
}

TEST(RudderOrder, ZeroGoesOutWithoutADirection) {
  Rig r(30.0);
  for (const double cmd : {0.0, -0.0, 1e-9, -1e-9, 4.9e-5, -4.9e-5}) {
    const Wire w = r.send(cmd);
    EXPECT_EQ(w.raw, 0) << cmd;
    EXPECT_EQ(w.direction, 0) << cmd;  // no order, not "to starboard"
  }
  EXPECT_EQ(r.send(5.1e-5).direction, 1);
  EXPECT_EQ(r.send(-5.1e-5).direction, 2);
}

TEST(RudderOrder, NeverBeyondTheLimitForAnyLimitAndOrder) {
  std::mt19937_64 rng(20261220);
  std::uniform_real_distribution<double> any_limit(0.01, 45.0);
  std::vector<double> limits = {1.0, 30.0, 0.5, 7.5, 25.0, 35.0, 44.99};
  for (int i = 0; i < 40; ++i) limits.push_back(any_limit(rng));
  for (const double limit_deg : limits) {
    Rig r(limit_deg);
    const double lim = r.board.rudder_limit_rad;
    // The limit itself and its neighbours in steps and in doubles, and a sweep.
    for (const double c : {lim, -lim, std::nextafter(lim, 0.0), lim - 0.5e-4, lim - 1e-4}) {
      check(r, c);
    }
    std::uniform_real_distribution<double> any_order(-lim, lim);
    for (int k = 0; k < 200; ++k) check(r, any_order(rng));
    // The order at the limit is the largest step within it.
    const Wire top = r.send(lim);
    EXPECT_GT(static_cast<double>(top.raw + 1) * 1e-4, lim) << limit_deg;
  }
}

TEST(RudderOrder, LimitStepsAgreeWithTheDecodersProduct) {
  EXPECT_EQ(rudder_limit_steps(0.0), 0);
  EXPECT_EQ(rudder_limit_steps(-1.0), 0);
  EXPECT_EQ(rudder_limit_steps(std::nan("")), 0);
  EXPECT_EQ(rudder_limit_steps(10.0), 15708);  // the field's range, pi/2
  EXPECT_EQ(rudder_limit_steps(0.5), 5000);    // exactly on a step: kept
  EXPECT_EQ(rudder_limit_steps(0.0003), 2);    // 3 x 1e-4 is 0.00030000000000000003
  EXPECT_FALSE(rudder_wire_order(std::nan(""), 0.5).steps != 0);
}

}  // namespace
}  // namespace usv::fw::test::rudder_order_test
