#pragma once
// Decoders of the AIS PGNs an NMEA 2000 AIS transponder or receiver sends for every vessel
// it hears (ITU-R M.1371 messages 1-3, 5, 18 and 24, re-encoded by the transponder):
//   129038 AIS Class A Position Report          (fast packet, 27 or 28 bytes)
//   129039 AIS Class B Position Report          (fast packet, 26 or 27 bytes)
//   129794 AIS Class A Static and Voyage Data   (fast packet, 75 or 76 bytes)
//   129809 AIS Class B Static Data, part A      (fast packet, 25..27 bytes)
//   129810 AIS Class B Static Data, part B      (fast packet, 33..35 bytes)
// Layouts as canboat's PGN database lists them. Every one of these PGNs has grown a last
// byte or two over the years (transceiver information, sequence ID): the decoders accept
// the shorter forms that recorded devices send and leave the missing fields empty.
//
// Conventions as messages.hpp: SI units (rad, rad/s, m/s, m), latitude/longitude in
// degrees, angles from north clockwise, true. "Not available" on the wire <-> an empty
// optional. Lookup fields whose every code means something in M.1371 (message ID,
// repeat indicator, time stamp, transceiver information) are kept as the raw code.
// Decoders check, in order: PGN, length, then fields left to right; the first failure is
// returned and counted once in `diag`; `out` is unspecified then.
// Cost of every decoder: O(payload length), no heap, no OS calls.
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>

#include "usv/n2k/fast_packet.hpp"
#include "usv/n2k/pgns.hpp"
#include "usv/n2k/status.hpp"

namespace usv::n2k {

// True for the five AIS PGNs (pgns.hpp; all sent as fast packets). Cost: O(1).
[[nodiscard]] constexpr bool is_ais_pgn(Pgn p) noexcept {
  return p == pgn::kAisClassAPosition || p == pgn::kAisClassBPosition ||
         p == pgn::kAisClassAStatic || p == pgn::kAisClassBStaticA || p == pgn::kAisClassBStaticB;
}

enum class AisClass : std::uint8_t { kA = 0, kB = 1 };

// Largest MMSI (nine decimal digits). 0 is a number the wire can carry but no station has.
inline constexpr std::uint32_t kMaxMmsi = 999'999'999;

// M.1371 rate of turn +-127 ("turning at more than 5 deg per 30 s, no turn indicator"),
// which transponders pass on as +-720 deg/min: a direction of turn, not a rate. Any
// |rate| at or above this value means "turning that way, rate unknown".
inline constexpr double kAisRotNoIndicator_radps = 0.2094;  // 720 deg/min = 0.20944 rad/s

// M.1371 time stamp codes above the UTC second (0..59).
inline constexpr std::uint8_t kAisTimeStampNotAvailable = 60;
inline constexpr std::uint8_t kAisTimeStampManual = 61;
inline constexpr std::uint8_t kAisTimeStampDeadReckoning = 62;
inline constexpr std::uint8_t kAisTimeStampInoperative = 63;

// Navigational status (4 bits; 15 = not defined, decoded as empty; 13 reserved).
enum class AisNavStatus : std::uint8_t {
  kUnderWayUsingEngine = 0,
  kAtAnchor = 1,
  kNotUnderCommand = 2,
  kRestrictedManoeuvrability = 3,
  kConstrainedByDraught = 4,
  kMoored = 5,
  kAground = 6,
  kEngagedInFishing = 7,
  kUnderWaySailing = 8,
  kHighSpeedCraftReserved = 9,
  kWingInGroundReserved = 10,
  kTowingAstern = 11,
  kPushingOrTowingAlongside = 12,
  kReserved13 = 13,
  kAisSart = 14,
};

// Position report, 129038 (class A, message 1, 2 or 3) or 129039 (class B, message 18).
struct AisPositionReport {
  AisClass ais_class = AisClass::kA;                    // from the PGN
  std::uint8_t message_id = 0;                          // 6 bits: 1..3 class A, 18 (19) class B
  std::uint8_t repeat_indicator = 0;                    // 2 bits, 0 = not repeated
  std::uint32_t mmsi = 0;                               // 0..kMaxMmsi
  std::optional<double> longitude_deg;                  // [-180, 180], 1e-7 deg; AIS 181 = empty
  std::optional<double> latitude_deg;                   // [-90, 90]; AIS 91 = empty
  bool position_accuracy_high = false;                  // < 10 m (DGNSS) when true
  bool raim = false;                                    // RAIM in use
  std::uint8_t time_stamp = kAisTimeStampNotAvailable;  // 6 bits, see kAisTimeStamp*
  std::optional<double> cog_rad;      // [0, 2*pi), 1e-4 rad, true; AIS 360.0 = empty
  std::optional<double> sog_mps;      // [0, 655.32], 0.01 m/s
  std::uint8_t transceiver = 0;       // 5 bits, 0/1 = received on channel A/B
  std::optional<double> heading_rad;  // [0, 2*pi], 1e-4 rad, true
  // Class A only (empty in class B):
  std::optional<double> rate_of_turn_radps;  // 3.125e-5 rad/s, + = to starboard
  std::optional<AisNavStatus> nav_status;
  std::uint8_t special_manoeuvre = 0;  // 2 bits: 0 n/a, 1 not engaged, 2 engaged
  // Class B only:
  std::optional<bool> unit_is_cs;           // true = carrier-sense (CS) unit, false = SOTDMA
  std::optional<bool> assigned_mode;        // true = assigned, false = autonomous
  std::optional<std::uint8_t> sequence_id;  // the later trailing byte, when sent
};

// Fixed-length AIS text (callsign 7, name 20, destination 20, vendor 7 characters),
// NUL-terminated. Cut at the first NUL; trailing 0xFF, spaces, NULs and '@' (the M.1371
// pad character) removed, as canboat reads these fields.
inline constexpr std::size_t kAisNameLen = 20;
inline constexpr std::size_t kAisCallsignLen = 7;
using AisName = std::array<char, kAisNameLen + 1>;
using AisCallsign = std::array<char, kAisCallsignLen + 1>;

// Ship dimensions from the reference point of the reported position (M.1371: A to the bow,
// B to the stern, C to port, D to starboard). The wire carries length = A + B, beam =
// C + D, and the reference point's distances from the starboard side and the bow.
struct AisDimensions {
  std::optional<double> length_m;  // 0.1 m
  std::optional<double> beam_m;    // 0.1 m
  std::optional<double> ref_from_starboard_m;
  std::optional<double> ref_from_bow_m;
};

// 129794: class A static and voyage related data (message 5).
struct AisClassAStatic {
  std::uint8_t message_id = 0;
  std::uint8_t repeat_indicator = 0;
  std::uint32_t mmsi = 0;
  std::optional<std::uint32_t> imo_number;
  AisCallsign callsign{};
  AisName name{};
  std::optional<std::uint8_t> ship_type;  // M.1371 table 53 code, 0 = not available
  AisDimensions dimensions;
  std::optional<double> draught_m;  // 0.01 m
  AisName destination{};
  std::uint8_t transceiver = 0;
  std::optional<std::uint8_t> sequence_id;
};

// 129809: class B static data part A (message 24A): the name.
struct AisClassBStaticA {
  std::uint8_t message_id = 0;
  std::uint8_t repeat_indicator = 0;
  std::uint32_t mmsi = 0;
  AisName name{};
  std::optional<std::uint8_t> transceiver;
  std::optional<std::uint8_t> sequence_id;
};

// 129810: class B static data part B (message 24B): type, vendor, callsign, dimensions.
struct AisClassBStaticB {
  std::uint8_t message_id = 0;
  std::uint8_t repeat_indicator = 0;
  std::uint32_t mmsi = 0;
  std::optional<std::uint8_t> ship_type;
  AisCallsign vendor_id{};
  AisCallsign callsign{};
  AisDimensions dimensions;
  std::optional<std::uint32_t> mothership_mmsi;
  std::optional<std::uint8_t> transceiver;
  std::optional<std::uint8_t> sequence_id;
};

// --- decoders of a reassembled payload (`len` bytes; bytes beyond the layout ignored) ---
// Fail with kWrongLength (shorter than the oldest layout), kMissingField (MMSI not
// available), kOutOfRange (MMSI > kMaxMmsi, a position beyond +-180/+-90 other than the
// AIS "not available" 181/91, a course or heading beyond 2*pi, a length or a rate of turn
// that is a number outside its field), kErrorIndicated / kReservedValue (the sender's
// sentinels in a scaled field).
[[nodiscard]] DecodeStatus decode_class_a_position(const std::uint8_t* data, std::size_t len,
                                                   AisPositionReport& out,
                                                   DecodeDiagnostics& diag) noexcept;
[[nodiscard]] DecodeStatus decode_class_b_position(const std::uint8_t* data, std::size_t len,
                                                   AisPositionReport& out,
                                                   DecodeDiagnostics& diag) noexcept;
[[nodiscard]] DecodeStatus decode_payload(const std::uint8_t* data, std::size_t len,
                                          AisClassAStatic& out, DecodeDiagnostics& diag) noexcept;
[[nodiscard]] DecodeStatus decode_payload(const std::uint8_t* data, std::size_t len,
                                          AisClassBStaticA& out, DecodeDiagnostics& diag) noexcept;
[[nodiscard]] DecodeStatus decode_payload(const std::uint8_t* data, std::size_t len,
                                          AisClassBStaticB& out, DecodeDiagnostics& diag) noexcept;

// --- a reassembled fast-packet message: checks its PGN (kWrongPgn), then as above. The
// position decoder takes either 129038 or 129039.
[[nodiscard]] DecodeStatus decode(const FastPacketMessage& m, AisPositionReport& out,
                                  DecodeDiagnostics& diag) noexcept;
[[nodiscard]] DecodeStatus decode(const FastPacketMessage& m, AisClassAStatic& out,
                                  DecodeDiagnostics& diag) noexcept;
[[nodiscard]] DecodeStatus decode(const FastPacketMessage& m, AisClassBStaticA& out,
                                  DecodeDiagnostics& diag) noexcept;
[[nodiscard]] DecodeStatus decode(const FastPacketMessage& m, AisClassBStaticB& out,
                                  DecodeDiagnostics& diag) noexcept;

}  // namespace usv::n2k
