#pragma once
// The firmware's adapter over the proprietary and fast-packet parts of usv_nmea2000:
// the Autopilot speaks these small structs, this file maps them onto the n2k layer's
// typed messages (one place to change if that layer's API moves).
// Cost of every function: O(1) (127237: 3 frames); no heap.
#include <cstddef>
#include <cstdint>

#include "usv/fw/modes.hpp"
#include "usv/hal/can_frame.hpp"
#include "usv/n2k/proprietary.hpp"
#include "usv/n2k/status.hpp"

namespace usv::fw {

struct CommandMsg {
  ModeCommand command = ModeCommand::kStandby;
  double heading_rad = 0.0;  // heading to hold (kHeadingHold), NaN when absent
  std::uint8_t sequence = 0;
};

struct ClockMsg {
  std::uint64_t tick = 0;     // tick index
  std::uint64_t time_us = 0;  // simulated time of this tick
};

struct StatusMsg {
  Mode mode = Mode::kStandby;
  std::uint32_t fault_flags = 0;  // AlarmSet bits
  std::uint64_t overruns = 0;
  std::uint64_t worst_compute_us = 0;
};

struct HeadingTrackMsg {
  Mode mode = Mode::kStandby;
  bool rudder_limit_exceeded = false, off_heading = false, off_track = false;
  double commanded_rudder_rad = 0;
  double heading_to_steer_rad = 0;  // NaN = n/a
  double track_rad = 0;             // NaN = n/a
  double rudder_limit_rad = 0;
  double off_heading_limit_rad = 0;
  double off_track_limit_m = 0;
  double vessel_heading_rad = 0;            // NaN = n/a
  bool headings_true = true;                // the reference of the headings (else magnetic)
  bool headings_reference_unknown = false;  // the compass sent none: the reference is n/a
};

// Decoders return kOk, kNotOurs (another manufacturer), or a rejection; counted in diag.
[[nodiscard]] n2k::DecodeStatus decode_command(const hal::CanFrame& f, std::uint16_t mfr,
                                               CommandMsg& out, n2k::DecodeDiagnostics& diag);
// The obstacle frames decode into the n2k layer's own messages (the one representation
// of a detection until ObstacleTracks places it).
[[nodiscard]] n2k::DecodeStatus decode_obstacle(const hal::CanFrame& f, std::uint16_t mfr,
                                                n2k::ObstacleDetection& out,
                                                n2k::DecodeDiagnostics& diag);
[[nodiscard]] n2k::DecodeStatus decode_obstacle_velocity(const hal::CanFrame& f, std::uint16_t mfr,
                                                         n2k::ObstacleVelocity& out,
                                                         n2k::DecodeDiagnostics& diag);
[[nodiscard]] n2k::DecodeStatus decode_clock(const hal::CanFrame& f, std::uint16_t mfr,
                                             ClockMsg& out, n2k::DecodeDiagnostics& diag);

[[nodiscard]] n2k::EncodeStatus encode_status(const StatusMsg& m, std::uint16_t mfr,
                                              std::uint8_t source, hal::CanFrame& out);
// 127237 as fast-packet frames into out[0..n); seq = fast-packet sequence counter (0..7).
[[nodiscard]] n2k::EncodeStatus encode_heading_track(const HeadingTrackMsg& m, std::uint8_t source,
                                                     std::uint8_t seq, hal::CanFrame* out,
                                                     std::size_t capacity, std::size_t& n);

// The AlarmSet bits as the status frame's 12 fault flags (n2k::fault::*). O(1).
[[nodiscard]] std::uint16_t status_fault_flags(std::uint32_t alarm_bits) noexcept;

}  // namespace usv::fw
