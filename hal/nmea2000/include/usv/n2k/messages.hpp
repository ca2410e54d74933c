#pragma once
// Typed encode/decode of the standard single-frame PGNs the autopilot uses.
//
// Conventions (docs/can-interface.md has the byte layouts):
// - Physical values are SI (rad, rad/s, m, m/s); latitude/longitude in degrees because
//   the wire carries degrees. Angles from north, clockwise. Rudder + = to starboard,
//   rate of turn + = turning to starboard, cross-track error + = vessel starboard of track.
// - "Not available" on the wire <-> an empty std::optional, never a number.
// - Encoders round to the field resolution (round half away from zero) and refuse
//   non-finite or out-of-range inputs with an EncodeStatus; they never wrap or clamp.
//   Reserved bits are sent as 1, spare bits as 0.
// - Decoders check, in this order: 29-bit id, PGN, length, then fields left to right;
//   the first failing check is returned and counted once in `diag`. On failure `out` is
//   left in an unspecified but valid state; use it only after kOk.
// - Cost of every function here: O(1), a few dozen instructions; no heap, no OS calls.
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>

#include "usv/hal/can_frame.hpp"
#include "usv/n2k/can_id.hpp"
#include "usv/n2k/pgns.hpp"
#include "usv/n2k/status.hpp"

namespace usv::n2k {

// Direction reference of headings and courses (2-bit field; 2 = error, 3 = n/a). A
// frame whose reference is "error" is refused by its decoder with kErrorIndicated (and
// counted in DecodeDiagnostics::error_indicated), so a heading of unknown reference never
// reaches a consumer; "not available" decodes as an empty reference.
enum class DirectionReference : std::uint8_t { kTrue = 0, kMagnetic = 1 };

// Valid physical ranges (encoders refuse, decoders reject beyond them).
inline constexpr double kMaxRateOfTurn_radps = 3.14159265358979323846;  // 180 deg/s
inline constexpr double kMaxRudderAngle_rad = 1.5708;                   // 90 deg

// PGN 127250 Vessel Heading.
struct VesselHeading {
  std::optional<std::uint8_t> sid;      // 0..252
  std::optional<double> heading_rad;    // [0, 2*pi], resolution 1e-4 rad
  std::optional<double> deviation_rad;  // [-pi, pi]
  std::optional<double> variation_rad;  // [-pi, pi], + = east
  std::optional<DirectionReference> reference;
};

// 4-bit source of a magnetic variation in 127258 (canboat MAGNETIC_VARIATION; 14 =
// error, 15 = n/a, 10..13 undefined).
enum class VariationSource : std::uint8_t {
  kManual = 0,
  kAutomaticChart = 1,
  kAutomaticTable = 2,
  kAutomaticCalculation = 3,
  kWmm2000 = 4,
  kWmm2005 = 5,
  kWmm2010 = 6,
  kWmm2015 = 7,
  kWmm2020 = 8,
  kWmm2025 = 9,
};

// PGN 127258 Magnetic Variation, sent by GNSS receivers and displays. Most recorded
// senders leave source and age of service "not available".
struct MagneticVariation {
  std::optional<std::uint8_t> sid;
  std::optional<VariationSource> source;
  std::optional<std::uint16_t> age_of_service_days;  // days since 1970-01-01, 0..65532
  std::optional<double> variation_rad;               // [-pi, pi], + = east, 1e-4 rad
};

// PGN 127251 Rate of Turn. + = turning to starboard (clockwise seen from above).
struct RateOfTurn {
  std::optional<std::uint8_t> sid;
  std::optional<double> rate_radps;  // [-pi, pi] rad/s, resolution 3.125e-8 rad/s
};

// 3-bit field in 127245 and 127237 (7 = n/a, 3..6 undefined).
enum class RudderDirectionOrder : std::uint8_t { kNoOrder = 0, kToStarboard = 1, kToPort = 2 };

// PGN 127245 Rudder. Angles + = to starboard. The autopilot sends angle_order_rad; a
// rudder sensor sends position_rad with direction order kNoOrder and no angle order.
struct Rudder {
  std::optional<std::uint8_t> instance;  // 0..252
  std::optional<RudderDirectionOrder> direction_order;
  std::optional<double> angle_order_rad;  // [-pi/2, pi/2], resolution 1e-4 rad
  std::optional<double> position_rad;     // [-pi/2, pi/2]
};

// PGN 129025 Position, Rapid Update (WGS-84).
struct PositionRapid {
  std::optional<double> latitude_deg;   // [-90, 90], resolution 1e-7 deg, + = north
  std::optional<double> longitude_deg;  // [-180, 180], + = east
};

// PGN 129026 COG & SOG, Rapid Update.
struct CogSogRapid {
  std::optional<std::uint8_t> sid;
  std::optional<DirectionReference> cog_reference;
  std::optional<double> cog_rad;  // [0, 2*pi], resolution 1e-4 rad
  std::optional<double> sog_mps;  // [0, 655.32], resolution 0.01 m/s
};

// 4-bit "residual mode" of 129283 (canboat RESIDUAL_MODE; 14 = error, 15 = n/a).
enum class XteMode : std::uint8_t {
  kAutonomous = 0,
  kDifferentialEnhanced = 1,
  kEstimated = 2,
  kSimulator = 3,
  kManual = 4,
};

// PGN 129283 Cross Track Error. xte_m + = vessel to starboard of the track (steer to
// port to correct), the Signal K reading of this field; see docs/can-interface.md.
struct CrossTrackError {
  std::optional<std::uint8_t> sid;
  std::optional<XteMode> mode;
  std::optional<bool> navigation_terminated;
  std::optional<double> xte_m;  // resolution 0.01 m, about +-21,474 km
};

enum class CanControllerState : std::uint8_t { kErrorActive = 0, kErrorPassive = 1, kBusOff = 2 };
enum class EquipmentStatus : std::uint8_t { kOperational = 0, kFault = 1 };

// PGN 126993 Heartbeat.
struct Heartbeat {
  std::optional<std::uint16_t> interval_ms;      // 0..65532 ms
  std::optional<std::uint8_t> sequence_counter;  // 0..252, wraps 252 -> 0
  std::optional<CanControllerState> can1_state;
  std::optional<CanControllerState> can2_state;
  std::optional<EquipmentStatus> equipment_status;
};

// PGN 60928 ISO Address Claim: the 64-bit ISO 11783 NAME. No sentinels: every field is
// a raw number; widths are enforced by the encoder.
struct AddressClaim {
  std::uint32_t unique_number = 0;         // 21 bits
  std::uint16_t manufacturer_code = 0;     // 11 bits
  std::uint8_t device_instance_lower = 0;  // 3 bits
  std::uint8_t device_instance_upper = 0;  // 5 bits
  std::uint8_t device_function = 0;        // 8 bits (class 40: 150 autopilot)
  std::uint8_t device_class = 0;           // 7 bits (40 steering and control surfaces)
  std::uint8_t system_instance = 0;        // 4 bits
  std::uint8_t industry_group = 4;         // 3 bits (4 marine)
  bool arbitrary_address_capable = false;
};

// The NAME as the 64-bit number compared in address arbitration (lower value wins).
// Cost: O(1). Fields wider than their width are masked.
[[nodiscard]] std::uint64_t name_of(const AddressClaim& c) noexcept;
// The fields of a 64-bit NAME (the inverse of name_of; the spare bit 48 is dropped).
// Cost: O(1); cannot fail.
[[nodiscard]] AddressClaim address_claim_of(std::uint64_t name) noexcept;

// PGN 59904 ISO Request (3 bytes).
struct IsoRequest {
  Pgn requested_pgn = 0;  // 0..0x3FFFF
};

// PGN 59392 ISO Acknowledgement (8 bytes, addressed to the requester). Only the answer
// to an ISO request is modelled: group function 0xFF (not available), PGN = the one
// requested.
enum class IsoControl : std::uint8_t { kAck = 0, kNack = 1, kAccessDenied = 2, kAddressBusy = 3 };
struct IsoAcknowledgement {
  IsoControl control = IsoControl::kNack;
  std::uint8_t group_function = 0xFF;
  Pgn pgn = 0;  // 0..0x3FFFF
};

// PGN 126996 Product Information: 134 bytes, sent as a fast packet. The four strings are
// fixed 32-byte fields; the encoder pads them with 0xFF (the NMEA 2000 "unknown" byte,
// which canboat's database lists first among the end-of-string bytes it accepts: 0xFF,
// '@', 0x00), the decoder stops at the first of those and drops trailing spaces (most
// recorded devices pad with spaces).
inline constexpr std::size_t kProductInformationLen = 134;
inline constexpr std::size_t kProductStringLen = 32;
using ProductString = std::array<char, kProductStringLen + 1>;  // NUL-terminated
struct ProductInformation {
  std::optional<double> nmea2000_version;  // 0..65.532, resolution 0.001 (2.100 = v2.1)
  std::optional<std::uint16_t> product_code;
  ProductString model_id{};
  ProductString software_version{};
  ProductString model_version{};
  ProductString serial_code{};
  std::optional<std::uint8_t> certification_level;  // 0 = level A, 1 = level B
  std::optional<std::uint8_t> load_equivalency;     // units of 50 mA
};

// Copies `text` into `out`, truncated to kProductStringLen characters. Cost: O(32).
void set_product_string(ProductString& out, const char* text) noexcept;

// PGN 126998 Configuration Information (fast packet): three variable-length strings, each
// sent as canboat's STRING_LAU (length byte = text + 2, control byte 1 = ASCII, the text).
struct ConfigurationInformation {
  const char* installation_description_1 = "";
  const char* installation_description_2 = "";
  const char* manufacturer_information = "";
};

// PGN 126464 PGN List (fast packet): which PGNs a device transmits or receives. Function
// code byte, then each PGN as u24 little-endian.
enum class PgnListFunction : std::uint8_t { kTransmit = 0, kReceive = 1 };
inline constexpr std::size_t kMaxPgnListEntries = 74;  // (223 - 1) / 3

// --- encoders -------------------------------------------------------------------------
// Each fills `out` (extended id, len 8, or 3 for IsoRequest; timestamp 0) from `m`, with
// source address `source` (0..253; 254, the null address, only for AddressClaim and for
// an IsoRequest of 60928) and `prio` (0..7). PDU1 PGNs (60928, 59904) take a destination (255 =
// global). Fails with kNonFinite / kOutOfRange / kInvalidEnum / kInvalidAddress; `out` is untouched
// then.
[[nodiscard]] EncodeStatus encode(const VesselHeading& m, std::uint8_t source, hal::CanFrame& out,
                                  std::uint8_t prio = priority::kVesselHeading) noexcept;
[[nodiscard]] EncodeStatus encode(const RateOfTurn& m, std::uint8_t source, hal::CanFrame& out,
                                  std::uint8_t prio = priority::kRateOfTurn) noexcept;
[[nodiscard]] EncodeStatus encode(const MagneticVariation& m, std::uint8_t source,
                                  hal::CanFrame& out,
                                  std::uint8_t prio = priority::kMagneticVariation) noexcept;
[[nodiscard]] EncodeStatus encode(const Rudder& m, std::uint8_t source, hal::CanFrame& out,
                                  std::uint8_t prio = priority::kRudder) noexcept;
[[nodiscard]] EncodeStatus encode(const PositionRapid& m, std::uint8_t source, hal::CanFrame& out,
                                  std::uint8_t prio = priority::kPositionRapid) noexcept;
[[nodiscard]] EncodeStatus encode(const CogSogRapid& m, std::uint8_t source, hal::CanFrame& out,
                                  std::uint8_t prio = priority::kCogSogRapid) noexcept;
[[nodiscard]] EncodeStatus encode(const CrossTrackError& m, std::uint8_t source, hal::CanFrame& out,
                                  std::uint8_t prio = priority::kCrossTrackError) noexcept;
[[nodiscard]] EncodeStatus encode(const Heartbeat& m, std::uint8_t source, hal::CanFrame& out,
                                  std::uint8_t prio = priority::kHeartbeat) noexcept;
[[nodiscard]] EncodeStatus encode(const AddressClaim& m, std::uint8_t source,
                                  std::uint8_t destination, hal::CanFrame& out,
                                  std::uint8_t prio = priority::kIsoAddressClaim) noexcept;
[[nodiscard]] EncodeStatus encode(const IsoRequest& m, std::uint8_t source,
                                  std::uint8_t destination, hal::CanFrame& out,
                                  std::uint8_t prio = priority::kIsoRequest) noexcept;

[[nodiscard]] EncodeStatus encode(const IsoAcknowledgement& m, std::uint8_t source,
                                  std::uint8_t destination, hal::CanFrame& out,
                                  std::uint8_t prio = priority::kIsoAcknowledgement) noexcept;
// The 134-byte payload of 126996 (split it with split_fast_packet). Fails with
// kOutOfRange (a version beyond 65.532, a string with no NUL in its 33 chars) or
// kNonFinite; `out` is unspecified then. A '@' in a string ends it for canboat's decoder:
// do not use one. Cost: O(134).
[[nodiscard]] EncodeStatus encode_payload(
    const ProductInformation& m, std::array<std::uint8_t, kProductInformationLen>& out) noexcept;

// The payload of 126998 into `out[0..len)`. Fails with kTooLong when the three strings
// need more than `capacity` or 223 bytes (nothing meaningful in `out` then). Cost: O(len).
[[nodiscard]] EncodeStatus encode_payload(const ConfigurationInformation& m, std::uint8_t* out,
                                          std::size_t capacity, std::size_t& len) noexcept;
// The payload of 126464 for `n` PGNs. Fails with kTooLong (n > kMaxPgnListEntries or
// capacity too small) or kOutOfRange (a PGN > 0x3FFFF). Cost: O(n).
[[nodiscard]] EncodeStatus encode_pgn_list(PgnListFunction function, const Pgn* pgns, std::size_t n,
                                           std::uint8_t* out, std::size_t capacity,
                                           std::size_t& len) noexcept;

// --- decoders -------------------------------------------------------------------------
// Length rules: exactly 8 bytes, except IsoRequest: 3..8 bytes (some senders pad to 8),
// only the first 3 are read. Reserved bits are not checked on receive (ISO 11783
// receivers ignore them). The frame's source/destination: parse_id(frame.id).
[[nodiscard]] DecodeStatus decode(const hal::CanFrame& f, VesselHeading& out,
                                  DecodeDiagnostics& diag) noexcept;
[[nodiscard]] DecodeStatus decode(const hal::CanFrame& f, RateOfTurn& out,
                                  DecodeDiagnostics& diag) noexcept;
[[nodiscard]] DecodeStatus decode(const hal::CanFrame& f, MagneticVariation& out,
                                  DecodeDiagnostics& diag) noexcept;
[[nodiscard]] DecodeStatus decode(const hal::CanFrame& f, Rudder& out,
                                  DecodeDiagnostics& diag) noexcept;
[[nodiscard]] DecodeStatus decode(const hal::CanFrame& f, PositionRapid& out,
                                  DecodeDiagnostics& diag) noexcept;
[[nodiscard]] DecodeStatus decode(const hal::CanFrame& f, CogSogRapid& out,
                                  DecodeDiagnostics& diag) noexcept;
[[nodiscard]] DecodeStatus decode(const hal::CanFrame& f, CrossTrackError& out,
                                  DecodeDiagnostics& diag) noexcept;
[[nodiscard]] DecodeStatus decode(const hal::CanFrame& f, Heartbeat& out,
                                  DecodeDiagnostics& diag) noexcept;
[[nodiscard]] DecodeStatus decode(const hal::CanFrame& f, AddressClaim& out,
                                  DecodeDiagnostics& diag) noexcept;
[[nodiscard]] DecodeStatus decode(const hal::CanFrame& f, IsoRequest& out,
                                  DecodeDiagnostics& diag) noexcept;

[[nodiscard]] DecodeStatus decode(const hal::CanFrame& f, IsoAcknowledgement& out,
                                  DecodeDiagnostics& diag) noexcept;
// A reassembled 126996 payload (`len` bytes, at least 134; more is ignored, as canboat
// does). Cost: O(134).
[[nodiscard]] DecodeStatus decode_payload(const std::uint8_t* data, std::size_t len,
                                          ProductInformation& out,
                                          DecodeDiagnostics& diag) noexcept;

}  // namespace usv::n2k
