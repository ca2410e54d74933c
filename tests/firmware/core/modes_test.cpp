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

// IDENTIFY: refused for each missing condition in the documented order, engaged with the
// present heading as the one to return to, ended into HEADING_HOLD on it.
TEST(Modes, IdentifyRefusalsEngageAndEnd) {
  EngageConditions ok{true, true, true};
  ok.rudder_feedback_ok = ok.speed_ok = ok.open_water = ok.no_alarm = true;
  struct Case {
    EngageConditions c;
    double heading = 0.0;
    ModeReason why = ModeReason::kNone;
  };
  EngageConditions no_heading = ok, no_fb = ok, slow = ok, near = ok, alarm = ok, all_bad = ok;
  no_heading.heading_ok = false;
  no_fb.rudder_feedback_ok = false;
  slow.speed_ok = false;
  near.open_water = false;
  alarm.no_alarm = false;
  all_bad.rudder_feedback_ok = all_bad.speed_ok = all_bad.open_water = all_bad.no_alarm = false;
  for (const Case& c : {Case{no_heading, 1.0, ModeReason::kRefusedNoHeading},
                        Case{ok, std::nan(""), ModeReason::kRefusedNoHeading},
                        Case{no_fb, 1.0, ModeReason::kRefusedNoRudderFeedback},
                        Case{slow, 1.0, ModeReason::kRefusedTooSlow},
                        Case{near, 1.0, ModeReason::kRefusedNotOpenWater},
                        Case{alarm, 1.0, ModeReason::kRefusedAlarm},
                        Case{all_bad, 1.0, ModeReason::kRefusedNoRudderFeedback}}) {
    ModeMachine m;
    const ModeChange ch = m.command(ModeCommand::kIdentify, c.heading, c.c);
    EXPECT_EQ(ch.reason, c.why) << to_string(c.why);
    EXPECT_TRUE(ch.refused());
    EXPECT_EQ(m.mode(), Mode::kStandby);
  }
  ModeMachine m;
  ASSERT_EQ(m.command(ModeCommand::kTrack, 0.0, kAllOk).to, Mode::kTrack);
  const ModeChange in = m.command(ModeCommand::kIdentify, 1.25, ok);
  EXPECT_EQ(in.to, Mode::kIdentify);
  EXPECT_EQ(in.reason, ModeReason::kCommand);
  EXPECT_FALSE(m.command(ModeCommand::kIdentify, 2.0, ok).changed());  // already running
  EXPECT_EQ(m.position_fallback(0.3).reason, ModeReason::kNone);       // only in TRACK
  const ModeChange out = m.identify_ended(1.25);
  EXPECT_EQ(out.from, Mode::kIdentify);
  EXPECT_EQ(out.to, Mode::kHeadingHold);
  EXPECT_EQ(out.reason, ModeReason::kIdentifyEnded);
  EXPECT_FALSE(out.refused());
  EXPECT_DOUBLE_EQ(m.held_heading_rad(), 1.25);
  EXPECT_EQ(m.identify_ended(0.0).reason, ModeReason::kNone);  // not in IDENTIFY: nothing
  // "resume" after the manoeuvre re-engages what it interrupted (TRACK here).
  EXPECT_EQ(m.command(ModeCommand::kResume, 0.0, kAllOk).to, Mode::kTrack);
  // A standby during the manoeuvre: resume gives HEADING_HOLD on the start heading.
  ModeMachine s;
  ASSERT_EQ(s.command(ModeCommand::kIdentify, 0.7, ok).to, Mode::kIdentify);
  ASSERT_EQ(s.command(ModeCommand::kStandby, 0.0, ok).to, Mode::kStandby);
  const ModeChange r = s.command(ModeCommand::kResume, 0.0, kAllOk);
  EXPECT_EQ(r.to, Mode::kHeadingHold);
  EXPECT_DOUBLE_EQ(s.held_heading_rad(), 0.7);
}

}  // namespace
