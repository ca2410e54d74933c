#include "usv/n2k/messages.hpp"

#include <array>

#include "detail_codec.hpp"
#include "fields.hpp"

namespace usv::n2k {
namespace {
using detail::finish;
using detail::FramePayload;
using detail::get_bits;
using detail::kAngleScale;
using detail::kLatLonScale;
using detail::kTwoPiRaw;
using detail::put_bits;
using detail::put_enum;
using detail::put_scaled;
using detail::Scaled;

constexpr std::int64_t kPiRaw = 31416;
constexpr std::int64_t kRudderRaw = 15708;    // pi/2
constexpr double kRateScale = 32.0e6;         // 3.125e-8 rad/s per bit
constexpr std::int64_t kRateRaw = 100530965;  // pi rad/s

constexpr Scaled kHeadingF{8, 16, false, kAngleScale, 0, kTwoPiRaw};
constexpr Scaled kDeviationF{24, 16, true, kAngleScale, -kPiRaw, kPiRaw};
constexpr Scaled kVariationF{40, 16, true, kAngleScale, -kPiRaw, kPiRaw};
constexpr Scaled kMagVariationF{32, 16, true, kAngleScale, -kPiRaw, kPiRaw};
constexpr Scaled kRateF{8, 32, true, kRateScale, -kRateRaw, kRateRaw};
constexpr Scaled kAngleOrderF{16, 16, true, kAngleScale, -kRudderRaw, kRudderRaw};
constexpr Scaled kPositionF{32, 16, true, kAngleScale, -kRudderRaw, kRudderRaw};
constexpr Scaled kLatF{0, 32, true, kLatLonScale, -900000000, 900000000};
constexpr Scaled kLonF{32, 32, true, kLatLonScale, -1800000000, 1800000000};
constexpr Scaled kCogF{16, 16, false, kAngleScale, 0, kTwoPiRaw};
constexpr Scaled kSogF{32, 16, false, 100.0, 0, 0xFFFC};
constexpr Scaled kXteF{16, 32, true, 100.0, -2147483647 - 1, 0x7FFFFFFC};

FramePayload ones() noexcept {
  FramePayload p;
  p.fill(0xFF);
  return p;
}

template <typename T>
std::optional<std::uint8_t> narrow_u8(const std::optional<T>& v) noexcept {
  if (!v) return std::nullopt;
  return static_cast<std::uint8_t>(*v);
}

template <typename T>
EncodeStatus put_uint(FramePayload& p, unsigned off, unsigned len,
                      const std::optional<T>& v) noexcept {
  std::uint64_t bits = 0;
  USV_N2K_TRY_ENC(detail::uint_to_raw(v, len, bits));
  put_bits(p.data(), off, len, bits);
  return EncodeStatus::kOk;
}

DecodeStatus get_u8(const std::uint8_t* d, unsigned off,
                    std::optional<std::uint8_t>& out) noexcept {
  std::optional<std::uint64_t> v;
  const DecodeStatus s = detail::read_uint(d, off, 8, v);
  out = narrow_u8(v);
  return s;
}
}  // namespace

// --- 127250 -------------------------------------------------------------------------
EncodeStatus encode(const VesselHeading& m, std::uint8_t source, hal::CanFrame& out,
                    std::uint8_t prio) noexcept {
  FramePayload p = ones();
  USV_N2K_TRY_ENC(put_uint(p, 0, 8, m.sid));
  USV_N2K_TRY_ENC(detail::put_direction(p, kHeadingF, m.heading_rad));
  USV_N2K_TRY_ENC(put_scaled(p, kDeviationF, m.deviation_rad));
  USV_N2K_TRY_ENC(put_scaled(p, kVariationF, m.variation_rad));
  USV_N2K_TRY_ENC(put_enum(p, 56, 2, 2, m.reference));
  return finish(pgn::kVesselHeading, prio, source, p, out);
}

DecodeStatus decode(const hal::CanFrame& f, VesselHeading& out, DecodeDiagnostics& diag) noexcept {
  USV_N2K_TRY_DEC(diag, detail::check_frame(f, pgn::kVesselHeading, 8, 8));
  const std::uint8_t* d = f.data.data();
  USV_N2K_TRY_DEC(diag, get_u8(d, 0, out.sid));
  USV_N2K_TRY_DEC(diag, detail::read_scaled(d, kHeadingF, out.heading_rad));
  USV_N2K_TRY_DEC(diag, detail::read_scaled(d, kDeviationF, out.deviation_rad));
  USV_N2K_TRY_DEC(diag, detail::read_scaled(d, kVariationF, out.variation_rad));
  USV_N2K_TRY_DEC(diag, detail::read_enum(d, 56, 2, 2, out.reference, 2));
  return diag.count(DecodeStatus::kOk);
}

// --- 127251 -------------------------------------------------------------------------
EncodeStatus encode(const RateOfTurn& m, std::uint8_t source, hal::CanFrame& out,
                    std::uint8_t prio) noexcept {
  FramePayload p = ones();
  USV_N2K_TRY_ENC(put_uint(p, 0, 8, m.sid));
  USV_N2K_TRY_ENC(put_scaled(p, kRateF, m.rate_radps));
  return finish(pgn::kRateOfTurn, prio, source, p, out);
}

DecodeStatus decode(const hal::CanFrame& f, RateOfTurn& out, DecodeDiagnostics& diag) noexcept {
  USV_N2K_TRY_DEC(diag, detail::check_frame(f, pgn::kRateOfTurn, 8, 8));
  const std::uint8_t* d = f.data.data();
  USV_N2K_TRY_DEC(diag, get_u8(d, 0, out.sid));
  USV_N2K_TRY_DEC(diag, detail::read_scaled(d, kRateF, out.rate_radps));
  return diag.count(DecodeStatus::kOk);
}

// --- 127258 -------------------------------------------------------------------------
EncodeStatus encode(const MagneticVariation& m, std::uint8_t source, hal::CanFrame& out,
                    std::uint8_t prio) noexcept {
  FramePayload p = ones();
  USV_N2K_TRY_ENC(put_uint(p, 0, 8, m.sid));
  USV_N2K_TRY_ENC(put_enum(p, 8, 4, 10, m.source));
  USV_N2K_TRY_ENC(put_uint(p, 16, 16, m.age_of_service_days));
  USV_N2K_TRY_ENC(put_scaled(p, kMagVariationF, m.variation_rad));
  return finish(pgn::kMagneticVariation, prio, source, p, out);
}

DecodeStatus decode(const hal::CanFrame& f, MagneticVariation& out,
                    DecodeDiagnostics& diag) noexcept {
  USV_N2K_TRY_DEC(diag, detail::check_frame(f, pgn::kMagneticVariation, 8, 8));
  const std::uint8_t* d = f.data.data();
  USV_N2K_TRY_DEC(diag, get_u8(d, 0, out.sid));
  USV_N2K_TRY_DEC(diag, detail::read_enum(d, 8, 4, 10, out.source));
  std::optional<std::uint64_t> age;
  USV_N2K_TRY_DEC(diag, detail::read_uint(d, 16, 16, age));
  out.age_of_service_days.reset();
  if (age) out.age_of_service_days = static_cast<std::uint16_t>(*age);
  USV_N2K_TRY_DEC(diag, detail::read_scaled(d, kMagVariationF, out.variation_rad));
  return diag.count(DecodeStatus::kOk);
}

// --- 127245 -------------------------------------------------------------------------
EncodeStatus encode(const Rudder& m, std::uint8_t source, hal::CanFrame& out,
                    std::uint8_t prio) noexcept {
  FramePayload p = ones();
  USV_N2K_TRY_ENC(put_uint(p, 0, 8, m.instance));
  USV_N2K_TRY_ENC(put_enum(p, 8, 3, 3, m.direction_order));
  USV_N2K_TRY_ENC(put_scaled(p, kAngleOrderF, m.angle_order_rad));
  USV_N2K_TRY_ENC(put_scaled(p, kPositionF, m.position_rad));
  return finish(pgn::kRudder, prio, source, p, out);
}

DecodeStatus decode(const hal::CanFrame& f, Rudder& out, DecodeDiagnostics& diag) noexcept {
  USV_N2K_TRY_DEC(diag, detail::check_frame(f, pgn::kRudder, 8, 8));
  const std::uint8_t* d = f.data.data();
  USV_N2K_TRY_DEC(diag, get_u8(d, 0, out.instance));
  USV_N2K_TRY_DEC(diag, detail::read_enum(d, 8, 3, 3, out.direction_order));
  USV_N2K_TRY_DEC(diag, detail::read_scaled(d, kAngleOrderF, out.angle_order_rad));
  USV_N2K_TRY_DEC(diag, detail::read_scaled(d, kPositionF, out.position_rad));
  return diag.count(DecodeStatus::kOk);
}

// --- 129025 -------------------------------------------------------------------------
EncodeStatus encode(const PositionRapid& m, std::uint8_t source, hal::CanFrame& out,
                    std::uint8_t prio) noexcept {
  FramePayload p = ones();
  USV_N2K_TRY_ENC(put_scaled(p, kLatF, m.latitude_deg));
  USV_N2K_TRY_ENC(put_scaled(p, kLonF, m.longitude_deg));
  return finish(pgn::kPositionRapid, prio, source, p, out);
}

DecodeStatus decode(const hal::CanFrame& f, PositionRapid& out, DecodeDiagnostics& diag) noexcept {
  USV_N2K_TRY_DEC(diag, detail::check_frame(f, pgn::kPositionRapid, 8, 8));
  const std::uint8_t* d = f.data.data();
  USV_N2K_TRY_DEC(diag, detail::read_scaled(d, kLatF, out.latitude_deg));
  USV_N2K_TRY_DEC(diag, detail::read_scaled(d, kLonF, out.longitude_deg));
  return diag.count(DecodeStatus::kOk);
}

// --- 129026 -------------------------------------------------------------------------
EncodeStatus encode(const CogSogRapid& m, std::uint8_t source, hal::CanFrame& out,
                    std::uint8_t prio) noexcept {
  FramePayload p = ones();
  USV_N2K_TRY_ENC(put_uint(p, 0, 8, m.sid));
  USV_N2K_TRY_ENC(put_enum(p, 8, 2, 2, m.cog_reference));
  USV_N2K_TRY_ENC(detail::put_direction(p, kCogF, m.cog_rad));
  USV_N2K_TRY_ENC(put_scaled(p, kSogF, m.sog_mps));
  return finish(pgn::kCogSogRapid, prio, source, p, out);
}

DecodeStatus decode(const hal::CanFrame& f, CogSogRapid& out, DecodeDiagnostics& diag) noexcept {
  USV_N2K_TRY_DEC(diag, detail::check_frame(f, pgn::kCogSogRapid, 8, 8));
  const std::uint8_t* d = f.data.data();
  USV_N2K_TRY_DEC(diag, get_u8(d, 0, out.sid));
  USV_N2K_TRY_DEC(diag, detail::read_enum(d, 8, 2, 2, out.cog_reference, 2));
  USV_N2K_TRY_DEC(diag, detail::read_scaled(d, kCogF, out.cog_rad));
  USV_N2K_TRY_DEC(diag, detail::read_scaled(d, kSogF, out.sog_mps));
  return diag.count(DecodeStatus::kOk);
}

// --- 129283 -------------------------------------------------------------------------
EncodeStatus encode(const CrossTrackError& m, std::uint8_t source, hal::CanFrame& out,
                    std::uint8_t prio) noexcept {
  FramePayload p = ones();
  USV_N2K_TRY_ENC(put_uint(p, 0, 8, m.sid));
  USV_N2K_TRY_ENC(put_enum(p, 8, 4, 5, m.mode));
  std::optional<std::uint8_t> term;
  if (m.navigation_terminated) term = *m.navigation_terminated ? 1 : 0;
  USV_N2K_TRY_ENC(put_enum(p, 14, 2, 2, term));
  USV_N2K_TRY_ENC(put_scaled(p, kXteF, m.xte_m));
  return finish(pgn::kCrossTrackError, prio, source, p, out);
}

DecodeStatus decode(const hal::CanFrame& f, CrossTrackError& out,
                    DecodeDiagnostics& diag) noexcept {
  USV_N2K_TRY_DEC(diag, detail::check_frame(f, pgn::kCrossTrackError, 8, 8));
  const std::uint8_t* d = f.data.data();
  USV_N2K_TRY_DEC(diag, get_u8(d, 0, out.sid));
  USV_N2K_TRY_DEC(diag, detail::read_enum(d, 8, 4, 5, out.mode));
  std::optional<std::uint8_t> term;
  USV_N2K_TRY_DEC(diag, detail::read_enum(d, 14, 2, 2, term, 2));
  out.navigation_terminated.reset();
  if (term) out.navigation_terminated = (*term == 1);
  USV_N2K_TRY_DEC(diag, detail::read_scaled(d, kXteF, out.xte_m));
  return diag.count(DecodeStatus::kOk);
}

// --- 126993 -------------------------------------------------------------------------
EncodeStatus encode(const Heartbeat& m, std::uint8_t source, hal::CanFrame& out,
                    std::uint8_t prio) noexcept {
  FramePayload p = ones();
  USV_N2K_TRY_ENC(put_uint(p, 0, 16, m.interval_ms));
  USV_N2K_TRY_ENC(put_uint(p, 16, 8, m.sequence_counter));
  USV_N2K_TRY_ENC(put_enum(p, 24, 2, 3, m.can1_state));
  USV_N2K_TRY_ENC(put_enum(p, 26, 2, 3, m.can2_state));
  USV_N2K_TRY_ENC(put_enum(p, 28, 2, 2, m.equipment_status));
  return finish(pgn::kHeartbeat, prio, source, p, out);
}

DecodeStatus decode(const hal::CanFrame& f, Heartbeat& out, DecodeDiagnostics& diag) noexcept {
  USV_N2K_TRY_DEC(diag, detail::check_frame(f, pgn::kHeartbeat, 8, 8));
  const std::uint8_t* d = f.data.data();
  std::optional<std::uint64_t> interval;
  USV_N2K_TRY_DEC(diag, detail::read_uint(d, 0, 16, interval));
  out.interval_ms.reset();
  if (interval) out.interval_ms = static_cast<std::uint16_t>(*interval);
  USV_N2K_TRY_DEC(diag, get_u8(d, 16, out.sequence_counter));
  USV_N2K_TRY_DEC(diag, detail::read_enum(d, 24, 2, 3, out.can1_state));
  USV_N2K_TRY_DEC(diag, detail::read_enum(d, 26, 2, 3, out.can2_state));
  USV_N2K_TRY_DEC(diag, detail::read_enum(d, 28, 2, 2, out.equipment_status));
  return diag.count(DecodeStatus::kOk);
}

// --- 60928 --------------------------------------------------------------------------
std::uint64_t name_of(const AddressClaim& c) noexcept {
  std::uint64_t n = 0;
  n |= std::uint64_t{c.unique_number} & detail::all_ones(21);
  n |= (std::uint64_t{c.manufacturer_code} & detail::all_ones(11)) << 21;
  n |= (std::uint64_t{c.device_instance_lower} & detail::all_ones(3)) << 32;
  n |= (std::uint64_t{c.device_instance_upper} & detail::all_ones(5)) << 35;
  n |= std::uint64_t{c.device_function} << 40;
  // bit 48: spare, 0
  n |= (std::uint64_t{c.device_class} & detail::all_ones(7)) << 49;
  n |= (std::uint64_t{c.system_instance} & detail::all_ones(4)) << 56;
  n |= (std::uint64_t{c.industry_group} & detail::all_ones(3)) << 60;
  n |= std::uint64_t{c.arbitrary_address_capable ? 1u : 0u} << 63;
  return n;
}

AddressClaim address_claim_of(std::uint64_t name) noexcept {
  const auto field = [name](unsigned lsb, unsigned width) {
    return (name >> lsb) & detail::all_ones(width);
  };
  AddressClaim c;
  c.unique_number = static_cast<std::uint32_t>(field(0, 21));
  c.manufacturer_code = static_cast<std::uint16_t>(field(21, 11));
  c.device_instance_lower = static_cast<std::uint8_t>(field(32, 3));
  c.device_instance_upper = static_cast<std::uint8_t>(field(35, 5));
  c.device_function = static_cast<std::uint8_t>(field(40, 8));
  c.device_class = static_cast<std::uint8_t>(field(49, 7));
  c.system_instance = static_cast<std::uint8_t>(field(56, 4));
  c.industry_group = static_cast<std::uint8_t>(field(60, 3));
  c.arbitrary_address_capable = field(63, 1) != 0;
  return c;
}

EncodeStatus encode(const AddressClaim& m, std::uint8_t source, std::uint8_t destination,
                    hal::CanFrame& out, std::uint8_t prio) noexcept {
  if (m.unique_number > detail::all_ones(21) || m.manufacturer_code > detail::all_ones(11) ||
      m.device_instance_lower > 7 || m.device_instance_upper > 31 || m.device_class > 127 ||
      m.system_instance > 15 || m.industry_group > 7) {
    return EncodeStatus::kOutOfRange;
  }
  const std::uint64_t n = name_of(m);
  FramePayload p{};
  for (unsigned i = 0; i < 8; ++i) p[i] = static_cast<std::uint8_t>(n >> (8 * i));
  return detail::finish_frame(pgn::kIsoAddressClaim, prio, source, destination, p.data(), 8, true,
                              out);
}

DecodeStatus decode(const hal::CanFrame& f, AddressClaim& out, DecodeDiagnostics& diag) noexcept {
  USV_N2K_TRY_DEC(diag, detail::check_frame(f, pgn::kIsoAddressClaim, 8, 8));
  const std::uint8_t* d = f.data.data();
  out.unique_number = static_cast<std::uint32_t>(get_bits(d, 0, 21));
  out.manufacturer_code = static_cast<std::uint16_t>(get_bits(d, 21, 11));
  out.device_instance_lower = static_cast<std::uint8_t>(get_bits(d, 32, 3));
  out.device_instance_upper = static_cast<std::uint8_t>(get_bits(d, 35, 5));
  out.device_function = static_cast<std::uint8_t>(get_bits(d, 40, 8));
  out.device_class = static_cast<std::uint8_t>(get_bits(d, 49, 7));
  out.system_instance = static_cast<std::uint8_t>(get_bits(d, 56, 4));
  out.industry_group = static_cast<std::uint8_t>(get_bits(d, 60, 3));
  out.arbitrary_address_capable = get_bits(d, 63, 1) != 0;
  return diag.count(DecodeStatus::kOk);
}

// --- 59904 --------------------------------------------------------------------------
EncodeStatus encode(const IsoRequest& m, std::uint8_t source, std::uint8_t destination,
                    hal::CanFrame& out, std::uint8_t prio) noexcept {
  if (m.requested_pgn > 0x3FFFFu) return EncodeStatus::kOutOfRange;
  const std::array<std::uint8_t, 3> p{static_cast<std::uint8_t>(m.requested_pgn),
                                      static_cast<std::uint8_t>(m.requested_pgn >> 8),
                                      static_cast<std::uint8_t>(m.requested_pgn >> 16)};
  // ISO 11783-5 lets a device that holds no address yet ask for the address claims from
  // the null address; no other request may come from there.
  const bool from_null_ok = m.requested_pgn == pgn::kIsoAddressClaim;
  return detail::finish_frame(pgn::kIsoRequest, prio, source, destination, p.data(), 3,
                              from_null_ok, out);
}

DecodeStatus decode(const hal::CanFrame& f, IsoRequest& out, DecodeDiagnostics& diag) noexcept {
  USV_N2K_TRY_DEC(diag, detail::check_frame(f, pgn::kIsoRequest, 3, 8));
  const auto v = static_cast<Pgn>(get_bits(f.data.data(), 0, 24));
  if (v > 0x3FFFFu) return diag.count(DecodeStatus::kOutOfRange);
  out.requested_pgn = v;
  return diag.count(DecodeStatus::kOk);
}

// --- 59392 --------------------------------------------------------------------------
EncodeStatus encode(const IsoAcknowledgement& m, std::uint8_t source, std::uint8_t destination,
                    hal::CanFrame& out, std::uint8_t prio) noexcept {
  if (m.pgn > 0x3FFFFu) return EncodeStatus::kOutOfRange;
  if (static_cast<unsigned>(m.control) > 3u) return EncodeStatus::kInvalidEnum;
  FramePayload p = ones();  // bytes 2..4 reserved
  p[0] = static_cast<std::uint8_t>(m.control);
  p[1] = m.group_function;
  put_bits(p.data(), 40, 24, m.pgn);
  return detail::finish_frame(pgn::kIsoAcknowledgement, prio, source, destination, p.data(), 8,
                              false, out);
}

DecodeStatus decode(const hal::CanFrame& f, IsoAcknowledgement& out,
                    DecodeDiagnostics& diag) noexcept {
  USV_N2K_TRY_DEC(diag, detail::check_frame(f, pgn::kIsoAcknowledgement, 8, 8));
  const std::uint8_t* d = f.data.data();
  if (d[0] > 3u) return diag.count(DecodeStatus::kReservedValue);
  const auto v = static_cast<Pgn>(get_bits(d, 40, 24));
  if (v > 0x3FFFFu) return diag.count(DecodeStatus::kOutOfRange);
  out.control = static_cast<IsoControl>(d[0]);
  out.group_function = d[1];
  out.pgn = v;
  return diag.count(DecodeStatus::kOk);
}

// --- 126996 -------------------------------------------------------------------------
namespace {
constexpr Scaled kN2kVersionF{0, 16, false, 1000.0, 0, 0xFFFC};
constexpr unsigned kModelIdOff = 4;
constexpr unsigned kSoftwareOff = 36;
constexpr unsigned kModelVersionOff = 68;
constexpr unsigned kSerialOff = 100;
constexpr unsigned kCertificationOff = 132;
constexpr unsigned kLoadOff = 133;
constexpr std::uint8_t kStringPad = 0xFF;

bool string_end(std::uint8_t c) noexcept { return c == 0xFF || c == 0x00 || c == '@'; }

EncodeStatus put_string(std::uint8_t* d, const ProductString& s) noexcept {
  std::size_t n = 0;
  while (n < s.size() && s[n] != '\0') ++n;
  if (n > kProductStringLen) return EncodeStatus::kOutOfRange;  // unterminated
  for (std::size_t i = 0; i < kProductStringLen; ++i) {
    d[i] = i < n ? static_cast<std::uint8_t>(s[i]) : kStringPad;
  }
  return EncodeStatus::kOk;
}

void get_string(const std::uint8_t* d, ProductString& s) noexcept {
  std::size_t n = 0;
  while (n < kProductStringLen && !string_end(d[n])) ++n;
  while (n > 0 && d[n - 1] == ' ') --n;
  for (std::size_t i = 0; i < s.size(); ++i) s[i] = i < n ? static_cast<char>(d[i]) : '\0';
}

template <std::size_t N>
EncodeStatus put_uint_at(std::array<std::uint8_t, N>& p, unsigned off, unsigned len,
                         const std::optional<std::uint64_t>& v) noexcept {
  std::uint64_t bits = 0;
  USV_N2K_TRY_ENC(detail::uint_to_raw(v, len, bits));
  put_bits(p.data(), off, len, bits);
  return EncodeStatus::kOk;
}

template <typename T>
std::optional<std::uint64_t> widen(const std::optional<T>& v) noexcept {
  if (!v) return std::nullopt;
  return static_cast<std::uint64_t>(*v);
}
}  // namespace

void set_product_string(ProductString& out, const char* text) noexcept {
  out.fill('\0');
  for (std::size_t i = 0; i < kProductStringLen && text != nullptr && text[i] != '\0'; ++i) {
    out[i] = text[i];
  }
}

EncodeStatus encode_payload(const ProductInformation& m,
                            std::array<std::uint8_t, kProductInformationLen>& out) noexcept {
  out.fill(0xFF);
  std::uint64_t bits = 0;
  USV_N2K_TRY_ENC(detail::to_raw(kN2kVersionF, m.nmea2000_version, bits));
  put_bits(out.data(), kN2kVersionF.off, kN2kVersionF.len, bits);
  USV_N2K_TRY_ENC(put_uint_at(out, 16, 16, widen(m.product_code)));
  USV_N2K_TRY_ENC(put_string(out.data() + kModelIdOff, m.model_id));
  USV_N2K_TRY_ENC(put_string(out.data() + kSoftwareOff, m.software_version));
  USV_N2K_TRY_ENC(put_string(out.data() + kModelVersionOff, m.model_version));
  USV_N2K_TRY_ENC(put_string(out.data() + kSerialOff, m.serial_code));
  USV_N2K_TRY_ENC(put_uint_at(out, 8 * kCertificationOff, 8, widen(m.certification_level)));
  USV_N2K_TRY_ENC(put_uint_at(out, 8 * kLoadOff, 8, widen(m.load_equivalency)));
  return EncodeStatus::kOk;
}

DecodeStatus decode_payload(const std::uint8_t* d, std::size_t len, ProductInformation& out,
                            DecodeDiagnostics& diag) noexcept {
  if (d == nullptr || len < kProductInformationLen) return diag.count(DecodeStatus::kWrongLength);
  USV_N2K_TRY_DEC(diag, detail::read_scaled(d, kN2kVersionF, out.nmea2000_version));
  std::optional<std::uint64_t> v;
  USV_N2K_TRY_DEC(diag, detail::read_uint(d, 16, 16, v));
  out.product_code =
      v ? std::optional<std::uint16_t>(static_cast<std::uint16_t>(*v)) : std::nullopt;
  get_string(d + kModelIdOff, out.model_id);
  get_string(d + kSoftwareOff, out.software_version);
  get_string(d + kModelVersionOff, out.model_version);
  get_string(d + kSerialOff, out.serial_code);
  USV_N2K_TRY_DEC(diag, get_u8(d, 8 * kCertificationOff, out.certification_level));
  USV_N2K_TRY_DEC(diag, get_u8(d, 8 * kLoadOff, out.load_equivalency));
  return diag.count(DecodeStatus::kOk);
}

// --- 126998, 126464 -----------------------------------------------------------------
namespace {
constexpr std::size_t kMaxFastPacket = 223;

bool put_lau(const char* text, std::uint8_t* out, std::size_t capacity, std::size_t& at) noexcept {
  std::size_t n = 0;
  while (text != nullptr && text[n] != '\0') ++n;
  if (n + 2 > 255 || at + n + 2 > capacity) return false;
  out[at++] = static_cast<std::uint8_t>(n + 2);
  out[at++] = 1;  // ASCII
  for (std::size_t i = 0; i < n; ++i) out[at++] = static_cast<std::uint8_t>(text[i]);
  return true;
}
}  // namespace

EncodeStatus encode_payload(const ConfigurationInformation& m, std::uint8_t* out,
                            std::size_t capacity, std::size_t& len) noexcept {
  const std::size_t cap = capacity < kMaxFastPacket ? capacity : kMaxFastPacket;
  std::size_t at = 0;
  if (out == nullptr || !put_lau(m.installation_description_1, out, cap, at) ||
      !put_lau(m.installation_description_2, out, cap, at) ||
      !put_lau(m.manufacturer_information, out, cap, at)) {
    return EncodeStatus::kTooLong;
  }
  len = at;
  return EncodeStatus::kOk;
}

EncodeStatus encode_pgn_list(PgnListFunction function, const Pgn* pgns, std::size_t n,
                             std::uint8_t* out, std::size_t capacity, std::size_t& len) noexcept {
  if (n > kMaxPgnListEntries || out == nullptr || capacity < 1 + 3 * n)
    return EncodeStatus::kTooLong;
  if (n > 0 && pgns == nullptr) return EncodeStatus::kTooLong;
  for (std::size_t i = 0; i < n; ++i) {
    if (pgns[i] > 0x3FFFFu) return EncodeStatus::kOutOfRange;
  }
  out[0] = static_cast<std::uint8_t>(function);
  for (std::size_t i = 0; i < n; ++i) put_bits(out + 1 + 3 * i, 0, 24, pgns[i]);
  len = 1 + 3 * n;
  return EncodeStatus::kOk;
}

}  // namespace usv::n2k
