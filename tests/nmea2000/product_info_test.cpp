// 126996 Product Information, 126998 Configuration Information, 126464 PGN List and 59392
// ISO Acknowledgement: the encoder's frames are the
// ones canboat's analyzer (v8.0.0-beta3, run once on them; no canboat code here) decoded
// to the values written beside them, byte for byte; the decoder reads those frames back
// to the same values; the encoder refuses what the wire cannot carry. The decoder is
// checked against canboat on real devices' 126996 in product_info_real_test.cpp.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstring>
#include <string>

#include "usv/n2k/can_id.hpp"
#include "usv/n2k/candump_log.hpp"
#include "usv/n2k/fast_packet.hpp"
#include "usv/n2k/messages.hpp"
#include "usv/n2k/pgns.hpp"

namespace usv::n2k {
namespace {

// candump "ID#DATA" of the frames below; canboat decoded them (source 35) as
//   {"NMEA 2000 Version":2.100,"Product Code":4321,"Model ID":"USV Autopilot",
//    "Software Version Code":"0.1.0","Model Version":"Model 2 rev C",
//    "Model Serial Code":"1193046","Certification Level":"Level B","Load Equivalency":3}
// and
//   {"NMEA 2000 Version":null,"Product Code":null,
//    "Model ID":"ABCDEFGHIJKLMNOPQRSTUVWXYZ012345","Software Version Code":"x",
//    "Model Version":null,"Model Serial Code":null,"Certification Level":null,
//    "Load Equivalency":null}
// and the NACK as {"dst":7,"Control":"NAK","Group Function":null,"PGN":126998}.
constexpr std::array<const char*, 20> kFullFrames = {
    "19F01423#00863408E1105553", "19F01423#0156204175746F70", "19F01423#02696C6F74FFFFFF",
    "19F01423#03FFFFFFFFFFFFFF", "19F01423#04FFFFFFFFFFFFFF", "19F01423#05FFFF302E312E30",
    "19F01423#06FFFFFFFFFFFFFF", "19F01423#07FFFFFFFFFFFFFF", "19F01423#08FFFFFFFFFFFFFF",
    "19F01423#09FFFFFFFFFFFF4D", "19F01423#0A6F64656C203220", "19F01423#0B7265762043FFFF",
    "19F01423#0CFFFFFFFFFFFFFF", "19F01423#0DFFFFFFFFFFFFFF", "19F01423#0EFFFFFF31313933",
    "19F01423#0F303436FFFFFFFF", "19F01423#10FFFFFFFFFFFFFF", "19F01423#11FFFFFFFFFFFFFF",
    "19F01423#12FFFFFFFFFFFFFF", "19F01423#130103FFFFFFFFFF",
};
constexpr std::array<const char*, 20> kUnknownFrames = {
    "19F01423#2086FFFFFFFF4142", "19F01423#2143444546474849", "19F01423#224A4B4C4D4E4F50",
    "19F01423#2351525354555657", "19F01423#2458595A30313233", "19F01423#25343578FFFFFFFF",
    "19F01423#26FFFFFFFFFFFFFF", "19F01423#27FFFFFFFFFFFFFF", "19F01423#28FFFFFFFFFFFFFF",
    "19F01423#29FFFFFFFFFFFFFF", "19F01423#2AFFFFFFFFFFFFFF", "19F01423#2BFFFFFFFFFFFFFF",
    "19F01423#2CFFFFFFFFFFFFFF", "19F01423#2DFFFFFFFFFFFFFF", "19F01423#2EFFFFFFFFFFFFFF",
    "19F01423#2FFFFFFFFFFFFFFF", "19F01423#30FFFFFFFFFFFFFF", "19F01423#31FFFFFFFFFFFFFF",
    "19F01423#32FFFFFFFFFFFFFF", "19F01423#33FFFFFFFFFFFFFF",
};
constexpr const char* kNackFrame = "18E80723#01FFFFFFFF16F001";

hal::CanFrame frame_of(const char* id_data) {
  CandumpRecord r;
  const std::string line = std::string("(1.000000) can0 ") + id_data;
  EXPECT_EQ(parse_candump_line(line, r), CandumpStatus::kOk) << id_data;
  return r.frame;
}

std::string hex_of(const hal::CanFrame& f) {
  std::array<char, kMaxCandumpLine + 1> buf{};
  std::size_t n = 0;
  EXPECT_EQ(format_candump_line(f, "can0", 1000000, buf.data(), buf.size(), n), CandumpStatus::kOk);
  const std::string line(buf.data(), n);
  return line.substr(line.rfind(' ') + 1);
}

ProductInformation full() {
  ProductInformation p;
  p.nmea2000_version = 2.1;
  p.product_code = 4321;
  set_product_string(p.model_id, "USV Autopilot");
  set_product_string(p.software_version, "0.1.0");
  set_product_string(p.model_version, "Model 2 rev C");
  set_product_string(p.serial_code, "1193046");
  p.certification_level = 1;
  p.load_equivalency = 3;
  return p;
}

ProductInformation unknown() {
  ProductInformation p;
  set_product_string(p.model_id, "ABCDEFGHIJKLMNOPQRSTUVWXYZ012345");  // all 32 bytes
  set_product_string(p.software_version, "x");
  return p;
}

template <std::size_t N>
void expect_frames(const ProductInformation& p, std::uint8_t seq,
                   const std::array<const char*, N>& expected) {
  std::array<std::uint8_t, kProductInformationLen> payload{};
  ASSERT_EQ(encode_payload(p, payload), EncodeStatus::kOk);
  std::array<hal::CanFrame, kFastPacketMaxFrames> frames{};
  std::size_t n = 0;
  ASSERT_EQ(
      split_fast_packet(pgn::kProductInformation, priority::kProductInformation, 35, kGlobalAddress,
                        seq, payload.data(), payload.size(), frames.data(), frames.size(), n),
      EncodeStatus::kOk);
  ASSERT_EQ(n, N);
  for (std::size_t i = 0; i < n; ++i) EXPECT_EQ(hex_of(frames[i]), expected[i]) << "frame " << i;
}

template <std::size_t N>
ProductInformation reassemble(const std::array<const char*, N>& frames) {
  FastPacketAssembler fp;
  FastPacketMessage m;
  for (std::size_t i = 0; i < N; ++i) {
    const FastPacketStatus s = fp.accept(frame_of(frames[i]), m);
    EXPECT_EQ(s, i + 1 == N ? FastPacketStatus::kComplete : FastPacketStatus::kInProgress);
  }
  EXPECT_EQ(m.pgn, pgn::kProductInformation);
  EXPECT_EQ(m.len, kProductInformationLen);
  ProductInformation p;
  DecodeDiagnostics diag;
  EXPECT_EQ(decode_payload(m.data.data(), m.len, p, diag), DecodeStatus::kOk);
  return p;
}

TEST(ProductInformation, EncodesTheFramesCanboatDecoded) {
  expect_frames(full(), 0, kFullFrames);
  expect_frames(unknown(), 1, kUnknownFrames);
}

TEST(ProductInformation, DecodesToCanboatsValues) {
  const ProductInformation a = reassemble(kFullFrames);
  ASSERT_TRUE(a.nmea2000_version.has_value());
  EXPECT_NEAR(*a.nmea2000_version, 2.100, 1e-9);
  EXPECT_EQ(a.product_code, std::optional<std::uint16_t>(4321));
  EXPECT_STREQ(a.model_id.data(), "USV Autopilot");
  EXPECT_STREQ(a.software_version.data(), "0.1.0");
  EXPECT_STREQ(a.model_version.data(), "Model 2 rev C");
  EXPECT_STREQ(a.serial_code.data(), "1193046");
  EXPECT_EQ(a.certification_level, std::optional<std::uint8_t>(1));
  EXPECT_EQ(a.load_equivalency, std::optional<std::uint8_t>(3));

  const ProductInformation b = reassemble(kUnknownFrames);
  EXPECT_FALSE(b.nmea2000_version.has_value());
  EXPECT_FALSE(b.product_code.has_value());
  EXPECT_STREQ(b.model_id.data(), "ABCDEFGHIJKLMNOPQRSTUVWXYZ012345");
  EXPECT_STREQ(b.software_version.data(), "x");
  EXPECT_STREQ(b.model_version.data(), "");
  EXPECT_STREQ(b.serial_code.data(), "");
  EXPECT_FALSE(b.certification_level.has_value());
  EXPECT_FALSE(b.load_equivalency.has_value());
}

TEST(ProductInformation, StringEndsAndPadding) {
  // Spaces at the end (the padding most recorded devices use) are dropped, inner ones
  // kept; 0x00 and '@' end a string as 0xFF does.
  std::array<std::uint8_t, kProductInformationLen> d{};
  ASSERT_EQ(encode_payload(full(), d), EncodeStatus::kOk);
  const char model[] = "H5000    Graphic Display       ";  // 32 bytes, space padded
  std::memcpy(d.data() + 4, model, 32);
  d[36 + 3] = 0x00;  // software "0.1" then NUL
  d[68 + 5] = '@';   // model version "Model" then '@'
  ProductInformation p;
  DecodeDiagnostics diag;
  ASSERT_EQ(decode_payload(d.data(), d.size(), p, diag), DecodeStatus::kOk);
  EXPECT_STREQ(p.model_id.data(), "H5000    Graphic Display");
  EXPECT_STREQ(p.software_version.data(), "0.1");
  EXPECT_STREQ(p.model_version.data(), "Model");
  EXPECT_EQ(decode_payload(d.data(), kProductInformationLen - 1, p, diag),
            DecodeStatus::kWrongLength);
}

TEST(ProductInformation, EncoderRefusals) {
  std::array<std::uint8_t, kProductInformationLen> d{};
  ProductInformation p = full();
  p.nmea2000_version = 65.533;
  EXPECT_EQ(encode_payload(p, d), EncodeStatus::kOutOfRange);
  p.nmea2000_version = std::nan("");
  EXPECT_EQ(encode_payload(p, d), EncodeStatus::kNonFinite);
  p = full();
  p.model_id.fill('A');  // no terminating NUL
  EXPECT_EQ(encode_payload(p, d), EncodeStatus::kOutOfRange);
  p = full();
  p.product_code = 0xFFFF;  // the n/a code is not a product code
  EXPECT_EQ(encode_payload(p, d), EncodeStatus::kOutOfRange);
  p = full();
  p.load_equivalency = 255;
  EXPECT_EQ(encode_payload(p, d), EncodeStatus::kOutOfRange);
  ProductString s;
  set_product_string(s, "a model name longer than thirty-two characters");
  EXPECT_EQ(std::strlen(s.data()), kProductStringLen);
}

TEST(IsoAcknowledgement, NackAsCanboatDecodedIt) {
  IsoAcknowledgement a;
  a.pgn = 126998;
  hal::CanFrame f;
  ASSERT_EQ(encode(a, 35, 7, f), EncodeStatus::kOk);
  EXPECT_EQ(hex_of(f), kNackFrame);
  const CanId id = parse_id(f.id);
  EXPECT_EQ(id.pgn, pgn::kIsoAcknowledgement);
  EXPECT_EQ(id.destination, 7);
  EXPECT_EQ(id.source, 35);

  IsoAcknowledgement b;
  DecodeDiagnostics diag;
  ASSERT_EQ(decode(frame_of(kNackFrame), b, diag), DecodeStatus::kOk);
  EXPECT_EQ(b.control, IsoControl::kNack);
  EXPECT_EQ(b.group_function, 0xFF);
  EXPECT_EQ(b.pgn, 126998u);

  a.pgn = 0x40000;
  EXPECT_EQ(encode(a, 35, 7, f), EncodeStatus::kOutOfRange);
  a.pgn = 126998;
  EXPECT_EQ(encode(a, 254, 7, f), EncodeStatus::kInvalidAddress);
}

// canboat decoded these (source 35) as 126998 {"Installation Description #1":"Port aft
// locker","Installation Description #2":null,"Manufacturer Information":"Open-source USV
// autopilot"}, 126464 {"Function Code":"Transmit PGN list","list":[59392, 59904, 60928,
// 126464, 126993, 126996, 126998, 127237, 127245, 129283, 65403]} and 126464
// {"Function Code":"Receive PGN list","list":[59904, 60928]}.
constexpr std::array<const char*, 7> kConfigFrames = {
    "19F01623#002E1101506F7274", "19F01623#0120616674206C6F", "19F01623#02636B657202011B",
    "19F01623#03014F70656E2D73", "19F01623#046F757263652055", "19F01623#055356206175746F",
    "19F01623#0670696C6F74FFFF",
};
constexpr std::array<const char*, 5> kTransmitListFrames = {
    "19EEFF23#00220000E80000EA", "19EEFF23#010000EE0000EE01", "19EEFF23#0211F00114F00116",
    "19EEFF23#03F00105F1010DF1", "19EEFF23#040103F9017BFF00",
};
constexpr std::array<const char*, 2> kReceiveListFrames = {
    "19EEFF23#20070100EA0000EE",
    "19EEFF23#2100FFFFFFFFFFFF",
};

template <std::size_t N>
void expect_fast_packet(Pgn pgn, std::uint8_t seq, const std::uint8_t* payload, std::size_t len,
                        const std::array<const char*, N>& expected) {
  std::array<hal::CanFrame, kFastPacketMaxFrames> frames{};
  std::size_t n = 0;
  ASSERT_EQ(split_fast_packet(pgn, 6, 35, kGlobalAddress, seq, payload, len, frames.data(),
                              frames.size(), n),
            EncodeStatus::kOk);
  ASSERT_EQ(n, N);
  for (std::size_t i = 0; i < n; ++i) EXPECT_EQ(hex_of(frames[i]), expected[i]) << "frame " << i;
}

TEST(ConfigurationInformation, EncodesTheFramesCanboatDecoded) {
  ConfigurationInformation c;
  c.installation_description_1 = "Port aft locker";
  c.manufacturer_information = "Open-source USV autopilot";
  std::array<std::uint8_t, kFastPacketMaxPayload> p{};
  std::size_t len = 0;
  ASSERT_EQ(encode_payload(c, p.data(), p.size(), len), EncodeStatus::kOk);
  EXPECT_EQ(len, 17u + 2u + 27u);
  expect_fast_packet(pgn::kConfigurationInformation, 0, p.data(), len, kConfigFrames);
  // Too long for a fast packet, or for the buffer.
  const std::string long_text(120, 'x');
  c.installation_description_1 = long_text.c_str();
  c.installation_description_2 = long_text.c_str();
  EXPECT_EQ(encode_payload(c, p.data(), p.size(), len), EncodeStatus::kTooLong);
  c.installation_description_2 = "";
  EXPECT_EQ(encode_payload(c, p.data(), 100, len), EncodeStatus::kTooLong);
}

TEST(PgnList, EncodesTheFramesCanboatDecoded) {
  const Pgn tx[] = {59392,  59904,  60928,  126464, 126993, 126996,
                    126998, 127237, 127245, 129283, 65403};
  const Pgn rx[] = {59904, 60928};
  std::array<std::uint8_t, kFastPacketMaxPayload> p{};
  std::size_t len = 0;
  ASSERT_EQ(encode_pgn_list(PgnListFunction::kTransmit, tx, std::size(tx), p.data(), p.size(), len),
            EncodeStatus::kOk);
  EXPECT_EQ(len, 1u + 3u * std::size(tx));
  expect_fast_packet(pgn::kPgnList, 0, p.data(), len, kTransmitListFrames);
  ASSERT_EQ(encode_pgn_list(PgnListFunction::kReceive, rx, std::size(rx), p.data(), p.size(), len),
            EncodeStatus::kOk);
  expect_fast_packet(pgn::kPgnList, 1, p.data(), len, kReceiveListFrames);
  const Pgn bad[] = {0x40000};
  EXPECT_EQ(encode_pgn_list(PgnListFunction::kReceive, bad, 1, p.data(), p.size(), len),
            EncodeStatus::kOutOfRange);
  EXPECT_EQ(encode_pgn_list(PgnListFunction::kReceive, tx, std::size(tx), p.data(), 10, len),
            EncodeStatus::kTooLong);
}

TEST(IsoAcknowledgement, FastPacketPgns) {
  EXPECT_TRUE(is_fast_packet(pgn::kProductInformation));
  EXPECT_TRUE(is_fast_packet(pgn::kConfigurationInformation));
  EXPECT_TRUE(is_fast_packet(pgn::kPgnList));
  EXPECT_FALSE(is_fast_packet(pgn::kIsoAcknowledgement));
}

}  // namespace
}  // namespace usv::n2k
