// SocketCAN behaviour beyond the shared contract, on a real kernel vcan (label vcan):
// interface re-created under an open bus, interface isolation, controller overflow
// reports, kernel drop counting with a small receive buffer.
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

#include "can_bus_contract.hpp"
#include "usv/hal/posix_clock.hpp"
#include "usv/hal/socketcan_bus.hpp"

namespace usv::hal {
namespace {

using test::make_frame;
using test::seq_of;

struct RealTimeTag {
  static constexpr bool kRealTime = true;
};

bool sh(const std::string& cmd) { return std::system(cmd.c_str()) == 0; }

SocketCanOptions fast_recovery() {
  SocketCanOptions o;
  o.recovery_retry_interval_us = 10000;
  return o;
}

TEST(SocketCan, OpensOnVcanAndReportsMissingInterfaces) {
  SocketCanBus bus;
  const SocketCanOpenResult ok = bus.open("vcan0");
  ASSERT_EQ(ok.status, CanStatus::kOk) << ok.message;
  EXPECT_TRUE(bus.is_open());
  EXPECT_STREQ(bus.ifname(), "vcan0");
  SocketCanBus none;
  const SocketCanOpenResult r = none.open("usvnosuch0");
  EXPECT_EQ(r.status, CanStatus::kDown) << r.message;
  EXPECT_EQ(r.error_number, ENODEV);
}

TEST(SocketCan, InterfacesAreIsolated) {
  SocketCanBus a0, b0, b1;
  ASSERT_EQ(a0.open("vcan0").status, CanStatus::kOk);
  ASSERT_EQ(b0.open("vcan0").status, CanStatus::kOk);
  ASSERT_EQ(b1.open("vcan1").status, CanStatus::kOk);
  ASSERT_EQ(a0.send(make_frame(0x123u, false, 4, 9)), CanStatus::kOk);
  ASSERT_EQ(b0.wait_readable(1000000), CanStatus::kOk);
  CanFrame f;
  EXPECT_EQ(b0.receive(f), CanStatus::kOk);
  EXPECT_EQ(b1.wait_readable(20000), CanStatus::kTimeout);
  EXPECT_EQ(b1.receive(f), CanStatus::kWouldBlock);
}

TEST(SocketCan, InterfaceRecreatedUnderAnOpenBusIsReopenedByName) {
  SocketCanBus a, b;
  ASSERT_EQ(a.open("vcan1", fast_recovery()).status, CanStatus::kOk);
  ASSERT_EQ(b.open("vcan1", fast_recovery()).status, CanStatus::kOk);
  const CanFilter only{0x200u, 0x7FFu, false};
  ASSERT_EQ(b.set_filters(&only, 1), CanStatus::kOk);

  ASSERT_TRUE(sh("ip link del dev vcan1"));
  EXPECT_EQ(a.send(make_frame(0x200u, false, 4, 1)), CanStatus::kDown);
  CanFrame f;
  EXPECT_EQ(b.receive(f), CanStatus::kDown);
  EXPECT_EQ(a.state(), CanBusState::kDown);
  // Gone for a while: calls keep failing, rate-limited probes find nothing.
  PosixMonotonicClock clock;
  clock.sleep_until_us(clock.now_us() + 30000);
  EXPECT_EQ(a.send(make_frame(0x200u, false, 4, 2)), CanStatus::kDown);

  ASSERT_TRUE(sh("ip link add dev vcan1 type vcan && ip link set up dev vcan1"));
  // The receiver must be back on the bus before a frame is sent (a frame sent while it
  // has no socket on the new interface never reaches it, as on a real bus).
  bool back = false;
  for (int i = 0; i < 100 && !back; ++i) {
    back = b.receive(f) == CanStatus::kWouldBlock;
    if (!back) clock.sleep_until_us(clock.now_us() + 10000);
  }
  ASSERT_TRUE(back);
  EXPECT_EQ(b.state(), CanBusState::kErrorActive);
  bool sent = false;
  for (int i = 0; i < 100 && !sent; ++i) {
    const CanStatus s = a.send(make_frame(0x200u, false, 4, 3));
    sent = s == CanStatus::kOk;
    if (!sent) clock.sleep_until_us(clock.now_us() + 10000);
  }
  ASSERT_TRUE(sent);
  ASSERT_EQ(a.send(make_frame(0x201u, false, 4, 4)), CanStatus::kOk);  // filtered out
  bool received = false;
  for (int i = 0; i < 100 && !received; ++i) {
    (void)b.wait_readable(10000);
    const CanStatus s = b.receive(f);
    received = s == CanStatus::kOk;
  }
  ASSERT_TRUE(received);
  EXPECT_EQ(seq_of(f), 3u);
  // The filters were re-applied in the kernel on the new socket.
  EXPECT_EQ(b.wait_readable(20000), CanStatus::kTimeout);
  EXPECT_EQ(b.receive(f), CanStatus::kWouldBlock);
  EXPECT_GE(a.counters().recoveries, 1u);
  EXPECT_GE(b.counters().recoveries, 1u);
  EXPECT_GE(a.counters().down_events, 1u);
  EXPECT_EQ(a.state(), CanBusState::kErrorActive);
}

TEST(SocketCan, SmallReceiveBufferDropsAreCountedExactly) {
  SocketCanOptions small;
  small.rcvbuf_bytes = 4096;  // the kernel doubles and floors it; a handful of frames
  SocketCanBus a, b;
  ASSERT_EQ(a.open("vcan0").status, CanStatus::kOk);
  ASSERT_EQ(b.open("vcan0", small).status, CanStatus::kOk);
  std::uint64_t ok = 0;
  for (std::uint32_t i = 0; i < 500; ++i) {
    if (a.send(make_frame(0x300u, false, 8, i)) == CanStatus::kOk) ++ok;
  }
  RealTimeTag w;
  const std::vector<CanFrame> got = test::drain(w, b, 50000);
  EXPECT_GT(b.counters().rx_dropped_overflow, 0u);
  EXPECT_EQ(got.size() + b.counters().rx_dropped_overflow, ok);
  // The frames that made it are the first ones (the kernel drops the newest).
  for (std::size_t i = 0; i < got.size(); ++i) EXPECT_EQ(seq_of(got[i]), i);
}

TEST(SocketCan, ControllerOverflowReportsCountAsDrops) {
  SocketCanBus a, b;
  ASSERT_EQ(a.open("vcan0").status, CanStatus::kOk);
  ASSERT_EQ(b.open("vcan0").status, CanStatus::kOk);
  const std::uint8_t rx_ovf[8] = {0, CanErrorClass::kCtrlRxOverflow, 0, 0, 0, 0, 0, 0};
  const std::uint8_t active[8] = {0, CanErrorClass::kCtrlActive, 0, 0, 0, 0, 0, 0};
  const std::uint8_t passive[8] = {0, CanErrorClass::kCtrlTxPassive, 0, 0, 0, 0, 0, 0};
  ASSERT_EQ(a.inject_error_frame(CanErrorClass::kController, rx_ovf), CanStatus::kOk);
  ASSERT_EQ(a.inject_error_frame(CanErrorClass::kController, passive), CanStatus::kOk);
  ASSERT_EQ(b.wait_readable(1000000), CanStatus::kOk);
  CanFrame f;
  EXPECT_EQ(b.receive(f), CanStatus::kWouldBlock);
  EXPECT_EQ(b.counters().rx_dropped_overflow, 1u);
  EXPECT_EQ(b.counters().rx_error_frames, 2u);
  EXPECT_EQ(b.state(), CanBusState::kErrorPassive);
  ASSERT_EQ(a.inject_error_frame(CanErrorClass::kController, active), CanStatus::kOk);
  ASSERT_EQ(b.wait_readable(1000000), CanStatus::kOk);
  EXPECT_EQ(b.receive(f), CanStatus::kWouldBlock);
  EXPECT_EQ(b.state(), CanBusState::kErrorActive);
  EXPECT_EQ(b.counters().recoveries, 1u);
  EXPECT_EQ(b.counters().rx_frames, 0u);
}

TEST(SocketCan, FullTransmitQueueIsWouldBlockCountedAndNeverBlocks) {
  // A token-bucket qdisc on vcan1 stands in for a slow real bus: its queue fills and
  // the kernel refuses frames with ENOBUFS.
  ASSERT_TRUE(sh("tc qdisc replace dev vcan1 root tbf rate 8kbit burst 200 limit 160"));
  SocketCanBus a, b;
  ASSERT_EQ(a.open("vcan1").status, CanStatus::kOk);
  ASSERT_EQ(b.open("vcan1").status, CanStatus::kOk);
  PosixMonotonicClock clock;
  std::uint64_t ok = 0, would_block = 0, slowest_us = 0;
  for (std::uint32_t i = 0; i < 300; ++i) {
    const std::uint64_t t0 = clock.now_us();
    const CanStatus s = a.send(make_frame(0x321u, false, 8, i));
    const std::uint64_t dt = clock.now_us() - t0;
    if (dt > slowest_us) slowest_us = dt;
    if (s == CanStatus::kOk) {
      ++ok;
    } else {
      ASSERT_EQ(s, CanStatus::kWouldBlock) << to_string(s);
      ++would_block;
    }
  }
  const bool removed = sh("tc qdisc del dev vcan1 root");
  EXPECT_GT(would_block, 0u);
  EXPECT_EQ(a.counters().tx_dropped_full, would_block);
  EXPECT_EQ(a.counters().tx_frames, ok);
  EXPECT_EQ(a.counters().tx_errors, 0u);
  EXPECT_LT(slowest_us, 200000u) << "send() must not wait for the queue";
  // Refused frames never reach the other sockets; accepted ones all do.
  RealTimeTag w;
  EXPECT_EQ(test::drain(w, b, 50000).size(), ok);
  EXPECT_EQ(a.state(), CanBusState::kErrorActive);
  ASSERT_TRUE(removed);
}

TEST(SocketCan, OpeningADownInterfaceReportsDownAndRecoversWhenItComesUp) {
  ASSERT_TRUE(sh("ip link set dev vcan1 down"));
  SocketCanBus a;
  const SocketCanOpenResult r = a.open("vcan1", fast_recovery());
  ASSERT_EQ(r.status, CanStatus::kOk) << r.message;
  EXPECT_EQ(a.state(), CanBusState::kDown);
  EXPECT_EQ(a.send(make_frame(0x1u, false, 1, 0)), CanStatus::kDown);
  ASSERT_TRUE(sh("ip link set dev vcan1 up"));
  PosixMonotonicClock clock;
  clock.sleep_until_us(clock.now_us() + 20000);
  EXPECT_EQ(a.send(make_frame(0x1u, false, 1, 0)), CanStatus::kOk);
  EXPECT_EQ(a.state(), CanBusState::kErrorActive);
}

}  // namespace
}  // namespace usv::hal
