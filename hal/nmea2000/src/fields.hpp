#pragma once
// Private helpers shared by the codecs: little-endian bit fields and the NMEA 2000
// sentinel rules (max = n/a, max-1 = error, max-2 = reserved for fields of >= 8 bits;
// 2 reserved values for 4-7 bits; 1 for 2-3 bits; none for 1 bit).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <optional>

#include "usv/hal/can_frame.hpp"
#include "usv/n2k/can_id.hpp"
#include "usv/n2k/status.hpp"

namespace usv::n2k::detail {

// Reads `len` (1..64) bits at bit offset `off`, LSB first. Caller guarantees the range
// lies inside the buffer (only the bytes holding those bits are read). A byte at a time:
// the fields are byte-aligned or nearly so, and a bit at a time made decoding a 32-bit
// field cost about 200 instructions.
inline std::uint64_t get_bits(const std::uint8_t* d, unsigned off, unsigned len) noexcept {
  const std::uint8_t* p = d + (off >> 3);
  const unsigned shift = off & 7u;
  std::uint64_t v = static_cast<std::uint64_t>(*p >> shift);
  // got < len <= 64 before each shift: no shift by 64 or more.
  for (unsigned got = 8u - shift; got < len; got += 8u) v |= std::uint64_t{*++p} << got;
  return len >= 64 ? v : v & ((std::uint64_t{1} << len) - 1u);
}

// Writes the low `len` (1..64) bits of v at bit offset `off`, LSB first, keeping the
// other bits of the bytes it touches. A byte at a time, as get_bits.
inline void put_bits(std::uint8_t* d, unsigned off, unsigned len, std::uint64_t v) noexcept {
  std::uint8_t* p = d + (off >> 3);
  unsigned shift = off & 7u;
  for (unsigned done = 0; done < len; ++p) {
    const unsigned room = 8u - shift;
    const unsigned n = len - done < room ? len - done : room;
    const auto field = static_cast<unsigned>((1u << n) - 1u);
    const auto mask = static_cast<std::uint8_t>(field << shift);
    const auto bits =
        static_cast<std::uint8_t>((static_cast<unsigned>(v >> done) & field) << shift);
    *p = static_cast<std::uint8_t>((*p & static_cast<std::uint8_t>(~mask)) | bits);
    done += n;
    shift = 0;
  }
}

inline constexpr std::uint64_t all_ones(unsigned len) noexcept {
  return len >= 64 ? ~std::uint64_t{0} : (std::uint64_t{1} << len) - 1u;
}

// Number of top raw values reserved as sentinels for a field of `len` bits.
inline constexpr unsigned sentinel_count(unsigned len) noexcept {
  return len >= 8 ? 3u : (len >= 4 ? 2u : (len >= 2 ? 1u : 0u));
}

// A scaled physical field: value = raw / scale; raw limited to [raw_min, raw_max] (which
// must exclude the sentinels).
struct Scaled {
  unsigned off;
  unsigned len;
  bool is_signed;
  double scale;
  std::int64_t raw_min;
  std::int64_t raw_max;
};

inline std::int64_t sign_extend(std::uint64_t raw, unsigned len) noexcept {
  const std::uint64_t sign = std::uint64_t{1} << (len - 1u);
  return static_cast<std::int64_t>(raw ^ sign) - static_cast<std::int64_t>(sign);
}

// The raw code of "not available" (max), as the field's own integer.
inline std::int64_t na_code(const Scaled& f) noexcept {
  return f.is_signed ? static_cast<std::int64_t>(all_ones(f.len - 1u))
                     : static_cast<std::int64_t>(all_ones(f.len));
}

// Sentinel check on an integer field read as unsigned raw bits. Returns kOk and
// `available` = false for n/a.
inline DecodeStatus classify(std::uint64_t raw_bits, unsigned len, bool is_signed,
                             bool& available) noexcept {
  const unsigned n = sentinel_count(len);
  const std::uint64_t na = is_signed ? all_ones(len - 1u) : all_ones(len);
  available = true;
  if (n >= 1 && raw_bits == na) {
    available = false;
    return DecodeStatus::kOk;
  }
  if (n >= 2 && raw_bits == na - 1u) return DecodeStatus::kErrorIndicated;
  if (n >= 3 && raw_bits == na - 2u) return DecodeStatus::kReservedValue;
  return DecodeStatus::kOk;
}

inline DecodeStatus read_scaled(const std::uint8_t* d, const Scaled& f,
                                std::optional<double>& out) noexcept {
  const std::uint64_t bits = get_bits(d, f.off, f.len);
  bool available = false;
  const DecodeStatus s = classify(bits, f.len, f.is_signed, available);
  if (s != DecodeStatus::kOk) return s;
  if (!available) {
    out.reset();
    return DecodeStatus::kOk;
  }
  const std::int64_t raw = f.is_signed ? sign_extend(bits, f.len) : static_cast<std::int64_t>(bits);
  if (raw < f.raw_min || raw > f.raw_max) return DecodeStatus::kOutOfRange;
  out = static_cast<double>(raw) / f.scale;
  return DecodeStatus::kOk;
}

// Rounds and range-checks; n/a for an empty optional. `ceil` rounds up instead of to
// nearest (used where rounding down would be unsafe, e.g. an obstacle radius).
inline EncodeStatus to_raw(const Scaled& f, const std::optional<double>& v, std::uint64_t& bits,
                           bool ceil = false) noexcept {
  if (!v) {
    bits = static_cast<std::uint64_t>(na_code(f));
    return EncodeStatus::kOk;
  }
  if (!std::isfinite(*v)) return EncodeStatus::kNonFinite;
  const double x = *v * f.scale;
  // Refuse before converting: far outside any field, and llround would be undefined.
  if (!(std::fabs(x) < 9.0e15)) return EncodeStatus::kOutOfRange;
  const std::int64_t raw = ceil ? static_cast<std::int64_t>(std::ceil(x)) : std::llround(x);
  if (raw < f.raw_min || raw > f.raw_max) return EncodeStatus::kOutOfRange;
  bits = static_cast<std::uint64_t>(raw) & all_ones(f.len);
  return EncodeStatus::kOk;
}

// Unsigned integer field with sentinels (SID, instance, counters): n/a <-> empty.
inline DecodeStatus read_uint(const std::uint8_t* d, unsigned off, unsigned len,
                              std::optional<std::uint64_t>& out) noexcept {
  const std::uint64_t bits = get_bits(d, off, len);
  bool available = false;
  const DecodeStatus s = classify(bits, len, false, available);
  if (s != DecodeStatus::kOk) return s;
  if (available) {
    out = bits;
  } else {
    out.reset();
  }
  return DecodeStatus::kOk;
}

inline std::uint64_t max_data(unsigned len) noexcept { return all_ones(len) - sentinel_count(len); }

template <typename T>
inline EncodeStatus uint_to_raw(const std::optional<T>& v, unsigned len,
                                std::uint64_t& bits) noexcept {
  if (!v) {
    bits = all_ones(len);
    return EncodeStatus::kOk;
  }
  if (static_cast<std::uint64_t>(*v) > max_data(len)) return EncodeStatus::kOutOfRange;
  bits = static_cast<std::uint64_t>(*v);
  return EncodeStatus::kOk;
}

// Enumerations: `defined` = number of defined values 0..defined-1; the top sentinel(s)
// of the field are n/a (and error for >= 4 bits); `error_raw` is an extra value the
// enumeration itself names "error" (2 in a 2-bit direction reference); anything else is
// reserved.
template <typename E>
inline DecodeStatus read_enum(const std::uint8_t* d, unsigned off, unsigned len, unsigned defined,
                              std::optional<E>& out,
                              std::uint64_t error_raw = ~std::uint64_t{0}) noexcept {
  const std::uint64_t bits = get_bits(d, off, len);
  if (bits == error_raw) return DecodeStatus::kErrorIndicated;
  bool available = false;
  const DecodeStatus s = classify(bits, len, false, available);
  if (s != DecodeStatus::kOk) return s;
  if (!available) {
    out.reset();
    return DecodeStatus::kOk;
  }
  if (bits >= defined) return DecodeStatus::kReservedValue;
  out = static_cast<E>(bits);
  return DecodeStatus::kOk;
}

template <typename E>
inline EncodeStatus enum_to_raw(const std::optional<E>& v, unsigned len, unsigned defined,
                                std::uint64_t& bits) noexcept {
  if (!v) {
    bits = all_ones(len);
    return EncodeStatus::kOk;
  }
  const auto raw = static_cast<std::uint64_t>(*v);
  if (raw >= defined) return EncodeStatus::kInvalidEnum;
  bits = raw;
  return EncodeStatus::kOk;
}

// Common decoder prelude: extended id, PGN match, length within [min_len, max_len].
inline DecodeStatus check_frame(const hal::CanFrame& f, Pgn expected, unsigned min_len,
                                unsigned max_len) noexcept {
  if (!f.extended) return DecodeStatus::kNotExtended;
  if (parse_id(f.id & hal::CanFrame::kExtIdMask).pgn != expected) return DecodeStatus::kWrongPgn;
  if (f.len < min_len || f.len > max_len || f.len > 8) return DecodeStatus::kWrongLength;
  return DecodeStatus::kOk;
}

// Common encoder epilogue: identifier and frame fields.
inline EncodeStatus finish_frame(Pgn pgn, std::uint8_t prio, std::uint8_t source,
                                 std::uint8_t destination, const std::uint8_t* payload,
                                 std::uint8_t len, bool allow_null_source,
                                 hal::CanFrame& out) noexcept {
  if (source > kMaxUnicastAddress && !(allow_null_source && source == kNullAddress)) {
    return EncodeStatus::kInvalidAddress;
  }
  CanId id;
  id.priority = prio;
  id.pgn = pgn;
  id.source = source;
  id.destination = destination;
  std::uint32_t raw = 0;
  if (compose_id(id, raw) != IdStatus::kOk) return EncodeStatus::kInvalidAddress;
  out.id = raw;
  out.extended = true;
  out.len = len;
  out.data.fill(0xFF);
  for (std::uint8_t i = 0; i < len; ++i) out.data[i] = payload[i];
  out.timestamp_us = 0;
  return EncodeStatus::kOk;
}

// Runs a sequence of encode steps, stopping at the first failure.
#define USV_N2K_TRY_ENC(expr)                           \
  do {                                                  \
    const ::usv::n2k::EncodeStatus s_ = (expr);         \
    if (s_ != ::usv::n2k::EncodeStatus::kOk) return s_; \
  } while (0)

#define USV_N2K_TRY_DEC(diag, expr)                                   \
  do {                                                                \
    const ::usv::n2k::DecodeStatus s_ = (expr);                       \
    if (s_ != ::usv::n2k::DecodeStatus::kOk) return (diag).count(s_); \
  } while (0)

}  // namespace usv::n2k::detail
