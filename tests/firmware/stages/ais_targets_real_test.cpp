// The target table fed with every AIS message of the can0-1 recording (a moored B&G boat at
// Lelystad, 113 class A and 11 class B vessels in one minute), as the autopilot would feed
// it: frames reassembled, decoded, placed around the boat's own position. The counts of
// ignored reports are compared with canboat's decode of the same messages (the fixture of
// tests/data/real-n2k), not with the table's own reading.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>

#include "canboat_fixture.hpp"
#include "usv/control/angles.hpp"
#include "usv/fw/ais_targets.hpp"
#include "usv/n2k/can_id.hpp"
#include "usv/n2k/candump_reader.hpp"
#include "usv/n2k/fast_packet.hpp"

#ifndef USV_REAL_N2K_DIR
#error "USV_REAL_N2K_DIR must name the directory of the decompressed recordings"
#endif

namespace usv::fw::test::ais_targets_real_test {
namespace {

constexpr double kDeg = control::kPi / 180.0;
// The boat's own position (its GNSS, source 21, 129025 in the recording).
constexpr double kOwnLat = 52.5317638, kOwnLon = 5.441162;
// The first 1404 lines carry overlapping and bogus timestamps (PROVENANCE.md): time is the
// line number, one millisecond a line (the recording has 49 928 lines in 60 s).
constexpr std::uint64_t kUsPerLine = 1000;

struct Expected {
  std::uint64_t reports = 0, own = 0, no_position = 0;
  std::set<std::uint32_t> mmsis;
};

// From canboat's decode: the position reports, the ones marked "own
// information" (transceiver 4), and the ones without a position.
Expected from_fixture() {
  Expected e;
  for (usv::test::CanboatMessage& m : usv::test::read_canboat_fixture(
           std::string(USV_REAL_N2K_DIR) + "/canboat-ais-decoded.txt")) {
    if (m.recording != "canboat-can0-1" || (m.pgn != 129038 && m.pgn != 129039)) continue;
    std::map<std::string, std::string>& f = m.fields;
    ++e.reports;
    if (f["AISTransceiverinformation"] == "4") {
      ++e.own;
      continue;
    }
    if (f["Latitude"] == "-" || f["Longitude"] == "-") {
      ++e.no_position;
      continue;
    }
    e.mmsis.insert(static_cast<std::uint32_t>(std::stoul(f["UserID"])));
  }
  return e;
}

TEST(AisTargetsRealBus, Can01RecordingFillsTheTable) {
  const Expected want = from_fixture();
  ASSERT_GT(want.reports, 400u);
  std::ifstream in(std::string(USV_REAL_N2K_DIR) + "/canboat-can0-1.candump.log");
  ASSERT_TRUE(in.good());
  n2k::CandumpReader reader(in);
  n2k::CandumpRecord rec;
  n2k::FastPacketAssembler fp(n2k::FastPacketAssembler::kMaxSlots);
  n2k::DecodeDiagnostics diag;
  control::GeodeticDatum datum;
  ASSERT_EQ(control::make_datum(kOwnLat * kDeg, kOwnLon * kDeg, 0, datum),
            control::GeodesyStatus::kOk);
  OwnShip own;
  own.valid = true;  // moored at the datum
  AisTargetTable table;
  std::uint64_t last_us = 0, statics = 0;
  while (reader.next(rec) != n2k::CandumpReader::Result::kEnd) {
    if (!n2k::is_ais_pgn(n2k::parse_id(rec.frame.id).pgn)) continue;
    rec.frame.timestamp_us = reader.line_number() * kUsPerLine;
    n2k::FastPacketMessage m;
    if (fp.accept(rec.frame, m) != n2k::FastPacketStatus::kComplete) continue;
    last_us = m.timestamp_us;
    if (m.pgn == n2k::pgn::kAisClassAPosition || m.pgn == n2k::pgn::kAisClassBPosition) {
      n2k::AisPositionReport r;
      ASSERT_EQ(n2k::decode(m, r, diag), n2k::DecodeStatus::kOk);
      (void)table.ingest(r, datum, own, m.timestamp_us);
    } else if (m.pgn == n2k::pgn::kAisClassAStatic) {
      n2k::AisClassAStatic s;
      ASSERT_EQ(n2k::decode(m, s, diag), n2k::DecodeStatus::kOk);
      (void)table.ingest(s, m.timestamp_us);
      ++statics;
    } else if (m.pgn == n2k::pgn::kAisClassBStaticA) {
      n2k::AisClassBStaticA s;
      ASSERT_EQ(n2k::decode(m, s, diag), n2k::DecodeStatus::kOk);
      (void)table.ingest(s, m.timestamp_us);
      ++statics;
    } else {
      n2k::AisClassBStaticB s;
      ASSERT_EQ(n2k::decode(m, s, diag), n2k::DecodeStatus::kOk);
      (void)table.ingest(s, m.timestamp_us);
      ++statics;
    }
  }
  const AisTargetDiagnostics& d = table.diagnostics();
  EXPECT_EQ(d.position_reports, want.reports);
  EXPECT_EQ(d.own_vessel, want.own);  // the boat's own transponder reporting itself
  EXPECT_GT(want.own, 0u);
  EXPECT_EQ(d.no_position, want.no_position);
  EXPECT_EQ(d.static_reports, statics);
  EXPECT_EQ(d.mmsi_zero, 0u);
  // More vessels than the table holds: full, the least relevant displaced or refused.
  EXPECT_GT(want.mmsis.size(), AisTargetTable::kCapacity);
  EXPECT_EQ(table.size(), AisTargetTable::kCapacity);
  EXPECT_GT(d.evicted + d.refused_full, 0u);
  for (const AisTarget& t : table.slots()) {
    if (!t.used || !t.have_position) continue;
    EXPECT_EQ(want.mmsis.count(t.mmsi), 1u) << t.mmsi;
    EXPECT_LT(std::hypot(t.x_m, t.y_m), control::kGeodesyMaxRange_m);
  }
  RankedTarget out[AisTargetTable::kMaxSelected];
  const std::size_t n = table.select(last_us, own, out, AisTargetTable::kMaxSelected);
  EXPECT_EQ(n, AisTargetTable::kMaxSelected);
  for (std::size_t i = 1; i < n; ++i) EXPECT_GE(out[i - 1].risk, out[i].risk);
  std::cout << "[real-n2k ais table] " << d.position_reports << " position reports: own "
            << d.own_vessel << ", no position " << d.no_position << ", no course " << d.no_course
            << ", out of area " << d.out_of_area << ", own position " << d.own_position << "; "
            << want.mmsis.size() << " vessels, " << table.size() << " kept, " << d.evicted
            << " displaced, " << d.refused_full << " refused; nearest risk "
            << (n > 0 ? out[0].risk : 0.0) << " at " << (n > 0 ? double(out[0].cpa.range_m) : 0.0)
            << " m\n";
}

}  // namespace
}  // namespace usv::fw::test::ais_targets_real_test
