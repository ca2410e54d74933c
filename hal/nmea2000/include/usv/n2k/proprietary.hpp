#pragma once
// Our proprietary single-frame PGNs (PDU2, broadcast, 8 bytes). Every payload starts with
// the proprietary header: bits 0:11 manufacturer code, 11:2 reserved (1s), 13:3 industry
// code (4 = marine); bytes 2..7 carry the message. The manufacturer code is configuration
// (a real product needs an NMEA-assigned code), passed in, never a constant.
//
// A frame on one of these PGNs whose manufacturer or industry code is not ours is
// another vendor's message: kNotOurs, counted separately, not an error.
// Cost of every function: O(1); no heap, no OS calls. Layouts: docs/can-interface.md.
#include <cstdint>
#include <optional>

#include "usv/hal/can_frame.hpp"
#include "usv/n2k/can_id.hpp"
#include "usv/n2k/pgns.hpp"
#include "usv/n2k/status.hpp"

namespace usv::n2k {

inline constexpr std::uint8_t kIndustryMarine = 4;

struct ProprietaryConfig {
  std::uint16_t manufacturer_code = 0;  // 0..2047 (11 bits)
};

// PGN 65400: one obstacle seen by the perception node. Bearing is true (from north,
// clockwise, from our vessel to the obstacle centre).
struct ObstacleDetection {
  std::uint8_t obstacle_id = 0;  // 0..252, stable across detections of one object
  double range_m = 0.0;          // [0, 655.32], 0.01 m, to the obstacle centre
  double bearing_rad = 0.0;      // [0, 2*pi], 1e-4 rad
  double radius_m = 0.0;         // [0, 25.2], 0.1 m, ROUNDED UP so it never shrinks
};

// PGN 65401: velocity over ground of an obstacle (east/north), sent after its 65400 so a
// crossing vessel can be predicted. Not sent for obstacles believed static.
struct ObstacleVelocity {
  std::uint8_t obstacle_id = 0;    // 0..252, same id as in ObstacleDetection
  double velocity_east_mps = 0.0;  // [-327.68, 327.64], 0.01 m/s
  double velocity_north_mps = 0.0;
};

enum class AutopilotCommandKind : std::uint8_t {
  kStandby = 0,      // rudder to centre, stop steering
  kHeadingHold = 1,  // hold heading_rad (or the current heading if heading_rad is empty)
  kTrack = 2,        // follow the mission track from the nearest leg
  kResume = 3,       // return to the mode before the last standby / failsafe
  kIdentify = 4,     // run the identification zig-zag from the present heading
};

// PGN 65402: command to the autopilot. `sequence` lets the autopilot ignore a repeated
// command and report which one it executed.
struct AutopilotCommand {
  AutopilotCommandKind command = AutopilotCommandKind::kStandby;
  std::uint8_t sequence = 0;          // 0..252, sender increments and wraps 252 -> 0
  std::optional<double> heading_rad;  // kHeadingHold only; [0, 2*pi], 1e-4 rad
};

enum class AutopilotMode : std::uint8_t {
  kStandby = 0,
  kHeadingHold = 1,
  kTrack = 2,
  kArrived = 3,
  kIdentify = 4
};

// Bits of AutopilotStatus::fault_flags (12 bits; set = alarm active).
namespace fault {
inline constexpr std::uint16_t kHeadingStale = 1u << 0;
inline constexpr std::uint16_t kRateStale = 1u << 1;
inline constexpr std::uint16_t kPositionStale = 1u << 2;
inline constexpr std::uint16_t kRudderFeedbackStale = 1u << 3;
inline constexpr std::uint16_t kRudderJam = 1u << 4;
inline constexpr std::uint16_t kOffTrack = 1u << 5;
inline constexpr std::uint16_t kOffHeading = 1u << 6;
inline constexpr std::uint16_t kSolverFallback = 1u << 7;
inline constexpr std::uint16_t kNonFiniteOutput = 1u << 8;
inline constexpr std::uint16_t kBusError = 1u << 9;
inline constexpr std::uint16_t kOverrun = 1u << 10;
inline constexpr std::uint16_t kDeadReckoning = 1u << 11;
inline constexpr std::uint16_t kAll = 0x0FFF;
}  // namespace fault

// PGN 65403: autopilot status (sent every tick or on change: docs/can-interface.md).
// The two counts saturate on the wire at 65532, which then reads ">= 65532".
struct AutopilotStatus {
  AutopilotMode mode = AutopilotMode::kStandby;
  std::uint16_t fault_flags = 0;       // fault:: bits, 12 bits
  std::uint32_t overrun_count = 0;     // ticks that missed their deadline, since start
  std::uint32_t worst_compute_us = 0;  // worst tick compute time since start, 1 us
};

// PGN 65404: the simulator's lock-step clock. The autopilot runs tick `tick` with
// now = tick * tick_period_us when this frame arrives, and answers with its 127245.
struct LockstepClock {
  std::uint32_t tick = 0;  // 0..0xFFFFFFFC
  // 100..6553200, a multiple of 100 us. No default: the sender states its tick (the
  // simulator sends the firmware's); 0 is refused by encode().
  std::uint32_t tick_period_us = 0;  // Simulated time of this tick. Cost: O(1).
  [[nodiscard]] std::uint64_t now_us() const noexcept {
    return std::uint64_t{tick} * tick_period_us;
  }
};

// How an identification manoeuvre ended (65405).
enum class IdentifyOutcome : std::uint8_t {
  kIdentified = 0,  // K, T, offset fitted and within the limits
  kAlarm = 1,       // an alarm was raised during the manoeuvre
  kSensorLost = 2,  // heading, rate of turn, rudder feedback or speed went stale
  kObstacle = 3,    // an obstacle or traffic within the safety distance
  kTooSlow = 4,     // speed below the minimum
  kDurationExceeded = 5,
  kPoorFit = 6,    // the fit refused, or its confidence too low
  kCancelled = 7,  // another command ended the manoeuvre
};

// PGN 65405: the result of an identification manoeuvre, in two pages (one frame each,
// page 0 then page 1, sent once when the manoeuvre ends). Fields are empty (n/a) when the
// manoeuvre ended before a fit.
struct IdentifyResultPage0 {
  IdentifyOutcome outcome = IdentifyOutcome::kIdentified;
  std::optional<double> K_per_s;            // [0, 6.5532], 1e-4 1/s
  std::optional<double> T_s;                // [0, 65.532], 1e-3 s
  std::optional<double> rudder_offset_rad;  // [-0.124, 0.124] (+-7.1 deg), 1e-3 rad
};
struct IdentifyResultPage1 {
  IdentifyOutcome outcome = IdentifyOutcome::kIdentified;
  std::optional<double> speed_mps;           // [0, 655.32], 0.01 m/s
  std::optional<double> residual_rms_degps;  // [0, 65.532], 1e-3 deg/s
  std::optional<double> rel_std;             // [0, 1.26], 0.005 (confidence: 1 sigma, relative)
};

// --- encoders: fail with kOutOfRange / kNonFinite / kInvalidEnum / kInvalidAddress
// (manufacturer code > 2047 is kOutOfRange); `out` untouched then.
[[nodiscard]] EncodeStatus encode(const ObstacleDetection& m, const ProprietaryConfig& cfg,
                                  std::uint8_t source, hal::CanFrame& out,
                                  std::uint8_t prio = priority::kPropObstacle) noexcept;
[[nodiscard]] EncodeStatus encode(const ObstacleVelocity& m, const ProprietaryConfig& cfg,
                                  std::uint8_t source, hal::CanFrame& out,
                                  std::uint8_t prio = priority::kPropObstacleVelocity) noexcept;
[[nodiscard]] EncodeStatus encode(const AutopilotCommand& m, const ProprietaryConfig& cfg,
                                  std::uint8_t source, hal::CanFrame& out,
                                  std::uint8_t prio = priority::kPropAutopilotCommand) noexcept;
// Counts above 65532 are sent as 65532 (saturated), not refused: a status report must
// always be sendable.
[[nodiscard]] EncodeStatus encode(const AutopilotStatus& m, const ProprietaryConfig& cfg,
                                  std::uint8_t source, hal::CanFrame& out,
                                  std::uint8_t prio = priority::kPropAutopilotStatus) noexcept;
[[nodiscard]] EncodeStatus encode(const LockstepClock& m, const ProprietaryConfig& cfg,
                                  std::uint8_t source, hal::CanFrame& out,
                                  std::uint8_t prio = priority::kPropLockstepClock) noexcept;

[[nodiscard]] EncodeStatus encode(const IdentifyResultPage0& m, const ProprietaryConfig& cfg,
                                  std::uint8_t source, hal::CanFrame& out,
                                  std::uint8_t prio = priority::kPropIdentifyResult) noexcept;
[[nodiscard]] EncodeStatus encode(const IdentifyResultPage1& m, const ProprietaryConfig& cfg,
                                  std::uint8_t source, hal::CanFrame& out,
                                  std::uint8_t prio = priority::kPropIdentifyResult) noexcept;

// --- decoders: id, PGN, header (kNotOurs), then length 8, then fields. A required
// field that is "not available" gives kMissingField.
[[nodiscard]] DecodeStatus decode(const hal::CanFrame& f, const ProprietaryConfig& cfg,
                                  ObstacleDetection& out, DecodeDiagnostics& diag) noexcept;
[[nodiscard]] DecodeStatus decode(const hal::CanFrame& f, const ProprietaryConfig& cfg,
                                  ObstacleVelocity& out, DecodeDiagnostics& diag) noexcept;
[[nodiscard]] DecodeStatus decode(const hal::CanFrame& f, const ProprietaryConfig& cfg,
                                  AutopilotCommand& out, DecodeDiagnostics& diag) noexcept;
[[nodiscard]] DecodeStatus decode(const hal::CanFrame& f, const ProprietaryConfig& cfg,
                                  AutopilotStatus& out, DecodeDiagnostics& diag) noexcept;
[[nodiscard]] DecodeStatus decode(const hal::CanFrame& f, const ProprietaryConfig& cfg,
                                  LockstepClock& out, DecodeDiagnostics& diag) noexcept;
// 65405: the page field (bits 16:4) says which page a frame is (-1: not a 65405 of 8
// bytes); a page decoder given the other page's frame returns kReservedValue.
[[nodiscard]] int identify_result_page(const hal::CanFrame& f) noexcept;
[[nodiscard]] DecodeStatus decode(const hal::CanFrame& f, const ProprietaryConfig& cfg,
                                  IdentifyResultPage0& out, DecodeDiagnostics& diag) noexcept;
[[nodiscard]] DecodeStatus decode(const hal::CanFrame& f, const ProprietaryConfig& cfg,
                                  IdentifyResultPage1& out, DecodeDiagnostics& diag) noexcept;

}  // namespace usv::n2k
