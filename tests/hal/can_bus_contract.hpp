#pragma once
// One behavioural suite for every CanBus backend (loopback in-process, SocketCAN on a
// real vcan). A backend is a fixture-owned struct B with:
//   bool setup(std::string& why)     open two nodes on one bus (false: fail with why)
//   CanBus& tx(); CanBus& rx();       two nodes on the same bus
//   std::uint64_t now_us();           the clock receive timestamps are on
//   void let_time_pass(std::uint64_t us)   sleep (real) or advance (manual)
//   void set_link_up(bool up)         whole bus down/up while both nodes stay open
//   void inject_bus_off_at_rx(); void inject_error_passive_at_rx();
//   void inject_restart_at_rx();      controller reports, as error frames would give
//   static constexpr std::uint64_t kTimestampSlackUs   allowed stamp error (kernel->mono)
//   static constexpr bool kRealTime   wait_readable really waits
//   std::uint64_t system_drops()      drops no socket can see (kernel backlog), 0 if none
// Expectations come from independent references: a brute-force filter predicate, the
// sequence numbers written into the frames, the counts of send() results.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "alloc_counter.hpp"
#include "can_test_frames.hpp"
#include "usv/hal/can_bus.hpp"

namespace usv::hal::test {

// Takes every frame queued at bus (until kWouldBlock), waiting up to settle_us for late
// ones on a real bus. Returns the frames; status_out gets the last non-kOk status.
template <class B>
std::vector<CanFrame> drain(B& backend, CanBus& bus, std::uint32_t settle_us = 50000) {
  std::vector<CanFrame> out;
  for (;;) {
    CanFrame f;
    const CanStatus s = bus.receive(f);
    if (s == CanStatus::kOk) {
      out.push_back(f);
      continue;
    }
    if (s != CanStatus::kWouldBlock) break;
    if (!B::kRealTime) break;
    if (bus.wait_readable(settle_us) != CanStatus::kOk) {
      // One last receive() after the wait so drop counters are refreshed at empty.
      if (bus.receive(f) == CanStatus::kOk) {
        out.push_back(f);
        continue;
      }
      break;
    }
  }
  (void)backend;
  return out;
}

template <class B>
class CanBusContract : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string why;
    ASSERT_TRUE(b.setup(why)) << why;
  }
  B b;
};

TYPED_TEST_SUITE_P(CanBusContract);

TYPED_TEST_P(CanBusContract, DeliversToOthersNotToSelf) {
  CanBus& tx = this->b.tx();
  CanBus& rx = this->b.rx();
  std::vector<CanFrame> sent;
  std::uint32_t seq = 0;
  for (std::uint8_t len = 0; len <= 8; ++len) {
    sent.push_back(make_frame(0x09F11223u + len, true, len, seq++));
    sent.push_back(make_frame(0x123u + len, false, len, seq++));
  }
  sent.push_back(make_frame(CanFrame::kExtIdMask, true, 8, seq++));
  sent.push_back(make_frame(CanFrame::kStdIdMask, false, 8, seq++));
  sent.push_back(make_frame(0, true, 8, seq++));
  for (const CanFrame& f : sent) ASSERT_EQ(tx.send(f), CanStatus::kOk);
  const std::vector<CanFrame> got = drain(this->b, rx);
  ASSERT_EQ(got.size(), sent.size());
  for (std::size_t i = 0; i < sent.size(); ++i) {
    EXPECT_EQ(got[i].id, sent[i].id) << i;
    EXPECT_EQ(got[i].extended, sent[i].extended) << i;
    ASSERT_EQ(got[i].len, sent[i].len) << i;
    for (std::size_t k = 0; k < got[i].len; ++k) EXPECT_EQ(got[i].data[k], sent[i].data[k]);
  }
  // The sender never hears itself.
  EXPECT_TRUE(drain(this->b, tx, 2000).empty());
  EXPECT_EQ(tx.counters().tx_frames, sent.size());
  EXPECT_EQ(rx.counters().rx_frames, sent.size());
  EXPECT_EQ(rx.counters().rx_dropped_overflow, 0u);
  CanFrame f;
  EXPECT_EQ(rx.receive(f), CanStatus::kWouldBlock);
  EXPECT_EQ(rx.state(), CanBusState::kErrorActive);
}

TYPED_TEST_P(CanBusContract, PreservesOrderAcrossInterleavedDrains) {
  CanBus& tx = this->b.tx();
  CanBus& rx = this->b.rx();
  std::vector<std::uint32_t> got;
  constexpr std::uint32_t kN = 600;
  for (std::uint32_t i = 0; i < kN; ++i) {
    // Two ids alternate, so an implementation that sorts by id would fail.
    ASSERT_EQ(tx.send(make_frame(i % 2 ? 0x18EEFF01u : 0x0CF00400u, true, 8, i)), CanStatus::kOk);
    if (i % 50 == 49) {
      for (const CanFrame& f : drain(this->b, rx)) got.push_back(seq_of(f));
    }
  }
  for (const CanFrame& f : drain(this->b, rx)) got.push_back(seq_of(f));
  ASSERT_EQ(got.size(), kN);
  for (std::uint32_t i = 0; i < kN; ++i) ASSERT_EQ(got[i], i);
}

TYPED_TEST_P(CanBusContract, FiltersAcceptExactlyTheMatchingFrames) {
  CanBus& tx = this->b.tx();
  CanBus& rx = this->b.rx();
  // PGN 127250 from any source, PGN 129025 from source 0x23 only, and standard id 0x100-0x10F.
  const CanFilter filters[] = {{0x00F11200u, 0x00FFFF00u, true},
                               {0x09F80123u, CanFrame::kExtIdMask, true},
                               {0x100u, 0x7F0u, false}};
  ASSERT_EQ(rx.set_filters(filters, 3), CanStatus::kOk);
  auto reference = [](const CanFrame& f) {  // written out independently of the backends
    if (f.extended) {
      const std::uint32_t pgn_ps = (f.id >> 8) & 0xFFFFu;
      return pgn_ps == 0xF112u || f.id == 0x09F80123u;
    }
    return f.id >= 0x100u && f.id <= 0x10Fu;
  };
  std::mt19937 gen(1234);
  auto rng = [&gen] { return static_cast<std::uint32_t>(gen()); };
  std::vector<std::uint32_t> expected;
  std::uint32_t seq = 0;
  for (int i = 0; i < 400; ++i) {
    CanFrame f;
    const std::uint32_t kind = rng() % 6;
    if (kind == 0) {
      f = make_frame((rng() & 0x1C0000FFu) | 0x00F11200u, true, 8, seq);
    } else if (kind == 1) {
      f = make_frame(rng() % 2 ? 0x09F80123u : 0x09F80124u, true, 8, seq);
    } else if (kind == 2) {
      f = make_frame(0x0F0u + rng() % 0x30u, false, 8, seq);
    } else if (kind == 3) {
      f = make_frame(0x00F11200u & 0x7FFu, false, 8, seq);  // right bits, wrong format
    } else {
      f = make_frame(rng() & CanFrame::kExtIdMask, true, 8, seq);
    }
    ASSERT_EQ(tx.send(f), CanStatus::kOk);
    if (reference(f)) expected.push_back(seq);
    ++seq;
    if (i % 50 == 49) {
      std::vector<CanFrame> got = drain(this->b, rx);
      for (const CanFrame& g : got) ASSERT_TRUE(reference(g)) << std::hex << g.id;
      std::vector<std::uint32_t> seqs;
      seqs.reserve(got.size());
      for (const CanFrame& g : got) seqs.push_back(seq_of(g));
      std::vector<std::uint32_t> want(expected.begin(), expected.end());
      ASSERT_EQ(seqs, want);
      expected.clear();
    }
  }
  EXPECT_EQ(rx.counters().rx_dropped_overflow, 0u);
}

TYPED_TEST_P(CanBusContract, FilteredFramesNeverOccupyTheQueue) {
  // Filtering where the frames arrive (the kernel for SocketCAN): thousands of
  // rejected frames must not fill the queue or count as overflow.
  CanBus& tx = this->b.tx();
  CanBus& rx = this->b.rx();
  const CanFilter only{0x09F10D23u, CanFrame::kExtIdMask, true};
  ASSERT_EQ(rx.set_filters(&only, 1), CanStatus::kOk);
  for (std::uint32_t i = 0; i < 3000; ++i) {
    const CanStatus s = tx.send(make_frame(0x09F11223u, true, 8, i));
    ASSERT_TRUE(s == CanStatus::kOk || s == CanStatus::kWouldBlock) << to_string(s);
  }
  for (std::uint32_t i = 0; i < 5; ++i) {
    ASSERT_EQ(tx.send(make_frame(0x09F10D23u, true, 8, 100000 + i)), CanStatus::kOk);
  }
  const std::vector<CanFrame> got = drain(this->b, rx);
  ASSERT_EQ(got.size(), 5u);
  for (std::uint32_t i = 0; i < 5; ++i) EXPECT_EQ(seq_of(got[i]), 100000 + i);
  EXPECT_EQ(rx.counters().rx_dropped_overflow, 0u);
  // Back to accept-all.
  ASSERT_EQ(rx.set_filters(nullptr, 0), CanStatus::kOk);
  ASSERT_EQ(tx.send(make_frame(0x123u, false, 2, 7)), CanStatus::kOk);
  EXPECT_EQ(drain(this->b, rx).size(), 1u);
}

TYPED_TEST_P(CanBusContract, RejectsInvalidFiltersAndFrames) {
  CanBus& tx = this->b.tx();
  CanBus& rx = this->b.rx();
  std::vector<CanFilter> many(kMaxCanFilters + 1, CanFilter{0x100u, 0x7FFu, false});
  EXPECT_EQ(rx.set_filters(many.data(), many.size()), CanStatus::kInvalidArgument);
  EXPECT_EQ(rx.set_filters(many.data(), kMaxCanFilters), CanStatus::kOk);
  const CanFilter wide{0x20000000u, 0xFFFFFFFFu, true};
  EXPECT_EQ(rx.set_filters(&wide, 1), CanStatus::kInvalidArgument);
  ASSERT_EQ(rx.set_filters(nullptr, 0), CanStatus::kOk);

  const std::uint64_t errors0 = tx.counters().tx_errors;
  CanFrame too_long = make_frame(0x100u, false, 8, 0);
  too_long.len = 9;
  EXPECT_EQ(tx.send(too_long), CanStatus::kInvalidArgument);
  EXPECT_EQ(tx.send(make_frame(0x800u, false, 1, 0)), CanStatus::kInvalidArgument);
  EXPECT_EQ(tx.send(make_frame(0x20000000u, true, 1, 0)), CanStatus::kInvalidArgument);
  EXPECT_EQ(tx.counters().tx_errors, errors0 + 3);
  EXPECT_EQ(tx.counters().tx_frames, 0u);
  EXPECT_TRUE(drain(this->b, rx, 2000).empty());
}

TYPED_TEST_P(CanBusContract, TimestampsAreMonotonicAndCloseToNow) {
  CanBus& tx = this->b.tx();
  CanBus& rx = this->b.rx();
  std::uint64_t previous = 0;
  for (std::uint32_t i = 0; i < 50; ++i) {
    const std::uint64_t before = this->b.now_us();
    ASSERT_EQ(tx.send(make_frame(0x09F11223u, true, 8, i)), CanStatus::kOk);
    if (TypeParam::kRealTime) {
      ASSERT_EQ(rx.wait_readable(1000000), CanStatus::kOk);
    }
    CanFrame f;
    ASSERT_EQ(rx.receive(f), CanStatus::kOk);
    const std::uint64_t after = this->b.now_us();
    EXPECT_GE(f.timestamp_us + TypeParam::kTimestampSlackUs, before) << i;
    EXPECT_LE(f.timestamp_us, after) << i;
    EXPECT_GE(f.timestamp_us, previous) << i;
    previous = f.timestamp_us;
    this->b.let_time_pass(200 + 37 * i);
  }
  // A burst: stamps non-decreasing in queue order.
  for (std::uint32_t i = 0; i < 100; ++i) {
    ASSERT_EQ(tx.send(make_frame(0x09F11223u, true, 8, i)), CanStatus::kOk);
  }
  const std::vector<CanFrame> got = drain(this->b, rx);
  ASSERT_EQ(got.size(), 100u);
  for (const CanFrame& f : got) {
    EXPECT_GE(f.timestamp_us, previous);
    previous = f.timestamp_us;
  }
  EXPECT_LE(previous, this->b.now_us());
}

TYPED_TEST_P(CanBusContract, WaitReadableTimesOutThenSignalsAFrame) {
  CanBus& tx = this->b.tx();
  CanBus& rx = this->b.rx();
  const std::uint64_t t0 = this->b.now_us();
  EXPECT_EQ(rx.wait_readable(20000), CanStatus::kTimeout);
  if (TypeParam::kRealTime) {
    EXPECT_GE(this->b.now_us() - t0, 20000u);
  }
  EXPECT_EQ(rx.wait_readable(0), CanStatus::kTimeout);
  ASSERT_EQ(tx.send(make_frame(0x100u, false, 1, 0)), CanStatus::kOk);
  EXPECT_EQ(rx.wait_readable(1000000), CanStatus::kOk);
  CanFrame f;
  EXPECT_EQ(rx.receive(f), CanStatus::kOk);
}

TYPED_TEST_P(CanBusContract, BurstOf10000IsFullyAccountedFor) {
  CanBus& tx = this->b.tx();
  CanBus& rx = this->b.rx();
  constexpr std::uint32_t kN = 10000;
  std::uint64_t ok = 0, would_block = 0;
  const std::uint64_t system_drops0 = this->b.system_drops();
  for (std::uint32_t i = 0; i < kN; ++i) {
    const CanStatus s = tx.send(make_frame(0x09F11223u, true, 8, i));
    if (s == CanStatus::kOk) {
      ++ok;
    } else {
      ASSERT_EQ(s, CanStatus::kWouldBlock) << to_string(s);  // full is the only excuse
      ++would_block;
    }
  }
  // A long settle: after a burst the kernel may still be working through its backlog.
  const std::vector<CanFrame> got = drain(this->b, rx, 1000000);
  const CanCounters& t = tx.counters();
  const CanCounters& r = rx.counters();
  EXPECT_EQ(ok + would_block, kN);
  EXPECT_EQ(t.tx_frames, ok);
  EXPECT_EQ(t.tx_dropped_full, would_block);
  EXPECT_EQ(r.rx_frames, got.size());
  // Nothing silently lost: every accepted frame was received or counted as dropped.
  // (system_drops: frames the kernel dropped before any socket, in its per-CPU input
  // backlog; counted system-wide in /proc/net/softnet_stat, so added here, not in the bus.)
  const std::uint64_t system_drops = this->b.system_drops() - system_drops0;
  EXPECT_EQ(r.rx_frames + r.rx_dropped_overflow + system_drops, ok)
      << "received " << r.rx_frames << ", dropped " << r.rx_dropped_overflow << " + "
      << system_drops << " (backlog), sent " << ok;
  // The burst is far larger than any receive queue: overflow must have happened.
  EXPECT_GT(r.rx_dropped_overflow, 0u);
  // What arrived is in order without duplicates.
  for (std::size_t i = 1; i < got.size(); ++i) ASSERT_LT(seq_of(got[i - 1]), seq_of(got[i]));
  // And the bus still works afterwards.
  ASSERT_EQ(tx.send(make_frame(0x100u, false, 4, 424242)), CanStatus::kOk);
  const std::vector<CanFrame> after = drain(this->b, rx);
  ASSERT_EQ(after.size(), 1u);
  EXPECT_EQ(seq_of(after[0]), 424242u);
}

TYPED_TEST_P(CanBusContract, LinkDownThenUpRecoversWithoutReopening) {
  CanBus& tx = this->b.tx();
  CanBus& rx = this->b.rx();
  ASSERT_EQ(tx.send(make_frame(0x100u, false, 4, 1)), CanStatus::kOk);
  ASSERT_EQ(drain(this->b, rx).size(), 1u);

  this->b.set_link_up(false);
  // Errors reported: the sender gets kDown, the receiver sees kDown too.
  EXPECT_EQ(tx.send(make_frame(0x100u, false, 4, 2)), CanStatus::kDown);
  EXPECT_EQ(tx.state(), CanBusState::kDown);
  CanFrame f;
  EXPECT_EQ(rx.receive(f), CanStatus::kDown);
  EXPECT_EQ(rx.state(), CanBusState::kDown);
  EXPECT_EQ(rx.wait_readable(1000), CanStatus::kDown);
  EXPECT_GE(tx.counters().down_events, 1u);
  EXPECT_GE(rx.counters().down_events, 1u);
  EXPECT_GE(tx.counters().tx_errors, 1u);
  const std::uint64_t tx_recoveries0 = tx.counters().recoveries;
  const std::uint64_t rx_recoveries0 = rx.counters().recoveries;

  this->b.set_link_up(true);
  // Traffic flows again through the same objects within a bounded time.
  bool sent = false;
  for (int i = 0; i < 200 && !sent; ++i) {
    const CanStatus s = tx.send(make_frame(0x100u, false, 4, 3));
    if (s == CanStatus::kOk) {
      sent = true;
    } else {
      ASSERT_EQ(s, CanStatus::kDown) << to_string(s);
      this->b.let_time_pass(10000);
    }
  }
  ASSERT_TRUE(sent);
  bool received = false;
  for (int i = 0; i < 200 && !received; ++i) {
    const CanStatus s = rx.receive(f);
    if (s == CanStatus::kOk) {
      received = true;
      EXPECT_EQ(seq_of(f), 3u);
    } else {
      ASSERT_TRUE(s == CanStatus::kDown || s == CanStatus::kWouldBlock) << to_string(s);
      if (TypeParam::kRealTime) (void)rx.wait_readable(10000);
      this->b.let_time_pass(10000);
    }
  }
  ASSERT_TRUE(received);
  EXPECT_EQ(tx.state(), CanBusState::kErrorActive);
  EXPECT_EQ(rx.state(), CanBusState::kErrorActive);
  EXPECT_GT(tx.counters().recoveries, tx_recoveries0);
  EXPECT_GT(rx.counters().recoveries, rx_recoveries0);
  // Counters only grow: the down events are still there.
  EXPECT_GE(rx.counters().down_events, 1u);
}

TYPED_TEST_P(CanBusContract, ControllerErrorsChangeStateAndAreNeverData) {
  CanBus& tx = this->b.tx();
  CanBus& rx = this->b.rx();
  CanFrame f;
  this->b.inject_error_passive_at_rx();
  EXPECT_NE(rx.receive(f), CanStatus::kOk);  // consumes the report, delivers nothing
  EXPECT_EQ(rx.state(), CanBusState::kErrorPassive);

  this->b.inject_bus_off_at_rx();
  EXPECT_NE(rx.receive(f), CanStatus::kOk);
  EXPECT_EQ(rx.state(), CanBusState::kBusOff);
  EXPECT_EQ(rx.counters().bus_off_events, 1u);
  EXPECT_GE(rx.counters().rx_error_frames, 2u);
  EXPECT_EQ(rx.counters().rx_frames, 0u);
  const std::uint64_t errors0 = rx.counters().tx_errors;
  EXPECT_EQ(rx.send(make_frame(0x100u, false, 1, 0)), CanStatus::kBusOff);
  EXPECT_EQ(rx.counters().tx_errors, errors0 + 1);

  const std::uint64_t recoveries0 = rx.counters().recoveries;
  this->b.inject_restart_at_rx();
  EXPECT_NE(rx.receive(f), CanStatus::kOk);
  EXPECT_EQ(rx.state(), CanBusState::kErrorActive);
  EXPECT_EQ(rx.counters().recoveries, recoveries0 + 1);
  EXPECT_EQ(rx.send(make_frame(0x100u, false, 1, 5)), CanStatus::kOk);
  const std::vector<CanFrame> got = drain(this->b, tx);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].id, 0x100u);
  EXPECT_EQ(rx.counters().rx_frames, 0u);  // the reports never became data

  // Bus-off also ends when the controller receives a frame again.
  this->b.inject_bus_off_at_rx();
  EXPECT_NE(rx.receive(f), CanStatus::kOk);
  ASSERT_EQ(rx.state(), CanBusState::kBusOff);
  ASSERT_EQ(tx.send(make_frame(0x101u, false, 1, 6)), CanStatus::kOk);
  ASSERT_EQ(drain(this->b, rx).size(), 1u);
  EXPECT_EQ(rx.state(), CanBusState::kErrorActive);
  EXPECT_EQ(rx.counters().bus_off_events, 2u);
}

TYPED_TEST_P(CanBusContract, SteadyStateDoesNotAllocate) {
  CanBus& tx = this->b.tx();
  CanBus& rx = this->b.rx();
  const CanFilter only{0x00F11200u, 0x00FFFF00u, true};
  ASSERT_EQ(rx.set_filters(&only, 1), CanStatus::kOk);
  std::size_t received = 0;
  usv::test::AllocScope scope;
  for (std::uint32_t i = 0; i < 200; ++i) {
    if (tx.send(make_frame(0x09F11223u, true, 8, i)) != CanStatus::kOk) break;
    if (TypeParam::kRealTime && rx.wait_readable(100000) != CanStatus::kOk) break;
    CanFrame f;
    while (rx.receive(f) == CanStatus::kOk) ++received;
  }
  EXPECT_EQ(scope.allocations(), 0u);
  EXPECT_EQ(received, 200u);
}

REGISTER_TYPED_TEST_SUITE_P(CanBusContract, DeliversToOthersNotToSelf,
                            PreservesOrderAcrossInterleavedDrains,
                            FiltersAcceptExactlyTheMatchingFrames,
                            FilteredFramesNeverOccupyTheQueue, RejectsInvalidFiltersAndFrames,
                            TimestampsAreMonotonicAndCloseToNow,
                            WaitReadableTimesOutThenSignalsAFrame, BurstOf10000IsFullyAccountedFor,
                            LinkDownThenUpRecoversWithoutReopening,
                            ControllerErrorsChangeStateAndAreNeverData, SteadyStateDoesNotAllocate);

}  // namespace usv::hal::test
