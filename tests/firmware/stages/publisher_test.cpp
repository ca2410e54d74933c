// Publisher (and BusPort) through their own API over a loopback network: nothing but the
// claim while the address is not ours, then the schedule of 127245 / 127237 + status /
// 129283 / heartbeat, the status sent at once when due, the rudder order as given.
#include "usv/fw/publisher.hpp"

#include <gtest/gtest.h>

#include <map>

#include "stage_fixtures.hpp"
#include "usv/hal/loopback_bus.hpp"
#include "usv/hal/manual_clock.hpp"
#include "usv/n2k/can_id.hpp"
#include "usv/n2k/pgns.hpp"

namespace usv::fw::test::publisher_test {
namespace {

struct Rig : PublisherRig {
  SteerOutput steer{};
  TickStats timing{};
  std::map<n2k::Pgn, int> seen;
  PublishInput input(double cmd, bool ran) const {
    return PublishInput{cmd, ran, steer, true, 1.0, timing};
  }
  void read() {
    hal::CanFrame f;
    while (peer.receive(f) == hal::CanStatus::kOk) ++seen[n2k::parse_id(f.id).pgn];
  }
};

TEST(Publisher, NothingWhileTheAddressIsNotOurs) {
  Rig r;
  (void)r.claims.start(1000000);
  r.pub.heartbeat_due();
  r.pub.publish(r.input(0.1, false), 0, 1100000);  // inside the 250 ms hold-off
  r.read();
  EXPECT_TRUE(r.seen.empty());
  EXPECT_EQ(r.diag.rudder_commands_held, 1u);
  EXPECT_GE(r.diag.tx_held_back, 3u);  // 127245, 127237 (fast packet), status
}

TEST(Publisher, ScheduleAfterTheHoldOff) {
  Rig r;
  (void)r.claims.start(0);
  r.pub.heartbeat_due();
  std::uint64_t t = 1000000;
  for (std::uint64_t tick = 0; tick < 24; ++tick, t += 80000) {
    r.pub.publish(r.input(0.05, true), tick, t);
  }
  r.read();
  EXPECT_EQ(r.seen[n2k::pgn::kRudder], 24);
  EXPECT_EQ(r.seen[n2k::pgn::kPropAutopilotStatus], 8);  // ticks 0, 3, ..., 21
  // 127237 with every status: its 21 bytes in 4 fast-packet frames (6 + 7 + 7 + 1).
  EXPECT_EQ(r.seen[n2k::pgn::kHeadingTrackControl], 8 * 4);
  EXPECT_EQ(r.seen[n2k::pgn::kCrossTrackError], 0);  // STANDBY: no cross-track error
  EXPECT_EQ(r.seen[n2k::pgn::kHeartbeat], 1);        // once, then every 60 s
  EXPECT_EQ(r.diag.tx_held_back, 0u);
}

TEST(Publisher, StatusAtOnceWhenDue) {
  Rig r;
  (void)r.claims.start(0);
  r.pub.publish(r.input(0.0, false), 1, 1000000);  // not a status tick
  r.read();
  EXPECT_EQ(r.seen[n2k::pgn::kPropAutopilotStatus], 0);
  r.alarms.set(Alarm::kSpeedLost, true, 1000000);  // a change: status due
  EXPECT_TRUE(r.alarms.status_due());
  r.pub.publish(r.input(0.0, false), 2, 1080000);
  r.read();
  EXPECT_EQ(r.seen[n2k::pgn::kPropAutopilotStatus], 1);
  EXPECT_FALSE(r.alarms.status_due());
}

TEST(Publisher, RudderOrderAsGiven) {
  Rig r;
  (void)r.claims.start(0);
  r.pub.rudder(-0.2, 1000000);
  hal::CanFrame f;
  ASSERT_EQ(r.peer.receive(f), hal::CanStatus::kOk);
  n2k::Rudder m;
  n2k::DecodeDiagnostics d;
  ASSERT_EQ(n2k::decode(f, m, d), n2k::DecodeStatus::kOk);
  ASSERT_TRUE(m.angle_order_rad.has_value());
  EXPECT_NEAR(*m.angle_order_rad, -0.2, 1e-4);
  EXPECT_EQ(m.direction_order, n2k::RudderDirectionOrder::kToPort);
  EXPECT_EQ(n2k::parse_id(f.id).source, 100);  // the address claimed
}

}  // namespace
}  // namespace usv::fw::test::publisher_test
