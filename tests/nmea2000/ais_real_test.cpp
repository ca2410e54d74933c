// AIS messages as real transponders sent them (the can0-1 and susteranna-actisense
// recordings of tests/data/real-n2k: a Simrad NAIS 500 and an NRS-2 VHF/AIS on one B&G boat,
// an Actisense-logged B&G boat): every message of 129038, 129039, 129794, 129809 and 129810,
// reassembled from its fast-packet frames, decodes to the values canboat's analyzer printed
// for it (canboat-ais-decoded.txt, recorded once; see tests/data/real-n2k/PROVENANCE.md).
//
// canboat prints a lookup code it has no name for as null when it is among the top codes
// of its field (the NMEA "not available / error / reserved" rule); the comparison of those
// fields follows that rule.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <utility>

#include "canboat_fixture.hpp"
#include "real_n2k_data.hpp"
#include "usv/n2k/ais.hpp"
#include "usv/n2k/can_id.hpp"
#include "usv/n2k/candump_reader.hpp"
#include "usv/n2k/fast_packet.hpp"

namespace usv::n2k {
namespace {

using usv::test::CanboatMessage;

const usv::test::CanboatByLine& ais_fixture() {
  static const usv::test::CanboatByLine all = usv::test::canboat_by_line(
      usv::test::read_canboat_fixture(usv::test::real_n2k_path("canboat-ais-decoded.txt")));
  return all;
}

struct AisTally {
  std::uint64_t compared = 0;
  std::uint64_t not_available = 0;
  std::uint64_t mismatches = 0;
};

class Checker {
 public:
  Checker(const CanboatMessage& c, std::string where, AisTally& t)
      : c_(c), where_(std::move(where)), t_(t) {}

  const std::string* raw(const std::string& key) {
    const auto it = c_.fields.find(key);
    if (it == c_.fields.end()) {
      ADD_FAILURE() << where_ << ": fixture has no field " << key;
      return nullptr;
    }
    ++t_.compared;
    if (it->second == "-") ++t_.not_available;
    return &it->second;
  }

  // A number within half a resolution step (`lsb` 0: exact). canboat null <-> empty.
  template <typename T>
  void number(const std::string& key, const std::optional<T>& ours, double lsb) {
    const std::string* v = raw(key);
    if (v == nullptr) return;
    const bool theirs_na = *v == "-";
    bool ok = theirs_na != ours.has_value();
    if (ok && ours) {
      const double theirs = std::strtod(v->c_str(), nullptr);
      const double mine = static_cast<double>(*ours);
      ok = lsb == 0.0 ? mine == theirs : std::fabs(mine - theirs) <= 0.5 * lsb + 1e-12;
    }
    if (!ok) fail(key, *v, ours ? std::to_string(static_cast<double>(*ours)) : "n/a");
  }

  // A raw lookup code of `bits` bits: canboat prints the code, or null for an unnamed code
  // among the top ones (top two for 2-bit fields, top three for wider ones).
  void code(const std::string& key, std::optional<unsigned> ours, unsigned bits) {
    const std::string* v = raw(key);
    if (v == nullptr) return;
    const unsigned max = (1u << bits) - 1u;
    const unsigned top = bits > 2 ? 2u : 1u;
    bool ok = false;
    if (*v == "-") {
      ok = !ours || *ours + top >= max;
    } else {
      ok = ours && *ours == static_cast<unsigned>(std::stoul(*v));
    }
    if (!ok) fail(key, *v, ours ? std::to_string(*ours) : "n/a");
  }

  template <std::size_t N>
  void text(const std::string& key, const std::array<char, N>& ours) {
    const std::string* v = raw(key);
    if (v == nullptr) return;
    const std::string mine(ours.data());
    // canboat shows an empty string as null.
    const std::string theirs = *v == "-" ? std::string() : usv::test::canboat_unpercent(*v);
    if (mine != theirs) fail(key, theirs, mine);
  }

 private:
  void fail(const std::string& key, const std::string& theirs, const std::string& mine) {
    ++t_.mismatches;
    ADD_FAILURE() << where_ << " " << key << ": canboat " << theirs << ", ours " << mine;
  }

  const CanboatMessage& c_;
  std::string where_;
  AisTally& t_;
};

template <typename T>
std::optional<unsigned> opt_code(const std::optional<T>& v) {
  if (!v) return std::nullopt;
  return static_cast<unsigned>(*v);
}

std::optional<unsigned> bool_code(const std::optional<bool>& v) {
  if (!v) return std::nullopt;
  return *v ? 1u : 0u;
}

void check_dimensions(Checker& k, const AisDimensions& d) {
  k.number("Length", d.length_m, 0.1);
  k.number("Beam", d.beam_m, 0.1);
  k.number("PositionreferencefromStarboard", d.ref_from_starboard_m, 0.1);
  k.number("PositionreferencefromBow", d.ref_from_bow_m, 0.1);
}

DecodeStatus check(const FastPacketMessage& m, Checker& k, DecodeDiagnostics& diag) {
  switch (m.pgn) {
    case pgn::kAisClassAPosition:
    case pgn::kAisClassBPosition: {
      AisPositionReport r;
      const DecodeStatus s = decode(m, r, diag);
      if (s != DecodeStatus::kOk) return s;
      const bool a = m.pgn == pgn::kAisClassAPosition;
      EXPECT_EQ(r.ais_class, a ? AisClass::kA : AisClass::kB);
      k.code("MessageID", r.message_id, 6);
      k.code("RepeatIndicator", r.repeat_indicator, 2);
      k.number("UserID", std::optional<std::uint32_t>(r.mmsi), 0);
      k.number("Longitude", r.longitude_deg, 1e-7);
      k.number("Latitude", r.latitude_deg, 1e-7);
      k.code("PositionAccuracy", r.position_accuracy_high ? 1u : 0u, 1);
      k.code("RAIM", r.raim ? 1u : 0u, 1);
      k.code("TimeStamp", r.time_stamp, 6);
      k.number("COG", r.cog_rad, 1e-4);
      k.number("SOG", r.sog_mps, 0.01);
      k.code("AISTransceiverinformation", r.transceiver, 5);
      k.number("Heading", r.heading_rad, 1e-4);
      k.number("SequenceID", r.sequence_id, 0);
      if (a) {
        k.number("RateofTurn", r.rate_of_turn_radps, 3.125e-5);
        k.code("NavStatus", opt_code(r.nav_status), 4);
        k.code("SpecialManeuverIndicator", r.special_manoeuvre, 2);
      } else {
        k.code("Unittype", bool_code(r.unit_is_cs), 1);
        k.code("AISmode", bool_code(r.assigned_mode), 1);
      }
      return s;
    }
    case pgn::kAisClassAStatic: {
      AisClassAStatic r;
      const DecodeStatus s = decode(m, r, diag);
      if (s != DecodeStatus::kOk) return s;
      k.code("MessageID", r.message_id, 6);
      k.code("RepeatIndicator", r.repeat_indicator, 2);
      k.number("UserID", std::optional<std::uint32_t>(r.mmsi), 0);
      k.number("IMOnumber", r.imo_number, 0);
      k.text("Callsign", r.callsign);
      k.text("Name", r.name);
      k.code("Typeofship", opt_code(r.ship_type), 8);
      check_dimensions(k, r.dimensions);
      k.number("Draft", r.draught_m, 0.01);
      k.text("Destination", r.destination);
      k.code("AISTransceiverinformation", r.transceiver, 5);
      k.number("SequenceID", r.sequence_id, 0);
      return s;
    }
    case pgn::kAisClassBStaticA: {
      AisClassBStaticA r;
      const DecodeStatus s = decode(m, r, diag);
      if (s != DecodeStatus::kOk) return s;
      k.code("MessageID", r.message_id, 6);
      k.code("RepeatIndicator", r.repeat_indicator, 2);
      k.number("UserID", std::optional<std::uint32_t>(r.mmsi), 0);
      k.text("Name", r.name);
      k.code("AISTransceiverinformation", opt_code(r.transceiver), 5);
      k.number("SequenceID", r.sequence_id, 0);
      return s;
    }
    case pgn::kAisClassBStaticB: {
      AisClassBStaticB r;
      const DecodeStatus s = decode(m, r, diag);
      if (s != DecodeStatus::kOk) return s;
      k.code("MessageID", r.message_id, 6);
      k.code("RepeatIndicator", r.repeat_indicator, 2);
      k.number("UserID", std::optional<std::uint32_t>(r.mmsi), 0);
      k.code("Typeofship", opt_code(r.ship_type), 8);
      k.text("VendorID", r.vendor_id);
      k.text("Callsign", r.callsign);
      check_dimensions(k, r.dimensions);
      k.number("MothershipUserID", r.mothership_mmsi, 0);
      k.code("AISTransceiverinformation", opt_code(r.transceiver), 5);
      k.number("SequenceID", r.sequence_id, 0);
      return s;
    }
    default:
      ADD_FAILURE() << "PGN " << m.pgn << " not an AIS PGN";
      return DecodeStatus::kWrongPgn;
  }
}

struct ExpectedAisRecording {
  const char* name = nullptr;
  // Messages per PGN (129038, 129039, 129794, 129809, 129810), counted from the raw
  // candump text by the first frames (frame index 0) of each PGN, not by the assembler.
  std::array<std::uint64_t, 5> messages{};
};
constexpr std::array<ExpectedAisRecording, 2> kAisRecordings = {{
    {"canboat-can0-1", {445, 76, 14, 5, 4}},
    {"canboat-susteranna-actisense", {176, 39, 2, 2, 2}},
}};

std::size_t ais_index(Pgn p) {
  switch (p) {
    case pgn::kAisClassAPosition:
      return 0;
    case pgn::kAisClassBPosition:
      return 1;
    case pgn::kAisClassAStatic:
      return 2;
    case pgn::kAisClassBStaticA:
      return 3;
    default:
      return 4;
  }
}

TEST(AisRealBus, EveryAisMessageDecodesAsCanboatDecodesIt) {
  ASSERT_GT(ais_fixture().size(), 0u)
      << "fixture " << usv::test::real_n2k_path("canboat-ais-decoded.txt") << " empty";
  std::uint64_t matched = 0;
  AisTally tally;
  std::set<std::uint32_t> mmsis;
  for (const ExpectedAisRecording& e : kAisRecordings) {
    std::ifstream in(usv::test::real_n2k_path(std::string(e.name) + ".candump.log"));
    ASSERT_TRUE(in.good()) << e.name;
    CandumpReader reader(in);
    CandumpRecord rec;
    FastPacketAssembler fp(FastPacketAssembler::kMaxSlots);
    DecodeDiagnostics diag;
    std::array<std::uint64_t, 5> per_pgn{};
    while (reader.next(rec) != CandumpReader::Result::kEnd) {
      if (!is_ais_pgn(parse_id(rec.frame.id).pgn)) continue;
      // can0-1 joins two captures with overlapping and bogus timestamps (PROVENANCE.md);
      // one millisecond per line keeps the frames in the order canboat read them.
      rec.frame.timestamp_us = reader.line_number() * 1000u;
      FastPacketMessage m;
      if (fp.accept(rec.frame, m) != FastPacketStatus::kComplete) continue;
      const std::string where = std::string(e.name) + ":" + std::to_string(reader.line_number());
      const auto it = ais_fixture().find({e.name, reader.line_number()});
      if (it == ais_fixture().end()) {
        ADD_FAILURE() << where << ": PGN " << m.pgn << " message not in the canboat fixture";
        continue;
      }
      const CanboatMessage& c = it->second;
      EXPECT_EQ(c.pgn, m.pgn) << where;
      EXPECT_EQ(c.source, m.source) << where;
      ++matched;
      ++per_pgn[ais_index(m.pgn)];
      Checker k(c, where, tally);
      const DecodeStatus s = check(m, k, diag);
      EXPECT_EQ(s, DecodeStatus::kOk) << where << ": " << to_string(s);
      mmsis.insert(static_cast<std::uint32_t>(std::stoul(c.fields.at("UserID"))));
    }
    EXPECT_EQ(per_pgn, e.messages) << e.name;
    EXPECT_EQ(diag.rejected(), 0u) << e.name;
    const FastPacketDiagnostics& f = fp.diagnostics();
    EXPECT_EQ(f.out_of_order + f.sequence_mismatch + f.restarted + f.orphan + f.no_free_slot +
                  f.timed_out + f.bad_frame,
              0u)
        << e.name;
    std::cout << "[real-n2k ais] " << e.name << ": 129038=" << per_pgn[0]
              << " 129039=" << per_pgn[1] << " 129794=" << per_pgn[2] << " 129809=" << per_pgn[3]
              << " 129810=" << per_pgn[4] << "; decoded ok " << diag.ok << "\n";
  }
  EXPECT_EQ(matched, ais_fixture().size());
  EXPECT_EQ(tally.mismatches, 0u);
  std::cout << "[real-n2k ais] fields compared with canboat " << tally.compared << " ("
            << tally.not_available << " not available), " << mmsis.size() << " vessels\n";
}

}  // namespace
}  // namespace usv::n2k
