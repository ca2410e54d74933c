#pragma once
// Result codes of the NMEA 2000 message layer and the counters that record them.
// Errors are values: every decoder returns a DecodeStatus and counts it in exactly one
// DecodeDiagnostics counter; every encoder returns an EncodeStatus and writes nothing
// meaningful to the frame unless it returns kOk.
#include <cstdint>

namespace usv::n2k {

enum class DecodeStatus : std::uint8_t {
  kOk,              // decoded; fields that were "not available" are empty optionals
  kNotExtended,     // 11-bit identifier: NMEA 2000 uses 29-bit identifiers only
  kWrongPgn,        // the identifier's PGN is not the one this decoder handles
  kWrongLength,     // payload shorter than the layout (or longer than a CAN frame)
  kOutOfRange,      // raw value is a number but outside the quantity's valid range
  kErrorIndicated,  // the sender put the "error / out of range" sentinel in a field
  kReservedValue,   // a reserved sentinel or an undefined enumeration value
  kMissingField,    // a field this message cannot do without is "not available"
  kNotOurs,         // proprietary PGN of another manufacturer / industry: not an error
};

[[nodiscard]] constexpr const char* to_string(DecodeStatus s) noexcept {
  switch (s) {
    case DecodeStatus::kOk:
      return "ok";
    case DecodeStatus::kNotExtended:
      return "not-extended";
    case DecodeStatus::kWrongPgn:
      return "wrong-pgn";
    case DecodeStatus::kWrongLength:
      return "wrong-length";
    case DecodeStatus::kOutOfRange:
      return "out-of-range";
    case DecodeStatus::kErrorIndicated:
      return "error-indicated";
    case DecodeStatus::kReservedValue:
      return "reserved-value";
    case DecodeStatus::kMissingField:
      return "missing-field";
    case DecodeStatus::kNotOurs:
      return "not-ours";
  }
  return "?";
}

enum class EncodeStatus : std::uint8_t {
  kOk,
  kNonFinite,       // NaN or infinity in a physical input
  kOutOfRange,      // finite input outside the field's valid range (never wrapped)
  kInvalidEnum,     // enumeration value that the wire format cannot carry
  kInvalidAddress,  // source address > 253 or priority > 7
  kTooLong,         // fast-packet payload > 223 bytes or output buffer too small
};

[[nodiscard]] constexpr const char* to_string(EncodeStatus s) noexcept {
  switch (s) {
    case EncodeStatus::kOk:
      return "ok";
    case EncodeStatus::kNonFinite:
      return "non-finite";
    case EncodeStatus::kOutOfRange:
      return "out-of-range";
    case EncodeStatus::kInvalidEnum:
      return "invalid-enum";
    case EncodeStatus::kInvalidAddress:
      return "invalid-address";
    case EncodeStatus::kTooLong:
      return "too-long";
  }
  return "?";
}

// One counter per DecodeStatus. Counters only grow (they saturate at the maximum rather
// than wrap), so a monitor can difference two snapshots.
struct DecodeDiagnostics {
  std::uint32_t ok = 0;
  std::uint32_t not_extended = 0;
  std::uint32_t wrong_pgn = 0;
  std::uint32_t wrong_length = 0;
  std::uint32_t out_of_range = 0;
  std::uint32_t error_indicated = 0;
  std::uint32_t reserved_value = 0;
  std::uint32_t missing_field = 0;
  std::uint32_t not_ours = 0;

  // Counts one outcome and returns it unchanged, so decoders can `return diag.count(s)`.
  // Cost: O(1). Never fails.
  DecodeStatus count(DecodeStatus s) noexcept;

  // Sum of the counters of rejected frames (everything but ok and not_ours).
  // Cost: O(1).
  [[nodiscard]] std::uint64_t rejected() const noexcept;

  // Sum of all counters: the number of decode calls made with this struct. Cost: O(1).
  [[nodiscard]] std::uint64_t total() const noexcept;
};

}  // namespace usv::n2k
