// FrameRouter through its own API: each kind of frame reaches its stage (or its counter),
// a trusted command comes back decoded, an untrusted one is counted and its log line rate
// limited, our own address and standard frames are dropped.
#include "usv/fw/frame_router.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "stage_fixtures.hpp"
#include "usv/control/angles.hpp"
#include "usv/fw/mission_config.hpp"
#include "usv/hal/loopback_bus.hpp"
#include "usv/hal/manual_clock.hpp"
#include "usv/n2k/can_id.hpp"
#include "usv/n2k/pgns.hpp"
#include "usv/n2k/proprietary.hpp"

namespace usv::fw::test::frame_router_test {
namespace {

struct Rig {
  Rig() {
    board.sources.command.address[0] = 50;
    board.sources.command.address_rank[0] = 0;
    board.sources.command.count = 1;
    board.preferred_address = 100;
    network.configure();
    network.start(port, 1000000);
    network.publish(port, alarms, 1000000 + kClaimHoldOffUs);
  }
  BoardConfig board = two_source_board();
  MissionConfig mission;
  hal::ManualClock clock;
  hal::LoopbackNetwork net{clock};
  hal::LoopbackBus node{net, 256};
  hal::LoopbackBus peer{net, 1024};
  ModeMachine modes;
  CountingLogger log;
  AlarmLog alarms{log, modes};
  FirmwareDiagnostics diag;
  Network network{board, diag, log};
  BusPort port{node, network.claimer(), diag, alarms};
  SensorInputs inputs{board, network.claimer()};
  ObstacleTracks obstacles{board, mission};
  Publisher publisher{board, port, network.claimer(), modes, alarms, diag};
  FrameRouter router{board, network, port, alarms, inputs, obstacles, publisher, diag, log};

  hal::CanFrame command(std::uint8_t seq, std::uint8_t source) const {
    n2k::AutopilotCommand c;
    c.command = n2k::AutopilotCommandKind::kHeadingHold;
    c.sequence = seq;
    c.heading_rad = 1.5;
    hal::CanFrame f;
    EXPECT_EQ(
        n2k::encode(c, n2k::ProprietaryConfig{board.proprietary_manufacturer_code}, source, f),
        n2k::EncodeStatus::kOk);
    return f;
  }
};

TEST(FrameRouter, TrustedCommandComesBackDecoded) {
  Rig r;
  CommandMsg c;
  ASSERT_TRUE(r.router.route(r.command(7, 50), 2000000, 0.0, 0.0, c));
  EXPECT_EQ(c.command, ModeCommand::kHeadingHold);
  EXPECT_EQ(c.sequence, 7);
  EXPECT_NEAR(c.heading_rad, 1.5, 1e-4);
  EXPECT_EQ(r.diag.commands_unauthorised, 0u);
  EXPECT_EQ(r.diag.frames_received, 1u);
}

TEST(FrameRouter, UntrustedCommandsAreCountedAndTheirLinesLimited) {
  Rig r;
  const int lines0 = r.log.lines;
  CommandMsg c;
  for (std::uint8_t i = 0; i < 40; ++i) {
    EXPECT_FALSE(r.router.route(r.command(i, 77), 2000000 + i * 1000u, 0.0, 0.0, c));
  }
  EXPECT_EQ(r.diag.commands_unauthorised, 40u);
  EXPECT_EQ(r.log.lines - lines0, static_cast<int>(kLogBurstLines));
  r.router.flush(2000000 + kLogWindowUs);
  EXPECT_EQ(r.log.lines - lines0, static_cast<int>(kLogBurstLines) + 1);  // the summary
}

TEST(FrameRouter, SensorFramesReachTheInputsOwnAndStandardFramesAreDropped) {
  Rig r;
  CommandMsg c;
  n2k::VesselHeading h;
  h.heading_rad = 2.0;
  h.reference = n2k::DirectionReference::kTrue;
  EXPECT_FALSE(r.router.route(frame_of(h, 10), 2000000, 0.0, 0.0, c));
  EXPECT_NEAR(r.inputs.values().heading_rad, 2.0, 1e-4);
  r.inputs.settle(2000000);  // no receive time on the frame: fresh from the tick
  EXPECT_TRUE(r.inputs.fresh(SensorRole::kHeading, 2000000));
  h.heading_rad = 3.0;
  EXPECT_FALSE(r.router.route(frame_of(h, 100), 2000000, 0.0, 0.0, c));  // our address
  EXPECT_EQ(r.diag.frames_own_address, 1u);
  EXPECT_NEAR(r.inputs.values().heading_rad, 2.0, 1e-4);
  hal::CanFrame s = frame_of(h, 10);
  s.extended = false;
  s.id &= 0x7FFu;
  EXPECT_FALSE(r.router.route(s, 2000000, 0.0, 0.0, c));
  EXPECT_EQ(r.diag.frames_not_extended, 1u);
}

TEST(FrameRouter, ClaimsAndRequestsGoToTheNetwork) {
  Rig r;
  CommandMsg c;
  // A lower NAME claims our address: the network moves us.
  n2k::AddressClaim low;
  low.unique_number = 1;
  low.industry_group = 0;  // the lowest NAME there is but one
  low.arbitrary_address_capable = false;
  hal::CanFrame f;
  ASSERT_EQ(n2k::encode(low, 100, n2k::kGlobalAddress, f), n2k::EncodeStatus::kOk);
  EXPECT_FALSE(r.router.route(f, 2000000, 0.0, 0.0, c));
  EXPECT_EQ(r.diag.address_conflicts, 1u);
  EXPECT_NE(r.network.claimer().address(), 100);
  // A global request for 60928 is answered with our claim.
  n2k::IsoRequest q;
  q.requested_pgn = n2k::pgn::kIsoAddressClaim;
  ASSERT_EQ(n2k::encode(q, 60, n2k::kGlobalAddress, f), n2k::EncodeStatus::kOk);
  EXPECT_FALSE(r.router.route(f, 2100000, 0.0, 0.0, c));
  EXPECT_EQ(r.diag.iso_requests_answered, 1u);
}

// 126992 System Time from a trusted position source reaches the inputs' date (2021-01-01,
// day 18628 since 1970), without counting as an unhandled PGN.
TEST(FrameRouter, BusDateReachesTheInputs) {
  Rig r;
  r.inputs.set_decimal_year(2026.5);
  hal::CanFrame f;
  n2k::CanId id;
  id.priority = 3;
  id.pgn = n2k::pgn::kSystemTime;
  id.source = 10;
  ASSERT_EQ(n2k::compose_id(id, f.id), n2k::IdStatus::kOk);
  f.extended = true;
  f.len = 8;
  f.data = {0x00, 0xF0, 18628 & 0xFF, 18628 >> 8, 0x00, 0x00, 0x00, 0x00};
  CommandMsg c;
  EXPECT_FALSE(r.router.route(f, 2000000, 0.0, 0.0, c));
  EXPECT_NEAR(r.inputs.variation().decimal_year(), 2021.0, 1e-12);
  EXPECT_EQ(r.inputs.date_source(), DateSource::k126992);
  EXPECT_EQ(r.diag.frames_unhandled_pgn, 0u);
}

}  // namespace
}  // namespace usv::fw::test::frame_router_test
