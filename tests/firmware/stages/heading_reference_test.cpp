// 127250 frames that must not steer as sent: the reference "not available" (used for
// heading hold only, never as true, with a variation at hand or not), the reference
// "error" and the heading "not available" (a VHF radio's 127250): ignored and counted,
// the role not refreshed, the last good heading kept. Then in TRACK through the
// Supervisor: a true heading followed by one of unknown reference is a heading lost.
#include <gtest/gtest.h>

#include "stage_fixtures.hpp"
#include "usv/fw/modes.hpp"
#include "usv/fw/sensor_inputs.hpp"
#include "usv/fw/supervisor.hpp"
#include "usv/n2k/candump_log.hpp"

namespace usv::fw::test::heading_reference_test {
namespace {

struct Inputs {
  BoardConfig board = [] {
    BoardConfig b = two_source_board();
    b.magnetic_variation_deg = 2.0;  // a variation is at hand: it must not be applied
    return b;
  }();
  AddressClaimer claims{0x1234, 100};
  SensorInputs in{board, claims};
  FirmwareDiagnostics diag;
  CountingLogger log;
  void take(const hal::CanFrame& f, std::uint64_t t) {
    in.take(SensorRole::kHeading, f, 10, t, true, diag, log);
  }
};

hal::CanFrame heading_without_reference(double rad) {
  n2k::VesselHeading m;
  m.heading_rad = rad;
  return frame_of(m, 10);
}

TEST(HeadingReference, NotAvailableIsHeldButNeverTrue) {
  Inputs t;
  t.take(heading_without_reference(1.0), 1000000);
  EXPECT_TRUE(t.in.fresh(SensorRole::kHeading, 1000000));
  EXPECT_FALSE(t.in.values().heading_true);
  EXPECT_TRUE(t.in.values().heading_reference_unknown);
  EXPECT_EQ(t.in.values().heading_rad, 1.0);  // as sent: no variation added
  EXPECT_EQ(t.in.values().variation_source, VariationSource::kNone);
  EXPECT_EQ(t.diag.headings_reference_unknown, 1u);
  EXPECT_EQ(t.log.lines, 1);  // says why TRACK is not available
  t.take(heading_without_reference(1.01), 1100000);
  EXPECT_EQ(t.diag.headings_reference_unknown, 2u);
  EXPECT_EQ(t.log.lines, 1);  // once per change
  // The compass states "true": used as sent, the flag cleared.
  t.take(heading_frame(1.02, 10), 1200000);
  EXPECT_TRUE(t.in.values().heading_true);
  EXPECT_FALSE(t.in.values().heading_reference_unknown);
  EXPECT_EQ(t.diag.headings_reference_unknown, 2u);
}

// The reference "error" and the heading "not available": never stored, counted.
TEST(HeadingReference, ErrorAndMissingHeadingAreIgnoredAndCounted) {
  Inputs t;
  t.take(heading_frame(1.0, 10), 1000000);
  n2k::CandumpRecord r;
  // Heading 6.0826 rad with reference 2 (error), from 10.
  ASSERT_EQ(n2k::parse_candump_line("(1.100000) can0 09F1120A#FF9AEDFF7FFF7FFE", r),
            n2k::CandumpStatus::kOk);
  t.take(r.frame, 1100000);
  EXPECT_EQ(t.diag.frames_rejected, 1u);
  EXPECT_EQ(t.diag.decode.error_indicated, 1u);
  // A VHF radio's 127250: heading, deviation and variation not available, magnetic.
  ASSERT_EQ(n2k::parse_candump_line("(1.200000) can0 09F1120A#FFFFFFFF7FFF7FFD", r),
            n2k::CandumpStatus::kOk);
  t.take(r.frame, 1200000);
  EXPECT_EQ(t.diag.frames_rejected, 2u);
  EXPECT_EQ(t.in.values().heading_rad, 1.0);  // the last good one
  EXPECT_TRUE(t.in.values().heading_true);
  EXPECT_EQ(t.in.freshness(SensorRole::kHeading).last_us(), 1000000u);
  EXPECT_FALSE(t.in.fresh(SensorRole::kHeading, 1000000 + t.board.heading_timeout_us + 1));
}

TEST(HeadingReference, UnknownReferenceWhileSteeringOnATrueHeadingIsAHeadingLoss) {
  BoardConfig board = two_source_board();
  AddressClaimer claims{0x1234, 100};
  SensorInputs in{board, claims};
  ModeMachine modes;
  CountingLogger log;
  AlarmLog alarms{log, modes};
  FirmwareDiagnostics diag;
  Supervisor sup{board, alarms, diag, log};
  in.take(SensorRole::kHeading, heading_frame(1.0, 10), 10, 1000000, true, diag, log);
  in.take(SensorRole::kRateOfTurn, rate_frame(0.0, 10), 10, 1000000, true, diag, log);
  sup.sensors(1000000, in, true);
  ASSERT_FALSE(sup.failsafe());
  // TRACK is refused on it, as on a magnetic heading without variation.
  EngageConditions c{true, true, true};
  in.take(SensorRole::kHeading, heading_without_reference(1.0), 10, 1080000, true, diag, log);
  in.take(SensorRole::kRateOfTurn, rate_frame(0.0, 10), 10, 1080000, true, diag, log);
  c.heading_true = in.values().heading_true;
  EXPECT_EQ(modes.command(ModeCommand::kTrack, 0.0, c).reason, ModeReason::kRefusedNoTrueHeading);
  sup.sensors(1080000, in, true);
  EXPECT_TRUE(sup.failsafe());
  EXPECT_EQ(diag.heading_reference_losses, 1u);
  EXPECT_TRUE(alarms.active(Alarm::kHeadingLost));
  EXPECT_TRUE(alarms.active(Alarm::kNoTrueHeading));
}

}  // namespace
}  // namespace usv::fw::test::heading_reference_test
