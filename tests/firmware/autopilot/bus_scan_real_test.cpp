// The scan's product information against real devices: every frame of the recordings of
// tests/data/real-n2k fed to BusScan as the scan would hear it, and what it assembled and
// decoded for each source address equal to canboat's decode of that source's last 126996
// Product Information and 126998 Configuration Information (canboat-product-decoded.txt,
// made once by tools/make_canboat_product_fixture.sh; PROVENANCE.md). The report shows
// each of them on the device's product line.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "canboat_fixture.hpp"
#include "capture_logger.hpp"
#include "usv/fw/board_config.hpp"
#include "usv/fw/bus_scan.hpp"
#include "usv/n2k/candump_reader.hpp"

#ifndef USV_REAL_N2K_DIR
#error "USV_REAL_N2K_DIR must name the directory of the decompressed recordings"
#endif

namespace usv::fw {
namespace {

using test::Lines;

struct Decoded {
  int line = 0;
  std::map<std::string, std::string> fields;  // '-' = not available
  [[nodiscard]] std::string text(const std::string& key) const {
    const std::string& v = fields.at(key);
    return v == "-" ? std::string() : usv::test::canboat_unpercent(v);
  }
};

// recording -> (pgn, source) -> the messages canboat decoded, in order.
using Fixture = std::map<std::string, std::map<std::pair<int, int>, std::vector<Decoded>>>;

Fixture read_fixture() {
  Fixture fx;
  const std::vector<usv::test::CanboatMessage> all = usv::test::read_canboat_fixture(
      std::string(USV_REAL_N2K_DIR) + "/canboat-product-decoded.txt");
  EXPECT_FALSE(all.empty());
  for (const usv::test::CanboatMessage& m : all) {
    Decoded d;
    d.line = static_cast<int>(m.line);
    d.fields = m.fields;
    fx[m.recording][{static_cast<int>(m.pgn), static_cast<int>(m.source)}].push_back(d);
  }
  return fx;
}

// Feeds a whole recording; time from the line number (100 us a line: monotonic, unlike
// some recordings' own clocks, and no frame of a message farther from the next than the
// reassembly's 750 ms).
std::unique_ptr<BusScan> scan_recording(const std::string& name) {
  auto scan = std::make_unique<BusScan>();
  std::ifstream in(std::string(USV_REAL_N2K_DIR) + "/" + name + ".candump.log");
  EXPECT_TRUE(in.good()) << name;
  n2k::CandumpReader reader(in);
  n2k::CandumpRecord rec;
  std::uint64_t t = 1;
  while (reader.next(rec) != n2k::CandumpReader::Result::kEnd) {
    t = 1 + reader.line_number() * 100;
    (void)scan->feed(rec.frame, t);
  }
  scan->finish(t);
  return scan;
}

void check_recording(const std::string& name, const Fixture& fx, std::size_t want_sources) {
  SCOPED_TRACE(name);
  ASSERT_TRUE(fx.count(name) != 0);
  const auto& mine = fx.at(name);
  const std::unique_ptr<BusScan> scan = scan_recording(name);
  std::size_t messages = 0;
  std::set<int> products;
  for (const auto& [key, list] : mine) messages += list.size();
  // Every message canboat decoded was assembled and decoded here too, none rejected.
  EXPECT_EQ(scan->info_messages(), messages);
  EXPECT_EQ(scan->rejected(), 0u);
  for (const auto& [key, list] : mine) {
    const auto [pgn, source] = key;
    const Decoded& want = list.back();  // the scan keeps each source's last
    const DeviceInfo& got = scan->info(static_cast<std::uint8_t>(source));
    SCOPED_TRACE("source " + std::to_string(source) + " line " + std::to_string(want.line));
    if (pgn == 126996) {
      products.insert(source);
      ASSERT_EQ(got.product_state, QueryState::kAnswered);
      const n2k::ProductInformation& p = got.product;
      EXPECT_EQ(p.model_id.data(), want.text("ModelID"));
      EXPECT_EQ(p.software_version.data(), want.text("SoftwareVersionCode"));
      EXPECT_EQ(p.model_version.data(), want.text("ModelVersion"));
      EXPECT_EQ(p.serial_code.data(), want.text("ModelSerialCode"));
      const std::string& v = want.fields.at("NMEA2000Version");
      ASSERT_EQ(p.nmea2000_version.has_value(), v != "-");
      if (p.nmea2000_version) {
        EXPECT_NEAR(*p.nmea2000_version, std::stod(v), 0.0005);
      }
      const std::string& code = want.fields.at("ProductCode");
      ASSERT_EQ(p.product_code.has_value(), code != "-");
      if (p.product_code) {
        EXPECT_EQ(*p.product_code, std::stoi(code));
      }
      const std::string& level = want.fields.at("CertificationLevel");
      ASSERT_EQ(p.certification_level.has_value(), level != "-");
      if (p.certification_level) {
        EXPECT_EQ(*p.certification_level, std::stoi(level));
      }
      const std::string& load = want.fields.at("LoadEquivalency");
      ASSERT_EQ(p.load_equivalency.has_value(), load != "-");
      if (p.load_equivalency) {
        EXPECT_EQ(*p.load_equivalency, std::stoi(load));
      }
    } else {
      ASSERT_EQ(pgn, 126998);
      ASSERT_EQ(got.config_state, QueryState::kAnswered);
      EXPECT_EQ(got.config.installation_1.data(), want.text("InstallationDescription1"));
      EXPECT_EQ(got.config.installation_2.data(), want.text("InstallationDescription2"));
      EXPECT_EQ(got.config.manufacturer.data(), want.text("ManufacturerInformation"));
    }
  }
  EXPECT_EQ(products.size(), want_sources);
  // The report: one product line with canboat's model ID and software version for each
  // device that sent 126996 (under its claim, or as "no claim heard").
  scan->sort();
  Lines out;
  BoardConfig board;
  (void)report_scan(*scan, board, out);
  for (const int source : products) {
    const Decoded& want = mine.at({126996, source}).back();
    const std::string needle = "product: model \"" + want.text("ModelID") + "\" software \"" +
                               want.text("SoftwareVersionCode") + "\"";
    int found = 0;
    for (const auto& l : out.lines) found += l.find(needle) != std::string::npos ? 1 : 0;
    // Devices with the same model and software (three Triton2 instruments) share a text.
    EXPECT_GE(found, 1) << needle;
  }
}

TEST(BusScanRealBus, Can0ProductAndConfigurationAsCanboat) {
  check_recording("canboat-can0-1", read_fixture(), 38);
}

// The AIS vessels tracked while listening to can0-1: one "ais vessel" line for each vessel
// of the table, each with its MMSI.
TEST(BusScanRealBus, Can0ListsEveryTrackedVessel) {
  const std::unique_ptr<BusScan> scan = scan_recording("canboat-can0-1");
  Lines out;
  BoardConfig board;
  (void)report_scan(*scan, board, out);
  std::size_t lines = 0;
  for (const auto& l : out.lines) lines += l.rfind("ais vessel mmsi=", 0) == 0 ? 1u : 0u;
  const AisTargetTable& table = scan->traffic().table();
  EXPECT_GT(table.size(), scan->traffic().count());  // more heard than ranked
  EXPECT_EQ(lines, table.size());
  for (const AisTarget& t : table.slots()) {
    if (!t.used) continue;
    int n = 0;
    for (const auto& l : out.lines) {
      n += l.rfind("ais vessel mmsi=" + std::to_string(t.mmsi) + " ", 0) == 0 ? 1 : 0;
    }
    EXPECT_EQ(n, 1) << t.mmsi;
  }
}

TEST(BusScanRealBus, OtherBusesAsCanboat) {
  const Fixture fx = read_fixture();
  check_recording("canboat-candumpSample1-garmin", fx, 2);
  check_recording("canboat-furuno-130842-wide-turn", fx, 3);
  check_recording("canboat-susteranna2020", fx, 11);
}

}  // namespace
}  // namespace usv::fw
