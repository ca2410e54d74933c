// Identifier compose/parse against the examples of nmea2000-frames.md and against an
// independent bit-level construction.
#include "usv/n2k/can_id.hpp"

#include <gtest/gtest.h>

#include <random>

namespace usv::n2k {
namespace {

struct IdExample {
  Pgn pgn;
  std::uint8_t prio;
  std::uint32_t id;
};

TEST(CanId, ReferenceExamplesComposeAndParse) {
  const IdExample examples[] = {
      {127250, 2, 0x09F11223}, {127251, 2, 0x09F11323}, {127245, 2, 0x09F10D23},
      {129025, 2, 0x09F80123}, {129026, 2, 0x09F80223}, {127237, 2, 0x09F10523},
      {126993, 7, 0x1DF01123}, {60928, 6, 0x18EEFF23},  {59904, 6, 0x18EAFF23},
  };
  for (const auto& e : examples) {
    CanId id;
    id.priority = e.prio;
    id.pgn = e.pgn;
    id.source = 0x23;
    id.destination = kGlobalAddress;
    std::uint32_t raw = 0;
    ASSERT_EQ(compose_id(id, raw), IdStatus::kOk) << e.pgn;
    EXPECT_EQ(raw, e.id) << e.pgn;
    const CanId back = parse_id(e.id);
    EXPECT_EQ(back.pgn, e.pgn);
    EXPECT_EQ(back.priority, e.prio);
    EXPECT_EQ(back.source, 0x23);
    EXPECT_EQ(back.destination, kGlobalAddress);
  }
}

TEST(CanId, Pdu1CarriesDestinationPdu2IgnoresIt) {
  CanId id;
  id.priority = 6;
  id.pgn = 59904;
  id.source = 0x10;
  id.destination = 0x23;
  std::uint32_t raw = 0;
  ASSERT_EQ(compose_id(id, raw), IdStatus::kOk);
  EXPECT_EQ(raw, 0x18EA2310u);
  EXPECT_EQ(parse_id(raw).destination, 0x23);
  EXPECT_EQ(parse_id(raw).pgn, 59904u);

  id.pgn = 127250;  // PDU2: destination must not leak into the id
  id.priority = 2;
  ASSERT_EQ(compose_id(id, raw), IdStatus::kOk);
  EXPECT_EQ(raw, 0x09F11210u);
  EXPECT_EQ(parse_id(raw).destination, kGlobalAddress);
}

TEST(CanId, RejectsWhatCannotBeSent) {
  std::uint32_t raw = 0xDEADBEEF;
  CanId id;
  id.pgn = 127250;
  id.priority = 8;
  EXPECT_EQ(compose_id(id, raw), IdStatus::kBadPriority);
  id.priority = 2;
  id.pgn = 0x20000;
  EXPECT_EQ(compose_id(id, raw), IdStatus::kBadPgn);
  id.pgn = 59905;  // PDU1 with a non-zero low byte
  EXPECT_EQ(compose_id(id, raw), IdStatus::kBadPgn);
  id.pgn = 127250;
  id.source = 255;
  EXPECT_EQ(compose_id(id, raw), IdStatus::kBadSource);
  EXPECT_EQ(raw, 0xDEADBEEFu);  // untouched on failure
}

// Random identifiers: parse(compose(x)) == x, and compose agrees with a construction
// from the field definitions (prio 28-26, DP 24, PF 23-16, PS 15-8, SA 7-0).
TEST(CanId, RandomRoundTripAgainstFieldConstruction) {
  std::mt19937 rng(7);  // 32-bit engine: results are uint32_t
  for (int i = 0; i < 100000; ++i) {
    const auto prio = static_cast<std::uint8_t>(rng() % 8);
    const std::uint32_t dp = static_cast<std::uint32_t>(rng() % 2);
    const std::uint32_t pf = static_cast<std::uint32_t>(rng() % 256);
    const std::uint32_t ps = static_cast<std::uint32_t>(rng() % 256);
    const auto sa = static_cast<std::uint8_t>(rng() % 254);
    CanId id;
    id.priority = prio;
    id.source = sa;
    std::uint32_t expected = (std::uint32_t{prio} << 26) | (dp << 24) | (pf << 16) | (ps << 8) | sa;
    if (pf < 240) {
      id.pgn = (dp << 16) | (pf << 8);
      id.destination = static_cast<std::uint8_t>(ps);
    } else {
      id.pgn = (dp << 16) | (pf << 8) | ps;
    }
    std::uint32_t raw = 0;
    ASSERT_EQ(compose_id(id, raw), IdStatus::kOk);
    ASSERT_EQ(raw, expected);
    const CanId back = parse_id(raw);
    ASSERT_EQ(back.pgn, id.pgn);
    ASSERT_EQ(back.priority, prio);
    ASSERT_EQ(back.source, sa);
    ASSERT_EQ(back.destination, pf < 240 ? ps : 255u);
    // Reserved bit 25 set by a foreign sender is ignored.
    ASSERT_EQ(parse_id(raw | (1u << 25)).pgn, id.pgn);
  }
}

}  // namespace
}  // namespace usv::n2k
