// Fuzz target: the fast-packet assembler (hal/nmea2000/src/fast_packet.cpp) fed sequences
// of frames, checked frame by frame against a reference model written from the contract
// in fast_packet.hpp (strict order, one open message per sender and PGN, `slots` open
// messages at most, expiry after kTimeout_us without a frame, a new frame 0 restarts);
// then split_fast_packet of a payload taken from the input must reassemble to itself.
//
// Input: byte 0 = slots - 1 (mod 8), byte 1 = split sequence number, then records of
// 10 bytes: control (bits 0-1 sender, 2-3 PGN, 4-6 time step, 7 = 11-bit frame), length
// (bit 7 clear: 8, else bits 0-3: 0..15), 8 data bytes. The senders and PGNs are few so
// that messages collide on purpose.
#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "fuzz_check.hpp"
#include "usv/n2k/can_id.hpp"
#include "usv/n2k/fast_packet.hpp"

namespace {
using namespace usv::n2k;
using usv::fuzz::Bytes;
using usv::hal::CanFrame;

constexpr std::uint8_t kSources[] = {0x0A, 0x14, 0x23, kNullAddress};
constexpr Pgn kPgns[] = {pgn::kHeadingTrackControl, pgn::kProductInformation,
                         pgn::kConfigurationInformation, pgn::kPgnList};
// Time steps around the 750 ms expiry, and one backwards (a clock step).
constexpr std::int64_t kSteps_us[] = {0, 1000, 20000, 100000, 749999, 750001, 5000000, -100000};

// The contract of FastPacketAssembler, as its header states it.
class Model {
 public:
  explicit Model(std::size_t slots) : slots_(std::clamp<std::size_t>(slots, 1, 8)) {}

  struct Result {
    FastPacketStatus status;
    std::size_t len = 0;
    std::array<std::uint8_t, kFastPacketMaxPayload> data{};
  };

  Result accept(const CanFrame& f) {
    for (Open& o : open_) {
      if (o.used && f.timestamp_us > o.last_us && f.timestamp_us - o.last_us > 750000) {
        o.used = false;
      }
    }
    Result r{FastPacketStatus::kDropped};
    if (!f.extended || f.len < 1 || f.len > 8) return r;
    const CanId id = parse_id(f.id);
    const std::uint8_t seq = f.data[0] >> 5;
    const std::uint8_t index = f.data[0] & 0x1F;
    Open* o = find(id.source, id.pgn);
    if (index == 0) {
      if (o != nullptr) {
        o->used = false;
      } else if (used() == slots_) {
        return r;
      }
      const std::size_t total = f.len >= 2 ? f.data[1] : 0;
      const std::size_t take = std::min<std::size_t>(6, total);
      if (total == 0 || total > kFastPacketMaxPayload || f.len < 2 + take) return r;
      o = &free_slot();
      *o = Open{};
      o->used = true;
      o->source = id.source;
      o->pgn = id.pgn;
      o->seq = seq;
      o->next = 1;
      o->total = total;
      o->last_us = f.timestamp_us;
      std::memcpy(o->data.data(), &f.data[2], take);
      o->have = take;
    } else {
      if (o == nullptr) return r;
      const std::size_t take = std::min<std::size_t>(7, o->total - o->have);
      if (seq != o->seq || index != o->next || f.len < 1 + take) {
        o->used = false;
        return r;
      }
      std::memcpy(o->data.data() + o->have, &f.data[1], take);
      o->have += take;
      ++o->next;
      o->last_us = f.timestamp_us;
    }
    if (o->have < o->total) {
      r.status = FastPacketStatus::kInProgress;
      return r;
    }
    r.status = FastPacketStatus::kComplete;
    r.len = o->total;
    r.data = o->data;
    o->used = false;
    return r;
  }

  [[nodiscard]] std::size_t used() const {
    return static_cast<std::size_t>(
        std::count_if(open_.begin(), open_.end(), [](const Open& o) { return o.used; }));
  }

 private:
  struct Open {
    bool used = false;
    std::uint8_t source = 0;
    Pgn pgn = 0;
    std::uint8_t seq = 0;
    std::size_t next = 0;
    std::size_t total = 0;
    std::size_t have = 0;
    std::uint64_t last_us = 0;
    std::array<std::uint8_t, kFastPacketMaxPayload> data{};
  };
  Open* find(std::uint8_t source, Pgn p) {
    for (Open& o : open_) {
      if (o.used && o.source == source && o.pgn == p) return &o;
    }
    return nullptr;
  }
  // Called only with used() < slots_ <= 8, so a free entry exists.
  Open& free_slot() {
    for (Open& o : open_) {
      if (!o.used) return o;
    }
    usv::fuzz::fail("model: no free entry", __FILE__, __LINE__);
  }
  std::size_t slots_;
  std::array<Open, 8> open_{};
};

void split_and_reassemble(const std::uint8_t* payload, std::size_t len, std::uint8_t sequence) {
  if (len == 0) return;
  len = std::min(len, kFastPacketMaxPayload);
  std::array<CanFrame, kFastPacketMaxFrames> frames;
  std::size_t count = 0;
  USV_FUZZ_REQUIRE(split_fast_packet(pgn::kProductInformation, 6, 0x23, kGlobalAddress, sequence,
                                     payload, len, frames.data(), frames.size(),
                                     count) == EncodeStatus::kOk);
  USV_FUZZ_REQUIRE(count == fast_packet_frame_count(len) && count <= kFastPacketMaxFrames);
  FastPacketAssembler a(1);
  FastPacketMessage m;
  for (std::size_t i = 0; i < count; ++i) {
    frames[i].timestamp_us = 1000 * (i + 1);
    const FastPacketStatus s = a.accept(frames[i], m);
    USV_FUZZ_REQUIRE(
        s == (i + 1 == count ? FastPacketStatus::kComplete : FastPacketStatus::kInProgress));
  }
  USV_FUZZ_REQUIRE(m.len == len && std::memcmp(m.data.data(), payload, len) == 0);
  USV_FUZZ_REQUIRE(m.pgn == pgn::kProductInformation && m.source == 0x23 &&
                   m.sequence == (sequence & 7u));
  USV_FUZZ_REQUIRE(a.open_count() == 0 && a.diagnostics().completed == 1);
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Bytes in(data, size);
  const std::size_t slots = 1u + (in.u8() & 7u);
  const std::uint8_t sequence = in.u8();
  FastPacketAssembler assembler(slots);
  Model model(slots);
  std::uint64_t now_us = 1000000;
  std::uint32_t completed = 0;
  while (in.left() >= 10) {
    const std::uint8_t control = in.u8();
    const std::uint8_t len_byte = in.u8();
    CanFrame f;
    CanId id;
    id.source = kSources[control & 3u];
    id.pgn = kPgns[(control >> 2) & 3u];
    id.priority = static_cast<std::uint8_t>((len_byte >> 4) & 7u);
    USV_FUZZ_REQUIRE(compose_id(id, f.id) == IdStatus::kOk);
    const std::int64_t step = kSteps_us[(control >> 4) & 7u];
    now_us = step < 0 && now_us < static_cast<std::uint64_t>(-step)
                 ? 0
                 : static_cast<std::uint64_t>(static_cast<std::int64_t>(now_us) + step);
    f.timestamp_us = now_us;
    f.extended = (control & 0x80u) == 0;
    if (!f.extended) f.id &= CanFrame::kStdIdMask;
    f.len = (len_byte & 0x80u) == 0 ? 8 : static_cast<std::uint8_t>(len_byte & 0x0Fu);
    for (std::size_t k = 0; k < 8; ++k) f.data[k] = in.u8();

    FastPacketMessage got;
    got.len = 0xDEAD;  // must stay untouched unless complete
    const FastPacketStatus s = assembler.accept(f, got);
    const Model::Result want = model.accept(f);
    USV_FUZZ_REQUIRE(s == want.status);
    if (s == FastPacketStatus::kComplete) {
      ++completed;
      USV_FUZZ_REQUIRE(got.len == want.len && got.len >= 1 && got.len <= kFastPacketMaxPayload);
      USV_FUZZ_REQUIRE(std::memcmp(got.data.data(), want.data.data(), got.len) == 0);
      const CanId fid = parse_id(f.id);
      USV_FUZZ_REQUIRE(got.pgn == fid.pgn && got.source == fid.source);
      USV_FUZZ_REQUIRE(got.sequence == (f.data[0] >> 5) && got.timestamp_us == f.timestamp_us);
    } else {
      USV_FUZZ_REQUIRE(got.len == 0xDEAD);
    }
    USV_FUZZ_REQUIRE(assembler.open_count() == model.used());
    USV_FUZZ_REQUIRE(assembler.diagnostics().completed == completed);
  }
  split_and_reassemble(data, size, sequence);
  return 0;
}
