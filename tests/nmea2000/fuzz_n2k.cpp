// libFuzzer target: every decoder, the fast-packet assembler and the candump parser on
// arbitrary bytes. Besides crashes (ASan/UBSan), it checks the layer's promises:
// exactly one diagnostics counter per decode call, and whatever decodes re-encodes.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "usv/n2k/candump_log.hpp"
#include "usv/n2k/fast_packet.hpp"
#include "usv/n2k/messages.hpp"
#include "usv/n2k/proprietary.hpp"

namespace {
using namespace usv::n2k;

void require(bool ok) {
  if (!ok) std::abort();
}

template <typename Msg>
void standard(const usv::hal::CanFrame& f, DecodeDiagnostics& d) {
  Msg m;
  const std::uint64_t before = d.total();
  const DecodeStatus s = decode(f, m, d);
  require(d.total() == before + 1);
  if (s == DecodeStatus::kOk) {
    usv::hal::CanFrame g;
    if constexpr (std::is_same_v<Msg, AddressClaim> || std::is_same_v<Msg, IsoRequest>) {
      require(encode(m, 0x23, kGlobalAddress, g) == EncodeStatus::kOk);
    } else {
      require(encode(m, 0x23, g) == EncodeStatus::kOk);
    }
  }
}

template <typename Msg>
void proprietary(const usv::hal::CanFrame& f, const ProprietaryConfig& cfg, DecodeDiagnostics& d) {
  Msg m;
  const std::uint64_t before = d.total();
  const DecodeStatus s = decode(f, cfg, m, d);
  require(d.total() == before + 1);
  if (s == DecodeStatus::kOk) {
    usv::hal::CanFrame g;
    require(encode(m, cfg, 0x23, g) == EncodeStatus::kOk);
  }
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  if (data[0] & 1u) {
    CandumpRecord r;
    const std::string_view line(reinterpret_cast<const char*>(data + 1), size - 1);
    if (parse_candump_line(line, r) == CandumpStatus::kOk) {
      char buf[kMaxCandumpLine + 1];
      std::size_t n = 0;
      require(format_candump_line(r.frame, r.interface_name(), r.timestamp_us, buf, sizeof buf,
                                  n) == CandumpStatus::kOk);
      CandumpRecord again;
      require(parse_candump_line(std::string_view(buf, n), again) == CandumpStatus::kOk);
      require(again.frame.id == r.frame.id && again.frame.len == r.frame.len &&
              again.timestamp_us == r.timestamp_us);
    }
    return 0;
  }
  // A stream of frames: 13 bytes each (4 id, 1 flags/len, 8 data).
  static const Pgn pgns[] = {127250, 127251, 127245, 129025, 129026, 129283, 126993, 60928,
                             59904,  127237, 65400,  65401,  65402,  65403,  65404,  127258};
  const ProprietaryConfig cfg{static_cast<std::uint16_t>(data[0] << 3)};
  FastPacketAssembler assembler(2);
  DecodeDiagnostics d;
  for (std::size_t at = 1; at + 13 <= size; at += 13) {
    usv::hal::CanFrame f;
    const std::uint8_t* p = data + at;
    CanId id;
    id.priority = static_cast<std::uint8_t>(p[0] & 7u);
    id.pgn = pgns[p[1] % (sizeof pgns / sizeof pgns[0])];
    id.source = static_cast<std::uint8_t>(p[2] % 254);
    id.destination = p[3];
    std::uint32_t raw = 0;
    if (compose_id(id, raw) != IdStatus::kOk) continue;
    f.id = (p[0] & 0x80u) ? raw ^ p[3] : raw;
    f.extended = (p[4] & 0x80u) == 0;
    f.len = static_cast<std::uint8_t>(p[4] & 0x0Fu);
    for (std::size_t k = 0; k < 8; ++k) f.data[k] = p[5 + k];
    f.timestamp_us = at * 1000u;
    standard<VesselHeading>(f, d);
    standard<RateOfTurn>(f, d);
    standard<MagneticVariation>(f, d);
    standard<Rudder>(f, d);
    standard<PositionRapid>(f, d);
    standard<CogSogRapid>(f, d);
    standard<CrossTrackError>(f, d);
    standard<Heartbeat>(f, d);
    standard<AddressClaim>(f, d);
    standard<IsoRequest>(f, d);
    proprietary<ObstacleDetection>(f, cfg, d);
    proprietary<ObstacleVelocity>(f, cfg, d);
    proprietary<AutopilotCommand>(f, cfg, d);
    proprietary<AutopilotStatus>(f, cfg, d);
    proprietary<LockstepClock>(f, cfg, d);
    FastPacketMessage m;
    if (assembler.accept(f, m) == FastPacketStatus::kComplete) {
      require(m.len >= 1 && m.len <= kFastPacketMaxPayload);
      HeadingTrackControl h;
      if (decode(m, h, d) == DecodeStatus::kOk) {
        std::array<usv::hal::CanFrame, 4> frames;
        std::size_t n = 0;
        require(encode(h, 0x23, 0, frames, n) == EncodeStatus::kOk);
      }
    }
  }
  return 0;
}
