// The traffic stage fed through the autopilot's frame dispatch (FrameRouter -> Traffic) with
// every AIS frame of the two real recordings that carry AIS (tests/data/real-n2k: can0-1, a
// moored B&G boat at Lelystad with a Simrad NAIS 500 at address 31 and an NRS-2 at 28;
// susteranna-actisense, an Actisense-logged boat with its AIS at address 0), ticked every
// 80 ms as the autopilot ticks it. The targets the table holds at the end are compared with
// canboat's decode of the same messages (canboat-ais-decoded.txt, recorded once with the
// canboat analyzer; PROVENANCE.md): each target's position, course, speed and heading are
// those of the last report canboat decoded for its MMSI that the table's rules accept, and
// its size that of the last static data canboat decoded for it. Frames from an AIS device
// not in sources.ais are counted as untrusted, frame by frame, and none of the vessels only
// that device heard is tracked.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <fstream>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "canboat_fixture.hpp"
#include "capture_logger.hpp"
#include "stage_fixtures.hpp"
#include "usv/control/angles.hpp"
#include "usv/fw/bus_scan.hpp"
#include "usv/fw/frame_router.hpp"
#include "usv/fw/mission_config.hpp"
#include "usv/fw/traffic.hpp"
#include "usv/hal/loopback_bus.hpp"
#include "usv/hal/manual_clock.hpp"
#include "usv/n2k/ais.hpp"
#include "usv/n2k/can_id.hpp"
#include "usv/n2k/candump_reader.hpp"

#ifndef USV_REAL_N2K_DIR
#error "USV_REAL_N2K_DIR must name the directory of the decompressed recordings"
#endif

namespace usv::fw::test::traffic_real_test {
namespace {

constexpr double kDeg = control::kPi / 180.0;
// can0-1 joins two captures with overlapping and bogus timestamps (PROVENANCE.md): time is
// the line number, one millisecond a line, as in the decoder tests.
constexpr std::uint64_t kUsPerLine = 1000;
constexpr std::uint64_t kTickUs = 80000;

using LinesLogger = Lines;

struct Rig {
  explicit Rig(std::uint8_t ais_address) {
    board.sources.ais.address[0] = ais_address;
    board.sources.ais.address_rank[0] = 0;
    board.sources.ais.count = 1;
    board.preferred_address = 100;
    network.configure();
    router.set_traffic(&traffic);
  }
  BoardConfig board = two_source_board();
  MissionConfig mission;
  hal::ManualClock clock;
  hal::LoopbackNetwork net{clock};
  hal::LoopbackBus node{net, 256};
  ModeMachine modes;
  LinesLogger log;
  AlarmLog alarms{log, modes};
  FirmwareDiagnostics diag;
  Network network{board, diag, log};
  BusPort port{node, network.claimer(), diag, alarms};
  SensorInputs inputs{board, network.claimer()};
  ObstacleTracks obstacles{board, mission};
  Publisher publisher{board, port, network.claimer(), modes, alarms, diag};
  FrameRouter router{board, network, port, alarms, inputs, obstacles, publisher, diag, log};
  Traffic traffic;
};

using Fields = std::map<std::string, std::string>;
struct Report {
  std::uint64_t line = 0;
  unsigned source = 0;
  Fields f;
};

// canboat's decode of one recording: every AIS message, in line order.
std::vector<std::pair<unsigned, Report>> canboat(const std::string& recording) {
  std::vector<std::pair<unsigned, Report>> out;
  for (usv::test::CanboatMessage& m : usv::test::read_canboat_fixture(
           std::string(USV_REAL_N2K_DIR) + "/canboat-ais-decoded.txt")) {
    if (m.recording != recording) continue;
    out.emplace_back(m.pgn, Report{m.line, m.source, std::move(m.fields)});
  }
  return out;
}

double num(const Fields& f, const char* key) { return std::stod(f.at(key)); }
bool given(const Fields& f, const char* key) { return f.count(key) != 0 && f.at(key) != "-"; }

// The first 129025 of the recording: the boat's own position (read here with the codec's
// decoder; the AIS path under test does not use it).
bool own_fix(const std::string& path, double& lat, double& lon, unsigned* source = nullptr) {
  std::ifstream in(path);
  n2k::CandumpReader reader(in);
  n2k::CandumpRecord rec;
  while (reader.next(rec) != n2k::CandumpReader::Result::kEnd) {
    if (n2k::parse_id(rec.frame.id).pgn != n2k::pgn::kPositionRapid) continue;
    n2k::PositionRapid p;
    n2k::DecodeDiagnostics d;
    if (n2k::decode(rec.frame, p, d) == n2k::DecodeStatus::kOk && p.latitude_deg &&
        p.longitude_deg) {
      lat = *p.latitude_deg;
      lon = *p.longitude_deg;
      if (source != nullptr) *source = n2k::parse_id(rec.frame.id).source;
      return true;
    }
  }
  return false;
}

struct Replay {
  std::uint64_t ais_frames = 0, ais_frames_untrusted_source = 0, end_us = 0;
};

void replay(const std::string& recording, Rig& r, std::uint8_t untrusted_source, Replay& out) {
  std::ifstream in(std::string(USV_REAL_N2K_DIR) + "/" + recording + ".candump.log");
  ASSERT_TRUE(in.good()) << recording;
  n2k::CandumpReader reader(in);
  n2k::CandumpRecord rec;
  OwnShip own;
  own.valid = true;  // moored at the datum
  std::uint64_t next_tick = kTickUs;
  while (reader.next(rec) != n2k::CandumpReader::Result::kEnd) {
    const n2k::CanId id = n2k::parse_id(rec.frame.id);
    // What the acceptance filters pass of AIS (the other PGNs have tests of their own).
    if (!n2k::is_ais_pgn(id.pgn)) continue;
    const std::uint64_t t = reader.line_number() * kUsPerLine;
    while (t >= next_tick) {
      r.traffic.tick(next_tick, own, 0.0, r.log);
      next_tick += kTickUs;
    }
    rec.frame.timestamp_us = t;
    ++out.ais_frames;
    if (id.source == untrusted_source) ++out.ais_frames_untrusted_source;
    CommandMsg c;
    EXPECT_FALSE(r.router.route(rec.frame, t, 0.0, 0.0, c));
    out.end_us = t;
  }
  r.traffic.tick(next_tick, own, 0.0, r.log);
}

// The last report of each MMSI that the table's rules accept (ais_targets.hpp: not MMSI 0,
// not "own information", a position, a course or at rest), and the last static data.
struct Expected {
  std::map<std::uint32_t, Fields> position;
  std::map<std::uint32_t, Fields> size;
  std::map<std::uint32_t, std::set<unsigned>> sources;
};

Expected expected(const std::string& recording, std::uint8_t trusted) {
  Expected e;
  for (const auto& [pgn, r] : canboat(recording)) {
    const auto mmsi = static_cast<std::uint32_t>(std::stoul(r.f.at("UserID")));
    e.sources[mmsi].insert(r.source);
    if (r.source != trusted) continue;
    if (pgn == 129038 || pgn == 129039) {
      if (mmsi == 0 || r.f.at("AISTransceiverinformation") == "4") continue;
      if (!given(r.f, "Latitude") || !given(r.f, "Longitude")) continue;
      const bool at_rest = given(r.f, "SOG") && num(r.f, "SOG") < 0.25;
      if (!(given(r.f, "COG") && given(r.f, "SOG")) && !at_rest) continue;
      e.position[mmsi] = r.f;
    } else if ((pgn == 129794 || pgn == 129810) && given(r.f, "Length") && num(r.f, "Length") > 0) {
      e.size[mmsi] = r.f;
    }
  }
  return e;
}

void check_recording(const std::string& recording, std::uint8_t trusted, std::uint8_t untrusted,
                     std::size_t min_targets) {
  double lat = 0, lon = 0;
  ASSERT_TRUE(own_fix(std::string(USV_REAL_N2K_DIR) + "/" + recording + ".candump.log", lat, lon));
  control::GeodeticDatum datum;
  ASSERT_EQ(control::make_datum(lat * kDeg, lon * kDeg, 0, datum), control::GeodesyStatus::kOk);
  Rig r(trusted);
  r.traffic.set_datum(datum);
  Replay run;
  replay(recording, r, untrusted, run);
  const Expected want = expected(recording, trusted);
  ASSERT_GE(want.position.size(), min_targets) << recording;

  // Untrusted frames counted one by one; nothing else refused.
  EXPECT_EQ(r.diag.frames_untrusted, run.ais_frames_untrusted_source) << recording;
  EXPECT_EQ(r.traffic.diagnostics().frames, run.ais_frames - run.ais_frames_untrusted_source);
  EXPECT_EQ(r.diag.frames_rejected, 0u) << recording;
  EXPECT_EQ(r.diag.fast_packet_dropped, 0u) << recording;
  EXPECT_EQ(r.traffic.diagnostics().decode_rejected, 0u);
  EXPECT_EQ(r.diag.frames_unhandled_pgn, 0u);

  std::size_t positioned = 0, sized = 0;
  for (const AisTarget& t : r.traffic.table().slots()) {
    if (!t.used) continue;
    const std::string where = recording + " mmsi " + std::to_string(t.mmsi);
    // Heard only by the untrusted device: never tracked.
    ASSERT_TRUE(want.sources.count(t.mmsi)) << where;
    EXPECT_TRUE(want.sources.at(t.mmsi).count(trusted)) << where;
    if (t.have_position) {
      ++positioned;
      ASSERT_TRUE(want.position.count(t.mmsi)) << where;
      const Fields& f = want.position.at(t.mmsi);
      control::LocalPoint p;
      ASSERT_EQ(control::geodetic_to_local(datum, num(f, "Latitude") * kDeg,
                                           num(f, "Longitude") * kDeg, p),
                control::GeodesyStatus::kOk);
      EXPECT_NEAR(t.x_m, p.east_m, 0.02) << where;
      EXPECT_NEAR(t.y_m, p.north_m, 0.02) << where;
      EXPECT_NEAR(t.sog_mps, given(f, "COG") ? num(f, "SOG") : 0.0, 0.006) << where;
      if (given(f, "COG")) {
        EXPECT_NEAR(t.cog_rad, num(f, "COG"), 1e-4) << where;
      }
      EXPECT_EQ(t.heading_rad.has_value(), given(f, "Heading")) << where;
      if (t.heading_rad && given(f, "Heading")) {
        EXPECT_NEAR(*t.heading_rad, num(f, "Heading"), 1e-4) << where;
      }
      EXPECT_EQ(t.ais_class, f.at("MessageID") == "18" ? n2k::AisClass::kB : n2k::AisClass::kA)
          << where;
    }
    if (t.size_known) {
      ++sized;
      ASSERT_TRUE(want.size.count(t.mmsi)) << where;
      EXPECT_NEAR(t.length_m, num(want.size.at(t.mmsi), "Length"), 0.051) << where;
      EXPECT_NEAR(t.beam_m, num(want.size.at(t.mmsi), "Beam"), 0.051) << where;
    }
  }
  // The table fills (64 slots; more vessels than that on both buses) with vessels in view.
  EXPECT_GE(positioned, min_targets) << recording;
  EXPECT_GT(sized, 0u) << recording;
  // And the ranking hands the most relevant on, each with a log line when first tracked.
  EXPECT_GT(r.traffic.count(), 0u);
  EXPECT_GE(r.log.count("ais target mmsi="), 1) << recording;
  char line[kLogLineMax];
  OwnShip own;
  own.valid = true;
  ASSERT_GT(format_target(line, sizeof line, r.traffic.target(0), own, &r.traffic.decision(0)), 0);
  EXPECT_NE(std::string(line).find("mmsi=" + std::to_string(r.traffic.target(0).mmsi) + " range="),
            std::string::npos)
      << line;
  EXPECT_NE(std::string(line).find(" encounter="), std::string::npos) << line;
  std::printf(
      "[traffic real] %s: %zu targets with a position, %zu with a size, %zu ranked, "
      "%llu untrusted AIS frames, %llu stale dropped, %llu evicted\n",
      recording.c_str(), positioned, sized, r.traffic.count(),
      static_cast<unsigned long long>(r.diag.frames_untrusted),
      static_cast<unsigned long long>(r.traffic.table().diagnostics().stale_dropped),
      static_cast<unsigned long long>(r.traffic.table().diagnostics().evicted));
}

TEST(TrafficRealBus, Can01TargetsMatchCanboatAndTheNrs2IsUntrusted) {
  // The NAIS 500 (31) trusted, the NRS-2 (28) not.
  check_recording("canboat-can0-1", 31, 28, 40);
}

TEST(TrafficRealBus, SusterannaTargetsMatchCanboat) {
  // Address 0 is the AIS; nobody else sends AIS there (255: no untrusted device).
  check_recording("canboat-susteranna-actisense", 0, 255, 20);
}

TEST(TrafficRealBus, NoAisRoleTrustsNobody) {
  Rig r(31);
  r.board.sources.ais = SourceList{};
  Replay run;
  replay("canboat-can0-1", r, 31, run);
  EXPECT_GT(run.ais_frames, 1000u);
  EXPECT_EQ(r.diag.frames_untrusted, run.ais_frames);
  EXPECT_EQ(r.traffic.table().size(), 0u);
  EXPECT_EQ(r.traffic.diagnostics().frames, 0u);
}

// --scan on the can0-1 bus: every frame of the recording fed to the scan (its own position
// from the first 129025 on the bus), the report lists the AIS summary and one line per ranked
// target, each a vessel canboat decoded, at the range and bearing of its ranked position.
TEST(TrafficRealBus, ScanListsTheRankedTargets) {
  std::ifstream in(std::string(USV_REAL_N2K_DIR) + "/canboat-can0-1.candump.log");
  ASSERT_TRUE(in.good());
  n2k::CandumpReader reader(in);
  n2k::CandumpRecord rec;
  auto scan = std::make_unique<BusScan>();
  std::uint64_t t = 0;
  while (reader.next(rec) != n2k::CandumpReader::Result::kEnd) {
    t = reader.line_number() * kUsPerLine;
    (void)scan->feed(rec.frame, t);
  }
  scan->finish(t);
  scan->sort();
  LinesLogger log;
  BoardConfig board;
  (void)report_scan(*scan, board, log);
  ASSERT_TRUE(scan->own().valid);
  double lat = 0, lon = 0;
  unsigned fix_source = 0;
  ASSERT_TRUE(own_fix(std::string(USV_REAL_N2K_DIR) + "/canboat-can0-1.candump.log", lat, lon,
                      &fix_source));
  EXPECT_EQ(scan->own_fix_source(), fix_source);
  EXPECT_EQ(log.count("ais: "), 1);
  EXPECT_EQ(log.count("ranked from our position (129025 from address " +
                      std::to_string(fix_source) + ")"),
            1);
  const Traffic& tr = scan->traffic();
  ASSERT_EQ(tr.count(), Traffic::kMaxTracked);
  EXPECT_EQ(static_cast<std::size_t>(log.count("ais target mmsi=")), tr.count());
  const Expected want = expected("canboat-can0-1", 31);
  for (std::size_t i = 0; i < tr.count(); ++i) {
    const RankedTarget& k = tr.target(i);
    EXPECT_TRUE(want.position.count(k.mmsi) != 0u) << k.mmsi;
    const double range = std::hypot(static_cast<double>(k.motion.x_m) - scan->own().x_m,
                                    static_cast<double>(k.motion.y_m) - scan->own().y_m);
    char range_text[32];
    std::snprintf(range_text, sizeof range_text, " range=%.0fm ", range);
    EXPECT_EQ(log.count("ais target mmsi=" + std::to_string(k.mmsi) + range_text), 1)
        << k.mmsi << range_text;
  }
  int shown = 0;
  for (const auto& l : log.lines) {
    if (l.rfind("ais", 0) == 0 && shown++ < 4) std::printf("[traffic scan] %s\n", l.c_str());
  }
  // Ranked highest risk first.
  for (std::size_t i = 1; i < tr.count(); ++i) {
    EXPECT_GE(tr.target(i - 1).risk, tr.target(i).risk);
  }
}

}  // namespace
}  // namespace usv::fw::test::traffic_real_test
