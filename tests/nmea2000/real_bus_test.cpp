// Recordings of real NMEA 2000 buses (tests/data/real-n2k, canboat's public samples):
// every line is parsed, and every frame of 127245, 127250, 127251, 127258, 129025 and
// 129026 decodes to the values canboat's analyzer printed for it (the fixture
// canboat-decoded.txt, recorded once; see tests/data/real-n2k/PROVENANCE.md). The same
// frames are also read with the test's own reference decoder and compared with canboat,
// so the fixture, the codec and the reference decoder are three independent readings.
//
// The recordings and the fixture are xz-compressed in the source tree; CMake decompresses
// them into the build tree (USV_REAL_N2K_DIR) with `xz -dc`.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "canboat_fixture.hpp"
#include "real_n2k_data.hpp"
#include "reference_decoder.hpp"
#include "usv/n2k/can_id.hpp"
#include "usv/n2k/candump_reader.hpp"
#include "usv/n2k/messages.hpp"
#include "usv/n2k/pgns.hpp"

namespace usv::n2k {
namespace {

constexpr std::array<Pgn, 6> kPgns = {pgn::kRudder,        pgn::kVesselHeading,
                                      pgn::kRateOfTurn,    pgn::kMagneticVariation,
                                      pgn::kPositionRapid, pgn::kCogSogRapid};

// Lines per recording and frames per PGN (in kPgns order), counted from the raw candump
// text with a separate script (identifier bits 8..25, PDU1 destination masked), not by
// the parser under test.
struct Expected {
  const char* name = nullptr;
  std::uint64_t lines = 0;
  std::array<std::uint64_t, kPgns.size()> frames{};
};
constexpr std::array<Expected, 7> kRecordings = {{
    {"canboat-can0-1", 49928, {763, 1788, 2382, 384, 1632, 1393}},
    {"canboat-candumpSample1-garmin", 6026, {0, 0, 0, 0, 963, 385}},
    {"canboat-furuno-130842-wide-turn", 30027, {0, 0, 6579, 0, 2852, 1665}},
    {"canboat-furuno-fap7011c-off-then-on", 469, {0, 147, 37, 3, 19, 19}},
    {"canboat-susteranna-actisense", 19634, {394, 941, 1255, 161, 936, 564}},
    {"canboat-susteranna2020", 7124, {177, 396, 536, 61, 244, 172}},
    {"canboat-ydnu02-raymarine-ev1", 28428, {7864, 2620, 2620, 0, 0, 0}},
}};

std::size_t pgn_index(Pgn p) {
  for (std::size_t i = 0; i < kPgns.size(); ++i) {
    if (kPgns[i] == p) return i;
  }
  return kPgns.size();
}

// One canboat-decoded frame: its PGN, source and fields as printed ('-' = n/a).
using CanboatFrame = usv::test::CanboatMessage;

const usv::test::CanboatByLine& fixture() {
  static const usv::test::CanboatByLine all = usv::test::canboat_by_line(
      usv::test::read_canboat_fixture(usv::test::real_n2k_path("canboat-decoded.txt")));
  return all;
}

// canboat's value of `key` (empty = not available). A missing key is a test error.
std::optional<double> canboat_value(const CanboatFrame& c, const std::string& key) {
  const auto it = c.fields.find(key);
  if (it == c.fields.end()) {
    ADD_FAILURE() << "fixture has no field " << key;
    return std::nullopt;
  }
  if (it->second == "-") return std::nullopt;
  return std::strtod(it->second.c_str(), nullptr);
}

// Counts of the comparisons made and of what they found, for the report.
struct Tally {
  std::uint64_t fields_compared = 0;
  std::uint64_t fields_na = 0;
  std::uint64_t mismatches = 0;
};

// `lsb` = the field's resolution (0 for integers and enumerations: exact). Scaled fields
// agree within half a resolution step: canboat prints rounded decimals.
template <typename T>
void compare(const CanboatFrame& c, const std::string& key, const std::optional<T>& ours,
             double lsb, const std::string& where, Tally& t) {
  const std::optional<double> theirs = canboat_value(c, key);
  ++t.fields_compared;
  if (!theirs) ++t.fields_na;
  bool ok = theirs.has_value() == ours.has_value();
  if (ok && theirs) {
    const double v = static_cast<double>(*ours);
    ok = lsb == 0.0 ? v == *theirs : std::fabs(v - *theirs) <= 0.5 * lsb;
  }
  if (!ok) {
    ++t.mismatches;
    ADD_FAILURE() << where << " " << key << ": canboat "
                  << (theirs ? std::to_string(*theirs) : std::string("n/a")) << ", ours "
                  << (ours ? std::to_string(static_cast<double>(*ours)) : std::string("n/a"));
  }
}

template <typename E>
std::optional<unsigned> code_of(const std::optional<E>& e) {
  if (!e) return std::nullopt;
  return static_cast<unsigned>(*e);
}

// The project codec against canboat. Returns the decode status.
DecodeStatus check_codec(const hal::CanFrame& f, const CanboatFrame& c, const std::string& where,
                         DecodeDiagnostics& diag, Tally& t, std::uint64_t& empty_headings) {
  DecodeStatus s = DecodeStatus::kWrongPgn;
  switch (c.pgn) {
    case pgn::kVesselHeading: {
      VesselHeading m;
      s = decode(f, m, diag);
      if (s != DecodeStatus::kOk) break;
      compare(c, "SID", m.sid, 0, where, t);
      compare(c, "Heading", m.heading_rad, 1e-4, where, t);
      compare(c, "Deviation", m.deviation_rad, 1e-4, where, t);
      compare(c, "Variation", m.variation_rad, 1e-4, where, t);
      compare(c, "Reference", code_of(m.reference), 0, where, t);
      if (!m.heading_rad) ++empty_headings;
      break;
    }
    case pgn::kRateOfTurn: {
      RateOfTurn m;
      s = decode(f, m, diag);
      if (s != DecodeStatus::kOk) break;
      compare(c, "SID", m.sid, 0, where, t);
      compare(c, "Rate", m.rate_radps, 3.125e-8, where, t);
      break;
    }
    case pgn::kMagneticVariation: {
      MagneticVariation m;
      s = decode(f, m, diag);
      if (s != DecodeStatus::kOk) break;
      compare(c, "SID", m.sid, 0, where, t);
      compare(c, "Source", code_of(m.source), 0, where, t);
      compare(c, "Ageofservice", m.age_of_service_days, 0, where, t);
      compare(c, "Variation", m.variation_rad, 1e-4, where, t);
      break;
    }
    case pgn::kRudder: {
      Rudder m;
      s = decode(f, m, diag);
      if (s != DecodeStatus::kOk) break;
      compare(c, "Instance", m.instance, 0, where, t);
      compare(c, "DirectionOrder", code_of(m.direction_order), 0, where, t);
      compare(c, "AngleOrder", m.angle_order_rad, 1e-4, where, t);
      compare(c, "Position", m.position_rad, 1e-4, where, t);
      break;
    }
    case pgn::kPositionRapid: {
      PositionRapid m;
      s = decode(f, m, diag);
      if (s != DecodeStatus::kOk) break;
      compare(c, "Latitude", m.latitude_deg, 1e-7, where, t);
      compare(c, "Longitude", m.longitude_deg, 1e-7, where, t);
      break;
    }
    case pgn::kCogSogRapid: {
      CogSogRapid m;
      s = decode(f, m, diag);
      if (s != DecodeStatus::kOk) break;
      compare(c, "SID", m.sid, 0, where, t);
      compare(c, "COGReference", code_of(m.cog_reference), 0, where, t);
      compare(c, "COG", m.cog_rad, 1e-4, where, t);
      compare(c, "SOG", m.sog_mps, 0.01, where, t);
      break;
    }
    default:
      ADD_FAILURE() << where << ": fixture PGN " << c.pgn << " not handled";
  }
  return s;
}

// The test's reference decoder against canboat: raw field, "not available" = the top
// code, physical = raw * resolution.
void check_reference(const hal::CanFrame& f, const CanboatFrame& c, const std::string& where,
                     Tally& t) {
  static const std::map<Pgn, std::vector<std::pair<const char*, const char*>>> names = {
      {pgn::kVesselHeading,
       {{"SID", "sid"},
        {"Heading", "heading"},
        {"Deviation", "deviation"},
        {"Variation", "variation"},
        {"Reference", "reference"}}},
      {pgn::kRateOfTurn, {{"SID", "sid"}, {"Rate", "rate"}}},
      {pgn::kMagneticVariation,
       {{"SID", "sid"}, {"Source", "source"}, {"Ageofservice", "age"}, {"Variation", "variation"}}},
      {pgn::kRudder,
       {{"Instance", "instance"},
        {"DirectionOrder", "direction"},
        {"AngleOrder", "angle_order"},
        {"Position", "position"}}},
      {pgn::kPositionRapid, {{"Latitude", "latitude"}, {"Longitude", "longitude"}}},
      {pgn::kCogSogRapid,
       {{"SID", "sid"}, {"COGReference", "reference"}, {"COG", "cog"}, {"SOG", "sog"}}},
  };
  const ref::Layout& l = ref::layout(c.pgn);
  ASSERT_EQ(l.pgn, c.pgn) << "reference decoder has no layout for " << c.pgn;
  for (const auto& [key, name] : names.at(c.pgn)) {
    const ref::Field& fd = ref::get(l, name);
    const std::uint64_t raw = ref::raw(f.data.data(), f.len, fd.off, fd.len);
    std::optional<double> v;
    if (raw != ref::not_available(fd)) {
      v = static_cast<double>(ref::field(fd, f.data.data(), f.len)) * fd.resolution;
    }
    compare(c, key, v, fd.resolution == 1 ? 0.0 : fd.resolution, where + " (reference)", t);
  }
}

struct RecordingResult {
  std::uint64_t lines = 0;
  std::uint64_t frames = 0;
  std::uint64_t non_frames = 0;
  std::array<std::uint64_t, kPgns.size()> per_pgn{};
  std::uint64_t empty_headings = 0;
  std::uint64_t in_fixture = 0;  // frames found in the canboat fixture
  Tally codec;
  Tally reference;
  DecodeDiagnostics diag;
};

RecordingResult run(const Expected& e) {
  RecordingResult r;
  std::ifstream in(usv::test::real_n2k_path(std::string(e.name) + ".candump.log"));
  EXPECT_TRUE(in.good()) << "cannot open "
                         << usv::test::real_n2k_path(std::string(e.name) + ".candump.log");
  CandumpReader reader(in);
  CandumpRecord rec;
  for (;;) {
    const CandumpReader::Result res = reader.next(rec);
    if (res == CandumpReader::Result::kEnd) break;
    if (res == CandumpReader::Result::kRejected) {
      ADD_FAILURE() << e.name << ":" << reader.line_number()
                    << " rejected: " << to_string(reader.last_status());
      continue;
    }
    ++r.frames;
    const std::uint64_t at = reader.line_number();
    const Pgn p = parse_id(rec.frame.id).pgn;
    const std::size_t k = pgn_index(p);
    if (k == kPgns.size()) continue;
    ++r.per_pgn[k];
    const std::string where = std::string(e.name) + ":" + std::to_string(at);
    const auto it = fixture().find({e.name, at});
    if (it == fixture().end()) {
      ADD_FAILURE() << where << ": PGN " << p << " frame missing from the canboat fixture";
      continue;
    }
    const CanboatFrame& c = it->second;
    ++r.in_fixture;
    EXPECT_EQ(c.pgn, p) << where;
    EXPECT_EQ(c.source, parse_id(rec.frame.id).source) << where;
    const DecodeStatus s = check_codec(rec.frame, c, where, r.diag, r.codec, r.empty_headings);
    EXPECT_EQ(s, DecodeStatus::kOk) << where << ": " << to_string(s);
    check_reference(rec.frame, c, where, r.reference);
  }
  r.lines = reader.stats().lines;
  r.non_frames = reader.stats().skipped;
  EXPECT_EQ(reader.stats().rejected, 0u) << e.name;
  return r;
}

TEST(RealBus, EveryRecordingParsesAndDecodesAsCanboatDoes) {
  ASSERT_GT(fixture().size(), 0u) << "fixture " << usv::test::real_n2k_path("canboat-decoded.txt")
                                  << " empty";
  std::array<std::uint64_t, kPgns.size()> totals{};
  std::uint64_t empty_headings = 0;
  std::uint64_t compared = 0;
  std::uint64_t compared_na = 0;
  std::uint64_t in_fixture = 0;
  for (const Expected& e : kRecordings) {
    const RecordingResult r = run(e);
    // No line lost: every line is a frame or a skipped non-frame line.
    EXPECT_EQ(r.lines, e.lines) << e.name;
    EXPECT_EQ(r.frames + r.non_frames, r.lines) << e.name;
    for (std::size_t k = 0; k < kPgns.size(); ++k) {
      EXPECT_EQ(r.per_pgn[k], e.frames[k]) << e.name << " PGN " << kPgns[k];
      totals[k] += r.per_pgn[k];
    }
    EXPECT_EQ(r.diag.rejected(), 0u) << e.name;
    EXPECT_EQ(r.codec.mismatches, 0u) << e.name;
    EXPECT_EQ(r.reference.mismatches, 0u) << e.name;
    empty_headings += r.empty_headings;
    in_fixture += r.in_fixture;
    compared += r.codec.fields_compared;
    compared_na += r.codec.fields_na;
    std::cout << "[real-n2k] " << e.name << ": " << r.lines << " lines, " << r.frames << " frames, "
              << r.non_frames << " non-frame lines;";
    for (std::size_t k = 0; k < kPgns.size(); ++k)
      std::cout << " " << kPgns[k] << "=" << r.per_pgn[k];
    std::cout << "; decoded ok " << r.diag.ok << ", rejected " << r.diag.rejected()
              << "; 127250 without heading " << r.empty_headings << "\n";
  }
  std::cout << "[real-n2k] total:";
  for (std::size_t k = 0; k < kPgns.size(); ++k) std::cout << " " << kPgns[k] << "=" << totals[k];
  std::cout << "; fields compared with canboat " << compared << " (" << compared_na
            << " not available); 127250 without heading " << empty_headings << "\n";
  // Every fixture line belongs to a frame that was read (lines are unique keys).
  EXPECT_EQ(in_fixture, fixture().size());
  EXPECT_EQ(fixture().size(),
            totals[0] + totals[1] + totals[2] + totals[3] + totals[4] + totals[5]);
  // None of these buses has a device sending 127250 without a heading (checked against
  // canboat: no fixture line has Heading=-); the synthetic case below covers it.
  EXPECT_EQ(empty_headings, 0u);
}

// A device that sends 127250 with the heading "not available" (some VHF radios and
// displays do): a recorded Raymarine EV-1 frame with its heading bytes set to 0xFFFF
// decodes to an empty heading, and the rest of the frame as recorded.
TEST(RealBus, HeadingNotAvailableDecodesToEmpty) {
  hal::CanFrame f;
  f.id = 0x09F112CC;  // prio 2, 127250, source 204 (the EV-1 in the ydnu02 recording)
  f.extended = true;
  f.len = 8;
  f.data = {0xFF, 0xFF, 0xFF, 0xFF, 0x7F, 0xFF, 0x7F, 0xFD};
  VesselHeading m;
  DecodeDiagnostics d;
  ASSERT_EQ(decode(f, m, d), DecodeStatus::kOk);
  EXPECT_FALSE(m.heading_rad.has_value());
  EXPECT_FALSE(m.deviation_rad.has_value());
  EXPECT_FALSE(m.variation_rad.has_value());
  EXPECT_EQ(m.reference, DirectionReference::kMagnetic);
  EXPECT_EQ(d.ok, 1u);
}

// Reference "error" (2) refuses the frame: counted as error-indicated, not decoded.
TEST(RealBus, HeadingReferenceErrorIsRefusedAndCounted) {
  hal::CanFrame f;
  f.id = 0x09F112CC;
  f.extended = true;
  f.len = 8;
  f.data = {0xFF, 0x9A, 0xED, 0xFF, 0x7F, 0xFF, 0x7F, 0xFE};  // heading 6.0826 rad, ref 2
  VesselHeading m;
  DecodeDiagnostics d;
  EXPECT_EQ(decode(f, m, d), DecodeStatus::kErrorIndicated);
  EXPECT_EQ(d.error_indicated, 1u);
  EXPECT_EQ(d.ok, 0u);
}

}  // namespace
}  // namespace usv::n2k
