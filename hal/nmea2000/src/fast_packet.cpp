#include "usv/n2k/fast_packet.hpp"

#include <algorithm>

#include "detail_codec.hpp"
#include "fields.hpp"

namespace usv::n2k {
EncodeStatus split_fast_packet(Pgn pgn, std::uint8_t prio, std::uint8_t source,
                               std::uint8_t destination, std::uint8_t sequence,
                               const std::uint8_t* payload, std::size_t len, hal::CanFrame* frames,
                               std::size_t capacity, std::size_t& count) noexcept {
  if (len == 0 || len > kFastPacketMaxPayload) return EncodeStatus::kTooLong;
  const std::size_t n = fast_packet_frame_count(len);
  if (n > capacity || frames == nullptr) return EncodeStatus::kTooLong;
  const auto seq = static_cast<std::uint8_t>((sequence & 7u) << 5);
  // Validate the identifier once, before writing anything.
  hal::CanFrame probe;
  const std::uint8_t none[1] = {0};
  USV_N2K_TRY_ENC(detail::finish_frame(pgn, prio, source, destination, none, 0, false, probe));
  std::size_t pos = 0;
  for (std::size_t i = 0; i < n; ++i) {
    hal::CanFrame& f = frames[i];
    f = probe;
    f.len = 8;
    f.data.fill(0xFF);
    f.data[0] = static_cast<std::uint8_t>(seq | i);
    std::size_t at = 1;
    if (i == 0) f.data[at++] = static_cast<std::uint8_t>(len);
    while (at < 8 && pos < len) f.data[at++] = payload[pos++];
  }
  count = n;
  return EncodeStatus::kOk;
}

FastPacketAssembler::FastPacketAssembler(std::size_t slots) noexcept
    : slot_count_(std::clamp<std::size_t>(slots, 1, kMaxSlots)) {}

std::size_t FastPacketAssembler::open_count() const noexcept {
  std::size_t n = 0;
  for (std::size_t i = 0; i < slot_count_; ++i) n += slots_[i].active ? 1u : 0u;
  return n;
}

FastPacketStatus FastPacketAssembler::complete(Slot& s, const hal::CanFrame& f,
                                               FastPacketMessage& out) noexcept {
  out.pgn = s.pgn;
  out.source = s.source;
  out.destination = s.destination;
  out.priority = s.priority;
  out.sequence = s.sequence;
  out.timestamp_us = f.timestamp_us;
  out.len = s.total;
  std::copy_n(s.data.begin(), s.total, out.data.begin());
  s.active = false;
  detail::bump(diag_.completed);
  return FastPacketStatus::kComplete;
}

FastPacketStatus FastPacketAssembler::accept(const hal::CanFrame& f,
                                             FastPacketMessage& out) noexcept {
  const std::uint64_t now = f.timestamp_us;
  // The timeouts and the search for the frame's message in one pass (each slot's timeout
  // concerns that slot alone); the identifier parsed first, also for a bad frame, which is
  // dropped after the timeouts as before.
  const CanId id = parse_id(f.id & hal::CanFrame::kExtIdMask);
  Slot* slot = nullptr;
  for (std::size_t i = 0; i < slot_count_; ++i) {
    Slot& s = slots_[i];
    if (s.active && now > s.last_us && now - s.last_us > kTimeout_us) {
      s.active = false;
      detail::bump(diag_.timed_out);
    }
    if (s.active && s.source == id.source && s.pgn == id.pgn) slot = &s;
  }
  if (!f.extended || f.len < 1 || f.len > 8) {
    detail::bump(diag_.bad_frame);
    return FastPacketStatus::kDropped;
  }
  const auto seq = static_cast<std::uint8_t>(f.data[0] >> 5);
  const auto index = static_cast<std::uint8_t>(f.data[0] & 0x1Fu);

  if (index == 0) {
    if (slot != nullptr) {
      // The open message never finished: its tail was lost.
      slot->active = false;
      detail::bump(diag_.restarted);
    } else {
      for (std::size_t i = 0; i < slot_count_ && slot == nullptr; ++i) {
        if (!slots_[i].active) slot = &slots_[i];
      }
      if (slot == nullptr) {
        detail::bump(diag_.no_free_slot);
        return FastPacketStatus::kDropped;
      }
    }
    if (f.len < 2 || f.data[1] == 0 || f.data[1] > kFastPacketMaxPayload) {
      detail::bump(diag_.bad_frame);
      return FastPacketStatus::kDropped;
    }
    const std::size_t total = f.data[1];
    const std::size_t take = std::min<std::size_t>(6, total);
    if (f.len < 2 + take) {
      detail::bump(diag_.bad_frame);
      return FastPacketStatus::kDropped;
    }
    Slot& s = *slot;
    s.active = true;
    s.source = id.source;
    s.pgn = id.pgn;
    s.destination = id.destination;
    s.priority = id.priority;
    s.sequence = seq;
    s.next_index = 1;
    s.last_us = now;
    s.total = total;
    s.have = take;
    std::copy_n(f.data.begin() + 2, take, s.data.begin());
    if (s.have == s.total) return complete(s, f, out);
    return FastPacketStatus::kInProgress;
  }

  if (slot == nullptr) {
    detail::bump(diag_.orphan);
    return FastPacketStatus::kDropped;
  }
  Slot& s = *slot;
  if (seq != s.sequence) {
    s.active = false;
    detail::bump(diag_.sequence_mismatch);
    return FastPacketStatus::kDropped;
  }
  if (index != s.next_index) {
    s.active = false;
    detail::bump(diag_.out_of_order);
    return FastPacketStatus::kDropped;
  }
  const std::size_t take = std::min<std::size_t>(7, s.total - s.have);
  if (f.len < 1 + take) {
    s.active = false;
    detail::bump(diag_.bad_frame);
    return FastPacketStatus::kDropped;
  }
  std::copy_n(f.data.begin() + 1, take, s.data.begin() + static_cast<std::ptrdiff_t>(s.have));
  s.have += take;
  s.next_index = static_cast<std::uint8_t>(s.next_index + 1u);
  s.last_us = now;
  if (s.have == s.total) return complete(s, f, out);
  return FastPacketStatus::kInProgress;
}

// --- 127237 -------------------------------------------------------------------------
namespace {
using detail::kAngleScale;
using detail::put_enum;
using detail::put_scaled;
using detail::Scaled;
constexpr Scaled kCmdRudderF{24, 16, true, kAngleScale, -15708, 15708};
constexpr Scaled kHeadingToSteerF{40, 16, false, kAngleScale, 0, detail::kTwoPiRaw};
constexpr Scaled kTrackF{56, 16, false, kAngleScale, 0, detail::kTwoPiRaw};
constexpr Scaled kRudderLimitF{72, 16, false, kAngleScale, 0, 15708};
constexpr Scaled kOffHeadingLimitF{88, 16, false, kAngleScale, 0, 31416};
constexpr Scaled kRadiusOfTurnOrderF{104, 16, true, 1.0, -32768, 32764};
constexpr Scaled kRotOrderF{120, 16, true, 32000.0, -32768, 32764};
constexpr Scaled kOffTrackLimitF{136, 16, true, 1.0, 0, 32764};
constexpr Scaled kVesselHeadingF{152, 16, false, kAngleScale, 0, detail::kTwoPiRaw};

using HeadingTrackControlPayload = std::array<std::uint8_t, kHeadingTrackControlLen>;

EncodeStatus put_flag(HeadingTrackControlPayload& p, unsigned off,
                      const std::optional<bool>& v) noexcept {
  std::optional<std::uint8_t> raw;
  if (v) raw = *v ? 1 : 0;
  return put_enum(p, off, 2, 2, raw);
}

DecodeStatus get_flag(const std::uint8_t* d, unsigned off, std::optional<bool>& out) noexcept {
  std::optional<std::uint8_t> raw;
  const DecodeStatus s = detail::read_enum(d, off, 2, 2, raw, 2);
  out.reset();
  if (raw) out = (*raw == 1);
  return s;
}
}  // namespace

EncodeStatus encode_payload(const HeadingTrackControl& m,
                            HeadingTrackControlPayload& out) noexcept {
  HeadingTrackControlPayload p;
  p.fill(0xFF);
  USV_N2K_TRY_ENC(put_flag(p, 0, m.rudder_limit_exceeded));
  USV_N2K_TRY_ENC(put_flag(p, 2, m.off_heading_limit_exceeded));
  USV_N2K_TRY_ENC(put_flag(p, 4, m.off_track_limit_exceeded));
  USV_N2K_TRY_ENC(put_flag(p, 6, m.override_active));
  USV_N2K_TRY_ENC(put_enum(p, 8, 3, 6, m.steering_mode));
  USV_N2K_TRY_ENC(put_enum(p, 11, 3, 3, m.turn_mode));
  USV_N2K_TRY_ENC(put_enum(p, 14, 2, 2, m.heading_reference));
  USV_N2K_TRY_ENC(put_enum(p, 21, 3, 3, m.commanded_rudder_direction));
  USV_N2K_TRY_ENC(put_scaled(p, kCmdRudderF, m.commanded_rudder_angle_rad));
  USV_N2K_TRY_ENC(detail::put_direction(p, kHeadingToSteerF, m.heading_to_steer_rad));
  USV_N2K_TRY_ENC(detail::put_direction(p, kTrackF, m.track_rad));
  USV_N2K_TRY_ENC(put_scaled(p, kRudderLimitF, m.rudder_limit_rad));
  USV_N2K_TRY_ENC(put_scaled(p, kOffHeadingLimitF, m.off_heading_limit_rad));
  USV_N2K_TRY_ENC(put_scaled(p, kRadiusOfTurnOrderF, m.radius_of_turn_order_m));
  USV_N2K_TRY_ENC(put_scaled(p, kRotOrderF, m.rate_of_turn_order_radps));
  USV_N2K_TRY_ENC(put_scaled(p, kOffTrackLimitF, m.off_track_limit_m));
  USV_N2K_TRY_ENC(detail::put_direction(p, kVesselHeadingF, m.vessel_heading_rad));
  out = p;
  return EncodeStatus::kOk;
}

DecodeStatus decode_payload(const std::uint8_t* d, std::size_t len, HeadingTrackControl& out,
                            DecodeDiagnostics& diag) noexcept {
  if (d == nullptr || len != kHeadingTrackControlLen) {
    return diag.count(DecodeStatus::kWrongLength);
  }
  USV_N2K_TRY_DEC(diag, get_flag(d, 0, out.rudder_limit_exceeded));
  USV_N2K_TRY_DEC(diag, get_flag(d, 2, out.off_heading_limit_exceeded));
  USV_N2K_TRY_DEC(diag, get_flag(d, 4, out.off_track_limit_exceeded));
  USV_N2K_TRY_DEC(diag, get_flag(d, 6, out.override_active));
  USV_N2K_TRY_DEC(diag, detail::read_enum(d, 8, 3, 6, out.steering_mode));
  USV_N2K_TRY_DEC(diag, detail::read_enum(d, 11, 3, 3, out.turn_mode));
  USV_N2K_TRY_DEC(diag, detail::read_enum(d, 14, 2, 2, out.heading_reference, 2));
  USV_N2K_TRY_DEC(diag, detail::read_enum(d, 21, 3, 3, out.commanded_rudder_direction));
  USV_N2K_TRY_DEC(diag, detail::read_scaled(d, kCmdRudderF, out.commanded_rudder_angle_rad));
  USV_N2K_TRY_DEC(diag, detail::read_scaled(d, kHeadingToSteerF, out.heading_to_steer_rad));
  USV_N2K_TRY_DEC(diag, detail::read_scaled(d, kTrackF, out.track_rad));
  USV_N2K_TRY_DEC(diag, detail::read_scaled(d, kRudderLimitF, out.rudder_limit_rad));
  USV_N2K_TRY_DEC(diag, detail::read_scaled(d, kOffHeadingLimitF, out.off_heading_limit_rad));
  USV_N2K_TRY_DEC(diag, detail::read_scaled(d, kRadiusOfTurnOrderF, out.radius_of_turn_order_m));
  USV_N2K_TRY_DEC(diag, detail::read_scaled(d, kRotOrderF, out.rate_of_turn_order_radps));
  USV_N2K_TRY_DEC(diag, detail::read_scaled(d, kOffTrackLimitF, out.off_track_limit_m));
  USV_N2K_TRY_DEC(diag, detail::read_scaled(d, kVesselHeadingF, out.vessel_heading_rad));
  return diag.count(DecodeStatus::kOk);
}

EncodeStatus encode(const HeadingTrackControl& m, std::uint8_t source, std::uint8_t sequence,
                    std::array<hal::CanFrame, 4>& frames, std::size_t& count,
                    std::uint8_t prio) noexcept {
  HeadingTrackControlPayload p;
  USV_N2K_TRY_ENC(encode_payload(m, p));
  return split_fast_packet(pgn::kHeadingTrackControl, prio, source, kGlobalAddress, sequence,
                           p.data(), p.size(), frames.data(), frames.size(), count);
}

DecodeStatus decode(const FastPacketMessage& msg, HeadingTrackControl& out,
                    DecodeDiagnostics& diag) noexcept {
  if (msg.pgn != pgn::kHeadingTrackControl) return diag.count(DecodeStatus::kWrongPgn);
  return decode_payload(msg.data.data(), msg.len, out, diag);
}

}  // namespace usv::n2k
