// Loopback-specific behaviour beyond the shared contract: several nodes, node-level
// faults, exact queue bounds, exact timestamps, the TX-full hook, threads with a mutex.
#include <gtest/gtest.h>

#include <mutex>
#include <thread>
#include <vector>

#include "can_bus_contract.hpp"
#include "usv/hal/loopback_bus.hpp"
#include "usv/hal/manual_clock.hpp"

namespace usv::hal {
namespace {

using test::make_frame;
using test::seq_of;

std::vector<std::uint32_t> drain_seqs(CanBus& bus) {
  std::vector<std::uint32_t> out;
  CanFrame f;
  while (bus.receive(f) == CanStatus::kOk) out.push_back(seq_of(f));
  return out;
}

TEST(Loopback, EveryOtherNodeGetsEachFrameThroughItsOwnFilters) {
  ManualClock clock;
  LoopbackNetwork net(clock);
  LoopbackBus a(net, 16), b(net, 16), c(net, 16);
  EXPECT_EQ(net.node_count(), 3u);
  const CanFilter only_std{0x100u, 0x700u, false};
  ASSERT_EQ(c.set_filters(&only_std, 1), CanStatus::kOk);
  ASSERT_EQ(a.send(make_frame(0x09F11223u, true, 8, 1)), CanStatus::kOk);
  ASSERT_EQ(b.send(make_frame(0x123u, false, 8, 2)), CanStatus::kOk);
  EXPECT_EQ(drain_seqs(a), (std::vector<std::uint32_t>{2}));
  EXPECT_EQ(drain_seqs(b), (std::vector<std::uint32_t>{1}));
  EXPECT_EQ(drain_seqs(c), (std::vector<std::uint32_t>{2}));
}

TEST(Loopback, QueueBoundIsExactAndOverflowIsCounted) {
  ManualClock clock;
  LoopbackNetwork net(clock);
  LoopbackBus a(net, 4), b(net, 4);
  for (std::uint32_t i = 0; i < 10; ++i)
    ASSERT_EQ(a.send(make_frame(1, true, 8, i)), CanStatus::kOk);
  EXPECT_EQ(b.rx_queued(), 4u);
  EXPECT_EQ(b.counters().rx_dropped_overflow, 6u);
  // The oldest frames are kept (newest dropped, like a full socket buffer).
  EXPECT_EQ(drain_seqs(b), (std::vector<std::uint32_t>{0, 1, 2, 3}));
  // Wrap-around keeps FIFO order.
  for (std::uint32_t round = 0; round < 5; ++round) {
    for (std::uint32_t i = 0; i < 3; ++i) {
      ASSERT_EQ(a.send(make_frame(1, true, 8, 100 * round + i)), CanStatus::kOk);
    }
    EXPECT_EQ(drain_seqs(b),
              (std::vector<std::uint32_t>{100 * round, 100 * round + 1, 100 * round + 2}));
  }
  EXPECT_EQ(b.counters().rx_dropped_overflow, 6u);
  EXPECT_EQ(b.counters().rx_frames, 19u);
}

TEST(Loopback, TimestampIsTheClockAtTheSend) {
  ManualClock clock(1000);
  LoopbackNetwork net(clock);
  LoopbackBus a(net, 8), b(net, 8);
  ASSERT_EQ(a.send(make_frame(1, true, 8, 0)), CanStatus::kOk);
  clock.advance_us(1234);
  ASSERT_EQ(a.send(make_frame(1, true, 8, 1)), CanStatus::kOk);
  clock.advance_us(10);
  CanFrame f;
  ASSERT_EQ(b.receive(f), CanStatus::kOk);
  EXPECT_EQ(f.timestamp_us, 1000u);
  ASSERT_EQ(b.receive(f), CanStatus::kOk);
  EXPECT_EQ(f.timestamp_us, 2234u);
}

TEST(Loopback, ANodeDownMissesTrafficAndKeepsItsQueue) {
  ManualClock clock;
  LoopbackNetwork net(clock);
  LoopbackBus a(net, 8), b(net, 8), c(net, 8);
  ASSERT_EQ(a.send(make_frame(1, true, 8, 1)), CanStatus::kOk);  // queued at b and c
  b.set_down(true);
  EXPECT_EQ(b.state(), CanBusState::kDown);
  EXPECT_EQ(a.state(), CanBusState::kErrorActive);
  ASSERT_EQ(a.send(make_frame(1, true, 8, 2)), CanStatus::kOk);  // c only
  CanFrame f;
  EXPECT_EQ(b.receive(f), CanStatus::kDown);
  EXPECT_EQ(b.send(f), CanStatus::kDown);
  EXPECT_EQ(b.wait_readable(0), CanStatus::kDown);
  b.set_down(true);  // no second transition
  EXPECT_EQ(b.counters().down_events, 1u);
  b.set_down(false);
  EXPECT_EQ(b.counters().recoveries, 1u);
  EXPECT_EQ(drain_seqs(b), (std::vector<std::uint32_t>{1}));
  EXPECT_EQ(drain_seqs(c), (std::vector<std::uint32_t>{1, 2}));
  EXPECT_EQ(b.counters().tx_errors, 1u);
}

TEST(Loopback, TxFullHookIsCountedAndNothingIsSent) {
  ManualClock clock;
  LoopbackNetwork net(clock);
  LoopbackBus a(net, 8), b(net, 8);
  a.set_tx_full(true);
  EXPECT_EQ(a.send(make_frame(1, true, 8, 1)), CanStatus::kWouldBlock);
  EXPECT_EQ(a.counters().tx_dropped_full, 1u);
  EXPECT_EQ(a.counters().tx_frames, 0u);
  a.set_tx_full(false);
  EXPECT_EQ(a.send(make_frame(1, true, 8, 2)), CanStatus::kOk);
  EXPECT_EQ(drain_seqs(b), (std::vector<std::uint32_t>{2}));
}

TEST(Loopback, NodesBeyondTheLimitStayDetachedAndSaySo) {
  ManualClock clock;
  LoopbackNetwork net(clock);
  std::vector<std::unique_ptr<LoopbackBus>> nodes;
  for (std::size_t i = 0; i < LoopbackNetwork::kMaxNodes; ++i) {
    nodes.push_back(std::make_unique<LoopbackBus>(net, 2));
    EXPECT_TRUE(nodes.back()->attached());
  }
  LoopbackBus extra(net, 2);
  EXPECT_FALSE(extra.attached());
  EXPECT_EQ(extra.send(make_frame(1, true, 8, 1)), CanStatus::kIoError);
  nodes.pop_back();  // detaching frees a slot
  EXPECT_EQ(net.node_count(), LoopbackNetwork::kMaxNodes - 1);
  LoopbackBus late(net, 2);
  EXPECT_TRUE(late.attached());
}

TEST(Loopback, OutlivingTheNetworkIsSafeAndReportsDown) {
  ManualClock clock;
  auto net = std::make_unique<LoopbackNetwork>(clock);
  LoopbackBus a(*net, 2);
  EXPECT_EQ(a.state(), CanBusState::kErrorActive);
  net.reset();
  EXPECT_FALSE(a.attached());
  EXPECT_EQ(a.state(), CanBusState::kDown);
  CanFrame f;
  EXPECT_EQ(a.send(make_frame(1, true, 8, 1)), CanStatus::kIoError);
  EXPECT_EQ(a.receive(f), CanStatus::kIoError);
}

TEST(Loopback, BytesPastLenArriveAsZero) {
  ManualClock clock;
  LoopbackNetwork net(clock);
  LoopbackBus a(net, 2), b(net, 2);
  CanFrame f = make_frame(1, true, 8, 0xFFFFFFFFu);
  f.len = 3;
  ASSERT_EQ(a.send(f), CanStatus::kOk);
  CanFrame g;
  ASSERT_EQ(b.receive(g), CanStatus::kOk);
  EXPECT_EQ(g.len, 3u);
  for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ(g.data[i], f.data[i]);
  for (std::size_t i = 3; i < 8; ++i) EXPECT_EQ(g.data[i], 0u);
}

TEST(Loopback, TwoThreadsSerialisedByOneMutex) {
  ManualClock clock;
  LoopbackNetwork net(clock);
  LoopbackBus a(net, 64), b(net, 64);
  std::mutex m;
  constexpr std::uint32_t kN = 5000;
  std::thread producer([&] {
    for (std::uint32_t i = 0; i < kN;) {
      std::lock_guard<std::mutex> lock(m);
      if (b.rx_queued() < b.rx_capacity()) {
        if (a.send(make_frame(1, true, 8, i)) == CanStatus::kOk) ++i;
      }
    }
  });
  std::vector<std::uint32_t> got;
  while (got.size() < kN) {
    std::lock_guard<std::mutex> lock(m);
    CanFrame f;
    while (b.receive(f) == CanStatus::kOk) got.push_back(seq_of(f));
  }
  producer.join();
  ASSERT_EQ(got.size(), kN);
  for (std::uint32_t i = 0; i < kN; ++i) ASSERT_EQ(got[i], i);
  EXPECT_EQ(b.counters().rx_dropped_overflow, 0u);
}

}  // namespace
}  // namespace usv::hal
