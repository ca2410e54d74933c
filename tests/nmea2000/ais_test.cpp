// AIS decoders on the sample payloads of canboat's PGN database (with the values that
// database expects for them), and on payloads edited to carry the cases the recordings do
// not: not-available and out-of-range MMSI, the M.1371 "not available" position and
// course, short (older) layouts, a wrong PGN.
#include "usv/n2k/ais.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

#include "test_util.hpp"

namespace usv::n2k {
namespace {

// "03,bd,13" -> bytes (own reader).
std::vector<std::uint8_t> bytes(const std::string& csv) {
  std::vector<std::uint8_t> out;
  std::istringstream s(csv);
  std::string b;
  while (std::getline(s, b, ','))
    out.push_back(static_cast<std::uint8_t>(std::stoul(b, nullptr, 16)));
  return out;
}

FastPacketMessage message(Pgn p, const std::vector<std::uint8_t>& payload) {
  FastPacketMessage m;
  m.pgn = p;
  m.len = payload.size();
  for (std::size_t i = 0; i < payload.size(); ++i) m.data[i] = payload[i];
  return m;
}

// canboat 129038 sample "from merrimac-2022.raw", 28 bytes.
const char* kClassA =
    "03,d0,dd,ac,0e,fc,bd,06,03,72,a3,c6,1f,f1,96,b8,15,01,e0,41,04,b9,b8,cc,ff,c0,f8,ff";

TEST(AisDecode, ClassAPositionAsCanboatsDatabaseExpects) {
  AisPositionReport r;
  DecodeDiagnostics d;
  ASSERT_EQ(decode(message(pgn::kAisClassAPosition, bytes(kClassA)), r, d), DecodeStatus::kOk);
  EXPECT_EQ(r.ais_class, AisClass::kA);
  EXPECT_EQ(r.message_id, 3);
  EXPECT_EQ(r.mmsi, 246210000u);
  EXPECT_NEAR(*r.longitude_deg, 5.0773500, 0.5e-7);
  EXPECT_NEAR(*r.latitude_deg, 53.3111666, 0.5e-7);
  EXPECT_TRUE(r.position_accuracy_high);
  EXPECT_FALSE(r.raim);
  EXPECT_EQ(r.time_stamp, kAisTimeStampNotAvailable);
  EXPECT_NEAR(*r.cog_rad, 4.7254, 0.5e-4);
  EXPECT_NEAR(*r.sog_mps, 2.77, 0.005);
  EXPECT_EQ(r.transceiver, 0);
  EXPECT_NEAR(*r.heading_rad, 4.7289, 0.5e-4);
  EXPECT_NEAR(*r.rate_of_turn_radps, -0.00163, 0.5 * 3.125e-5);
  EXPECT_EQ(r.nav_status, AisNavStatus::kUnderWayUsingEngine);
  EXPECT_EQ(r.special_manoeuvre, 0);
  EXPECT_FALSE(r.sequence_id.has_value());
  EXPECT_FALSE(r.unit_is_cs.has_value());
  EXPECT_EQ(d.ok, 1u);
}

TEST(AisDecode, ClassAPositionOlderLayoutWithoutSequenceId) {
  // canboat's 27-byte sample "from susteranna-actisense-serial.raw".
  const auto p =
      bytes("03,bd,13,95,0e,3a,02,25,03,44,bc,67,1f,1b,c3,af,00,00,53,2f,00,ff,ff,ff,7f,c0,f8");
  AisPositionReport r;
  DecodeDiagnostics d;
  ASSERT_EQ(decode_class_a_position(p.data(), p.size(), r, d), DecodeStatus::kOk);
  EXPECT_EQ(r.mmsi, 244650941u);
  EXPECT_EQ(r.time_stamp, 6);
  EXPECT_EQ(r.nav_status, AisNavStatus::kUnderWayUsingEngine);
  EXPECT_FALSE(r.heading_rad.has_value());
  EXPECT_FALSE(r.rate_of_turn_radps.has_value());
  EXPECT_FALSE(r.sequence_id.has_value());
  EXPECT_EQ(decode_class_a_position(p.data(), 26, r, d), DecodeStatus::kWrongLength);
  EXPECT_EQ(d.wrong_length, 1u);
}

TEST(AisDecode, ClassBPositionAsCanboatsDatabaseExpects) {
  // canboat's 26-byte 129039 sample "from susteranna-actisense-serial.raw".
  const auto p =
      bytes("12,05,9d,94,0e,1f,da,3d,03,1a,72,4f,1f,1a,f8,6d,00,00,06,00,06,ff,ff,00,74,ff");
  AisPositionReport r;
  DecodeDiagnostics d;
  ASSERT_EQ(decode(message(pgn::kAisClassBPosition, p), r, d), DecodeStatus::kOk);
  EXPECT_EQ(r.ais_class, AisClass::kB);
  EXPECT_EQ(r.message_id, 18);
  EXPECT_EQ(r.mmsi, 244620549u);
  EXPECT_FALSE(r.rate_of_turn_radps.has_value());
  EXPECT_FALSE(r.nav_status.has_value());
  ASSERT_TRUE(r.unit_is_cs.has_value());
  EXPECT_FALSE(r.sequence_id.has_value());
  EXPECT_EQ(decode_class_b_position(p.data(), 25, r, d), DecodeStatus::kWrongLength);
}

TEST(AisDecode, ClassAStaticAsCanboatsDatabaseExpects) {
  const auto p = bytes(
      "05,80,26,aa,0e,f8,8e,8c,00,50,43,48,51,20,00,ff,55,4b,31,34,37,20,4d,4f,52,47,45,4e,53,54,"
      "45,52,00,ff,ff,ff,1e,a4,01,50,00,28,00,40,01,31,4a,00,00,00,00,e0,01,46,49,53,48,49,4e,47,"
      "20,47,52,4f,55,4e,44,53,20,20,20,00,ff,3d,e1,ff");
  AisClassAStatic r;
  DecodeDiagnostics d;
  ASSERT_EQ(decode(message(pgn::kAisClassAStatic, p), r, d), DecodeStatus::kOk);
  EXPECT_EQ(r.mmsi, 246032000u);
  EXPECT_EQ(r.imo_number, 9211640u);
  EXPECT_STREQ(r.callsign.data(), "PCHQ");
  EXPECT_STREQ(r.name.data(), "UK147 MORGENSTER");
  EXPECT_EQ(r.ship_type, 30);
  EXPECT_NEAR(*r.dimensions.length_m, 42.0, 1e-9);
  EXPECT_NEAR(*r.dimensions.beam_m, 8.0, 1e-9);
  EXPECT_NEAR(*r.dimensions.ref_from_starboard_m, 4.0, 1e-9);
  EXPECT_NEAR(*r.dimensions.ref_from_bow_m, 32.0, 1e-9);
  EXPECT_NEAR(*r.draught_m, 4.80, 1e-9);
  EXPECT_STREQ(r.destination.data(), "FISHING GROUNDS");
  EXPECT_EQ(r.transceiver, 1);
}

TEST(AisDecode, ClassAStaticPaddedWithAtSigns) {
  // 75-byte sample: '@' is the M.1371 pad character; the IMO number is not available.
  const auto p = bytes(
      "05,3a,73,96,0e,ff,ff,ff,ff,50,47,39,31,38,32,40,47,41,41,53,54,45,52,4c,41,4e,44,40,40,40,"
      "40,40,40,40,40,40,21,5c,03,6e,00,32,00,f8,02,37,43,40,20,49,1a,ff,ff,40,40,40,40,40,40,40,"
      "40,40,40,40,40,40,40,40,40,40,40,40,40,3d,e0");
  AisClassAStatic r;
  DecodeDiagnostics d;
  ASSERT_EQ(decode_payload(p.data(), p.size(), r, d), DecodeStatus::kOk);
  EXPECT_EQ(r.mmsi, 244740922u);
  EXPECT_FALSE(r.imo_number.has_value());
  EXPECT_STREQ(r.callsign.data(), "PG9182");
  EXPECT_STREQ(r.name.data(), "GAASTERLAND");
  EXPECT_NEAR(*r.dimensions.length_m, 86.0, 1e-9);
  EXPECT_NEAR(*r.dimensions.beam_m, 11.0, 1e-9);
  EXPECT_FALSE(r.draught_m.has_value());
  EXPECT_STREQ(r.destination.data(), "");
  EXPECT_EQ(decode_payload(p.data(), 74, r, d), DecodeStatus::kWrongLength);
}

TEST(AisDecode, ClassBStaticPartsAsCanboatsDatabaseExpects) {
  const auto a =
      bytes("18,47,38,8c,0e,56,4c,49,45,47,45,52,40,40,40,40,40,40,40,40,40,40,40,40,40,e0");
  AisClassBStaticA ra;
  DecodeDiagnostics d;
  ASSERT_EQ(decode(message(pgn::kAisClassBStaticA, a), ra, d), DecodeStatus::kOk);
  EXPECT_EQ(ra.mmsi, 244070471u);
  EXPECT_STREQ(ra.name.data(), "VLIEGER");
  EXPECT_EQ(ra.transceiver, 0);
  // The oldest, 25-byte form ends after the name.
  ASSERT_EQ(decode_payload(a.data(), 25, ra, d), DecodeStatus::kOk);
  EXPECT_FALSE(ra.transceiver.has_value());

  const auto b = bytes(
      "18,f6,b5,9c,0c,25,53,52,54,45,51,23,2d,44,44,37,35,35,38,00,82,00,28,00,0a,00,64,00,00,00,"
      "00,00,03,e0,ff");
  AisClassBStaticB rb;
  ASSERT_EQ(decode(message(pgn::kAisClassBStaticB, b), rb, d), DecodeStatus::kOk);
  EXPECT_EQ(rb.mmsi, 211596790u);
  EXPECT_EQ(rb.ship_type, 37);
  EXPECT_STREQ(rb.vendor_id.data(), "SRTEQ#-");
  EXPECT_STREQ(rb.callsign.data(), "DD7558");
  EXPECT_NEAR(*rb.dimensions.length_m, 13.0, 1e-9);
  EXPECT_NEAR(*rb.dimensions.beam_m, 4.0, 1e-9);
  EXPECT_EQ(rb.mothership_mmsi, 0u);
  EXPECT_EQ(rb.transceiver, 0);
  EXPECT_FALSE(rb.sequence_id.has_value());
  EXPECT_EQ(decode_payload(b.data(), 32, rb, d), DecodeStatus::kWrongLength);
}

TEST(AisDecode, MmsiNotAvailableOrBeyondNineDigitsIsRefused) {
  auto p = bytes(kClassA);
  AisPositionReport r;
  DecodeDiagnostics d;
  p[1] = p[2] = p[3] = p[4] = 0xFF;
  EXPECT_EQ(decode_class_a_position(p.data(), p.size(), r, d), DecodeStatus::kMissingField);
  EXPECT_EQ(d.missing_field, 1u);
  // 1'000'000'000 = 0x3B9ACA00
  p[1] = 0x00;
  p[2] = 0xCA;
  p[3] = 0x9A;
  p[4] = 0x3B;
  EXPECT_EQ(decode_class_a_position(p.data(), p.size(), r, d), DecodeStatus::kOutOfRange);
  p[1] = 0xFF;  // 999'999'999 = 0x3B9AC9FF
  p[2] = 0xC9;
  ASSERT_EQ(decode_class_a_position(p.data(), p.size(), r, d), DecodeStatus::kOk);
  EXPECT_EQ(r.mmsi, kMaxMmsi);
  p[1] = p[2] = p[3] = p[4] = 0;  // MMSI 0 decodes: the target table refuses it
  ASSERT_EQ(decode_class_a_position(p.data(), p.size(), r, d), DecodeStatus::kOk);
  EXPECT_EQ(r.mmsi, 0u);
}

void put_le(std::vector<std::uint8_t>& p, std::size_t at, std::uint32_t v, int n) {
  for (int i = 0; i < n; ++i)
    p[at + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(v >> (8 * i));
}

TEST(AisDecode, AisNotAvailablePositionAndCourseReadAsEmpty) {
  auto p = bytes(kClassA);
  AisPositionReport r;
  DecodeDiagnostics d;
  put_le(p, 5, 1'810'000'000u, 4);  // longitude 181 deg
  put_le(p, 9, 910'000'000u, 4);    // latitude 91 deg
  put_le(p, 14, 62832u, 2);         // COG 360.0 deg
  ASSERT_EQ(decode_class_a_position(p.data(), p.size(), r, d), DecodeStatus::kOk);
  EXPECT_FALSE(r.longitude_deg.has_value());
  EXPECT_FALSE(r.latitude_deg.has_value());
  EXPECT_FALSE(r.cog_rad.has_value());
  put_le(p, 5, 0x7FFFFFFFu, 4);  // NMEA "not available"
  ASSERT_EQ(decode_class_a_position(p.data(), p.size(), r, d), DecodeStatus::kOk);
  EXPECT_FALSE(r.longitude_deg.has_value());
}

TEST(AisDecode, OutOfRangeFieldsAreRefused) {
  AisPositionReport r;
  DecodeDiagnostics d;
  auto p = bytes(kClassA);
  put_le(p, 5, 1'800'000'001u, 4);  // longitude just past 180
  EXPECT_EQ(decode_class_a_position(p.data(), p.size(), r, d), DecodeStatus::kOutOfRange);
  p = bytes(kClassA);
  put_le(p, 9, static_cast<std::uint32_t>(-900'000'001), 4);
  EXPECT_EQ(decode_class_a_position(p.data(), p.size(), r, d), DecodeStatus::kOutOfRange);
  p = bytes(kClassA);
  put_le(p, 14, 62833u, 2);  // COG past 2*pi
  EXPECT_EQ(decode_class_a_position(p.data(), p.size(), r, d), DecodeStatus::kOutOfRange);
  p = bytes(kClassA);
  put_le(p, 21, 62833u, 2);  // heading past 2*pi
  EXPECT_EQ(decode_class_a_position(p.data(), p.size(), r, d), DecodeStatus::kOutOfRange);
  p = bytes(kClassA);
  put_le(p, 14, 0xFFFEu, 2);  // COG "error"
  EXPECT_EQ(decode_class_a_position(p.data(), p.size(), r, d), DecodeStatus::kErrorIndicated);
  EXPECT_EQ(d.out_of_range, 4u);
  EXPECT_EQ(d.error_indicated, 1u);
}

TEST(AisDecode, WrongPgnAndNullPayloadAreRefused) {
  AisPositionReport r;
  AisClassAStatic s;
  DecodeDiagnostics d;
  EXPECT_EQ(decode(message(pgn::kAisClassAStatic, bytes(kClassA)), r, d), DecodeStatus::kWrongPgn);
  EXPECT_EQ(decode(message(pgn::kAisClassAPosition, bytes(kClassA)), s, d),
            DecodeStatus::kWrongPgn);
  EXPECT_EQ(decode_class_a_position(nullptr, 28, r, d), DecodeStatus::kWrongLength);
  EXPECT_EQ(d.wrong_pgn, 2u);
  EXPECT_TRUE(is_ais_pgn(129038));
  EXPECT_TRUE(is_ais_pgn(129810));
  EXPECT_FALSE(is_ais_pgn(129026));
}

}  // namespace
}  // namespace usv::n2k
