// 126996 Product Information as 38 real devices sent it (the can0-1 recording of
// tests/data/real-n2k, a B&G / Simrad boat with third-party devices): every message,
// reassembled from its fast-packet frames, decodes to the values canboat's analyzer
// (v8.0.0-beta3, `analyzer -json -empty -si` on candump2analyzer's output, run once) printed
// for it, which are written below. Certification level: canboat's "Level A" = 0,
// "Level B" = 1, a number where its lookup has none; null = not available.
#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <fstream>
#include <map>
#include <optional>
#include <string>
#include <utility>

#include "real_n2k_data.hpp"
#include "usv/n2k/can_id.hpp"
#include "usv/n2k/candump_reader.hpp"
#include "usv/n2k/fast_packet.hpp"
#include "usv/n2k/messages.hpp"
#include "usv/n2k/pgns.hpp"

namespace usv::n2k {
namespace {

struct Canboat {
  const char* recording = nullptr;
  std::uint8_t source = 0;
  int messages = 0;
  std::optional<int> version_milli;
  std::optional<int> product_code;
  const char* model_id = nullptr;
  const char* software = nullptr;
  const char* model_version = nullptr;
  const char* serial = nullptr;
  std::optional<int> certification;
  std::optional<int> load;
};

// clang-format off
const std::array<Canboat, 38> kCanboat = {{
    {"canboat-can0-1", 1, 1, 2000, 7794, "MBI (80-911-0072-00)", "6.24.8.0", "A", "MBI 255", 1, 1},
    {"canboat-can0-1", 2, 1, 2000, 19596, "ZC2", "01100_E 100500", "", "001942#", 1, 2},
    {"canboat-can0-1", 3, 1, 2100, 19271, "Zeus S 9 Pilot Controller", "01000_E 1.4.75", "", "63580", 2, 0},
    {"canboat-can0-1", 11, 1, {}, 27765, "BT-1", "1100    1002 B000002", "1,1C38,", "002974#", 1, 3},
    {"canboat-can0-1", 12, 1, 2100, 29148, "Zeus3 GH 16 Pilot Controller", "01000_E 22.2.66.1.9", "", "118803573", 2, 0},
    {"canboat-can0-1", 13, 1, 2100, 25800, "H5000   _Pilot controller", "1100    110024", "", "006484#", 2, 3},
    {"canboat-can0-1", 14, 1, 2100, 15216, "Triton2 Pilot Keypad", "1100    1417 B0.2", "", "003364#", 2, 3},
    {"canboat-can0-1", 15, 1, 2100, {}, "Sonar Hub CH2", "20.3.67.main.66", "", "3257560021", 2, 0},
    {"canboat-can0-1", 16, 19, {}, 25881, "H5000   Sail Pilot", "1100    120508", "", "000597#", 1, 2},
    {"canboat-can0-1", 17, 1, 2100, {}, "Sonar Hub CH1", "20.3.67.main.66", "", "3257560021", 2, 0},
    {"canboat-can0-1", 19, 1, 2100, 19271, "Zeus S 9 Echo CH1", "01000_E 1.4.75", "", "63580", 2, 0},
    {"canboat-can0-1", 20, 1, 2100, 18794, "Zeus3 9  iGPS", "01000_E 22.2.66.1.9", "", "108077181", 2, 0},
    {"canboat-can0-1", 21, 1, 2100, 19271, "Zeus S 9 iGPS", "01000_E 1.4.75", "", "63580", 2, 0},
    {"canboat-can0-1", 23, 1, 1210, 13233, "Precision-9 Compass", "2.0.4-3", "", "107018012", 1, 1},
    {"canboat-can0-1", 24, 1, 2100, 21488, "H5000 Motion Sensor", "1.2.4", "Motion", "8520", 2, 1},
    {"canboat-can0-1", 25, 1, 2100, 29148, "Zeus3 GH 16 Navigator", "01000_E 22.2.66.1.9", "", "118803573", 2, 0},
    {"canboat-can0-1", 26, 1, 2100, 2817, "Triton Edge", "1.0-1.0.52", "", "128333895", 2, 1},
    {"canboat-can0-1", 27, 1, 2100, 19271, "Zeus S 9 Navigator", "01000_E 1.4.75", "", "63580", 2, 0},
    {"canboat-can0-1", 28, 1, 2101, 8374, "NRS-2 VHF DSC-AIS Radio", "5.38", "2.00", "2007H30160004", 2, 1},
    {"canboat-can0-1", 29, 1, 2100, 29148, "Zeus3 GH 16 MFD", "01000_E 22.2.66.1.9", "", "118803573", 2, 1},
    {"canboat-can0-1", 31, 1, 2100, 1949, "NAIS 500", "V1.2.8.08", "M-PCB-B108MBV1", "1704L10734", 2, 1},
    {"canboat-can0-1", 32, 1, 2100, 19271, "Zeus S 9 MFD", "01000_E 1.4.75", "", "63580", 2, 1},
    {"canboat-can0-1", 33, 1, {}, {}, "H5000   _Rudder feedback", "1100    120508", "", "000597#", 1, 0},
    {"canboat-can0-1", 34, 1, 2100, 17537, "WS310", "01100_E 100000 051", "", "005074#", 1, 1},
    {"canboat-can0-1", 35, 1, 2100, 11114, "H5000 Barometric/Air Sensor", "1.2.4", "Baro Pressure + Air Temp", "9071", 2, 1},
    {"canboat-can0-1", 36, 1, 2000, 1061, "DX900+", "4.003,4.029,0.000,1.015", "25-1054-01,HW2:11,OEM0", "60365498", 2, 10},
    {"canboat-can0-1", 37, 1, 2000, 14367, "DST XXX", "3.005,3.085", "OEM-ModelVersion", "OEM-SerialCode", {}, 4},
    {"canboat-can0-1", 38, 1, 2000, 14367, "DST200", "3.005,3.085", "OEM-ModelVersion", "OEM-SerialCode", {}, 4},
    {"canboat-can0-1", 40, 1, 2100, 5120, "WS320", "1100    1000 B000002", "1,AE80,", "001805#", 2, 3},
    {"canboat-can0-1", 41, 1, 2100, 484, "Temperature", "1.2.0-MZ1694C-B1.0", "1.0.0", "7727", 1, 2},
    {"canboat-can0-1", 42, 1, 2100, 29816, "H5000    Graphic Display", "01000_E 2.2.57.3.163", "", "108096141", 2, 4},
    {"canboat-can0-1", 43, 1, 2100, 18794, "Zeus3 9  MFD", "01000_E 22.2.66.1.9", "", "108077181", 2, 1},
    {"canboat-can0-1", 45, 1, 2100, 1964, "Triton2  Instrument", "01000_E 2.2.57.3.186", "", "107302403", 2, 4},
    {"canboat-can0-1", 46, 1, 2100, 1964, "Triton2  Instrument", "01000_E 2.2.57.3.186", "", "108153178", 2, 4},
    {"canboat-can0-1", 48, 1, 2100, 1964, "Triton2  Instrument", "01000_E 2.2.57.3.186", "", "107015746", 2, 4},
    {"canboat-can0-1", 50, 1, 2101, 26225, "MS-RA70", "1.1.56", "FUSION-LINK-1.0", "252011", 2, 1},
    {"canboat-can0-1", 127, 1, 1111, 13682, "ZG100        Antenna", "01100_E 1401 TB102512_10", "", "100D62#", 1, 1},
    {"canboat-can0-1", 128, 1, 1111, 13682, "ZG100        Compass", "01100_E 1401 TB102512_10", "", "100D62#", 1, 1},
}};
// clang-format on

TEST(ProductInformationRealBus, EveryMessageAsCanboatDecodedIt) {
  std::map<std::uint8_t, const Canboat*> by_source;
  for (const Canboat& c : kCanboat) by_source[c.source] = &c;
  std::ifstream in(usv::test::real_n2k_path("canboat-can0-1.candump.log"));
  ASSERT_TRUE(in.good());
  CandumpReader reader(in);
  CandumpRecord rec;
  FastPacketAssembler fp(FastPacketAssembler::kMaxSlots);
  std::map<std::uint8_t, int> seen;
  DecodeDiagnostics diag;
  while (reader.next(rec) != CandumpReader::Result::kEnd) {
    if (parse_id(rec.frame.id).pgn != pgn::kProductInformation) continue;
    // The recording is two captures joined: source 20's message straddles the two-week
    // jump between them, which canboat (no timeout) reassembles and the 750 ms timeout
    // would drop. One millisecond per line keeps canboat's reading.
    rec.frame.timestamp_us = reader.line_number() * 1000u;
    FastPacketMessage m;
    if (fp.accept(rec.frame, m) != FastPacketStatus::kComplete) continue;
    const auto it = by_source.find(m.source);
    ASSERT_NE(it, by_source.end()) << "126996 from " << int{m.source} << " not decoded by canboat";
    const Canboat& c = *it->second;
    ++seen[m.source];
    ProductInformation p;
    ASSERT_EQ(decode_payload(m.data.data(), m.len, p, diag), DecodeStatus::kOk);
    const std::string where = "source " + std::to_string(m.source);
    if (c.version_milli) {
      ASSERT_TRUE(p.nmea2000_version.has_value()) << where;
      EXPECT_NEAR(*p.nmea2000_version * 1000.0, *c.version_milli, 1e-6) << where;
    } else {
      EXPECT_FALSE(p.nmea2000_version.has_value()) << where;
    }
    EXPECT_EQ(p.product_code ? std::optional<int>(*p.product_code) : std::nullopt, c.product_code)
        << where;
    EXPECT_EQ(std::string(p.model_id.data()), c.model_id) << where;
    EXPECT_EQ(std::string(p.software_version.data()), c.software) << where;
    EXPECT_EQ(std::string(p.model_version.data()), c.model_version) << where;
    EXPECT_EQ(std::string(p.serial_code.data()), c.serial) << where;
    EXPECT_EQ(p.certification_level ? std::optional<int>(*p.certification_level) : std::nullopt,
              c.certification)
        << where;
    EXPECT_EQ(p.load_equivalency ? std::optional<int>(*p.load_equivalency) : std::nullopt, c.load)
        << where;
  }
  for (const Canboat& c : kCanboat) {
    EXPECT_EQ(seen[c.source], c.messages) << "messages from source " << int{c.source};
  }
}

}  // namespace
}  // namespace usv::n2k
