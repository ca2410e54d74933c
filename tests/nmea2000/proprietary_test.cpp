// Proprietary PGNs: header, every field against the reference reader, round trips over
// the field ranges, "not ours" for other manufacturers, refusals, random frames.
#include "usv/n2k/proprietary.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "reference_decoder.hpp"
#include "test_util.hpp"

namespace usv::n2k {
namespace {

constexpr ProprietaryConfig kOurs{1851};
constexpr ProprietaryConfig kOther{1852};

void check_header(const hal::CanFrame& f, unsigned pgn) {
  const ref::Layout& l = ref::layout(pgn);
  EXPECT_EQ(ref::field(l, f.data.data(), 8, "manufacturer"), kOurs.manufacturer_code);
  EXPECT_EQ(ref::field(l, f.data.data(), 8, "industry"), 4);
  EXPECT_TRUE(ref::reserved_ok(l, f.data.data(), 8));
  EXPECT_EQ(parse_id(f.id).pgn, pgn);
  EXPECT_EQ(f.len, 8);
}

TEST(Proprietary, PgnsAreInTheProprietarySingleFrameRangeAndDistinct) {
  const Pgn all[] = {pgn::kPropObstacle, pgn::kPropObstacleVelocity, pgn::kPropAutopilotCommand,
                     pgn::kPropAutopilotStatus, pgn::kPropLockstepClock};
  for (std::size_t i = 0; i < 5; ++i) {
    EXPECT_GE(all[i], 65280u);
    EXPECT_LE(all[i], 65535u);
    EXPECT_FALSE(is_pdu1(all[i]));
    for (std::size_t j = 0; j < i; ++j) EXPECT_NE(all[i], all[j]);
  }
}

TEST(Proprietary, GoldenObstacleFrame) {
  // Hand-made: manufacturer 1851 = 0x73B, industry 4: byte0 = 0x3B, byte1 = 0x07 | 0x18
  // (reserved 11:2) | 0x80 (industry 4 << 5) = 0x9F. Id 7, range 12.34 m (1234 = 0x04D2),
  // bearing 1.5708 rad (15708 = 0x3D5C), radius 2.0 m (20 = 0x14). Priority 3, SA 0x30.
  const hal::CanFrame golden = test::frame_from("0CFF7830#3B9F07D2045C3D14");
  ObstacleDetection m;
  DecodeDiagnostics d;
  ASSERT_EQ(decode(golden, kOurs, m, d), DecodeStatus::kOk);
  EXPECT_EQ(m.obstacle_id, 7);
  EXPECT_EQ(m.range_m, 12.34);
  EXPECT_EQ(m.bearing_rad, 1.5708);
  EXPECT_EQ(m.radius_m, 2.0);
  hal::CanFrame f;
  ASSERT_EQ(encode(m, kOurs, 0x30, f), EncodeStatus::kOk);
  EXPECT_EQ(f.id, golden.id);
  EXPECT_EQ(test::bytes_of(f), test::bytes_of(golden));
  check_header(f, pgn::kPropObstacle);
}

TEST(Proprietary, ObstacleRoundTripAndRadiusRoundsUp) {
  const ref::Layout& l = ref::layout(pgn::kPropObstacle);
  std::mt19937_64 rng(1);
  DecodeDiagnostics d;
  for (int i = 0; i < 5000; ++i) {
    const auto id = static_cast<std::uint8_t>(rng() % 253);
    const auto range = static_cast<std::int64_t>(rng() % 65533);
    // Every bearing code; 62832 (2 pi) is sent as 0, the same direction.
    const auto bearing = i == 0 ? std::int64_t{62832} : static_cast<std::int64_t>(rng() % 62833);
    const double radius_m = static_cast<double>(rng() % 2520) / 100.0;  // finer than wire
    ObstacleDetection m{id, static_cast<double>(range) * 0.01, static_cast<double>(bearing) * 1e-4,
                        radius_m};
    hal::CanFrame f;
    ASSERT_EQ(encode(m, kOurs, 0x30, f), EncodeStatus::kOk);
    ASSERT_EQ(ref::field(l, f.data.data(), 8, "id"), id);
    ASSERT_EQ(ref::field(l, f.data.data(), 8, "range"), range);
    ASSERT_EQ(ref::field(l, f.data.data(), 8, "bearing"), bearing == 62832 ? 0 : bearing);
    const auto radius_raw = ref::field(l, f.data.data(), 8, "radius");
    ASSERT_GE(static_cast<double>(radius_raw) * 0.1 + 1e-9, radius_m) << "radius shrank";
    ASSERT_LT(static_cast<double>(radius_raw) * 0.1, radius_m + 0.1 + 1e-9);
    ObstacleDetection back;
    ASSERT_EQ(decode(f, kOurs, back, d), DecodeStatus::kOk);
    ASSERT_EQ(back.obstacle_id, id);
    ASSERT_NEAR(back.range_m, m.range_m, 1e-9);
    ASSERT_NEAR(back.bearing_rad, bearing == 62832 ? 0.0 : m.bearing_rad, 1e-9);
    ASSERT_GE(back.radius_m + 1e-9, radius_m);
  }
  hal::CanFrame f;
  ObstacleDetection bad{1, 10.0, 1.0, 1.0};
  bad.range_m = -0.01;
  EXPECT_EQ(encode(bad, kOurs, 0x30, f), EncodeStatus::kOutOfRange);
  bad.range_m = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(encode(bad, kOurs, 0x30, f), EncodeStatus::kNonFinite);
  bad = {1, 10.0, 6.3, 1.0};  // bearing > 2 pi
  EXPECT_EQ(encode(bad, kOurs, 0x30, f), EncodeStatus::kOutOfRange);
  bad = {253, 10.0, 1.0, 1.0};  // id is a sentinel
  EXPECT_EQ(encode(bad, kOurs, 0x30, f), EncodeStatus::kOutOfRange);
  bad = {1, 10.0, 1.0, 25.21};  // radius > 25.2 m after rounding up
  EXPECT_EQ(encode(bad, kOurs, 0x30, f), EncodeStatus::kOutOfRange);
  EXPECT_EQ(encode(ObstacleDetection{}, ProprietaryConfig{2048}, 0x30, f),
            EncodeStatus::kOutOfRange);
}

TEST(Proprietary, ObstacleVelocityRoundTrip) {
  const ref::Layout& l = ref::layout(pgn::kPropObstacleVelocity);
  DecodeDiagnostics d;
  for (std::int64_t raw = -32768; raw <= 32764; raw += 3) {
    ObstacleVelocity m{9, static_cast<double>(raw) * 0.01, static_cast<double>(-raw - 1) * 0.01};
    if (-raw - 1 > 32764) m.velocity_north_mps = 0.0;
    hal::CanFrame f;
    ASSERT_EQ(encode(m, kOurs, 0x30, f), EncodeStatus::kOk);
    check_header(f, pgn::kPropObstacleVelocity);
    ASSERT_EQ(ref::field(l, f.data.data(), 8, "vel_east"), raw);
    ObstacleVelocity back;
    ASSERT_EQ(decode(f, kOurs, back, d), DecodeStatus::kOk);
    ASSERT_NEAR(back.velocity_east_mps, m.velocity_east_mps, 1e-9);
    ASSERT_NEAR(back.velocity_north_mps, m.velocity_north_mps, 1e-9);
  }
  // Not available velocity is a missing field (a velocity frame without velocity).
  hal::CanFrame f;
  ASSERT_EQ(encode(ObstacleVelocity{1, 0.5, 0.5}, kOurs, 0x30, f), EncodeStatus::kOk);
  f.data[3] = 0xFF;
  f.data[4] = 0x7F;
  ObstacleVelocity back;
  EXPECT_EQ(decode(f, kOurs, back, d), DecodeStatus::kMissingField);
  EXPECT_EQ(d.missing_field, 1u);
}

TEST(Proprietary, AutopilotCommand) {
  const ref::Layout& l = ref::layout(pgn::kPropAutopilotCommand);
  DecodeDiagnostics d;
  for (unsigned k = 0; k < 4; ++k) {
    for (unsigned seq = 0; seq <= 252; seq += 7) {
      AutopilotCommand m{static_cast<AutopilotCommandKind>(k), static_cast<std::uint8_t>(seq),
                         std::nullopt};
      if (k == 1 && seq % 2 == 0) m.heading_rad = 0.5 + seq * 0.01;
      hal::CanFrame f;
      ASSERT_EQ(encode(m, kOurs, 0x40, f), EncodeStatus::kOk);
      check_header(f, pgn::kPropAutopilotCommand);
      ASSERT_EQ(ref::field(l, f.data.data(), 8, "command"), k);
      ASSERT_EQ(ref::field(l, f.data.data(), 8, "sequence"), seq);
      ASSERT_EQ(ref::field(l, f.data.data(), 8, "heading"),
                m.heading_rad ? std::llround(*m.heading_rad * 1e4) : 0xFFFF);
      AutopilotCommand back;
      ASSERT_EQ(decode(f, kOurs, back, d), DecodeStatus::kOk);
      ASSERT_EQ(back.command, m.command);
      ASSERT_EQ(back.sequence, m.sequence);
      ASSERT_EQ(back.heading_rad.has_value(), m.heading_rad.has_value());
      if (m.heading_rad) {
        ASSERT_NEAR(*back.heading_rad, *m.heading_rad, 0.5e-4);
      }
    }
  }
  hal::CanFrame f;
  EXPECT_EQ(encode(AutopilotCommand{AutopilotCommandKind::kTrack, 1, 1.0}, kOurs, 0x40, f),
            EncodeStatus::kOutOfRange);
  EXPECT_EQ(encode(AutopilotCommand{static_cast<AutopilotCommandKind>(5), 1, std::nullopt}, kOurs,
                   0x40, f),
            EncodeStatus::kInvalidEnum);
  // Unknown command code on the wire -> reserved value; n/a command -> missing.
  ASSERT_EQ(encode(AutopilotCommand{}, kOurs, 0x40, f), EncodeStatus::kOk);
  AutopilotCommand back;
  f.data[2] = 4;  // identify
  EXPECT_EQ(decode(f, kOurs, back, d), DecodeStatus::kOk);
  EXPECT_EQ(back.command, AutopilotCommandKind::kIdentify);
  f.data[2] = 5;
  EXPECT_EQ(decode(f, kOurs, back, d), DecodeStatus::kReservedValue);
  f.data[2] = 0xFF;
  EXPECT_EQ(decode(f, kOurs, back, d), DecodeStatus::kMissingField);
}

TEST(Proprietary, AutopilotStatusSaturatesCounts) {
  const ref::Layout& l = ref::layout(pgn::kPropAutopilotStatus);
  DecodeDiagnostics d;
  std::mt19937_64 rng(3);
  for (int i = 0; i < 5000; ++i) {
    AutopilotStatus m;
    m.mode = static_cast<AutopilotMode>(rng() % 5);
    m.fault_flags = static_cast<std::uint16_t>(rng() & fault::kAll);
    m.overrun_count = static_cast<std::uint32_t>(rng() % 100000);
    m.worst_compute_us = static_cast<std::uint32_t>(rng() % 100000);
    hal::CanFrame f;
    ASSERT_EQ(encode(m, kOurs, 0x23, f), EncodeStatus::kOk);
    check_header(f, pgn::kPropAutopilotStatus);
    ASSERT_EQ(ref::field(l, f.data.data(), 8, "mode"), static_cast<std::int64_t>(m.mode));
    ASSERT_EQ(ref::field(l, f.data.data(), 8, "faults"), m.fault_flags);
    ASSERT_EQ(ref::field(l, f.data.data(), 8, "overruns"),
              std::min<std::uint32_t>(m.overrun_count, 65532));
    ASSERT_EQ(ref::field(l, f.data.data(), 8, "worst_us"),
              std::min<std::uint32_t>(m.worst_compute_us, 65532));
    AutopilotStatus back;
    ASSERT_EQ(decode(f, kOurs, back, d), DecodeStatus::kOk);
    ASSERT_EQ(back.mode, m.mode);
    ASSERT_EQ(back.fault_flags, m.fault_flags);
    ASSERT_EQ(back.overrun_count, std::min<std::uint32_t>(m.overrun_count, 65532));
  }
  hal::CanFrame f;
  AutopilotStatus bad;
  bad.fault_flags = 0x1000;
  EXPECT_EQ(encode(bad, kOurs, 0x23, f), EncodeStatus::kOutOfRange);
}

TEST(Proprietary, LockstepClock) {
  const ref::Layout& l = ref::layout(pgn::kPropLockstepClock);
  DecodeDiagnostics d;
  const std::uint32_t ticks[] = {0, 1, 2, 12345, 0x7FFFFFFF, 0xFFFFFFFC};
  for (const std::uint32_t t : ticks) {
    LockstepClock m{t, 80000};
    hal::CanFrame f;
    ASSERT_EQ(encode(m, kOurs, 0x50, f), EncodeStatus::kOk);
    check_header(f, pgn::kPropLockstepClock);
    EXPECT_EQ(ref::field(l, f.data.data(), 8, "tick"), t);
    EXPECT_EQ(ref::field(l, f.data.data(), 8, "period"), 800);
    LockstepClock back;
    ASSERT_EQ(decode(f, kOurs, back, d), DecodeStatus::kOk);
    EXPECT_EQ(back.tick, t);
    EXPECT_EQ(back.tick_period_us, 80000u);
    EXPECT_EQ(back.now_us(), std::uint64_t{t} * 80000u);
  }
  hal::CanFrame f;
  EXPECT_EQ(encode(LockstepClock{0xFFFFFFFD, 80000}, kOurs, 0x50, f), EncodeStatus::kOutOfRange);
  EXPECT_EQ(encode(LockstepClock{1, 80050}, kOurs, 0x50, f), EncodeStatus::kOutOfRange);
  EXPECT_EQ(encode(LockstepClock{1, 0}, kOurs, 0x50, f), EncodeStatus::kOutOfRange);
}

TEST(Proprietary, OtherManufacturerIsNotOursNotAnError) {
  DecodeDiagnostics d;
  hal::CanFrame f;
  ASSERT_EQ(encode(LockstepClock{5, 80000}, kOther, 0x50, f), EncodeStatus::kOk);
  LockstepClock c;
  EXPECT_EQ(decode(f, kOurs, c, d), DecodeStatus::kNotOurs);
  // Even with a length our layout would reject: the header decides first.
  f.len = 4;
  EXPECT_EQ(decode(f, kOurs, c, d), DecodeStatus::kNotOurs);
  // Our manufacturer but another industry code: not ours either.
  ASSERT_EQ(encode(LockstepClock{5, 80000}, kOurs, 0x50, f), EncodeStatus::kOk);
  f.data[1] = static_cast<std::uint8_t>((f.data[1] & 0x1F) | (2u << 5));
  EXPECT_EQ(decode(f, kOurs, c, d), DecodeStatus::kNotOurs);
  EXPECT_EQ(d.not_ours, 3u);
  EXPECT_EQ(d.rejected(), 0u);
  // Ours but short: rejected.
  ASSERT_EQ(encode(LockstepClock{5, 80000}, kOurs, 0x50, f), EncodeStatus::kOk);
  f.len = 7;
  EXPECT_EQ(decode(f, kOurs, c, d), DecodeStatus::kWrongLength);
  EXPECT_EQ(d.rejected(), 1u);
}

template <typename Msg>
void random_into(Pgn pgn) {
  SCOPED_TRACE(pgn);
  std::mt19937_64 rng(pgn);
  DecodeDiagnostics d;
  std::uint64_t ok = 0;
  for (int i = 0; i < 12000; ++i) {
    hal::CanFrame f;
    CanId id;
    id.priority = 3;
    id.pgn = rng() % 16 == 0 ? 65280u + static_cast<Pgn>(rng() % 256) : pgn;
    id.source = static_cast<std::uint8_t>(rng() % 254);
    std::uint32_t raw = 0;
    ASSERT_EQ(compose_id(id, raw), IdStatus::kOk);
    f.id = raw;
    f.extended = rng() % 32 != 0;
    f.len = static_cast<std::uint8_t>(rng() % 8 == 0 ? rng() % 256 : 8);
    for (auto& b : f.data) b = static_cast<std::uint8_t>(rng());
    if (rng() % 4 != 0) {  // mostly our header, so the field checks are exercised
      f.data[0] = 0x3B;
      f.data[1] = static_cast<std::uint8_t>(0x87 | (f.data[1] & 0x18));
    }
    if (rng() % 2 == 0) f.data[2] = static_cast<std::uint8_t>(rng() % 5);  // valid commands
    Msg m;
    const DecodeDiagnostics before = d;
    const DecodeStatus s = decode(f, kOurs, m, d);
    ASSERT_EQ(d.total(), before.total() + 1);
    ASSERT_EQ(test::counter_of(d, s), test::counter_of(before, s) + 1);
    if (s == DecodeStatus::kOk) {
      ++ok;
      hal::CanFrame g;
      ASSERT_EQ(encode(m, kOurs, id.source, g), EncodeStatus::kOk);
      // Data bits agree (reserved bits aside).
      const ref::Layout& l = ref::layout(pgn);
      for (const auto& fld : l.fields) {
        if (fld.kind == ref::Kind::kReserved) continue;
        if (pgn == pgn::kPropObstacle && std::string(fld.name) == "radius") continue;
        ASSERT_EQ(ref::raw(g.data.data(), 8, fld.off, fld.len),
                  ref::raw(f.data.data(), 8, fld.off, fld.len))
            << fld.name;
      }
    }
  }
  EXPECT_GT(ok, 100u);
}

TEST(Proprietary, RandomFramesIntoEveryDecoder) {
  random_into<ObstacleDetection>(pgn::kPropObstacle);
  random_into<ObstacleVelocity>(pgn::kPropObstacleVelocity);
  random_into<AutopilotCommand>(pgn::kPropAutopilotCommand);
  random_into<AutopilotStatus>(pgn::kPropAutopilotStatus);
  random_into<LockstepClock>(pgn::kPropLockstepClock);
}

// 65405 by hand: the bits of both pages at the offsets docs/can-interface.md gives.
TEST(Proprietary, IdentifyResultPagesLayout) {
  DecodeDiagnostics d;
  hal::CanFrame f;
  IdentifyResultPage0 p0;
  p0.outcome = IdentifyOutcome::kPoorFit;
  p0.K_per_s = 0.6463;
  p0.T_s = 1.0674;
  p0.rudder_offset_rad = -0.0262;
  ASSERT_EQ(encode(p0, kOurs, 0x23, f), EncodeStatus::kOk);
  EXPECT_EQ((f.id >> 8) & 0x3FFFFu, 65405u);
  EXPECT_EQ(identify_result_page(f), 0);
  EXPECT_EQ(f.data[2], 0x60);                           // page 0, outcome 6
  EXPECT_EQ(f.data[3] | (f.data[4] << 8), 6463);        // 1e-4 1/s
  EXPECT_EQ(f.data[5] | (f.data[6] << 8), 1067);        // 1e-3 s
  EXPECT_EQ(static_cast<std::int8_t>(f.data[7]), -26);  // 1e-3 rad
  IdentifyResultPage0 b0;
  ASSERT_EQ(decode(f, kOurs, b0, d), DecodeStatus::kOk);
  EXPECT_EQ(b0.outcome, IdentifyOutcome::kPoorFit);
  EXPECT_NEAR(*b0.K_per_s, 0.6463, 1e-9);
  EXPECT_NEAR(*b0.rudder_offset_rad, -0.026, 1e-9);
  IdentifyResultPage1 wrong;
  EXPECT_EQ(decode(f, kOurs, wrong, d), DecodeStatus::kReservedValue);
  // Page 1, everything n/a but the outcome.
  IdentifyResultPage1 p1;
  p1.outcome = IdentifyOutcome::kObstacle;
  ASSERT_EQ(encode(p1, kOurs, 0x23, f), EncodeStatus::kOk);
  EXPECT_EQ(identify_result_page(f), 1);
  EXPECT_EQ(f.data[2], 0x31);
  for (int i = 3; i < 7; ++i) EXPECT_EQ(f.data[static_cast<std::size_t>(i)], 0xFF);
  EXPECT_EQ(f.data[7], 0xFF);
  IdentifyResultPage1 b1;
  ASSERT_EQ(decode(f, kOurs, b1, d), DecodeStatus::kOk);
  EXPECT_FALSE(b1.speed_mps || b1.residual_rms_degps || b1.rel_std);
  p1.speed_mps = 2.03;
  p1.residual_rms_degps = 0.123;
  p1.rel_std = 0.04;
  ASSERT_EQ(encode(p1, kOurs, 0x23, f), EncodeStatus::kOk);
  ASSERT_EQ(decode(f, kOurs, b1, d), DecodeStatus::kOk);
  EXPECT_NEAR(*b1.speed_mps, 2.03, 1e-9);
  EXPECT_NEAR(*b1.residual_rms_degps, 0.123, 1e-9);
  EXPECT_NEAR(*b1.rel_std, 0.04, 1e-9);
  // Refusals: an undefined outcome, a value beyond its field, another page number.
  p1.outcome = static_cast<IdentifyOutcome>(8);
  EXPECT_EQ(encode(p1, kOurs, 0x23, f), EncodeStatus::kInvalidEnum);
  p0.outcome = IdentifyOutcome::kIdentified;
  p0.rudder_offset_rad = 0.2;
  EXPECT_EQ(encode(p0, kOurs, 0x23, f), EncodeStatus::kOutOfRange);
  p0.rudder_offset_rad = 0.0;
  ASSERT_EQ(encode(p0, kOurs, 0x23, f), EncodeStatus::kOk);
  f.data[2] = static_cast<std::uint8_t>((f.data[2] & 0xF0u) | 2u);  // page 2
  EXPECT_EQ(decode(f, kOurs, b0, d), DecodeStatus::kReservedValue);
}

}  // namespace
}  // namespace usv::n2k
