#include "usv/n2k/ais.hpp"

#include <cctype>

#include "detail_codec.hpp"
#include "fields.hpp"

// Returns the first failing field's status from a helper (counted by its caller).
#define USV_N2K_TRY_DEC_PLAIN(expr)                     \
  do {                                                  \
    const ::usv::n2k::DecodeStatus s_ = (expr);         \
    if (s_ != ::usv::n2k::DecodeStatus::kOk) return s_; \
  } while (0)

namespace usv::n2k {
namespace {
using detail::get_bits;
using detail::kAngleScale;
using detail::kLatLonScale;
using detail::kTwoPiRaw;
using detail::Scaled;

constexpr std::int64_t kLonRaw = 1'800'000'000;
constexpr std::int64_t kLatRaw = 900'000'000;
// M.1371 "not available" positions, which some transponders pass on as numbers.
constexpr std::int64_t kAisLonNaRaw = 1'810'000'000;  // 181 deg
constexpr std::int64_t kAisLatNaRaw = 910'000'000;    // 91 deg
constexpr std::int64_t kMaxI32Data = 0x7FFFFFFC;

// Every scaled field may carry any number below its sentinels: range checks that matter
// (latitude, longitude, angles) are done here, the others accept the whole field.
constexpr Scaled kAisLonF{40, 32, true, kLatLonScale, -kMaxI32Data - 3, kMaxI32Data};
constexpr Scaled kAisLatF{72, 32, true, kLatLonScale, -kMaxI32Data - 3, kMaxI32Data};
constexpr Scaled kAisCogF{112, 16, false, kAngleScale, 0, 0xFFFC};
constexpr Scaled kAisSogF{128, 16, false, 100.0, 0, 0xFFFC};
constexpr Scaled kAisHeadingF{168, 16, false, kAngleScale, 0, kTwoPiRaw};
constexpr Scaled kAisRotF{184, 16, true, 32.0e3, -32768, 32764};  // 3.125e-5 rad/s

constexpr std::size_t kClassAPositionMin = 27;  // without the sequence ID
constexpr std::size_t kClassBPositionMin = 26;
constexpr std::size_t kClassAStaticMin = 75;
constexpr std::size_t kClassBStaticAMin = 25;
constexpr std::size_t kClassBStaticBMin = 33;

constexpr Scaled length_at(unsigned off) noexcept {
  return Scaled{off, 16, false, 10.0, 0, 0xFFFC};
}

// A field that exists only when the payload reaches its last bit.
bool present(std::size_t len, unsigned off, unsigned bits) noexcept {
  return (off + bits + 7u) / 8u <= len;
}

// Lookup or count whose every code but the top one (all ones: not available) has a
// meaning; the NMEA sentinel rule of error / reserved codes does not apply to them.
template <typename T>
std::optional<T> code_or_empty(const std::uint8_t* d, std::size_t len, unsigned off,
                               unsigned bits) noexcept {
  if (!present(len, off, bits)) return std::nullopt;
  const std::uint64_t v = get_bits(d, off, bits);
  if (v == detail::all_ones(bits)) return std::nullopt;
  return static_cast<T>(v);
}

// Counts (IMO number, sequence ID): the top three codes are "not available / error /
// reserved", read as empty: none of these is worth refusing a report for.
template <typename T>
std::optional<T> count_or_empty(const std::uint8_t* d, std::size_t len, unsigned off,
                                unsigned bits) noexcept {
  if (!present(len, off, bits)) return std::nullopt;
  const std::uint64_t v = get_bits(d, off, bits);
  if (v > detail::max_data(bits)) return std::nullopt;
  return static_cast<T>(v);
}

// MMSI: required. Not available -> kMissingField, beyond nine digits -> kOutOfRange.
DecodeStatus read_mmsi(const std::uint8_t* d, unsigned off, std::uint32_t& out) noexcept {
  const auto v = static_cast<std::uint32_t>(get_bits(d, off, 32));
  if (v == 0xFFFFFFFFu) return DecodeStatus::kMissingField;
  if (v > kMaxMmsi) return DecodeStatus::kOutOfRange;
  out = v;
  return DecodeStatus::kOk;
}

// Latitude or longitude: the AIS "not available" (181 / 91 deg) reads as empty too.
DecodeStatus read_geo(const std::uint8_t* d, const Scaled& f, std::int64_t limit_raw,
                      std::int64_t ais_na_raw, std::optional<double>& out) noexcept {
  USV_N2K_TRY_DEC_PLAIN(detail::read_scaled(d, f, out));
  if (!out) return DecodeStatus::kOk;
  const std::int64_t raw = detail::sign_extend(get_bits(d, f.off, f.len), f.len);
  if (raw == ais_na_raw) {
    out.reset();
    return DecodeStatus::kOk;
  }
  if (raw < -limit_raw || raw > limit_raw) return DecodeStatus::kOutOfRange;
  return DecodeStatus::kOk;
}

// Course over ground: the AIS "not available" 360.0 deg passed on as 2*pi reads as empty.
DecodeStatus read_cog(const std::uint8_t* d, std::optional<double>& out) noexcept {
  USV_N2K_TRY_DEC_PLAIN(detail::read_scaled(d, kAisCogF, out));
  if (!out) return DecodeStatus::kOk;
  const auto raw = static_cast<std::int64_t>(get_bits(d, kAisCogF.off, kAisCogF.len));
  if (raw == kTwoPiRaw) {
    out.reset();
    return DecodeStatus::kOk;
  }
  if (raw > kTwoPiRaw) return DecodeStatus::kOutOfRange;
  return DecodeStatus::kOk;
}

template <std::size_t N>
void read_text(const std::uint8_t* d, std::size_t len, unsigned byte_off,
               std::array<char, N>& out) noexcept {
  constexpr std::size_t kField = N - 1;
  out.fill('\0');
  if (byte_off >= len) return;
  std::size_t n = len - byte_off < kField ? len - byte_off : kField;
  const std::uint8_t* s = d + byte_off;
  for (std::size_t i = 0; i + 1 < n; ++i) {
    if (s[i] == 0) {
      n = i;
      break;
    }
  }
  while (n > 0) {
    const std::uint8_t c = s[n - 1];
    if (c == 0xFF || c == 0 || c == '@' || std::isspace(c) != 0) {
      --n;
    } else {
      break;
    }
  }
  for (std::size_t i = 0; i < n; ++i) out[i] = static_cast<char>(s[i]);
}

DecodeStatus read_dimensions(const std::uint8_t* d, unsigned off, AisDimensions& out) noexcept {
  USV_N2K_TRY_DEC_PLAIN(detail::read_scaled(d, length_at(off), out.length_m));
  USV_N2K_TRY_DEC_PLAIN(detail::read_scaled(d, length_at(off + 16), out.beam_m));
  USV_N2K_TRY_DEC_PLAIN(detail::read_scaled(d, length_at(off + 32), out.ref_from_starboard_m));
  USV_N2K_TRY_DEC_PLAIN(detail::read_scaled(d, length_at(off + 48), out.ref_from_bow_m));
  return DecodeStatus::kOk;
}

// The fields 129038 and 129039 share (bits 0..183).
DecodeStatus read_position_common(const std::uint8_t* d, AisPositionReport& out) noexcept {
  out.message_id = static_cast<std::uint8_t>(get_bits(d, 0, 6));
  out.repeat_indicator = static_cast<std::uint8_t>(get_bits(d, 6, 2));
  USV_N2K_TRY_DEC_PLAIN(read_mmsi(d, 8, out.mmsi));
  USV_N2K_TRY_DEC_PLAIN(read_geo(d, kAisLonF, kLonRaw, kAisLonNaRaw, out.longitude_deg));
  USV_N2K_TRY_DEC_PLAIN(read_geo(d, kAisLatF, kLatRaw, kAisLatNaRaw, out.latitude_deg));
  out.position_accuracy_high = get_bits(d, 104, 1) != 0;
  out.raim = get_bits(d, 105, 1) != 0;
  out.time_stamp = static_cast<std::uint8_t>(get_bits(d, 106, 6));
  USV_N2K_TRY_DEC_PLAIN(read_cog(d, out.cog_rad));
  USV_N2K_TRY_DEC_PLAIN(detail::read_scaled(d, kAisSogF, out.sog_mps));
  out.transceiver = static_cast<std::uint8_t>(get_bits(d, 163, 5));
  USV_N2K_TRY_DEC_PLAIN(detail::read_scaled(d, kAisHeadingF, out.heading_rad));
  return DecodeStatus::kOk;
}
}  // namespace

DecodeStatus decode_class_a_position(const std::uint8_t* d, std::size_t len, AisPositionReport& out,
                                     DecodeDiagnostics& diag) noexcept {
  if (d == nullptr || len < kClassAPositionMin) return diag.count(DecodeStatus::kWrongLength);
  out = AisPositionReport{};
  out.ais_class = AisClass::kA;
  USV_N2K_TRY_DEC(diag, read_position_common(d, out));
  USV_N2K_TRY_DEC(diag, detail::read_scaled(d, kAisRotF, out.rate_of_turn_radps));
  out.nav_status = code_or_empty<AisNavStatus>(d, len, 200, 4);
  out.special_manoeuvre = static_cast<std::uint8_t>(get_bits(d, 204, 2));
  out.sequence_id = count_or_empty<std::uint8_t>(d, len, 216, 8);
  return diag.count(DecodeStatus::kOk);
}

DecodeStatus decode_class_b_position(const std::uint8_t* d, std::size_t len, AisPositionReport& out,
                                     DecodeDiagnostics& diag) noexcept {
  if (d == nullptr || len < kClassBPositionMin) return diag.count(DecodeStatus::kWrongLength);
  out = AisPositionReport{};
  out.ais_class = AisClass::kB;
  USV_N2K_TRY_DEC(diag, read_position_common(d, out));
  out.unit_is_cs = get_bits(d, 194, 1) != 0;
  out.assigned_mode = get_bits(d, 199, 1) != 0;
  out.sequence_id = count_or_empty<std::uint8_t>(d, len, 208, 8);
  return diag.count(DecodeStatus::kOk);
}

DecodeStatus decode_payload(const std::uint8_t* d, std::size_t len, AisClassAStatic& out,
                            DecodeDiagnostics& diag) noexcept {
  if (d == nullptr || len < kClassAStaticMin) return diag.count(DecodeStatus::kWrongLength);
  out = AisClassAStatic{};
  out.message_id = static_cast<std::uint8_t>(get_bits(d, 0, 6));
  out.repeat_indicator = static_cast<std::uint8_t>(get_bits(d, 6, 2));
  USV_N2K_TRY_DEC(diag, read_mmsi(d, 8, out.mmsi));
  out.imo_number = count_or_empty<std::uint32_t>(d, len, 40, 32);
  read_text(d, len, 9, out.callsign);
  read_text(d, len, 16, out.name);
  out.ship_type = code_or_empty<std::uint8_t>(d, len, 288, 8);
  USV_N2K_TRY_DEC(diag, read_dimensions(d, 296, out.dimensions));
  USV_N2K_TRY_DEC(diag,
                  detail::read_scaled(d, Scaled{408, 16, false, 100.0, 0, 0xFFFC}, out.draught_m));
  read_text(d, len, 53, out.destination);
  out.transceiver = static_cast<std::uint8_t>(get_bits(d, 592, 5));
  out.sequence_id = count_or_empty<std::uint8_t>(d, len, 600, 8);
  return diag.count(DecodeStatus::kOk);
}

DecodeStatus decode_payload(const std::uint8_t* d, std::size_t len, AisClassBStaticA& out,
                            DecodeDiagnostics& diag) noexcept {
  if (d == nullptr || len < kClassBStaticAMin) return diag.count(DecodeStatus::kWrongLength);
  out = AisClassBStaticA{};
  out.message_id = static_cast<std::uint8_t>(get_bits(d, 0, 6));
  out.repeat_indicator = static_cast<std::uint8_t>(get_bits(d, 6, 2));
  USV_N2K_TRY_DEC(diag, read_mmsi(d, 8, out.mmsi));
  read_text(d, len, 5, out.name);
  out.transceiver = code_or_empty<std::uint8_t>(d, len, 200, 5);
  out.sequence_id = count_or_empty<std::uint8_t>(d, len, 208, 8);
  return diag.count(DecodeStatus::kOk);
}

DecodeStatus decode_payload(const std::uint8_t* d, std::size_t len, AisClassBStaticB& out,
                            DecodeDiagnostics& diag) noexcept {
  if (d == nullptr || len < kClassBStaticBMin) return diag.count(DecodeStatus::kWrongLength);
  out = AisClassBStaticB{};
  out.message_id = static_cast<std::uint8_t>(get_bits(d, 0, 6));
  out.repeat_indicator = static_cast<std::uint8_t>(get_bits(d, 6, 2));
  USV_N2K_TRY_DEC(diag, read_mmsi(d, 8, out.mmsi));
  out.ship_type = code_or_empty<std::uint8_t>(d, len, 40, 8);
  read_text(d, len, 6, out.vendor_id);
  read_text(d, len, 13, out.callsign);
  USV_N2K_TRY_DEC(diag, read_dimensions(d, 160, out.dimensions));
  out.mothership_mmsi = code_or_empty<std::uint32_t>(d, len, 224, 32);
  out.transceiver = code_or_empty<std::uint8_t>(d, len, 264, 5);
  out.sequence_id = count_or_empty<std::uint8_t>(d, len, 272, 8);
  return diag.count(DecodeStatus::kOk);
}

DecodeStatus decode(const FastPacketMessage& m, AisPositionReport& out,
                    DecodeDiagnostics& diag) noexcept {
  if (m.pgn == pgn::kAisClassAPosition) {
    return decode_class_a_position(m.data.data(), m.len, out, diag);
  }
  if (m.pgn == pgn::kAisClassBPosition) {
    return decode_class_b_position(m.data.data(), m.len, out, diag);
  }
  return diag.count(DecodeStatus::kWrongPgn);
}

DecodeStatus decode(const FastPacketMessage& m, AisClassAStatic& out,
                    DecodeDiagnostics& diag) noexcept {
  if (m.pgn != pgn::kAisClassAStatic) return diag.count(DecodeStatus::kWrongPgn);
  return decode_payload(m.data.data(), m.len, out, diag);
}

DecodeStatus decode(const FastPacketMessage& m, AisClassBStaticA& out,
                    DecodeDiagnostics& diag) noexcept {
  if (m.pgn != pgn::kAisClassBStaticA) return diag.count(DecodeStatus::kWrongPgn);
  return decode_payload(m.data.data(), m.len, out, diag);
}

DecodeStatus decode(const FastPacketMessage& m, AisClassBStaticB& out,
                    DecodeDiagnostics& diag) noexcept {
  if (m.pgn != pgn::kAisClassBStaticB) return diag.count(DecodeStatus::kWrongPgn);
  return decode_payload(m.data.data(), m.len, out, diag);
}

}  // namespace usv::n2k
