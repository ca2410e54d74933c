// The `variation` source role: PGN 127258 from a trusted [sources] variation makes a
// magnetic heading true, after the frame's own variation field and before the board key
// and the World Magnetic Model; fresh by [timeouts] variation_s; priority and failover as
// every role. Then a real recorded bus (tests/data/real-n2k, can0-1: a B&G Precision-9
// compass at address 23 sending magnetic headings with no variation, and a Zeus S9 iGPS at
// 21 sending 127258 = 0.0413 rad, as canboat decodes it: README.md there).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <string>

#include "stage_fixtures.hpp"
#include "usv/control/angles.hpp"
#include "usv/fw/magnetic_variation.hpp"
#include "usv/fw/sensor_inputs.hpp"
#include "usv/n2k/can_id.hpp"
#include "usv/n2k/candump_log.hpp"

namespace usv::fw::test::variation_role_test {
namespace {

using control::deg_to_rad;

hal::CanFrame variation_frame(double rad, std::uint8_t source) {
  n2k::MagneticVariation v;
  v.variation_rad = rad;
  return frame_of(v, source);
}

struct Inputs {
  BoardConfig board = [] {
    BoardConfig b = two_source_board();
    trust_two(b.sources.variation);  // 10, then 11
    return b;
  }();
  AddressClaimer claims{0x1234, 100};
  SensorInputs in{board, claims};
  FirmwareDiagnostics diag;
  CountingLogger log;
  void heading(const n2k::VesselHeading& m, std::uint64_t t) {
    in.take(SensorRole::kHeading, frame_of(m, 10), 10, t, true, diag, log);
  }
  void variation(double rad, std::uint8_t sa, std::uint64_t t) {
    in.take(SensorRole::kVariation, variation_frame(rad, sa), sa, t, true, diag, log);
  }
};

TEST(VariationRole, PgnHasItsRole) {
  SensorRole r = SensorRole::kHeading;
  ASSERT_TRUE(SensorInputs::role_of(n2k::pgn::kMagneticVariation, r));
  EXPECT_EQ(r, SensorRole::kVariation);
}

TEST(VariationRole, OrderFrameThen127258ThenBoardKey) {
  Inputs t;
  t.board.magnetic_variation_deg = 5.0;
  std::uint64_t now = 1000000;
  t.heading(magnetic(1.0), now);
  EXPECT_EQ(t.in.values().variation_source, VariationSource::kBoard);
  t.variation(deg_to_rad(2.37), 10, now);
  t.heading(magnetic(1.0), now + 1000);
  EXPECT_EQ(t.in.values().variation_source, VariationSource::k127258);
  EXPECT_NEAR(t.in.values().heading_rad, 1.0 + deg_to_rad(2.37), 1e-4);
  EXPECT_TRUE(t.in.values().heading_true);
  // The frame's own field comes first.
  n2k::VesselHeading own = magnetic(1.0);
  own.variation_rad = deg_to_rad(1.5);
  t.heading(own, now + 2000);
  EXPECT_EQ(t.in.values().variation_source, VariationSource::kFrame);
  EXPECT_NEAR(t.in.values().heading_rad, 1.0 + deg_to_rad(1.5), 1e-4);
  // 127258 stale after [timeouts] variation_s: the board key again.
  t.heading(magnetic(1.0), now + t.board.variation_timeout_us);
  EXPECT_EQ(t.in.values().variation_source, VariationSource::k127258);
  t.heading(magnetic(1.0), now + t.board.variation_timeout_us + 1);
  EXPECT_EQ(t.in.values().variation_source, VariationSource::kBoard);
  EXPECT_NEAR(t.in.values().heading_rad, 1.0 + deg_to_rad(5.0), 1e-4);
}

TEST(VariationRole, WithoutBoardKeyOrModelStale127258LeavesTheHeadingMagnetic) {
  Inputs t;
  t.variation(deg_to_rad(-15.0), 10, 1000000);
  t.heading(magnetic(1.0), 1000000);
  EXPECT_TRUE(t.in.values().heading_true);
  EXPECT_NEAR(t.in.values().variation_rad, deg_to_rad(-15.0), 1e-4);
  t.heading(magnetic(1.0), 1000001 + t.board.variation_timeout_us);
  EXPECT_FALSE(t.in.values().heading_true);
}

TEST(VariationRole, UntrustedOrMissingVariationIsCountedAndUnused) {
  Inputs t;
  t.in.take(SensorRole::kVariation, variation_frame(deg_to_rad(9.5), 12), 12, 1000000, true, t.diag,
            t.log);
  EXPECT_EQ(t.diag.frames_untrusted, 1u);
  n2k::MagneticVariation none;  // variation not available
  t.in.take(SensorRole::kVariation, frame_of(none, 10), 10, 1000000, true, t.diag, t.log);
  EXPECT_EQ(t.diag.frames_rejected, 1u);
  t.heading(magnetic(1.0), 1000000);
  EXPECT_FALSE(t.in.values().heading_true);
  EXPECT_FALSE(t.in.freshness(SensorRole::kVariation).ever());
}

TEST(VariationRole, PriorityAndFailoverBetweenTwoSources) {
  Inputs t;
  std::uint64_t now = 1000000;
  for (int i = 0; i < 3; ++i, now += 1000000) {
    t.variation(deg_to_rad(2.0), 10, now);
    t.variation(deg_to_rad(3.0), 11, now + 1000);  // the second in the list: standby
  }
  t.heading(magnetic(1.0), now);
  EXPECT_NEAR(t.in.values().variation_rad, deg_to_rad(2.0), 1e-4);
  EXPECT_EQ(t.diag.frames_standby_source, 3u);
  // 10 goes quiet: 11 is taken once 10 has been silent for its window (twice its 1 s
  // interval, within [timeout / 2, timeout]).
  for (int i = 0; i < 4; ++i, now += 1000000) t.variation(deg_to_rad(3.0), 11, now);
  t.heading(magnetic(1.0), now);
  EXPECT_NEAR(t.in.values().variation_rad, deg_to_rad(3.0), 1e-4);
  EXPECT_EQ(t.diag.source_switches, 1u);
}

TEST(VariationRole, BoardKeysAndTheTrustedRoles) {
  const BoardConfig b;
  EXPECT_EQ(b.variation_timeout_us, 5000000u);
  bool listed = false;
  for (const auto& [key, list] : trusted_roles(b.sources)) {
    listed = listed || (std::string(key) == "variation" && list == &b.sources.variation);
  }
  EXPECT_TRUE(listed);
}

hal::CanFrame cog_frame(double cog_rad, n2k::DirectionReference ref, std::uint8_t source) {
  n2k::CogSogRapid c;
  c.cog_reference = ref;
  c.cog_rad = cog_rad;
  c.sog_mps = 1.5;
  return frame_of(c, source);
}

TEST(MagneticCog, MadeTrueAsAHeadingIsElseNotUsed) {
  Inputs t;
  const auto cog = [&t](n2k::DirectionReference ref, std::uint64_t now) {
    t.in.take(SensorRole::kCogSog, cog_frame(1.0, ref, 10), 10, now, true, t.diag, t.log);
  };
  // True: as sent, bit for bit (what the 129026 decoder gives).
  n2k::CogSogRapid sent;
  n2k::DecodeDiagnostics d;
  ASSERT_EQ(n2k::decode(cog_frame(1.0, n2k::DirectionReference::kTrue, 10), sent, d),
            n2k::DecodeStatus::kOk);
  cog(n2k::DirectionReference::kTrue, 1000000);
  EXPECT_EQ(t.in.values().cog_rad, *sent.cog_rad);
  // Magnetic with no variation known: no course over ground (the speed is still used).
  cog(n2k::DirectionReference::kMagnetic, 1100000);
  EXPECT_TRUE(std::isnan(t.in.values().cog_rad));
  EXPECT_NEAR(t.in.values().sog_mps, 1.5, 1e-9);
  EXPECT_EQ(t.diag.cogs_magnetic_no_variation, 1u);
  // With a 127258 of the variation role, then with the board key once it is stale.
  t.variation(deg_to_rad(-15.0), 10, 1200000);
  cog(n2k::DirectionReference::kMagnetic, 1200000);
  // 127258 carries 1e-4 rad.
  EXPECT_NEAR(t.in.values().cog_rad, *sent.cog_rad + std::round(deg_to_rad(-15.0) * 1e4) * 1e-4,
              1e-12);
  t.board.magnetic_variation_deg = 9.5;
  cog(n2k::DirectionReference::kMagnetic, 1200001 + t.board.variation_timeout_us);
  EXPECT_NEAR(t.in.values().cog_rad, *sent.cog_rad + deg_to_rad(9.5), 1e-12);
  EXPECT_EQ(t.diag.cogs_magnetic_no_variation, 1u);
}

#ifdef USV_REAL_N2K_DIR
TEST(VariationRole, RealBusPrecision9MadeTrueBy127258OfTheIgps) {
  std::ifstream in(USV_REAL_N2K_DIR "/canboat-can0-1.candump.log");
  ASSERT_TRUE(in.good());
  BoardConfig board;
  board.sources.heading.address[0] = 23;  // B&G Precision-9: magnetic, no variation
  board.sources.heading.address_rank[0] = 0;
  board.sources.heading.count = 1;
  board.sources.variation.address[0] = 21;  // Zeus S9 iGPS
  board.sources.variation.address_rank[0] = 0;
  board.sources.variation.count = 1;
  board.vessel_K_per_s = 0.2;
  board.vessel_T_s = 2.0;
  AddressClaimer claims{0x1234, 100};
  SensorInputs inputs{board, claims};  // no date: no World Magnetic Model
  FirmwareDiagnostics diag;
  CountingLogger log;
  std::size_t headings = 0, made_true = 0, variations = 0;
  for (std::string line; std::getline(in, line);) {
    n2k::CandumpRecord r;
    if (n2k::parse_candump_line(line, r) != n2k::CandumpStatus::kOk) continue;
    const n2k::CanId id = n2k::parse_id(r.frame.id);
    SensorRole role = SensorRole::kHeading;
    if (!SensorInputs::role_of(id.pgn, role)) continue;
    if (role != SensorRole::kHeading && role != SensorRole::kVariation) continue;
    inputs.take(role, r.frame, id.source, r.timestamp_us, true, diag, log);
    if (role == SensorRole::kVariation && id.source == 21) ++variations;
    if (role != SensorRole::kHeading || id.source != 23) continue;
    ++headings;
    n2k::VesselHeading m;
    n2k::DecodeDiagnostics d;
    ASSERT_EQ(n2k::decode(r.frame, m, d), n2k::DecodeStatus::kOk);
    ASSERT_TRUE(m.heading_rad);
    ASSERT_EQ(m.reference, n2k::DirectionReference::kMagnetic);
    if (!inputs.values().heading_true) continue;
    ++made_true;
    EXPECT_EQ(inputs.values().variation_source, VariationSource::k127258);
    EXPECT_NEAR(inputs.values().variation_rad, 0.0413, 1e-9);  // 0x019D e-4 rad, canboat 2.37 deg
    EXPECT_NEAR(std::fabs(control::wrap_pi(inputs.values().heading_rad - *m.heading_rad - 0.0413)),
                0.0, 1e-9);
  }
  EXPECT_EQ(headings, 1192u);
  EXPECT_EQ(variations, 59u);
  // Every heading after the iGPS's first 127258 (at 1669809630.20 s, 0.5 s into the log)
  // while it keeps sending once a second.
  EXPECT_GT(made_true, 1150u);
  EXPECT_EQ(diag.headings_implausible, 0u);
  // The other senders of 127258 on that bus are not trusted: counted, not used.
  EXPECT_GT(diag.frames_untrusted, 300u);
}

// The ZG100 antenna (127) on the same bus sends 129026 with reference = magnetic.
TEST(MagneticCog, RealBusZg100CourseMadeTrueBy127258) {
  std::ifstream in(USV_REAL_N2K_DIR "/canboat-can0-1.candump.log");
  ASSERT_TRUE(in.good());
  BoardConfig board;
  board.sources.cog_sog.address[0] = 127;
  board.sources.cog_sog.address_rank[0] = 0;
  board.sources.cog_sog.count = 1;
  board.sources.variation.address[0] = 21;
  board.sources.variation.address_rank[0] = 0;
  board.sources.variation.count = 1;
  board.vessel_K_per_s = 0.2;
  board.vessel_T_s = 2.0;
  AddressClaimer claims{0x1234, 100};
  SensorInputs inputs{board, claims};
  FirmwareDiagnostics diag;
  CountingLogger log;
  std::size_t cogs = 0, made_true = 0;
  for (std::string line; std::getline(in, line);) {
    n2k::CandumpRecord r;
    if (n2k::parse_candump_line(line, r) != n2k::CandumpStatus::kOk) continue;
    const n2k::CanId id = n2k::parse_id(r.frame.id);
    SensorRole role = SensorRole::kHeading;
    if (!SensorInputs::role_of(id.pgn, role)) continue;
    if (role != SensorRole::kCogSog && role != SensorRole::kVariation) continue;
    inputs.take(role, r.frame, id.source, r.timestamp_us, true, diag, log);
    if (role != SensorRole::kCogSog || id.source != 127) continue;
    n2k::CogSogRapid m;
    n2k::DecodeDiagnostics d;
    ASSERT_EQ(n2k::decode(r.frame, m, d), n2k::DecodeStatus::kOk);
    ASSERT_EQ(m.cog_reference, n2k::DirectionReference::kMagnetic);
    if (!m.cog_rad) continue;
    ++cogs;
    if (std::isnan(inputs.values().cog_rad)) continue;
    ++made_true;
    EXPECT_NEAR(std::fabs(control::wrap_pi(inputs.values().cog_rad - *m.cog_rad - 0.0413)), 0.0,
                1e-9);
  }
  EXPECT_EQ(cogs, 596u);
  EXPECT_GT(made_true, 570u);
  EXPECT_EQ(diag.cogs_magnetic_no_variation, cogs - made_true);
}
#endif

}  // namespace
}  // namespace usv::fw::test::variation_role_test
