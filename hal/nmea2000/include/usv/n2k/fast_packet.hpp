#pragma once
// NMEA 2000 fast packet: messages of 9..223 bytes split over up to 32 CAN frames, and
// the typed PGN 127237 Heading/Track Control carried that way.
//
// Frame 0: byte 0 = seq<<5 | 0, byte 1 = total length, then 6 payload bytes.
// Frame n: byte 0 = seq<<5 | n, then 7 payload bytes. Last frame padded with 0xFF.
// The 3-bit sequence number distinguishes consecutive messages of one sender and PGN.
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>

#include "usv/hal/can_frame.hpp"
#include "usv/n2k/can_id.hpp"
#include "usv/n2k/messages.hpp"
#include "usv/n2k/pgns.hpp"
#include "usv/n2k/status.hpp"

namespace usv::n2k {

inline constexpr std::size_t kFastPacketMaxPayload = 223;
inline constexpr std::size_t kFastPacketMaxFrames = 32;

// Number of frames a payload of `len` bytes takes (0 for len 0). Cost: O(1).
[[nodiscard]] constexpr std::size_t fast_packet_frame_count(std::size_t len) noexcept {
  return len == 0 ? 0 : (len <= 6 ? 1 : 1 + (len - 6 + 6) / 7);
}

// Splits `payload` (1..223 bytes) into `frames[0..count)`. `sequence` is taken mod 8.
// Cost: O(len). Fails with kTooLong (len 0, len > 223 or capacity too small) or
// kInvalidAddress (bad source/priority/PGN); nothing is written then.
[[nodiscard]] EncodeStatus split_fast_packet(Pgn pgn, std::uint8_t prio, std::uint8_t source,
                                             std::uint8_t destination, std::uint8_t sequence,
                                             const std::uint8_t* payload, std::size_t len,
                                             hal::CanFrame* frames, std::size_t capacity,
                                             std::size_t& count) noexcept;

// The sender's 3-bit message counter for one PGN. take() returns 0,1,..,7,0,...
struct FastPacketSequence {
  std::uint8_t next = 0;
  // Cost: O(1). Never fails.
  std::uint8_t take() noexcept {
    const std::uint8_t s = next;
    next = static_cast<std::uint8_t>((next + 1u) & 7u);
    return s;
  }
};

// A reassembled message.
struct FastPacketMessage {
  Pgn pgn = 0;
  std::uint8_t source = 0;
  std::uint8_t destination = kGlobalAddress;
  std::uint8_t priority = 0;
  std::uint8_t sequence = 0;
  std::uint64_t timestamp_us = 0;  // receive time of the last frame
  std::size_t len = 0;
  std::array<std::uint8_t, kFastPacketMaxPayload> data{};
};

enum class FastPacketStatus : std::uint8_t {
  kInProgress,  // frame stored, message not complete yet
  kComplete,    // `out` holds a whole message
  kDropped,     // this frame (and the partial message it belonged to, if any) discarded
};

// Counters only grow (saturating).
struct FastPacketDiagnostics {
  std::uint32_t completed = 0;
  std::uint32_t bad_frame = 0;          // 11-bit id, too short, length byte 0 or > 223
  std::uint32_t out_of_order = 0;       // frame index not the next expected (gap/repeat)
  std::uint32_t sequence_mismatch = 0;  // later frame of another message than the open one
  std::uint32_t restarted = 0;          // new frame 0 while a message was incomplete
  std::uint32_t orphan = 0;             // frame n > 0 with no message open for its sender
  std::uint32_t no_free_slot = 0;       // frame 0 while all slots are busy
  std::uint32_t timed_out = 0;          // open message expired (no frame for kTimeout_us)
};

// Reassembles fast packets from up to `slots` senders (source, PGN) at once.
// Storage is inside the object (about 240 bytes per slot); no heap. Strict: frames of a
// message must arrive in order (a single CAN bus does not reorder); any gap, repeat or
// foreign sequence number drops the partial message, which is counted, never delivered.
// Caller passes only frames of fast-packet PGNs (see is_fast_packet()).
// Context: one thread; not thread-safe.
class FastPacketAssembler {
 public:
  static constexpr std::size_t kMaxSlots = 8;
  static constexpr std::uint64_t kTimeout_us = 750'000;  // ISO 11783-3 T1 is 750 ms

  // `slots` is clamped to 1..kMaxSlots. Cost: O(kMaxSlots).
  explicit FastPacketAssembler(std::size_t slots = 4) noexcept;

  // Feeds one received frame. Open messages whose last frame is older than kTimeout_us
  // (by frame.timestamp_us) are expired first. Returns kComplete with `out` filled when
  // this frame ends a message; `out` is untouched otherwise. Cost: O(slots + 8).
  [[nodiscard]] FastPacketStatus accept(const hal::CanFrame& frame,
                                        FastPacketMessage& out) noexcept;

  // Number of messages currently open. Cost: O(slots).
  [[nodiscard]] std::size_t open_count() const noexcept;

  [[nodiscard]] const FastPacketDiagnostics& diagnostics() const noexcept { return diag_; }

 private:
  struct Slot {
    bool active = false;
    std::uint8_t source = 0;
    Pgn pgn = 0;
    std::uint8_t sequence = 0;
    std::uint8_t next_index = 0;
    std::uint8_t destination = 0;
    std::uint8_t priority = 0;
    std::uint64_t last_us = 0;
    std::size_t total = 0;
    std::size_t have = 0;
    std::array<std::uint8_t, kFastPacketMaxPayload> data{};
  };
  FastPacketStatus complete(Slot& s, const hal::CanFrame& f, FastPacketMessage& out) noexcept;

  std::array<Slot, kMaxSlots> slots_{};
  std::size_t slot_count_;
  FastPacketDiagnostics diag_{};
};

// PGN 127237 Heading/Track Control (21 bytes). Angles from north, clockwise; rudder
// + = to starboard; rate of turn order + = turning to starboard; radius + = turning to
// starboard (canboat gives no sign; this is ours).
enum class SteeringMode : std::uint8_t {
  kMainSteering = 0,
  kNonFollowUp = 1,
  kFollowUp = 2,
  kHeadingControlStandalone = 3,
  kHeadingControl = 4,
  kTrackControl = 5,
};
enum class TurnMode : std::uint8_t {
  kRudderLimitControlled = 0,
  kTurnRateControlled = 1,
  kRadiusControlled = 2
};

struct HeadingTrackControl {
  std::optional<bool> rudder_limit_exceeded;
  std::optional<bool> off_heading_limit_exceeded;
  std::optional<bool> off_track_limit_exceeded;
  std::optional<bool> override_active;
  std::optional<SteeringMode> steering_mode;
  std::optional<TurnMode> turn_mode;
  std::optional<DirectionReference> heading_reference;
  std::optional<RudderDirectionOrder> commanded_rudder_direction;
  std::optional<double> commanded_rudder_angle_rad;  // [-pi/2, pi/2], 1e-4 rad
  std::optional<double> heading_to_steer_rad;        // [0, 2*pi]
  std::optional<double> track_rad;                   // [0, 2*pi]
  std::optional<double> rudder_limit_rad;            // [0, pi/2]
  std::optional<double> off_heading_limit_rad;       // [0, pi]
  std::optional<double> radius_of_turn_order_m;      // [-32768, 32764] m, 1 m
  std::optional<double> rate_of_turn_order_radps;    // about +-1.024 rad/s, 3.125e-5 rad/s
  std::optional<double> off_track_limit_m;           // [0, 32764] m, 1 m
  std::optional<double> vessel_heading_rad;          // [0, 2*pi]
};

inline constexpr std::size_t kHeadingTrackControlLen = 21;

// Payload only (21 bytes, reserved bits 1). Cost: O(1). Failures as the single-frame
// encoders; `out` untouched then.
[[nodiscard]] EncodeStatus encode_payload(
    const HeadingTrackControl& m, std::array<std::uint8_t, kHeadingTrackControlLen>& out) noexcept;

// Payload of exactly 21 bytes. Cost: O(1). Counted in `diag` like every decoder.
[[nodiscard]] DecodeStatus decode_payload(const std::uint8_t* payload, std::size_t len,
                                          HeadingTrackControl& out,
                                          DecodeDiagnostics& diag) noexcept;

// Whole message: encode and split into 4 frames (`sequence` mod 8).
// Cost: O(1). Fails as encode_payload / split_fast_packet.
[[nodiscard]] EncodeStatus encode(const HeadingTrackControl& m, std::uint8_t source,
                                  std::uint8_t sequence, std::array<hal::CanFrame, 4>& frames,
                                  std::size_t& count,
                                  std::uint8_t prio = priority::kHeadingTrackControl) noexcept;

// A reassembled message: checks the PGN (kWrongPgn) then decode_payload.
[[nodiscard]] DecodeStatus decode(const FastPacketMessage& msg, HeadingTrackControl& out,
                                  DecodeDiagnostics& diag) noexcept;

}  // namespace usv::n2k
