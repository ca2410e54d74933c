#include "usv/fw/bus_codec.hpp"

#include <array>
#include <cmath>

#include "usv/fw/alarms.hpp"
#include "usv/n2k/fast_packet.hpp"
#include "usv/n2k/proprietary.hpp"

namespace usv::fw {
namespace {

n2k::ProprietaryConfig cfg(std::uint16_t mfr) {
  n2k::ProprietaryConfig c;
  c.manufacturer_code = mfr;
  return c;
}

// Our alarms onto the status frame's 12 fault bits (one table, tested).
std::uint16_t fault_flags(std::uint32_t alarms) {
  struct Map {
    Alarm a;
    std::uint16_t bit;
  };
  static constexpr Map kMap[] = {
      {Alarm::kHeadingLost, n2k::fault::kHeadingStale},
      {Alarm::kRateLost, n2k::fault::kRateStale},
      {Alarm::kPositionFallback, n2k::fault::kPositionStale},
      {Alarm::kPositionLost, n2k::fault::kDeadReckoning},
      {Alarm::kRudderFeedbackLost, n2k::fault::kRudderFeedbackStale},
      {Alarm::kRudderJam, n2k::fault::kRudderJam},
      {Alarm::kOffTrack, n2k::fault::kOffTrack},
      {Alarm::kOffHeading, n2k::fault::kOffHeading},
      {Alarm::kSolverFallback, n2k::fault::kSolverFallback},
      {Alarm::kControlFault, n2k::fault::kNonFiniteOutput},
      {Alarm::kBusFault, n2k::fault::kBusError},
      {Alarm::kOverrun, n2k::fault::kOverrun},
  };
  std::uint16_t f = 0;
  for (const Map& m : kMap) {
    if ((alarms & alarm_bit(m.a)) != 0) f = static_cast<std::uint16_t>(f | m.bit);
  }
  return f;
}

std::optional<double> opt(double v) {
  if (!std::isfinite(v)) return std::nullopt;
  return v;
}

}  // namespace

std::uint16_t status_fault_flags(std::uint32_t alarm_bits) noexcept {
  return fault_flags(alarm_bits);
}

n2k::DecodeStatus decode_command(const hal::CanFrame& f, std::uint16_t mfr, CommandMsg& out,
                                 n2k::DecodeDiagnostics& diag) {
  n2k::AutopilotCommand m;
  const n2k::DecodeStatus s = n2k::decode(f, cfg(mfr), m, diag);
  if (s != n2k::DecodeStatus::kOk) return s;
  switch (m.command) {
    case n2k::AutopilotCommandKind::kStandby:
      out.command = ModeCommand::kStandby;
      break;
    case n2k::AutopilotCommandKind::kHeadingHold:
      out.command = ModeCommand::kHeadingHold;
      break;
    case n2k::AutopilotCommandKind::kTrack:
      out.command = ModeCommand::kTrack;
      break;
    case n2k::AutopilotCommandKind::kResume:
      out.command = ModeCommand::kResume;
      break;
    case n2k::AutopilotCommandKind::kIdentify:
      out.command = ModeCommand::kIdentify;
      break;
  }
  out.heading_rad = m.heading_rad ? *m.heading_rad : std::nan("");
  out.sequence = m.sequence;
  return s;
}

n2k::DecodeStatus decode_obstacle(const hal::CanFrame& f, std::uint16_t mfr,
                                  n2k::ObstacleDetection& out, n2k::DecodeDiagnostics& diag) {
  return n2k::decode(f, cfg(mfr), out, diag);
}

n2k::DecodeStatus decode_obstacle_velocity(const hal::CanFrame& f, std::uint16_t mfr,
                                           n2k::ObstacleVelocity& out,
                                           n2k::DecodeDiagnostics& diag) {
  return n2k::decode(f, cfg(mfr), out, diag);
}

n2k::DecodeStatus decode_clock(const hal::CanFrame& f, std::uint16_t mfr, ClockMsg& out,
                               n2k::DecodeDiagnostics& diag) {
  n2k::LockstepClock m;
  const n2k::DecodeStatus s = n2k::decode(f, cfg(mfr), m, diag);
  if (s != n2k::DecodeStatus::kOk) return s;
  out.tick = m.tick;
  out.time_us = m.now_us();
  return s;
}

n2k::EncodeStatus encode_status(const StatusMsg& m, std::uint16_t mfr, std::uint8_t source,
                                hal::CanFrame& out) {
  n2k::AutopilotStatus s;
  s.mode = static_cast<n2k::AutopilotMode>(static_cast<std::uint8_t>(m.mode));
  s.fault_flags = fault_flags(m.fault_flags);
  s.overrun_count = m.overruns > 0xFFFFFFFFu ? 0xFFFFFFFFu : static_cast<std::uint32_t>(m.overruns);
  s.worst_compute_us = m.worst_compute_us > 0xFFFFFFFFu
                           ? 0xFFFFFFFFu
                           : static_cast<std::uint32_t>(m.worst_compute_us);
  return n2k::encode(s, cfg(mfr), source, out);
}

n2k::EncodeStatus encode_heading_track(const HeadingTrackMsg& m, std::uint8_t source,
                                       std::uint8_t seq, hal::CanFrame* out, std::size_t capacity,
                                       std::size_t& n) {
  n2k::HeadingTrackControl h;
  h.rudder_limit_exceeded = m.rudder_limit_exceeded;
  h.off_heading_limit_exceeded = m.off_heading;
  h.off_track_limit_exceeded = m.off_track;
  h.override_active = false;
  switch (m.mode) {
    case Mode::kStandby:
      h.steering_mode = n2k::SteeringMode::kMainSteering;
      break;
    case Mode::kHeadingHold:
    case Mode::kArrived:
      h.steering_mode = n2k::SteeringMode::kHeadingControl;
      break;
    case Mode::kTrack:
      h.steering_mode = n2k::SteeringMode::kTrackControl;
      break;
    case Mode::kIdentify:
      // The zig-zag orders rudder angles itself: follow-up steering, in 127237's terms.
      h.steering_mode = n2k::SteeringMode::kFollowUp;
      break;
  }
  h.turn_mode = n2k::TurnMode::kRudderLimitControlled;
  h.heading_reference =
      m.headings_true ? n2k::DirectionReference::kTrue : n2k::DirectionReference::kMagnetic;
  // A compass that states no reference: 127237 states none either (not "magnetic").
  if (m.headings_reference_unknown) h.heading_reference.reset();
  h.commanded_rudder_direction =
      m.commanded_rudder_rad > 0.0   ? n2k::RudderDirectionOrder::kToStarboard
      : m.commanded_rudder_rad < 0.0 ? n2k::RudderDirectionOrder::kToPort
                                     : n2k::RudderDirectionOrder::kNoOrder;
  h.commanded_rudder_angle_rad = opt(m.commanded_rudder_rad);
  h.heading_to_steer_rad = opt(m.heading_to_steer_rad);
  h.track_rad = opt(m.track_rad);
  h.rudder_limit_rad = opt(m.rudder_limit_rad);
  h.off_heading_limit_rad = opt(m.off_heading_limit_rad);
  h.off_track_limit_m = opt(std::round(m.off_track_limit_m));
  h.vessel_heading_rad = opt(m.vessel_heading_rad);
  std::array<std::uint8_t, n2k::kHeadingTrackControlLen> payload{};
  const n2k::EncodeStatus s = n2k::encode_payload(h, payload);
  if (s != n2k::EncodeStatus::kOk) return s;
  return n2k::split_fast_packet(n2k::pgn::kHeadingTrackControl, n2k::priority::kHeadingTrackControl,
                                source, n2k::kGlobalAddress, seq, payload.data(), payload.size(),
                                out, capacity, n);
}

}  // namespace usv::fw
