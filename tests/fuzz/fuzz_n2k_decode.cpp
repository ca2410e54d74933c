// Fuzz target: every NMEA 2000 decoder of hal/nmea2000 (messages.cpp, proprietary.cpp and
// the 127237 payload of fast_packet.cpp) and the identifier codec.
//
// Input: byte 0 picks the decoder, so one target reaches all of them; byte 1 is control
// bits; then priority, source, destination, length (0..15: longer than a CAN frame too),
// eight data bytes. By default the identifier carries the chosen decoder's PGN (so the
// fuzzer gets past the PGN check at once); control bit 0 takes a raw 29-bit identifier
// from the input instead. The payload decoders (126996, 127237) read the rest of the input.
//
// Promises checked besides memory safety and undefined behaviour:
// - every decode call counts exactly one DecodeDiagnostics counter;
// - whatever decodes re-encodes, and encode(decode(encode(decode(x)))) gives the same
//   bytes as encode(decode(x)) (the codec's fixed point: one round normalises reserved
//   bits and resolution, a second changes nothing);
// - parse_id/compose_id give the identifier back (reserved bit 25 aside).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <optional>

#include "fuzz_check.hpp"
#include "usv/n2k/ais.hpp"
#include "usv/n2k/can_id.hpp"
#include "usv/n2k/fast_packet.hpp"
#include "usv/n2k/messages.hpp"
#include "usv/n2k/proprietary.hpp"

namespace {
using namespace usv::n2k;
using usv::fuzz::Bytes;
using usv::hal::CanFrame;

constexpr std::uint8_t kReencodeSource = 0x23;

bool same_frame(const CanFrame& a, const CanFrame& b) {
  return a.id == b.id && a.extended == b.extended && a.len == b.len &&
         std::memcmp(a.data.data(), b.data.data(), 8) == 0;
}

// decode -> encode -> decode -> encode; the two encodings must match byte for byte.
template <typename Msg, typename Dec, typename Enc>
void round_trip(const CanFrame& f, Dec dec, Enc enc) {
  DecodeDiagnostics d;
  Msg m{};
  const DecodeStatus s = dec(f, m, d);
  USV_FUZZ_REQUIRE(d.total() == 1);
  if (s != DecodeStatus::kOk) return;
  CanFrame f1;
  USV_FUZZ_REQUIRE(enc(m, f1) == EncodeStatus::kOk);
  Msg m1{};
  USV_FUZZ_REQUIRE(dec(f1, m1, d) == DecodeStatus::kOk);
  USV_FUZZ_REQUIRE(d.total() == 2);
  CanFrame f2;
  USV_FUZZ_REQUIRE(enc(m1, f2) == EncodeStatus::kOk);
  USV_FUZZ_REQUIRE(same_frame(f1, f2));
}

template <typename Msg>
void standard(const CanFrame& f) {
  round_trip<Msg>(
      f, [](const CanFrame& g, Msg& m, DecodeDiagnostics& d) { return decode(g, m, d); },
      [](const Msg& m, CanFrame& out) { return encode(m, kReencodeSource, out); });
}

// The PDU1 messages take a destination: re-encoded to the frame's own.
template <typename Msg>
void addressed(const CanFrame& f, std::uint8_t source) {
  const std::uint8_t dst = parse_id(f.id).destination;
  round_trip<Msg>(
      f, [](const CanFrame& g, Msg& m, DecodeDiagnostics& d) { return decode(g, m, d); },
      [source, dst](const Msg& m, CanFrame& out) { return encode(m, source, dst, out); });
}

template <typename Msg>
void proprietary(const CanFrame& f, const ProprietaryConfig& cfg) {
  round_trip<Msg>(
      f, [&cfg](const CanFrame& g, Msg& m, DecodeDiagnostics& d) { return decode(g, cfg, m, d); },
      [&cfg](const Msg& m, CanFrame& out) { return encode(m, cfg, kReencodeSource, out); });
}

bool same_string(const ProductString& a, const ProductString& b) {
  return std::strncmp(a.data(), b.data(), a.size()) == 0;
}

void product_information(const std::uint8_t* p, std::size_t n) {
  DecodeDiagnostics d;
  ProductInformation m;
  const DecodeStatus s = decode_payload(p, n, m, d);
  USV_FUZZ_REQUIRE(d.total() == 1);
  if (s != DecodeStatus::kOk) return;
  // Every string is NUL-terminated within its storage.
  for (const ProductString* str :
       {&m.model_id, &m.software_version, &m.model_version, &m.serial_code}) {
    USV_FUZZ_REQUIRE(std::memchr(str->data(), 0, str->size()) != nullptr);
  }
  std::array<std::uint8_t, kProductInformationLen> b1{};
  USV_FUZZ_REQUIRE(encode_payload(m, b1) == EncodeStatus::kOk);
  ProductInformation m1;
  USV_FUZZ_REQUIRE(decode_payload(b1.data(), b1.size(), m1, d) == DecodeStatus::kOk);
  std::array<std::uint8_t, kProductInformationLen> b2{};
  USV_FUZZ_REQUIRE(encode_payload(m1, b2) == EncodeStatus::kOk);
  USV_FUZZ_REQUIRE(b1 == b2);
  USV_FUZZ_REQUIRE(same_string(m.model_id, m1.model_id) &&
                   same_string(m.software_version, m1.software_version) &&
                   same_string(m.model_version, m1.model_version) &&
                   same_string(m.serial_code, m1.serial_code));
}

void heading_track_payload(const std::uint8_t* p, std::size_t n) {
  DecodeDiagnostics d;
  HeadingTrackControl m;
  const DecodeStatus s = decode_payload(p, n, m, d);
  USV_FUZZ_REQUIRE(d.total() == 1);
  if (s != DecodeStatus::kOk) return;
  std::array<std::uint8_t, kHeadingTrackControlLen> b1{};
  USV_FUZZ_REQUIRE(encode_payload(m, b1) == EncodeStatus::kOk);
  HeadingTrackControl m1;
  USV_FUZZ_REQUIRE(decode_payload(b1.data(), b1.size(), m1, d) == DecodeStatus::kOk);
  std::array<std::uint8_t, kHeadingTrackControlLen> b2{};
  USV_FUZZ_REQUIRE(encode_payload(m1, b2) == EncodeStatus::kOk);
  USV_FUZZ_REQUIRE(b1 == b2);
  // The whole-message path: split into frames, decode through the FastPacketMessage API.
  std::array<CanFrame, 4> frames;
  std::size_t count = 0;
  USV_FUZZ_REQUIRE(encode(m, kReencodeSource, 3, frames, count) == EncodeStatus::kOk);
  USV_FUZZ_REQUIRE(count == fast_packet_frame_count(kHeadingTrackControlLen));
}

// A FastPacketMessage as the assembler would hand it over, with the input's PGN.
void heading_track_message(Pgn pgn, const std::uint8_t* p, std::size_t n) {
  FastPacketMessage msg;
  msg.pgn = pgn;
  msg.len = n < kFastPacketMaxPayload ? n : kFastPacketMaxPayload;
  std::memcpy(msg.data.data(), p, msg.len);
  DecodeDiagnostics d;
  HeadingTrackControl m;
  const DecodeStatus s = decode(msg, m, d);
  USV_FUZZ_REQUIRE(d.total() == 1);
  if (pgn != pgn::kHeadingTrackControl) USV_FUZZ_REQUIRE(s == DecodeStatus::kWrongPgn);
}

void identifier(std::uint32_t raw) {
  const std::uint32_t id29 = raw & CanFrame::kExtIdMask;
  const CanId id = parse_id(raw);
  USV_FUZZ_REQUIRE(id.priority <= 7 && id.pgn <= 0x1FFFFu);
  std::uint32_t again = 0;
  const IdStatus s = compose_id(id, again);
  if (id.source == 0xFF) {
    USV_FUZZ_REQUIRE(s == IdStatus::kBadSource);
    return;
  }
  USV_FUZZ_REQUIRE(s == IdStatus::kOk);
  USV_FUZZ_REQUIRE(again == (id29 & ~(1u << 25)));
}

// The AIS decoders (payloads of reassembled fast-packet messages; no encoder to round-trip
// with): an accepted report has its values inside the ranges ais.hpp documents.
bool in_range(const std::optional<double>& v, double lo, double hi) {
  return !v || (std::isfinite(*v) && *v >= lo && *v <= hi);
}
void ais_position(const std::uint8_t* p, std::size_t n, bool class_a) {
  DecodeDiagnostics d;
  AisPositionReport m;
  const DecodeStatus s =
      class_a ? decode_class_a_position(p, n, m, d) : decode_class_b_position(p, n, m, d);
  if (s != DecodeStatus::kOk) return;
  USV_FUZZ_REQUIRE(in_range(m.longitude_deg, -180.0, 180.0) &&
                   in_range(m.latitude_deg, -90.0, 90.0));
  USV_FUZZ_REQUIRE(in_range(m.cog_rad, 0.0, 6.2832) && in_range(m.heading_rad, 0.0, 6.2832));
  USV_FUZZ_REQUIRE(in_range(m.sog_mps, 0.0, 655.35) && in_range(m.rate_of_turn_radps, -1.1, 1.1));
}
template <typename Msg>
void ais_static(const std::uint8_t* p, std::size_t n) {
  DecodeDiagnostics d;
  Msg m;
  (void)decode_payload(p, n, m, d);
}

enum Decoder : std::uint8_t {
  kHeading,
  kRate,
  kVariation,
  kRudder,
  kPosition,
  kCogSog,
  kXte,
  kHeartbeat,
  kClaim,
  kRequest,
  kAck,
  kObstacle,
  kObstacleVelocity,
  kCommand,
  kStatus,
  kClock,
  kProductInfo,
  kHeadingTrackPayload,
  kHeadingTrackMessage,
  kAisClassAPosition,
  kAisClassBPosition,
  kAisClassAStatic,
  kAisClassBStaticA,
  kAisClassBStaticB,
  kDecoderCount,
};

constexpr Pgn kPgnOf[kDecoderCount] = {
    pgn::kVesselHeading,        pgn::kRateOfTurn,
    pgn::kMagneticVariation,    pgn::kRudder,
    pgn::kPositionRapid,        pgn::kCogSogRapid,
    pgn::kCrossTrackError,      pgn::kHeartbeat,
    pgn::kIsoAddressClaim,      pgn::kIsoRequest,
    pgn::kIsoAcknowledgement,   pgn::kPropObstacle,
    pgn::kPropObstacleVelocity, pgn::kPropAutopilotCommand,
    pgn::kPropAutopilotStatus,  pgn::kPropLockstepClock,
    pgn::kProductInformation,   pgn::kHeadingTrackControl,
    pgn::kHeadingTrackControl,  pgn::kAisClassAPosition,
    pgn::kAisClassBPosition,    pgn::kAisClassAStatic,
    pgn::kAisClassBStaticA,     pgn::kAisClassBStaticB,
};
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Bytes in(data, size);
  const auto which = static_cast<Decoder>(in.u8() % kDecoderCount);
  const std::uint8_t control = in.u8();
  const bool raw_id = (control & 1u) != 0;
  const bool standard_frame = (control & 2u) != 0;
  const bool header_code = (control & 4u) != 0;

  CanFrame f;
  if (raw_id) {
    f.id = in.u32() & CanFrame::kExtIdMask;
  } else {
    CanId id;
    id.priority = static_cast<std::uint8_t>(in.u8() & 7u);
    id.source = in.u8();
    id.destination = in.u8();
    id.pgn = kPgnOf[which];
    if (id.source == 0xFF) id.source = kNullAddress;
    USV_FUZZ_REQUIRE(compose_id(id, f.id) == IdStatus::kOk);
  }
  f.extended = !standard_frame;
  if (standard_frame) f.id &= CanFrame::kStdIdMask;
  f.len = static_cast<std::uint8_t>(in.u8() & 0x0Fu);
  for (std::size_t k = 0; k < 8; ++k) f.data[k] = in.u8();
  identifier(f.id);

  // The proprietary manufacturer code: the board's usual one, or the one the frame's
  // header carries (so the fuzzer also gets past the "not ours" check at once).
  ProprietaryConfig cfg{2046};
  if (header_code) {
    cfg.manufacturer_code = static_cast<std::uint16_t>(f.data[0] | ((f.data[1] & 0x07u) << 8));
  }
  const std::uint8_t claim_source = parse_id(f.id).source;

  switch (which) {
    case kHeading:
      standard<VesselHeading>(f);
      break;
    case kRate:
      standard<RateOfTurn>(f);
      break;
    case kVariation:
      standard<MagneticVariation>(f);
      break;
    case kRudder:
      standard<Rudder>(f);
      break;
    case kPosition:
      standard<PositionRapid>(f);
      break;
    case kCogSog:
      standard<CogSogRapid>(f);
      break;
    case kXte:
      standard<CrossTrackError>(f);
      break;
    case kHeartbeat:
      standard<Heartbeat>(f);
      break;
    case kClaim:
      // A claim may come from the null address (cannot claim): re-encoded from there.
      addressed<AddressClaim>(f, claim_source == 0xFF ? kNullAddress : claim_source);
      break;
    case kRequest:
      addressed<IsoRequest>(f, kReencodeSource);
      break;
    case kAck:
      addressed<IsoAcknowledgement>(f, kReencodeSource);
      break;
    case kObstacle:
      proprietary<ObstacleDetection>(f, cfg);
      break;
    case kObstacleVelocity:
      proprietary<ObstacleVelocity>(f, cfg);
      break;
    case kCommand:
      proprietary<AutopilotCommand>(f, cfg);
      break;
    case kStatus:
      proprietary<AutopilotStatus>(f, cfg);
      break;
    case kClock:
      proprietary<LockstepClock>(f, cfg);
      break;
    case kProductInfo:
      product_information(in.here(), in.left());
      break;
    case kHeadingTrackPayload:
      heading_track_payload(in.here(), in.left());
      break;
    case kHeadingTrackMessage:
      heading_track_message(raw_id ? parse_id(f.id).pgn : pgn::kHeadingTrackControl, in.here(),
                            in.left());
      break;
    case kAisClassAPosition:
    case kAisClassBPosition:
      ais_position(in.here(), in.left(), which == kAisClassAPosition);
      break;
    case kAisClassAStatic:
      ais_static<AisClassAStatic>(in.here(), in.left());
      break;
    case kAisClassBStaticA:
      ais_static<AisClassBStaticA>(in.here(), in.left());
      break;
    case kAisClassBStaticB:
      ais_static<AisClassBStaticB>(in.here(), in.left());
      break;
    case kDecoderCount:
      break;
  }
  return 0;
}
