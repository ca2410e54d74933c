#include "usv/fw/modes.hpp"

#include <cmath>

namespace usv::fw {

ModeChange ModeMachine::go(Mode to, ModeReason why) noexcept {
  ModeChange ch{mode_, to, why};
  mode_ = to;
  return ch;
}

ModeChange ModeMachine::command(ModeCommand cmd, double heading_rad,
                                const EngageConditions& c) noexcept {
  const auto refuse = [this](ModeReason why) { return ModeChange{mode_, mode_, why}; };
  switch (cmd) {
    case ModeCommand::kStandby:
      if (mode_ == Mode::kTrack || mode_ == Mode::kHeadingHold) resume_mode_ = mode_;
      if (mode_ == Mode::kIdentify) resume_mode_ = Mode::kHeadingHold;
      return go(Mode::kStandby, mode_ == Mode::kStandby ? ModeReason::kNone : ModeReason::kCommand);
    case ModeCommand::kHeadingHold:
      if (!std::isfinite(heading_rad)) return refuse(ModeReason::kRefusedBadHeading);
      if (!c.heading_ok) return refuse(ModeReason::kRefusedNoHeading);
      held_heading_rad_ = heading_rad;
      // A new heading in HEADING_HOLD is a change of set point, reported as a command.
      return go(Mode::kHeadingHold, ModeReason::kCommand);
    case ModeCommand::kTrack:
      if (!c.heading_ok) return refuse(ModeReason::kRefusedNoHeading);
      if (!c.heading_true) return refuse(ModeReason::kRefusedNoTrueHeading);
      if (!c.position_ok) return refuse(ModeReason::kRefusedNoPosition);
      if (!c.route_ok) return refuse(ModeReason::kRefusedNoRoute);
      return go(Mode::kTrack, mode_ == Mode::kTrack ? ModeReason::kNone : ModeReason::kCommand);
    case ModeCommand::kIdentify:
      // Checked in the order an operator fixes them; the heading to come back to is the
      // present one (heading_rad).
      if (mode_ == Mode::kIdentify) return refuse(ModeReason::kNone);
      if (!c.heading_ok || !std::isfinite(heading_rad))
        return refuse(ModeReason::kRefusedNoHeading);
      if (!c.rudder_feedback_ok) return refuse(ModeReason::kRefusedNoRudderFeedback);
      if (!c.speed_ok) return refuse(ModeReason::kRefusedTooSlow);
      if (!c.open_water) return refuse(ModeReason::kRefusedNotOpenWater);
      if (!c.no_alarm) return refuse(ModeReason::kRefusedAlarm);
      if (mode_ == Mode::kTrack || mode_ == Mode::kHeadingHold) resume_mode_ = mode_;
      held_heading_rad_ = heading_rad;
      return go(Mode::kIdentify, ModeReason::kCommand);
    case ModeCommand::kResume:
      if (resume_mode_ == Mode::kTrack) {
        return command(ModeCommand::kTrack, heading_rad, c);
      }
      if (resume_mode_ == Mode::kHeadingHold) {
        return command(ModeCommand::kHeadingHold, held_heading_rad_, c);
      }
      return refuse(ModeReason::kRefusedNothingToResume);
  }
  return refuse(ModeReason::kNone);
}

ModeChange ModeMachine::arrived(ArrivalBehaviour behaviour, double heading_rad) noexcept {
  if (mode_ != Mode::kTrack) return ModeChange{mode_, mode_, ModeReason::kNone};
  resume_mode_ = Mode::kStandby;  // the route is done: nothing to resume
  arrival_ = behaviour;
  if (behaviour == ArrivalBehaviour::kHoldHeading && std::isfinite(heading_rad)) {
    held_heading_rad_ = heading_rad;
  }
  return go(Mode::kArrived, ModeReason::kArrived);
}

ModeChange ModeMachine::identify_ended(double heading_rad) noexcept {
  if (mode_ != Mode::kIdentify) return ModeChange{mode_, mode_, ModeReason::kNone};
  if (std::isfinite(heading_rad)) held_heading_rad_ = heading_rad;
  return go(Mode::kHeadingHold, ModeReason::kIdentifyEnded);
}

ModeChange ModeMachine::position_fallback(double heading_rad) noexcept {
  if (mode_ != Mode::kTrack) return ModeChange{mode_, mode_, ModeReason::kNone};
  resume_mode_ = Mode::kTrack;  // "resume" re-engages the route once the fix is back
  if (std::isfinite(heading_rad)) held_heading_rad_ = heading_rad;
  return go(Mode::kHeadingHold, ModeReason::kPositionFallback);
}

}  // namespace usv::fw
