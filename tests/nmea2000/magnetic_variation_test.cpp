// PGN 127258 Magnetic Variation. The golden frames are recorded ones (a Furuno bus and a
// B&G display, tests/data/real-n2k) with the values canboat's analyzer decoded from them;
// they must decode to those values and encode back to the recorded bytes.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>

#include "reference_decoder.hpp"
#include "test_util.hpp"
#include "usv/n2k/messages.hpp"

namespace usv::n2k {
namespace {
using test::bytes_of;
using test::frame_from;

TEST(MagneticVariation, RecordedFuruno127258DecodesAndReencodes) {
  // canboat: SID 206, Source 5 (WMM 2005), Age of service 18530 (2020.09.25),
  // Variation 0.0698 rad.
  const hal::CanFrame f = frame_from("1DF11A24#CEF56248BA02FFFF");
  MagneticVariation m;
  DecodeDiagnostics d;
  ASSERT_EQ(decode(f, m, d), DecodeStatus::kOk);
  EXPECT_EQ(m.sid, 206);
  EXPECT_EQ(m.source, VariationSource::kWmm2005);
  EXPECT_EQ(m.age_of_service_days, 18530);
  ASSERT_TRUE(m.variation_rad.has_value());
  EXPECT_NEAR(*m.variation_rad, 0.0698, 0.5e-4);
  hal::CanFrame g;
  ASSERT_EQ(encode(m, 0x24, g), EncodeStatus::kOk);
  EXPECT_EQ(g.id, f.id);  // priority 7, as the Furuno sends it
  EXPECT_EQ(bytes_of(g), "CEF56248BA02FFFF");
}

TEST(MagneticVariation, RecordedDisplay127258WithAgeNotAvailable) {
  // canboat: SID 0, Source 6 (WMM 2010), Age of service n/a, Variation 0.0318 rad.
  const hal::CanFrame f = frame_from("1DF11A7F#00F6FFFF3E01FFFF");
  MagneticVariation m;
  DecodeDiagnostics d;
  ASSERT_EQ(decode(f, m, d), DecodeStatus::kOk);
  EXPECT_EQ(m.sid, 0);
  EXPECT_EQ(m.source, VariationSource::kWmm2010);
  EXPECT_FALSE(m.age_of_service_days.has_value());
  ASSERT_TRUE(m.variation_rad.has_value());
  EXPECT_NEAR(*m.variation_rad, 0.0318, 0.5e-4);
  hal::CanFrame g;
  ASSERT_EQ(encode(m, 0x7F, g), EncodeStatus::kOk);
  EXPECT_EQ(g.id, f.id);
  EXPECT_EQ(bytes_of(g), "00F6FFFF3E01FFFF");
}

TEST(MagneticVariation, RoundTripAgreesWithReferenceReader) {
  const ref::Layout& l = ref::layout(127258);
  ASSERT_EQ(l.pgn, 127258u);
  for (int raw = -31416; raw <= 31416; raw += 997) {
    const MagneticVariation m{static_cast<std::uint8_t>((raw + 40000) % 253),
                              static_cast<VariationSource>((raw + 40000) % 10),
                              static_cast<std::uint16_t>((raw + 40000) % 65533), raw * 1e-4};
    hal::CanFrame f;
    ASSERT_EQ(encode(m, 0x10, f), EncodeStatus::kOk) << raw;
    EXPECT_EQ(ref::field(l, f.data.data(), f.len, "variation"), raw);
    EXPECT_EQ(ref::field(l, f.data.data(), f.len, "sid"), *m.sid);
    EXPECT_EQ(ref::field(l, f.data.data(), f.len, "source"), static_cast<int>(*m.source));
    EXPECT_EQ(ref::field(l, f.data.data(), f.len, "age"), *m.age_of_service_days);
    EXPECT_TRUE(ref::reserved_ok(l, f.data.data(), f.len));
    MagneticVariation back;
    DecodeDiagnostics d;
    ASSERT_EQ(decode(f, back, d), DecodeStatus::kOk);
    EXPECT_EQ(back.sid, m.sid);
    EXPECT_EQ(back.source, m.source);
    EXPECT_EQ(back.age_of_service_days, m.age_of_service_days);
    ASSERT_TRUE(back.variation_rad.has_value());
    EXPECT_NEAR(*back.variation_rad, *m.variation_rad, 1e-9);
  }
}

TEST(MagneticVariation, AllNotAvailableRoundTrips) {
  hal::CanFrame f;
  ASSERT_EQ(encode(MagneticVariation{}, 0x10, f), EncodeStatus::kOk);
  EXPECT_EQ(bytes_of(f), "FFFFFFFFFF7FFFFF");
  MagneticVariation m{1, VariationSource::kManual, 1, 0.1};
  DecodeDiagnostics d;
  ASSERT_EQ(decode(f, m, d), DecodeStatus::kOk);
  EXPECT_FALSE(m.sid || m.source || m.age_of_service_days || m.variation_rad);
}

TEST(MagneticVariation, EncoderRefusesWhatTheWireCannotCarry) {
  hal::CanFrame f;
  EXPECT_EQ(encode(MagneticVariation{0, std::nullopt, std::nullopt, 3.1417}, 1, f),
            EncodeStatus::kOutOfRange);
  EXPECT_EQ(encode(MagneticVariation{0, std::nullopt, std::nullopt, -3.1417}, 1, f),
            EncodeStatus::kOutOfRange);
  EXPECT_EQ(encode(MagneticVariation{0, std::nullopt, std::nullopt,
                                     std::numeric_limits<double>::quiet_NaN()},
                   1, f),
            EncodeStatus::kNonFinite);
  EXPECT_EQ(encode(MagneticVariation{0, static_cast<VariationSource>(10), std::nullopt, 0.0}, 1, f),
            EncodeStatus::kInvalidEnum);
  EXPECT_EQ(encode(MagneticVariation{0, std::nullopt, 65533, 0.0}, 1, f),
            EncodeStatus::kOutOfRange);
  EXPECT_EQ(encode(MagneticVariation{253, std::nullopt, std::nullopt, 0.0}, 1, f),
            EncodeStatus::kOutOfRange);
}

TEST(MagneticVariation, DecoderRejectsAndCountsBadFields) {
  struct Case {
    const char* text;
    DecodeStatus want;
  };
  const Case cases[] = {
      {"1DF11A24#CEFEFFFFBA02FFFF", DecodeStatus::kErrorIndicated},  // source 14 = error
      {"1DF11A24#CEFCFFFFBA02FFFF", DecodeStatus::kReservedValue},   // source 12 undefined
      {"1DF11A24#CEF5FEFFBA02FFFF", DecodeStatus::kErrorIndicated},  // age 0xFFFE
      {"1DF11A24#CEF5FFFFFE7FFFFF", DecodeStatus::kErrorIndicated},  // variation 0x7FFE
      {"1DF11A24#CEF5FFFF5E7BFFFF", DecodeStatus::kOutOfRange},      // 31582 > pi
      {"1DF11A24#CEF5FFFFA284FFFF", DecodeStatus::kOutOfRange},      // -31582 < -pi
      {"1DF11A24#CEF56248BA02FF", DecodeStatus::kWrongLength},
      {"1DF11324#CEF56248BA02FFFF", DecodeStatus::kWrongPgn},
  };
  for (const Case& c : cases) {
    MagneticVariation m;
    DecodeDiagnostics d;
    EXPECT_EQ(decode(frame_from(c.text), m, d), c.want) << c.text;
    EXPECT_EQ(test::counter_of(d, c.want), 1u) << c.text;
    EXPECT_EQ(d.total(), 1u) << c.text;
  }
}

}  // namespace
}  // namespace usv::n2k
