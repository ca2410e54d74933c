#include "usv/n2k/proprietary.hpp"

#include <array>

#include "detail_codec.hpp"
#include "fields.hpp"

namespace usv::n2k {
namespace {
using detail::finish;
using detail::FramePayload;
using detail::get_bits;
using detail::kAngleScale;
using detail::put_bits;
using detail::put_scaled;
using detail::Scaled;

constexpr Scaled kRangeF{24, 16, false, 100.0, 0, 0xFFFC};
constexpr Scaled kBearingF{40, 16, false, kAngleScale, 0, detail::kTwoPiRaw};
constexpr Scaled kObstacleRadiusF{56, 8, false, 10.0, 0, 252};
constexpr Scaled kVelEastF{24, 16, true, 100.0, -32768, 32764};
constexpr Scaled kVelNorthF{40, 16, true, 100.0, -32768, 32764};
constexpr Scaled kCmdHeadingF{32, 16, false, kAngleScale, 0, detail::kTwoPiRaw};
constexpr std::uint32_t kCountMax = 0xFFFC;
constexpr Scaled kIdKF{24, 16, false, kAngleScale, 0, 0xFFFC};
constexpr Scaled kIdTF{40, 16, false, 1.0e3, 0, 0xFFFC};
constexpr Scaled kIdOffsetF{56, 8, true, 1.0e3, -124, 124};
constexpr Scaled kIdSpeedF{24, 16, false, 100.0, 0, 0xFFFC};
constexpr Scaled kIdResidualF{40, 16, false, 1.0e3, 0, 0xFFFC};
constexpr Scaled kIdRelStdF{56, 8, false, 200.0, 0, 252};
constexpr unsigned kIdOutcomes = 8;
constexpr std::uint32_t kPeriodUnit_us = 100;

EncodeStatus start(const ProprietaryConfig& cfg, FramePayload& p) noexcept {
  if (cfg.manufacturer_code > 0x7FFu) return EncodeStatus::kOutOfRange;
  p.fill(0xFF);
  put_bits(p.data(), 0, 11, cfg.manufacturer_code);
  put_bits(p.data(), 13, 3, kIndustryMarine);  // bits 11:2 stay 1 (reserved)
  return EncodeStatus::kOk;
}

EncodeStatus put_id(FramePayload& p, unsigned off, std::uint8_t v) noexcept {
  if (v > detail::max_data(8)) return EncodeStatus::kOutOfRange;
  put_bits(p.data(), off, 8, v);
  return EncodeStatus::kOk;
}

// Frame checks common to all our proprietary PGNs.
DecodeStatus check(const hal::CanFrame& f, Pgn pgn, const ProprietaryConfig& cfg) noexcept {
  const DecodeStatus s = detail::check_frame(f, pgn, 2, 8);
  if (s != DecodeStatus::kOk) return s;
  const auto mfr = get_bits(f.data.data(), 0, 11);
  const auto industry = get_bits(f.data.data(), 13, 3);
  if (mfr != cfg.manufacturer_code || industry != kIndustryMarine) return DecodeStatus::kNotOurs;
  if (f.len != 8) return DecodeStatus::kWrongLength;
  return DecodeStatus::kOk;
}

DecodeStatus get_required(const std::uint8_t* d, const Scaled& f, double& out) noexcept {
  std::optional<double> v;
  const DecodeStatus s = detail::read_scaled(d, f, v);
  if (s != DecodeStatus::kOk) return s;
  if (!v) return DecodeStatus::kMissingField;
  out = *v;
  return DecodeStatus::kOk;
}

DecodeStatus get_id(const std::uint8_t* d, unsigned off, unsigned len,
                    std::uint64_t& out) noexcept {
  std::optional<std::uint64_t> v;
  const DecodeStatus s = detail::read_uint(d, off, len, v);
  if (s != DecodeStatus::kOk) return s;
  if (!v) return DecodeStatus::kMissingField;
  out = *v;
  return DecodeStatus::kOk;
}
}  // namespace

// --- 65400 obstacle ---------------------------------------------------------------
EncodeStatus encode(const ObstacleDetection& m, const ProprietaryConfig& cfg, std::uint8_t source,
                    hal::CanFrame& out, std::uint8_t prio) noexcept {
  FramePayload p;
  USV_N2K_TRY_ENC(start(cfg, p));
  USV_N2K_TRY_ENC(put_id(p, 16, m.obstacle_id));
  USV_N2K_TRY_ENC(put_scaled(p, kRangeF, m.range_m));
  USV_N2K_TRY_ENC(detail::put_direction(p, kBearingF, m.bearing_rad));
  USV_N2K_TRY_ENC(put_scaled(p, kObstacleRadiusF, m.radius_m, /*ceil=*/true));
  return finish(pgn::kPropObstacle, prio, source, p, out);
}

DecodeStatus decode(const hal::CanFrame& f, const ProprietaryConfig& cfg, ObstacleDetection& out,
                    DecodeDiagnostics& diag) noexcept {
  USV_N2K_TRY_DEC(diag, check(f, pgn::kPropObstacle, cfg));
  const std::uint8_t* d = f.data.data();
  std::uint64_t id = 0;
  USV_N2K_TRY_DEC(diag, get_id(d, 16, 8, id));
  out.obstacle_id = static_cast<std::uint8_t>(id);
  USV_N2K_TRY_DEC(diag, get_required(d, kRangeF, out.range_m));
  USV_N2K_TRY_DEC(diag, get_required(d, kBearingF, out.bearing_rad));
  USV_N2K_TRY_DEC(diag, get_required(d, kObstacleRadiusF, out.radius_m));
  return diag.count(DecodeStatus::kOk);
}

// --- 65401 obstacle velocity ------------------------------------------------------
EncodeStatus encode(const ObstacleVelocity& m, const ProprietaryConfig& cfg, std::uint8_t source,
                    hal::CanFrame& out, std::uint8_t prio) noexcept {
  FramePayload p;
  USV_N2K_TRY_ENC(start(cfg, p));
  USV_N2K_TRY_ENC(put_id(p, 16, m.obstacle_id));
  USV_N2K_TRY_ENC(put_scaled(p, kVelEastF, m.velocity_east_mps));
  USV_N2K_TRY_ENC(put_scaled(p, kVelNorthF, m.velocity_north_mps));
  return finish(pgn::kPropObstacleVelocity, prio, source, p, out);
}

DecodeStatus decode(const hal::CanFrame& f, const ProprietaryConfig& cfg, ObstacleVelocity& out,
                    DecodeDiagnostics& diag) noexcept {
  USV_N2K_TRY_DEC(diag, check(f, pgn::kPropObstacleVelocity, cfg));
  const std::uint8_t* d = f.data.data();
  std::uint64_t id = 0;
  USV_N2K_TRY_DEC(diag, get_id(d, 16, 8, id));
  out.obstacle_id = static_cast<std::uint8_t>(id);
  USV_N2K_TRY_DEC(diag, get_required(d, kVelEastF, out.velocity_east_mps));
  USV_N2K_TRY_DEC(diag, get_required(d, kVelNorthF, out.velocity_north_mps));
  return diag.count(DecodeStatus::kOk);
}

// --- 65402 autopilot command ------------------------------------------------------
EncodeStatus encode(const AutopilotCommand& m, const ProprietaryConfig& cfg, std::uint8_t source,
                    hal::CanFrame& out, std::uint8_t prio) noexcept {
  if (static_cast<unsigned>(m.command) > 4u) return EncodeStatus::kInvalidEnum;
  if (m.heading_rad && m.command != AutopilotCommandKind::kHeadingHold) {
    return EncodeStatus::kOutOfRange;  // a heading only means something for heading hold
  }
  FramePayload p;
  USV_N2K_TRY_ENC(start(cfg, p));
  put_bits(p.data(), 16, 8, static_cast<std::uint8_t>(m.command));
  USV_N2K_TRY_ENC(put_id(p, 24, m.sequence));
  USV_N2K_TRY_ENC(detail::put_direction(p, kCmdHeadingF, m.heading_rad));
  return finish(pgn::kPropAutopilotCommand, prio, source, p, out);
}

DecodeStatus decode(const hal::CanFrame& f, const ProprietaryConfig& cfg, AutopilotCommand& out,
                    DecodeDiagnostics& diag) noexcept {
  USV_N2K_TRY_DEC(diag, check(f, pgn::kPropAutopilotCommand, cfg));
  const std::uint8_t* d = f.data.data();
  std::optional<AutopilotCommandKind> kind;
  USV_N2K_TRY_DEC(diag, detail::read_enum(d, 16, 8, 5, kind));
  if (!kind) return diag.count(DecodeStatus::kMissingField);
  std::uint64_t seq = 0;
  USV_N2K_TRY_DEC(diag, get_id(d, 24, 8, seq));
  std::optional<double> heading;
  USV_N2K_TRY_DEC(diag, detail::read_scaled(d, kCmdHeadingF, heading));
  if (heading && *kind != AutopilotCommandKind::kHeadingHold) {
    return diag.count(DecodeStatus::kReservedValue);
  }
  out.command = *kind;
  out.sequence = static_cast<std::uint8_t>(seq);
  out.heading_rad = heading;
  return diag.count(DecodeStatus::kOk);
}

// --- 65403 autopilot status -------------------------------------------------------
EncodeStatus encode(const AutopilotStatus& m, const ProprietaryConfig& cfg, std::uint8_t source,
                    hal::CanFrame& out, std::uint8_t prio) noexcept {
  if (static_cast<unsigned>(m.mode) > 4u) return EncodeStatus::kInvalidEnum;
  if ((m.fault_flags & ~fault::kAll) != 0) return EncodeStatus::kOutOfRange;
  FramePayload p;
  USV_N2K_TRY_ENC(start(cfg, p));
  put_bits(p.data(), 16, 4, static_cast<std::uint8_t>(m.mode));
  put_bits(p.data(), 20, 12, m.fault_flags);
  put_bits(p.data(), 32, 16, m.overrun_count > kCountMax ? kCountMax : m.overrun_count);
  put_bits(p.data(), 48, 16, m.worst_compute_us > kCountMax ? kCountMax : m.worst_compute_us);
  return finish(pgn::kPropAutopilotStatus, prio, source, p, out);
}

DecodeStatus decode(const hal::CanFrame& f, const ProprietaryConfig& cfg, AutopilotStatus& out,
                    DecodeDiagnostics& diag) noexcept {
  USV_N2K_TRY_DEC(diag, check(f, pgn::kPropAutopilotStatus, cfg));
  const std::uint8_t* d = f.data.data();
  std::optional<AutopilotMode> mode;
  USV_N2K_TRY_DEC(diag, detail::read_enum(d, 16, 4, 5, mode));
  if (!mode) return diag.count(DecodeStatus::kMissingField);
  std::uint64_t overruns = 0;
  std::uint64_t worst = 0;
  USV_N2K_TRY_DEC(diag, get_id(d, 32, 16, overruns));
  USV_N2K_TRY_DEC(diag, get_id(d, 48, 16, worst));
  out.mode = *mode;
  out.fault_flags = static_cast<std::uint16_t>(get_bits(d, 20, 12));  // bitfield: no sentinel
  out.overrun_count = static_cast<std::uint32_t>(overruns);
  out.worst_compute_us = static_cast<std::uint32_t>(worst);
  return diag.count(DecodeStatus::kOk);
}

// --- 65404 lock-step clock --------------------------------------------------------
EncodeStatus encode(const LockstepClock& m, const ProprietaryConfig& cfg, std::uint8_t source,
                    hal::CanFrame& out, std::uint8_t prio) noexcept {
  if (m.tick > 0xFFFFFFFCu) return EncodeStatus::kOutOfRange;
  if (m.tick_period_us == 0 || m.tick_period_us % kPeriodUnit_us != 0 ||
      m.tick_period_us / kPeriodUnit_us > kCountMax) {
    return EncodeStatus::kOutOfRange;
  }
  FramePayload p;
  USV_N2K_TRY_ENC(start(cfg, p));
  put_bits(p.data(), 16, 32, m.tick);
  put_bits(p.data(), 48, 16, m.tick_period_us / kPeriodUnit_us);
  return finish(pgn::kPropLockstepClock, prio, source, p, out);
}

DecodeStatus decode(const hal::CanFrame& f, const ProprietaryConfig& cfg, LockstepClock& out,
                    DecodeDiagnostics& diag) noexcept {
  USV_N2K_TRY_DEC(diag, check(f, pgn::kPropLockstepClock, cfg));
  const std::uint8_t* d = f.data.data();
  std::uint64_t tick = 0;
  std::uint64_t period = 0;
  USV_N2K_TRY_DEC(diag, get_id(d, 16, 32, tick));
  USV_N2K_TRY_DEC(diag, get_id(d, 48, 16, period));
  if (period == 0) return diag.count(DecodeStatus::kOutOfRange);
  out.tick = static_cast<std::uint32_t>(tick);
  out.tick_period_us = static_cast<std::uint32_t>(period) * kPeriodUnit_us;
  return diag.count(DecodeStatus::kOk);
}

// --- 65405 identification result -------------------------------------------------
namespace {
#define USV_N2K_TRY_ID(expr)                \
  do {                                      \
    const DecodeStatus s_ = (expr);         \
    if (s_ != DecodeStatus::kOk) return s_; \
  } while (0)

EncodeStatus put_optional(FramePayload& p, const Scaled& f,
                          const std::optional<double>& v) noexcept {
  std::uint64_t bits = 0;
  USV_N2K_TRY_ENC(detail::to_raw(f, v, bits));
  put_bits(p.data(), f.off, f.len, bits);
  return EncodeStatus::kOk;
}

EncodeStatus start_identify(const ProprietaryConfig& cfg, unsigned page, IdentifyOutcome outcome,
                            FramePayload& p) noexcept {
  if (static_cast<unsigned>(outcome) >= kIdOutcomes) return EncodeStatus::kInvalidEnum;
  USV_N2K_TRY_ENC(start(cfg, p));
  put_bits(p.data(), 16, 4, page);
  put_bits(p.data(), 20, 4, static_cast<std::uint8_t>(outcome));
  return EncodeStatus::kOk;
}

DecodeStatus read_identify(const hal::CanFrame& f, const ProprietaryConfig& cfg, unsigned page,
                           IdentifyOutcome& outcome) noexcept {
  USV_N2K_TRY_ID(check(f, pgn::kPropIdentifyResult, cfg));
  if (get_bits(f.data.data(), 16, 4) != page) return DecodeStatus::kReservedValue;
  std::optional<IdentifyOutcome> o;
  USV_N2K_TRY_ID(detail::read_enum(f.data.data(), 20, 4, kIdOutcomes, o));
  if (!o) return DecodeStatus::kMissingField;
  outcome = *o;
  return DecodeStatus::kOk;
}
#undef USV_N2K_TRY_ID
}  // namespace

EncodeStatus encode(const IdentifyResultPage0& m, const ProprietaryConfig& cfg, std::uint8_t source,
                    hal::CanFrame& out, std::uint8_t prio) noexcept {
  FramePayload p;
  USV_N2K_TRY_ENC(start_identify(cfg, 0, m.outcome, p));
  USV_N2K_TRY_ENC(put_optional(p, kIdKF, m.K_per_s));
  USV_N2K_TRY_ENC(put_optional(p, kIdTF, m.T_s));
  USV_N2K_TRY_ENC(put_optional(p, kIdOffsetF, m.rudder_offset_rad));
  return finish(pgn::kPropIdentifyResult, prio, source, p, out);
}

EncodeStatus encode(const IdentifyResultPage1& m, const ProprietaryConfig& cfg, std::uint8_t source,
                    hal::CanFrame& out, std::uint8_t prio) noexcept {
  FramePayload p;
  USV_N2K_TRY_ENC(start_identify(cfg, 1, m.outcome, p));
  USV_N2K_TRY_ENC(put_optional(p, kIdSpeedF, m.speed_mps));
  USV_N2K_TRY_ENC(put_optional(p, kIdResidualF, m.residual_rms_degps));
  USV_N2K_TRY_ENC(put_optional(p, kIdRelStdF, m.rel_std));
  return finish(pgn::kPropIdentifyResult, prio, source, p, out);
}

int identify_result_page(const hal::CanFrame& f) noexcept {
  if (detail::check_frame(f, pgn::kPropIdentifyResult, 8, 8) != DecodeStatus::kOk) return -1;
  return static_cast<int>(get_bits(f.data.data(), 16, 4));
}

DecodeStatus decode(const hal::CanFrame& f, const ProprietaryConfig& cfg, IdentifyResultPage0& out,
                    DecodeDiagnostics& diag) noexcept {
  IdentifyResultPage0 m;
  USV_N2K_TRY_DEC(diag, read_identify(f, cfg, 0, m.outcome));
  const std::uint8_t* d = f.data.data();
  USV_N2K_TRY_DEC(diag, detail::read_scaled(d, kIdKF, m.K_per_s));
  USV_N2K_TRY_DEC(diag, detail::read_scaled(d, kIdTF, m.T_s));
  USV_N2K_TRY_DEC(diag, detail::read_scaled(d, kIdOffsetF, m.rudder_offset_rad));
  out = m;
  return diag.count(DecodeStatus::kOk);
}

DecodeStatus decode(const hal::CanFrame& f, const ProprietaryConfig& cfg, IdentifyResultPage1& out,
                    DecodeDiagnostics& diag) noexcept {
  IdentifyResultPage1 m;
  USV_N2K_TRY_DEC(diag, read_identify(f, cfg, 1, m.outcome));
  const std::uint8_t* d = f.data.data();
  USV_N2K_TRY_DEC(diag, detail::read_scaled(d, kIdSpeedF, m.speed_mps));
  USV_N2K_TRY_DEC(diag, detail::read_scaled(d, kIdResidualF, m.residual_rms_degps));
  USV_N2K_TRY_DEC(diag, detail::read_scaled(d, kIdRelStdF, m.rel_std));
  out = m;
  return diag.count(DecodeStatus::kOk);
}

}  // namespace usv::n2k
