// Round trip of every scaled field of every standard message over its whole raw range
// (exhaustive for 16-bit fields, strided + random for 32-bit), sentinels included, each
// encoded frame checked with the independent reference reader; encoder refusals; and
// random bytes / lengths into every decoder.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <random>
#include <vector>

#include "reference_decoder.hpp"
#include "test_util.hpp"
#include "usv/n2k/fast_packet.hpp"
#include "usv/n2k/messages.hpp"

namespace usv::n2k {
namespace {

template <typename Msg>
struct ScaledCase {
  const char* field = nullptr;
  std::int64_t raw_min = 0;
  std::int64_t raw_max = 0;
  std::function<void(Msg&, std::optional<double>)> set;
  std::function<std::optional<double>(const Msg&)> get;
  // A direction (0 to 2 pi): the encoder sends 2 pi (raw 62832) as 0, the same direction,
  // and the decoders still accept 62832 from others.
  bool direction = false;
};

// The raw code the encoder sends for `raw`: 62832 as 0 in a direction field.
std::int64_t sent_raw(std::int64_t raw, bool direction) {
  return direction && raw == 62832 ? 0 : raw;
}

template <typename Msg>
using EncFn = std::function<EncodeStatus(const Msg&, hal::CanFrame&)>;
template <typename Msg>
using DecFn = std::function<DecodeStatus(const hal::CanFrame&, Msg&, DecodeDiagnostics&)>;

std::vector<std::int64_t> sample(std::int64_t lo, std::int64_t hi, std::mt19937_64& rng) {
  std::vector<std::int64_t> v;
  const std::int64_t span = hi - lo;
  const std::int64_t stride = span <= 8000 ? 1 : span / 5000;
  for (std::int64_t r = lo; r <= hi; r += stride) v.push_back(r);
  v.push_back(hi);
  std::uniform_int_distribution<std::int64_t> u(lo, hi);
  for (int i = 0; i < 1000; ++i) v.push_back(u(rng));
  return v;
}

template <typename Msg>
void sweep(unsigned pgn, const Msg& base, const ScaledCase<Msg>& c, const EncFn<Msg>& enc,
           const DecFn<Msg>& dec) {
  SCOPED_TRACE(std::string(c.field) + " of " + std::to_string(pgn));
  const ref::Layout& l = ref::layout(pgn);
  const ref::Field* f = ref::find(l, c.field);
  ASSERT_NE(f, nullptr);
  const double res = f->resolution;
  std::mt19937_64 rng(pgn * 31u + f->off);
  DecodeDiagnostics diag;
  for (const std::int64_t raw : sample(c.raw_min, c.raw_max, rng)) {
    const double value = static_cast<double>(raw) * res;
    const std::int64_t sent = sent_raw(raw, c.direction);
    Msg m = base;
    c.set(m, value);
    hal::CanFrame fr;
    ASSERT_EQ(enc(m, fr), EncodeStatus::kOk) << raw;
    ASSERT_EQ(ref::field(*f, fr.data.data(), fr.len), sent);
    if (raw % 64 == 0) {
      ASSERT_TRUE(ref::reserved_ok(l, fr.data.data(), fr.len));
    }
    Msg back;
    ASSERT_EQ(dec(fr, back, diag), DecodeStatus::kOk) << raw;
    const auto got = c.get(back);
    ASSERT_TRUE(got.has_value());
    ASSERT_NEAR(*got, static_cast<double>(sent) * res, std::fabs(res) * 1e-6) << raw;
    hal::CanFrame again;
    ASSERT_EQ(enc(back, again), EncodeStatus::kOk);
    ASSERT_EQ(test::bytes_of(again), test::bytes_of(fr));
  }
  // Not available both ways.
  {
    Msg m = base;
    c.set(m, std::nullopt);
    hal::CanFrame fr;
    ASSERT_EQ(enc(m, fr), EncodeStatus::kOk);
    EXPECT_EQ(ref::raw(fr.data.data(), fr.len, f->off, f->len), ref::not_available(*f));
    Msg back;
    c.set(back, 1.0);
    ASSERT_EQ(dec(fr, back, diag), DecodeStatus::kOk);
    EXPECT_FALSE(c.get(back).has_value());

    // Sentinels and out-of-range raws on receive.
    const std::uint64_t na = ref::not_available(*f);
    auto with_raw = [&](std::uint64_t bits) {
      hal::CanFrame g = fr;
      ref::put(g.data.data(), *f, bits);
      Msg x;
      return dec(g, x, diag);
    };
    EXPECT_EQ(with_raw(na - 1), DecodeStatus::kErrorIndicated);
    EXPECT_EQ(with_raw(na - 2), DecodeStatus::kReservedValue);
    if (c.raw_max < static_cast<std::int64_t>(na) - 3) {
      EXPECT_EQ(with_raw(static_cast<std::uint64_t>(c.raw_max + 1)), DecodeStatus::kOutOfRange);
    }
    const std::int64_t type_min =
        f->kind == ref::Kind::kSigned ? -static_cast<std::int64_t>(na) - 1 : 0;
    if (c.raw_min > type_min) {
      const std::uint64_t mask = (std::uint64_t{1} << f->len) - 1;
      EXPECT_EQ(with_raw(static_cast<std::uint64_t>(c.raw_min - 1) & mask),
                DecodeStatus::kOutOfRange);
    }
  }
  // Encoder refusals: never wrapped or clamped.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  for (const double bad : {nan, inf, -inf}) {
    Msg m = base;
    c.set(m, bad);
    hal::CanFrame fr;
    EXPECT_EQ(enc(m, fr), EncodeStatus::kNonFinite);
  }
  for (const double bad : {static_cast<double>(c.raw_max + 1) * res,
                           static_cast<double>(c.raw_min - 1) * res, 1e300, -1e300}) {
    Msg m = base;
    c.set(m, bad);
    hal::CanFrame fr;
    EXPECT_EQ(enc(m, fr), EncodeStatus::kOutOfRange) << bad;
  }
}

// A type and a member name cannot be parenthesised.
// NOLINTBEGIN(bugprone-macro-parentheses)
#define FIELD(Msg, member) \
  [](Msg& m, std::optional<double> v) { m.member = v; }, [](const Msg& m) { return m.member; }
// NOLINTEND(bugprone-macro-parentheses)

TEST(RoundTrip, VesselHeading) {
  const EncFn<VesselHeading> enc = [](const VesselHeading& m, hal::CanFrame& f) {
    return encode(m, 0x23, f);
  };
  const DecFn<VesselHeading> dec = [](const hal::CanFrame& f, VesselHeading& m,
                                      DecodeDiagnostics& d) { return decode(f, m, d); };
  const VesselHeading base{3, 1.0, 0.01, -0.02, DirectionReference::kTrue};
  sweep<VesselHeading>(127250, base, {"heading", 0, 62832, FIELD(VesselHeading, heading_rad), true},
                       enc, dec);
  sweep<VesselHeading>(127250, base,
                       {"deviation", -31416, 31416, FIELD(VesselHeading, deviation_rad)}, enc, dec);
  sweep<VesselHeading>(127250, base,
                       {"variation", -31416, 31416, FIELD(VesselHeading, variation_rad)}, enc, dec);
}

TEST(RoundTrip, RateOfTurn) {
  const EncFn<RateOfTurn> enc = [](const RateOfTurn& m, hal::CanFrame& f) {
    return encode(m, 0x23, f);
  };
  const DecFn<RateOfTurn> dec = [](const hal::CanFrame& f, RateOfTurn& m, DecodeDiagnostics& d) {
    return decode(f, m, d);
  };
  sweep<RateOfTurn>(127251, RateOfTurn{0, 0.0},
                    {"rate", -100530965, 100530965, FIELD(RateOfTurn, rate_radps)}, enc, dec);
}

TEST(RoundTrip, Rudder) {
  const EncFn<Rudder> enc = [](const Rudder& m, hal::CanFrame& f) { return encode(m, 0x23, f); };
  const DecFn<Rudder> dec = [](const hal::CanFrame& f, Rudder& m, DecodeDiagnostics& d) {
    return decode(f, m, d);
  };
  const Rudder base{0, RudderDirectionOrder::kNoOrder, 0.0, 0.0};
  sweep<Rudder>(127245, base, {"angle_order", -15708, 15708, FIELD(Rudder, angle_order_rad)}, enc,
                dec);
  sweep<Rudder>(127245, base, {"position", -15708, 15708, FIELD(Rudder, position_rad)}, enc, dec);
}

TEST(RoundTrip, PositionRapid) {
  const EncFn<PositionRapid> enc = [](const PositionRapid& m, hal::CanFrame& f) {
    return encode(m, 0x23, f);
  };
  const DecFn<PositionRapid> dec = [](const hal::CanFrame& f, PositionRapid& m,
                                      DecodeDiagnostics& d) { return decode(f, m, d); };
  const PositionRapid base{10.0, 20.0};
  sweep<PositionRapid>(129025, base,
                       {"latitude", -900000000, 900000000, FIELD(PositionRapid, latitude_deg)}, enc,
                       dec);
  sweep<PositionRapid>(129025, base,
                       {"longitude", -1800000000, 1800000000, FIELD(PositionRapid, longitude_deg)},
                       enc, dec);
}

TEST(RoundTrip, CogSogRapid) {
  const EncFn<CogSogRapid> enc = [](const CogSogRapid& m, hal::CanFrame& f) {
    return encode(m, 0x23, f);
  };
  const DecFn<CogSogRapid> dec = [](const hal::CanFrame& f, CogSogRapid& m, DecodeDiagnostics& d) {
    return decode(f, m, d);
  };
  const CogSogRapid base{1, DirectionReference::kTrue, 1.0, 1.0};
  sweep<CogSogRapid>(129026, base, {"cog", 0, 62832, FIELD(CogSogRapid, cog_rad), true}, enc, dec);
  sweep<CogSogRapid>(129026, base, {"sog", 0, 0xFFFC, FIELD(CogSogRapid, sog_mps)}, enc, dec);
}

// A direction just below 2 pi (a wrapped angle west of north) rounds to 62832: sent as 0,
// north, in every direction field the autopilot and the simulator send, never as 360 deg.
TEST(RoundTrip, ADirectionThatRoundsTo2PiIsSentAsNorth) {
  const double just_below = std::nextafter(2.0 * 3.14159265358979323846, 0.0);
  for (const double a : {just_below, 6.28316, 6.2832}) {
    SCOPED_TRACE(a);
    hal::CanFrame f;
    ASSERT_EQ(encode(VesselHeading{1, a, {}, {}, DirectionReference::kTrue}, 0x23, f),
              EncodeStatus::kOk);
    EXPECT_EQ(ref::field(ref::layout(127250), f.data.data(), 8, "heading"), 0);
    ASSERT_EQ(encode(CogSogRapid{1, DirectionReference::kTrue, a, 1.0}, 0x23, f),
              EncodeStatus::kOk);
    EXPECT_EQ(ref::field(ref::layout(129026), f.data.data(), 8, "cog"), 0);
    HeadingTrackControl m;
    m.heading_to_steer_rad = a;
    m.track_rad = a;
    m.vessel_heading_rad = a;
    std::array<std::uint8_t, kHeadingTrackControlLen> p{};
    ASSERT_EQ(encode_payload(m, p), EncodeStatus::kOk);
    const ref::Layout& l = ref::layout(127237);
    for (const char* name : {"heading_to_steer", "track", "vessel_heading"}) {
      const ref::Field* field = ref::find(l, name);
      ASSERT_NE(field, nullptr) << name;
      EXPECT_EQ(ref::field(*field, p.data(), p.size()), 0) << name;
    }
  }
  // Half a bit below: still the largest code, 62831.
  hal::CanFrame f;
  ASSERT_EQ(encode(VesselHeading{1, 6.28314, {}, {}, DirectionReference::kTrue}, 0x23, f),
            EncodeStatus::kOk);
  EXPECT_EQ(ref::field(ref::layout(127250), f.data.data(), 8, "heading"), 62831);
}

TEST(RoundTrip, CrossTrackError) {
  const EncFn<CrossTrackError> enc = [](const CrossTrackError& m, hal::CanFrame& f) {
    return encode(m, 0x23, f);
  };
  const DecFn<CrossTrackError> dec = [](const hal::CanFrame& f, CrossTrackError& m,
                                        DecodeDiagnostics& d) { return decode(f, m, d); };
  const CrossTrackError base{1, XteMode::kAutonomous, false, 0.0};
  sweep<CrossTrackError>(129283, base,
                         {"xte", INT32_MIN, 0x7FFFFFFC, FIELD(CrossTrackError, xte_m)}, enc, dec);
}

TEST(RoundTrip, HeadingTrackControlScaledFields) {
  // The sweep helper works on 8-byte frames; 127237 has its own loop over the payload.
  struct Case {
    const char* field = nullptr;
    std::int64_t lo = 0, hi = 0;
    std::optional<double> HeadingTrackControl::*member = nullptr;
    bool direction = false;
  };
  const Case cases[] = {
      {"rudder_angle", -15708, 15708, &HeadingTrackControl::commanded_rudder_angle_rad},
      {"heading_to_steer", 0, 62832, &HeadingTrackControl::heading_to_steer_rad, true},
      {"track", 0, 62832, &HeadingTrackControl::track_rad, true},
      {"rudder_limit", 0, 15708, &HeadingTrackControl::rudder_limit_rad},
      {"off_heading_limit", 0, 31416, &HeadingTrackControl::off_heading_limit_rad},
      {"radius", -32768, 32764, &HeadingTrackControl::radius_of_turn_order_m},
      {"rate_order", -32768, 32764, &HeadingTrackControl::rate_of_turn_order_radps},
      {"off_track_limit", 0, 32764, &HeadingTrackControl::off_track_limit_m},
      {"vessel_heading", 0, 62832, &HeadingTrackControl::vessel_heading_rad, true},
  };
  const ref::Layout& l = ref::layout(127237);
  std::mt19937_64 rng(127237);
  DecodeDiagnostics diag;
  for (const auto& c : cases) {
    SCOPED_TRACE(c.field);
    const ref::Field* f = ref::find(l, c.field);
    ASSERT_NE(f, nullptr);
    for (const std::int64_t raw : sample(c.lo, c.hi, rng)) {
      HeadingTrackControl m;
      m.*(c.member) = static_cast<double>(raw) * f->resolution;
      std::array<std::uint8_t, kHeadingTrackControlLen> p{};
      ASSERT_EQ(encode_payload(m, p), EncodeStatus::kOk) << raw;
      const std::int64_t sent = sent_raw(raw, c.direction);
      ASSERT_EQ(ref::field(*f, p.data(), p.size()), sent);
      if (raw % 64 == 0) {
        ASSERT_TRUE(ref::reserved_ok(l, p.data(), p.size()));
      }
      HeadingTrackControl back;
      ASSERT_EQ(decode_payload(p.data(), p.size(), back, diag), DecodeStatus::kOk);
      ASSERT_NEAR(*(back.*(c.member)), static_cast<double>(sent) * f->resolution,
                  std::fabs(f->resolution) * 1e-6);
    }
    HeadingTrackControl m;
    m.*(c.member) = static_cast<double>(c.hi + 1) * f->resolution;
    std::array<std::uint8_t, kHeadingTrackControlLen> p{};
    EXPECT_EQ(encode_payload(m, p), EncodeStatus::kOutOfRange);
    m.*(c.member) = std::numeric_limits<double>::quiet_NaN();
    EXPECT_EQ(encode_payload(m, p), EncodeStatus::kNonFinite);
  }
  // All fields not available: every non-reserved field reads as its n/a code.
  std::array<std::uint8_t, kHeadingTrackControlLen> p{};
  ASSERT_EQ(encode_payload(HeadingTrackControl{}, p), EncodeStatus::kOk);
  for (const auto& f : l.fields) {
    EXPECT_EQ(ref::raw(p.data(), p.size(), f.off, f.len), ref::not_available(f)) << f.name;
  }
}

// Enumerations and integers: every raw code of every enum field decodes to the value or
// the status the sentinel rules give, and valid ones encode back to the same code.
TEST(RoundTrip, EnumFieldsEveryCode) {
  DecodeDiagnostics diag;
  // 127250 reference (2 bits): 0,1 valid, 2 error, 3 n/a.
  const DecodeStatus expect_ref[] = {DecodeStatus::kOk, DecodeStatus::kOk,
                                     DecodeStatus::kErrorIndicated, DecodeStatus::kOk};
  for (std::uint64_t code = 0; code < 4; ++code) {
    hal::CanFrame f = test::frame_from("09F11223#01AE1EFF7FFF7FFD");
    ref::put(f.data.data(), ref::get(ref::layout(127250), "reference"), code);
    VesselHeading m;
    EXPECT_EQ(decode(f, m, diag), expect_ref[code]) << code;
    if (code < 2) {
      EXPECT_EQ(static_cast<std::uint64_t>(*m.reference), code);
      hal::CanFrame g;
      ASSERT_EQ(encode(m, 0x23, g), EncodeStatus::kOk);
      EXPECT_EQ(test::bytes_of(g), test::bytes_of(f));
    }
    if (code == 3) {
      EXPECT_FALSE(m.reference.has_value());
    }
  }
  // 127245 direction order (3 bits): 0..2 valid, 3..6 reserved, 7 n/a.
  for (std::uint64_t code = 0; code < 8; ++code) {
    hal::CanFrame f = test::frame_from("09F10D23#00F8D1067A06FFFF");
    ref::put(f.data.data(), ref::get(ref::layout(127245), "direction"), code);
    Rudder m;
    const DecodeStatus s = decode(f, m, diag);
    if (code <= 2) {
      ASSERT_EQ(s, DecodeStatus::kOk);
      EXPECT_EQ(static_cast<std::uint64_t>(*m.direction_order), code);
    } else if (code == 7) {
      ASSERT_EQ(s, DecodeStatus::kOk);
      EXPECT_FALSE(m.direction_order.has_value());
    } else {
      EXPECT_EQ(s, DecodeStatus::kReservedValue) << code;
    }
  }
  // 129283 mode (4 bits): 0..4 valid, 5..13 reserved, 14 error, 15 n/a.
  for (std::uint64_t code = 0; code < 16; ++code) {
    hal::CanFrame f = test::frame_from("0DF90323#053002FFFFFFFFFF");
    ref::put(f.data.data(), ref::get(ref::layout(129283), "mode"), code);
    CrossTrackError m;
    const DecodeStatus s = decode(f, m, diag);
    const DecodeStatus want = code <= 4 || code == 15 ? DecodeStatus::kOk
                              : code == 14            ? DecodeStatus::kErrorIndicated
                                                      : DecodeStatus::kReservedValue;
    EXPECT_EQ(s, want) << code;
    if (code == 15) {
      EXPECT_FALSE(m.mode.has_value());
    }
  }
  // SID (8 bits): 0..252 valid, 253 reserved, 254 error, 255 n/a; encoder refuses > 252.
  for (std::uint64_t code = 0; code < 256; ++code) {
    hal::CanFrame f = test::frame_from("09F11323#01006A1800FFFFFF");
    f.data[0] = static_cast<std::uint8_t>(code);
    RateOfTurn m;
    const DecodeStatus s = decode(f, m, diag);
    const DecodeStatus want = code <= 252 || code == 255 ? DecodeStatus::kOk
                              : code == 254              ? DecodeStatus::kErrorIndicated
                                                         : DecodeStatus::kReservedValue;
    EXPECT_EQ(s, want) << code;
    RateOfTurn e{static_cast<std::uint8_t>(code), 0.0};
    hal::CanFrame g;
    EXPECT_EQ(encode(e, 0x23, g), code <= 252 ? EncodeStatus::kOk : EncodeStatus::kOutOfRange);
  }
  // Heartbeat every controller/equipment code.
  for (std::uint64_t code = 0; code < 4; ++code) {
    hal::CanFrame f = test::frame_from("1DF01123#60EA07C0FFFFFFFF");
    ref::put(f.data.data(), ref::get(ref::layout(126993), "can1"), code);
    Heartbeat m;
    EXPECT_EQ(decode(f, m, diag), DecodeStatus::kOk);
    if (code == 3) {
      EXPECT_FALSE(m.can1_state.has_value());
    }
    f = test::frame_from("1DF01123#60EA07C0FFFFFFFF");
    ref::put(f.data.data(), ref::get(ref::layout(126993), "equipment"), code);
    EXPECT_EQ(decode(f, m, diag), code == 2 ? DecodeStatus::kReservedValue : DecodeStatus::kOk);
  }
  // Invalid enum values refused by encoders.
  Rudder r{0, static_cast<RudderDirectionOrder>(3), 0.0, 0.0};
  hal::CanFrame g;
  EXPECT_EQ(encode(r, 0x23, g), EncodeStatus::kInvalidEnum);
  VesselHeading h{0, 0.0, std::nullopt, std::nullopt, static_cast<DirectionReference>(2)};
  EXPECT_EQ(encode(h, 0x23, g), EncodeStatus::kInvalidEnum);
}

TEST(RoundTrip, AddressClaimRandomNames) {
  std::mt19937_64 rng(60928);
  const ref::Layout& l = ref::layout(60928);
  DecodeDiagnostics diag;
  for (int i = 0; i < 5000; ++i) {
    AddressClaim c;
    c.unique_number = static_cast<std::uint32_t>(rng() & 0x1FFFFF);
    c.manufacturer_code = static_cast<std::uint16_t>(rng() & 0x7FF);
    c.device_instance_lower = static_cast<std::uint8_t>(rng() & 7);
    c.device_instance_upper = static_cast<std::uint8_t>(rng() & 31);
    c.device_function = static_cast<std::uint8_t>(rng() & 255);
    c.device_class = static_cast<std::uint8_t>(rng() & 127);
    c.system_instance = static_cast<std::uint8_t>(rng() & 15);
    c.industry_group = static_cast<std::uint8_t>(rng() & 7);
    c.arbitrary_address_capable = (rng() & 1) != 0;
    hal::CanFrame f;
    ASSERT_EQ(encode(c, 0x23, kGlobalAddress, f), EncodeStatus::kOk);
    const std::uint8_t* d = f.data.data();
    ASSERT_EQ(ref::field(l, d, 8, "unique"), c.unique_number);
    ASSERT_EQ(ref::field(l, d, 8, "manufacturer"), c.manufacturer_code);
    ASSERT_EQ(ref::field(l, d, 8, "instance_lower"), c.device_instance_lower);
    ASSERT_EQ(ref::field(l, d, 8, "instance_upper"), c.device_instance_upper);
    ASSERT_EQ(ref::field(l, d, 8, "function"), c.device_function);
    ASSERT_EQ(ref::field(l, d, 8, "class"), c.device_class);
    ASSERT_EQ(ref::field(l, d, 8, "system_instance"), c.system_instance);
    ASSERT_EQ(ref::field(l, d, 8, "industry"), c.industry_group);
    ASSERT_EQ(ref::field(l, d, 8, "aac"), c.arbitrary_address_capable ? 1 : 0);
    ASSERT_TRUE(ref::reserved_ok(l, d, 8));
    // NAME as the little-endian 64-bit number of the payload.
    std::uint64_t name = 0;
    for (int b = 7; b >= 0; --b) name = (name << 8) | d[b];
    ASSERT_EQ(name_of(c), name);
    AddressClaim back;
    ASSERT_EQ(decode(f, back, diag), DecodeStatus::kOk);
    ASSERT_EQ(name_of(back), name);
    // And back from the number: every field, checked against the reference layout's.
    const AddressClaim unpacked = address_claim_of(name);
    ASSERT_EQ(unpacked.unique_number, c.unique_number);
    ASSERT_EQ(unpacked.manufacturer_code, c.manufacturer_code);
    ASSERT_EQ(unpacked.device_instance_lower, c.device_instance_lower);
    ASSERT_EQ(unpacked.device_instance_upper, c.device_instance_upper);
    ASSERT_EQ(unpacked.device_function, c.device_function);
    ASSERT_EQ(unpacked.device_class, c.device_class);
    ASSERT_EQ(unpacked.system_instance, c.system_instance);
    ASSERT_EQ(unpacked.industry_group, c.industry_group);
    ASSERT_EQ(unpacked.arbitrary_address_capable, c.arbitrary_address_capable);
  }
  // The spare bit 48 does not survive (it is not a field).
  EXPECT_EQ(name_of(address_claim_of(~0ull)), ~0ull & ~(1ull << 48));
  AddressClaim bad;
  bad.unique_number = 1u << 21;
  hal::CanFrame f;
  EXPECT_EQ(encode(bad, 0x23, kGlobalAddress, f), EncodeStatus::kOutOfRange);
  EXPECT_EQ(encode(AddressClaim{}, kNullAddress, kGlobalAddress, f),
            EncodeStatus::kOk);  // cannot-claim
  EXPECT_EQ(encode(Rudder{}, kNullAddress, f), EncodeStatus::kInvalidAddress);
}

TEST(RoundTrip, IsoRequestAndHeartbeatIntegers) {
  DecodeDiagnostics diag;
  const ref::Layout& l = ref::layout(59904);
  for (Pgn p = 0; p <= 0x3FFFF; p += 61) {
    hal::CanFrame f;
    ASSERT_EQ(encode(IsoRequest{p}, 0x23, kGlobalAddress, f), EncodeStatus::kOk);
    ASSERT_EQ(f.len, 3);
    ASSERT_EQ(ref::field(l, f.data.data(), 3, "pgn"), p);
    IsoRequest back;
    ASSERT_EQ(decode(f, back, diag), DecodeStatus::kOk);
    ASSERT_EQ(back.requested_pgn, p);
  }
  hal::CanFrame f;
  EXPECT_EQ(encode(IsoRequest{0x40000}, 0x23, kGlobalAddress, f), EncodeStatus::kOutOfRange);
  // From the null address only the request for the address claims may be sent.
  EXPECT_EQ(encode(IsoRequest{60928}, kNullAddress, kGlobalAddress, f), EncodeStatus::kOk);
  EXPECT_EQ(encode(IsoRequest{126993}, kNullAddress, kGlobalAddress, f),
            EncodeStatus::kInvalidAddress);
  EXPECT_EQ(encode(IsoRequest{60928}, 253, kGlobalAddress, f), EncodeStatus::kOk);
  EXPECT_EQ(encode(IsoRequest{60928}, 255, kGlobalAddress, f), EncodeStatus::kInvalidAddress);
  // Padded to 8 bytes is accepted; 2 bytes is not.
  f = test::frame_from("18EAFF23#00EE00FFFFFFFFFF");
  IsoRequest r;
  EXPECT_EQ(decode(f, r, diag), DecodeStatus::kOk);
  f = test::frame_from("18EAFF23#00EE");
  EXPECT_EQ(decode(f, r, diag), DecodeStatus::kWrongLength);

  const ref::Layout& hb = ref::layout(126993);
  for (std::uint32_t ms = 0; ms <= 0xFFFC; ms += 5) {
    Heartbeat h{static_cast<std::uint16_t>(ms), static_cast<std::uint8_t>(ms % 253),
                CanControllerState::kBusOff, CanControllerState::kErrorPassive,
                EquipmentStatus::kFault};
    ASSERT_EQ(encode(h, 0x23, f), EncodeStatus::kOk);
    ASSERT_EQ(ref::field(hb, f.data.data(), 8, "interval"), ms);
    ASSERT_EQ(ref::field(hb, f.data.data(), 8, "sequence"), ms % 253);
    ASSERT_EQ(ref::field(hb, f.data.data(), 8, "can1"), 2);
    ASSERT_EQ(ref::field(hb, f.data.data(), 8, "can2"), 1);
    ASSERT_EQ(ref::field(hb, f.data.data(), 8, "equipment"), 1);
    ASSERT_TRUE(ref::reserved_ok(hb, f.data.data(), 8));
    Heartbeat back;
    ASSERT_EQ(decode(f, back, diag), DecodeStatus::kOk);
    ASSERT_EQ(back.interval_ms, ms);
  }
  Heartbeat h{0xFFFD, 0, std::nullopt, std::nullopt, std::nullopt};
  EXPECT_EQ(encode(h, 0x23, f), EncodeStatus::kOutOfRange);
}

// Random frames into every decoder: no crash (ASan/UBSan builds), exactly one counter
// grows per call and it is the one of the returned status, and a frame that decodes
// re-encodes to the same non-reserved bits (the decoder accepted nothing it cannot mean).
template <typename Msg>
void random_frames(unsigned pgn, std::uint8_t prio, const EncFn<Msg>& enc, const DecFn<Msg>& dec) {
  SCOPED_TRACE(pgn);
  std::mt19937_64 rng(pgn);
  DecodeDiagnostics diag;
  const ref::Layout& l = ref::layout(pgn);
  std::uint64_t ok = 0;
  for (int i = 0; i < 12000; ++i) {
    hal::CanFrame f;
    CanId id;
    id.priority = prio;
    id.pgn = (rng() % 8 == 0) ? static_cast<Pgn>(rng() % 0x20000) : pgn;
    id.source = static_cast<std::uint8_t>(rng() % 254);
    id.destination = static_cast<std::uint8_t>(rng());
    if (is_pdu1(id.pgn)) id.pgn &= 0x1FF00u;
    std::uint32_t raw = 0;
    if (compose_id(id, raw) != IdStatus::kOk) continue;
    f.id = raw;
    f.extended = rng() % 32 != 0;
    f.len = static_cast<std::uint8_t>(rng() % 8 == 0 ? rng() % 256 : 8);
    for (auto& b : f.data) b = static_cast<std::uint8_t>(rng());
    Msg m;
    const std::uint64_t before_total = diag.total();
    DecodeDiagnostics snapshot = diag;
    const DecodeStatus s = dec(f, m, diag);
    ASSERT_EQ(diag.total(), before_total + 1);
    ASSERT_EQ(test::counter_of(diag, s), test::counter_of(snapshot, s) + 1);
    if (s != DecodeStatus::kOk) continue;
    ++ok;
    hal::CanFrame g;
    ASSERT_EQ(enc(m, g), EncodeStatus::kOk);
    for (const auto& fld : l.fields) {
      if (fld.kind == ref::Kind::kReserved || fld.kind == ref::Kind::kSpare) continue;
      ASSERT_EQ(ref::raw(g.data.data(), g.len, fld.off, fld.len),
                ref::raw(f.data.data(), g.len, fld.off, fld.len))
          << fld.name;
    }
  }
  EXPECT_GT(ok, 100u) << "random frames never decoded: the test exercised only rejections";
  EXPECT_GT(diag.rejected(), 100u);
}

TEST(RandomFrames, EveryStandardDecoder) {
  random_frames<VesselHeading>(
      127250, 2, [](const VesselHeading& m, hal::CanFrame& f) { return encode(m, 0x23, f); },
      [](const hal::CanFrame& f, VesselHeading& m, DecodeDiagnostics& d) {
        return decode(f, m, d);
      });
  random_frames<RateOfTurn>(
      127251, 2, [](const RateOfTurn& m, hal::CanFrame& f) { return encode(m, 0x23, f); },
      [](const hal::CanFrame& f, RateOfTurn& m, DecodeDiagnostics& d) { return decode(f, m, d); });
  random_frames<Rudder>(
      127245, 2, [](const Rudder& m, hal::CanFrame& f) { return encode(m, 0x23, f); },
      [](const hal::CanFrame& f, Rudder& m, DecodeDiagnostics& d) { return decode(f, m, d); });
  random_frames<PositionRapid>(
      129025, 2, [](const PositionRapid& m, hal::CanFrame& f) { return encode(m, 0x23, f); },
      [](const hal::CanFrame& f, PositionRapid& m, DecodeDiagnostics& d) {
        return decode(f, m, d);
      });
  random_frames<CogSogRapid>(
      129026, 2, [](const CogSogRapid& m, hal::CanFrame& f) { return encode(m, 0x23, f); },
      [](const hal::CanFrame& f, CogSogRapid& m, DecodeDiagnostics& d) { return decode(f, m, d); });
  random_frames<CrossTrackError>(
      129283, 3, [](const CrossTrackError& m, hal::CanFrame& f) { return encode(m, 0x23, f); },
      [](const hal::CanFrame& f, CrossTrackError& m, DecodeDiagnostics& d) {
        return decode(f, m, d);
      });
  random_frames<Heartbeat>(
      126993, 7, [](const Heartbeat& m, hal::CanFrame& f) { return encode(m, 0x23, f); },
      [](const hal::CanFrame& f, Heartbeat& m, DecodeDiagnostics& d) { return decode(f, m, d); });
  random_frames<AddressClaim>(
      60928, 6,
      [](const AddressClaim& m, hal::CanFrame& f) { return encode(m, 0x23, kGlobalAddress, f); },
      [](const hal::CanFrame& f, AddressClaim& m, DecodeDiagnostics& d) {
        return decode(f, m, d);
      });
  random_frames<IsoRequest>(
      59904, 6,
      [](const IsoRequest& m, hal::CanFrame& f) { return encode(m, 0x23, kGlobalAddress, f); },
      [](const hal::CanFrame& f, IsoRequest& m, DecodeDiagnostics& d) { return decode(f, m, d); });
}

TEST(RandomFrames, HeadingTrackControlPayloads) {
  std::mt19937_64 rng(5);
  DecodeDiagnostics diag;
  const ref::Layout& l = ref::layout(127237);
  std::uint64_t ok = 0;
  for (int i = 0; i < 12000; ++i) {
    std::array<std::uint8_t, 40> buf{};
    for (auto& b : buf) b = static_cast<std::uint8_t>(rng());
    const std::size_t len = rng() % 4 == 0 ? rng() % buf.size() : kHeadingTrackControlLen;
    HeadingTrackControl m;
    const std::uint64_t before = diag.total();
    const DecodeStatus s = decode_payload(buf.data(), len, m, diag);
    ASSERT_EQ(diag.total(), before + 1);
    if (s != DecodeStatus::kOk) continue;
    ++ok;
    std::array<std::uint8_t, kHeadingTrackControlLen> p{};
    ASSERT_EQ(encode_payload(m, p), EncodeStatus::kOk);
    for (const auto& fld : l.fields) {
      if (fld.kind == ref::Kind::kReserved) continue;
      ASSERT_EQ(ref::raw(p.data(), p.size(), fld.off, fld.len),
                ref::raw(buf.data(), p.size(), fld.off, fld.len));
    }
  }
  EXPECT_GT(ok, 10u);
}

}  // namespace
}  // namespace usv::n2k
