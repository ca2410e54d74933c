// LockstepBus over a loopback network: the clock frame is kept back for the runner, the
// frames before it come first and those after it only once the clock is taken, receive
// times are cleared, and the clock frame's filter joins the caller's.
#include "usv/fw/lockstep_bus.hpp"

#include <gtest/gtest.h>

#include "stage_fixtures.hpp"
#include "usv/hal/loopback_bus.hpp"
#include "usv/hal/manual_clock.hpp"
#include "usv/n2k/can_id.hpp"
#include "usv/n2k/proprietary.hpp"

namespace usv::fw::test::lockstep_bus_test {
namespace {

constexpr std::uint16_t kMfr = 1851;

hal::CanFrame clock_frame(std::uint32_t tick, std::uint16_t mfr = kMfr) {
  n2k::LockstepClock c;
  c.tick = tick;
  c.tick_period_us = 80000;  // the sender states its tick; 0 is refused
  n2k::ProprietaryConfig cfg;
  cfg.manufacturer_code = mfr;
  hal::CanFrame f;
  EXPECT_EQ(n2k::encode(c, cfg, 90, f), n2k::EncodeStatus::kOk);
  return f;
}

n2k::Pgn pgn_of(const hal::CanFrame& f) { return n2k::parse_id(f.id).pgn; }

struct Net {
  hal::ManualClock clock;
  hal::LoopbackNetwork net{clock};
  hal::LoopbackBus sim{net, 64};
  hal::LoopbackBus node{net, 64};
  LockstepBus bus{node, kMfr};
  Net() { clock.set_us(5000000); }
};

TEST(LockstepBus, ClockFrameKeptBackUntilTaken) {
  Net n;
  ASSERT_EQ(n.sim.send(heading_frame(1.0, 10)), hal::CanStatus::kOk);
  ASSERT_EQ(n.sim.send(clock_frame(7)), hal::CanStatus::kOk);
  ASSERT_EQ(n.sim.send(rate_frame(0.1, 10)), hal::CanStatus::kOk);
  ClockMsg c;
  EXPECT_FALSE(n.bus.take_clock(c));
  hal::CanFrame f;
  ASSERT_EQ(n.bus.receive(f), hal::CanStatus::kOk);
  EXPECT_EQ(pgn_of(f), 127250u);
  EXPECT_EQ(f.timestamp_us, 0u);  // the loopback stamped it 5 s: cleared
  // The clock frame: not handed out, kept; the frame after it waits.
  EXPECT_EQ(n.bus.receive(f), hal::CanStatus::kWouldBlock);
  EXPECT_EQ(n.bus.receive(f), hal::CanStatus::kWouldBlock);
  EXPECT_EQ(n.bus.wait_readable(0), hal::CanStatus::kOk);
  ASSERT_TRUE(n.bus.take_clock(c));
  EXPECT_EQ(c.tick, 7u);
  EXPECT_EQ(c.time_us, 7u * 80000u);
  EXPECT_FALSE(n.bus.take_clock(c));  // once
  EXPECT_EQ(n.bus.clock_frames(), 1u);
  ASSERT_EQ(n.bus.receive(f), hal::CanStatus::kOk);
  EXPECT_EQ(pgn_of(f), 127251u);
  EXPECT_EQ(n.bus.receive(f), hal::CanStatus::kWouldBlock);
}

TEST(LockstepBus, AnotherManufacturersClockPgnPassesThrough) {
  Net n;
  ASSERT_EQ(n.sim.send(clock_frame(3, kMfr + 1)), hal::CanStatus::kOk);
  hal::CanFrame f;
  ASSERT_EQ(n.bus.receive(f), hal::CanStatus::kOk);
  EXPECT_EQ(pgn_of(f), n2k::pgn::kPropLockstepClock);
  ClockMsg c;
  EXPECT_FALSE(n.bus.take_clock(c));
}

TEST(LockstepBus, ClockFilterAddedToTheCallersSet) {
  Net n;
  // The caller's filters pass 127250 only; the clock frame still gets through.
  hal::CanFilter only_heading;
  only_heading.extended = true;
  only_heading.id = (127250u & 0x3FFFFu) << 8;
  only_heading.mask = 0x3FFFF00u;
  ASSERT_EQ(n.bus.set_filters(&only_heading, 1), hal::CanStatus::kOk);
  ASSERT_EQ(n.sim.send(rate_frame(0.1, 10)), hal::CanStatus::kOk);
  ASSERT_EQ(n.sim.send(clock_frame(1)), hal::CanStatus::kOk);
  hal::CanFrame f;
  EXPECT_EQ(n.bus.receive(f), hal::CanStatus::kWouldBlock);  // the rate frame filtered out
  ClockMsg c;
  EXPECT_TRUE(n.bus.take_clock(c));
  // No room for the clock filter: refused, as the bus beneath refuses too many.
  hal::CanFilter full[hal::kMaxCanFilters];
  for (auto& x : full) x = only_heading;
  EXPECT_EQ(n.bus.set_filters(full, hal::kMaxCanFilters), hal::CanStatus::kInvalidArgument);
  EXPECT_EQ(n.bus.set_filters(full, hal::kMaxCanFilters - 1), hal::CanStatus::kOk);
}

}  // namespace
}  // namespace usv::fw::test::lockstep_bus_test
