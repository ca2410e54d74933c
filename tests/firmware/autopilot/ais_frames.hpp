#pragma once
// A class A position report (129038) as an AIS transponder sends it, for the autopilot
// tests: the payload laid out as canboat's PGN database lists it (28 bytes), split into
// fast-packet frames. The project has decoders only; the tests check that the decoder reads
// back what was written here (AisFrames.RoundTrip), so a layout error here fails there.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "usv/hal/can_frame.hpp"
#include "usv/n2k/ais.hpp"
#include "usv/n2k/fast_packet.hpp"

namespace usv::fw::test {

struct AisReport {
  std::uint32_t mmsi = 0;
  double lat_deg = 0, lon_deg = 0;
  double cog_rad = 0, sog_mps = 0;
  double heading_rad = 0;
};

inline void put_le(std::uint8_t* p, std::uint64_t v, int bytes) {
  for (int i = 0; i < bytes; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}

inline std::array<std::uint8_t, 28> class_a_payload(const AisReport& r) {
  std::array<std::uint8_t, 28> d{};
  d.fill(0);
  d[0] = 1;  // message 1, not repeated
  put_le(&d[1], r.mmsi, 4);
  put_le(&d[5], static_cast<std::uint32_t>(static_cast<std::int32_t>(std::lround(r.lon_deg * 1e7))),
         4);
  put_le(&d[9], static_cast<std::uint32_t>(static_cast<std::int32_t>(std::lround(r.lat_deg * 1e7))),
         4);
  d[13] = static_cast<std::uint8_t>(60u << 2);  // accuracy 0, RAIM 0, time stamp n/a
  put_le(&d[14], static_cast<std::uint64_t>(std::lround(r.cog_rad * 1e4)), 2);
  put_le(&d[16], static_cast<std::uint64_t>(std::lround(r.sog_mps * 100.0)), 2);
  // 18..20: communication state 0, transceiver 0 (channel A)
  put_le(&d[21], static_cast<std::uint64_t>(std::lround(r.heading_rad * 1e4)), 2);
  put_le(&d[23], 0x7FFFu, 2);  // rate of turn not available
  d[25] = 0x00;                // under way using engine, no special manoeuvre
  d[26] = 0xFF;                // reserved
  d[27] = 0;                   // sequence ID
  return d;
}

// The report's frames from `source`, fast-packet sequence `seq`.
inline std::vector<hal::CanFrame> class_a_frames(const AisReport& r, std::uint8_t source,
                                                 std::uint8_t seq) {
  const auto d = class_a_payload(r);
  std::array<hal::CanFrame, n2k::kFastPacketMaxFrames> frames{};
  std::size_t n = 0;
  EXPECT_EQ(n2k::split_fast_packet(n2k::pgn::kAisClassAPosition, 4, source, n2k::kGlobalAddress,
                                   seq, d.data(), d.size(), frames.data(), frames.size(), n),
            n2k::EncodeStatus::kOk);
  return {frames.begin(), frames.begin() + static_cast<std::ptrdiff_t>(n)};
}

}  // namespace usv::fw::test
