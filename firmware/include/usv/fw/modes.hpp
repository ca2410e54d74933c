#pragma once
// Steering modes (docs/firmware.md) as a small state machine with no I/O. The Autopilot
// feeds it commands from the trusted command station and events from guidance and the
// failsafes; every change comes back as a ModeChange so the caller logs and reports it.
//
//   STANDBY       rudder centred, no steering (start-up state)
//   HEADING_HOLD  hold a heading with the same MPC on a virtual straight path
//   TRACK         follow the mission route with obstacle avoidance
//   ARRIVED       after the last waypoint: hold the final heading, or standby (board file)
//   IDENTIFY      the identification zig-zag (IdentifyManoeuvre steers); it ends in
//                 HEADING_HOLD on the heading it started from
#include <cstdint>

namespace usv::fw {

enum class Mode : std::uint8_t {
  kStandby = 0,
  kHeadingHold = 1,
  kTrack = 2,
  kArrived = 3,
  kIdentify = 4
};

[[nodiscard]] constexpr const char* to_string(Mode m) noexcept {
  switch (m) {
    case Mode::kStandby:
      return "STANDBY";
    case Mode::kHeadingHold:
      return "HEADING_HOLD";
    case Mode::kTrack:
      return "TRACK";
    case Mode::kArrived:
      return "ARRIVED";
    case Mode::kIdentify:
      return "IDENTIFY";
  }
  return "?";
}

enum class ModeCommand : std::uint8_t { kStandby, kHeadingHold, kTrack, kResume, kIdentify };

[[nodiscard]] constexpr const char* to_string(ModeCommand c) noexcept {
  switch (c) {
    case ModeCommand::kStandby:
      return "standby";
    case ModeCommand::kHeadingHold:
      return "heading-hold";
    case ModeCommand::kTrack:
      return "track";
    case ModeCommand::kResume:
      return "resume";
    case ModeCommand::kIdentify:
      return "identify";
  }
  return "?";
}

enum class ArrivalBehaviour : std::uint8_t { kHoldHeading, kStandby };

// Why a mode changed (or why a command was refused).
enum class ModeReason : std::uint8_t {
  kNone,               // nothing changed
  kCommand,            // accepted command
  kArrived,            // last waypoint reached
  kPositionFallback,   // position stale beyond the dead-reckoning limit in TRACK
  kIdentifyEnded,      // the identification manoeuvre ended (done or aborted: logged why)
  kRefusedNoHeading,   // engage refused: heading or rate of turn not fresh
  kRefusedNoPosition,  // TRACK refused: no fresh position
  kRefusedNoRoute,     // TRACK refused: route finished or unusable
  kRefusedBadHeading,  // HEADING_HOLD refused: heading to hold not finite
  kRefusedNothingToResume,
  kRefusedNoTrueHeading,  // TRACK refused: magnetic heading and no variation to make it true
  // IDENTIFY refused (the manoeuvre needs all of these for its whole length):
  kRefusedNoRudderFeedback,  // no fresh rudder position feedback
  kRefusedTooSlow,           // speed unknown or below [identify] min_speed_mps
  kRefusedNotOpenWater,      // an obstacle or traffic within the safety distance
  kRefusedAlarm,             // an alarm is active
};

[[nodiscard]] constexpr const char* to_string(ModeReason r) noexcept {
  switch (r) {
    case ModeReason::kNone:
      return "none";
    case ModeReason::kCommand:
      return "command";
    case ModeReason::kArrived:
      return "arrived";
    case ModeReason::kPositionFallback:
      return "position-lost";
    case ModeReason::kIdentifyEnded:
      return "identify-ended";
    case ModeReason::kRefusedNoHeading:
      return "refused:no-heading";
    case ModeReason::kRefusedNoPosition:
      return "refused:no-position";
    case ModeReason::kRefusedNoRoute:
      return "refused:no-route";
    case ModeReason::kRefusedBadHeading:
      return "refused:bad-heading";
    case ModeReason::kRefusedNothingToResume:
      return "refused:nothing-to-resume";
    case ModeReason::kRefusedNoTrueHeading:
      return "refused:magnetic-heading-no-variation";
    case ModeReason::kRefusedNoRudderFeedback:
      return "refused:no-rudder-feedback";
    case ModeReason::kRefusedTooSlow:
      return "refused:too-slow";
    case ModeReason::kRefusedNotOpenWater:
      return "refused:not-open-water";
    case ModeReason::kRefusedAlarm:
      return "refused:alarm-active";
  }
  return "?";
}

struct ModeChange {
  Mode from = Mode::kStandby;
  Mode to = Mode::kStandby;
  ModeReason reason = ModeReason::kNone;
  [[nodiscard]] bool changed() const noexcept { return from != to; }
  [[nodiscard]] bool refused() const noexcept { return reason >= ModeReason::kRefusedNoHeading; }
};

// What the machine needs to know to accept an engage command.
struct EngageConditions {
  bool heading_ok = false;   // heading and rate of turn fresh
  bool position_ok = false;  // position fresh (not dead-reckoned)
  bool route_ok = false;     // route configured and not yet finished
  // The heading is true (a magnetic one with a variation to make it so): a route's bearings
  // are true, so TRACK needs it; HEADING_HOLD holds whatever reference the compass gives.
  bool heading_true = true;
  // IDENTIFY only (the Autopilot fills them when the command is IDENTIFY):
  bool rudder_feedback_ok = false;  // rudder position feedback fresh
  bool speed_ok = false;            // speed fresh and at least [identify] min_speed_mps
  bool open_water = false;          // nothing within the safety distance
  bool no_alarm = false;            // no alarm active
};

class ModeMachine {
 public:
  // Cost of every call: O(1), no heap. None can fail; refusals are reported in the result.
  [[nodiscard]] Mode mode() const noexcept { return mode_; }
  // Heading held in HEADING_HOLD (and ARRIVED with hold), compass rad.
  [[nodiscard]] double held_heading_rad() const noexcept { return held_heading_rad_; }
  // In ARRIVED: true when the board asked to keep holding the final heading (else the
  // rudder is centred as in STANDBY).
  [[nodiscard]] bool arrived_holds_heading() const noexcept {
    return arrival_ == ArrivalBehaviour::kHoldHeading;
  }

  // A command from the trusted command station. heading_rad is used by kHeadingHold
  // (the heading to hold); kResume re-engages the last steering mode left through a
  // standby command or a position fallback (TRACK, else HEADING_HOLD on the held heading).
  ModeChange command(ModeCommand cmd, double heading_rad, const EngageConditions& c) noexcept;

  // Guidance reported arrival at the last waypoint (only acts in TRACK).
  ModeChange arrived(ArrivalBehaviour behaviour, double heading_rad) noexcept;

  // The identification manoeuvre ended, done or aborted (only acts in IDENTIFY):
  // HEADING_HOLD on heading_rad (the heading it started from). "resume" then re-engages
  // what the manoeuvre interrupted, as after a standby.
  ModeChange identify_ended(double heading_rad) noexcept;

  // Position stale past the dead-reckoning limit (only acts in TRACK): HEADING_HOLD on
  // heading_rad (the course being steered when the fix was lost).
  ModeChange position_fallback(double heading_rad) noexcept;

 private:
  ModeChange go(Mode to, ModeReason why) noexcept;

  Mode mode_ = Mode::kStandby;
  Mode resume_mode_ = Mode::kStandby;
  double held_heading_rad_ = 0.0;
  ArrivalBehaviour arrival_ = ArrivalBehaviour::kHoldHeading;
};

}  // namespace usv::fw
