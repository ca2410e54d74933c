#include "usv/fw/modes.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace {

using namespace usv::fw;

constexpr EngageConditions kAllOk{true, true, true};

TEST(Modes, StartsInStandbyAndEngagesTrack) {
  ModeMachine m;
  EXPECT_EQ(m.mode(), Mode::kStandby);
  const ModeChange c = m.command(ModeCommand::kTrack, 0.0, kAllOk);
  EXPECT_TRUE(c.changed());
  EXPECT_EQ(c.from, Mode::kStandby);
  EXPECT_EQ(c.to, Mode::kTrack);
  EXPECT_EQ(c.reason, ModeReason::kCommand);
}

TEST(Modes, RefusalsKeepTheModeAndSayWhy) {
  ModeMachine m;
  EXPECT_EQ(m.command(ModeCommand::kTrack, 0.0, {false, true, true}).reason,
            ModeReason::kRefusedNoHeading);
  EXPECT_EQ(m.command(ModeCommand::kTrack, 0.0, {true, false, true}).reason,
            ModeReason::kRefusedNoPosition);
  EXPECT_EQ(m.command(ModeCommand::kTrack, 0.0, {true, true, false}).reason,
            ModeReason::kRefusedNoRoute);
  EXPECT_EQ(m.command(ModeCommand::kHeadingHold, std::nan(""), kAllOk).reason,
            ModeReason::kRefusedBadHeading);
  EXPECT_EQ(m.command(ModeCommand::kHeadingHold, 1.0, {false, true, true}).reason,
            ModeReason::kRefusedNoHeading);
  EXPECT_EQ(m.command(ModeCommand::kResume, 0.0, kAllOk).reason,
            ModeReason::kRefusedNothingToResume);
  EXPECT_EQ(m.mode(), Mode::kStandby);
  EXPECT_TRUE(m.command(ModeCommand::kTrack, 0.0, {false, true, true}).refused());
}

TEST(Modes, HeadingHoldKeepsTheCommandedHeading) {
  ModeMachine m;
  auto c = m.command(ModeCommand::kHeadingHold, 1.25, {true, false, false});
  EXPECT_EQ(c.to, Mode::kHeadingHold);
  EXPECT_DOUBLE_EQ(m.held_heading_rad(), 1.25);
  c = m.command(ModeCommand::kHeadingHold, 2.0, {true, false, false});
  EXPECT_DOUBLE_EQ(m.held_heading_rad(), 2.0);
}

TEST(Modes, PositionFallbackThenResume) {
  ModeMachine m;
  (void)m.command(ModeCommand::kTrack, 0.0, kAllOk);
  const ModeChange f = m.position_fallback(0.7);
  EXPECT_EQ(f.to, Mode::kHeadingHold);
  EXPECT_EQ(f.reason, ModeReason::kPositionFallback);
  EXPECT_DOUBLE_EQ(m.held_heading_rad(), 0.7);
  // Not in TRACK any more: a second fallback does nothing.
  EXPECT_FALSE(m.position_fallback(0.1).changed());
  // Resume without a fix is refused, with a fix goes back to TRACK.
  EXPECT_EQ(m.command(ModeCommand::kResume, 0.0, {true, false, true}).reason,
            ModeReason::kRefusedNoPosition);
  EXPECT_EQ(m.command(ModeCommand::kResume, 0.0, kAllOk).to, Mode::kTrack);
}

TEST(Modes, StandbyThenResumeHeadingHold) {
  ModeMachine m;
  (void)m.command(ModeCommand::kHeadingHold, 0.3, kAllOk);
  EXPECT_EQ(m.command(ModeCommand::kStandby, 0.0, kAllOk).to, Mode::kStandby);
  const ModeChange r = m.command(ModeCommand::kResume, 9.0, kAllOk);
  EXPECT_EQ(r.to, Mode::kHeadingHold);
  EXPECT_DOUBLE_EQ(m.held_heading_rad(), 0.3);  // the old set point, not the argument
}

TEST(Modes, ArrivalBehaviour) {
  ModeMachine m;
  EXPECT_FALSE(m.arrived(ArrivalBehaviour::kHoldHeading, 1.0).changed());  // not in TRACK
  (void)m.command(ModeCommand::kTrack, 0.0, kAllOk);
  const ModeChange a = m.arrived(ArrivalBehaviour::kStandby, 1.0);
  EXPECT_EQ(a.to, Mode::kArrived);
  EXPECT_FALSE(m.arrived_holds_heading());
  EXPECT_EQ(m.command(ModeCommand::kResume, 0.0, kAllOk).reason,
            ModeReason::kRefusedNothingToResume);
  ModeMachine h;
  (void)h.command(ModeCommand::kTrack, 0.0, kAllOk);
  (void)h.arrived(ArrivalBehaviour::kHoldHeading, 0.9);
  EXPECT_TRUE(h.arrived_holds_heading());
  EXPECT_DOUBLE_EQ(h.held_heading_rad(), 0.9);
}

}  // namespace
