// The simulator's AIS transponder. Its encoders round-trip through the project's decoders
// (usv/n2k/ais.hpp); its output for the ais-traffic.toml fixture scenario is regenerated
// here and must equal the frames recorded in ais-traffic.candump.log, whose decode by
// canboat's analyzer (ais-traffic-canboat.txt, recorded once by
// data/make_ais_traffic_fixture.sh) must carry what the scenario says of each vessel: so
// a third-party decoder reads the simulator's AIS as the scenario means it. The reporting
// times are checked against the ITU-R M.1371 intervals worked out by hand for the fixture.
#include "usv/n2k/ais.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "usv/control/angles.hpp"
#include "usv/control/geodesy.hpp"
#include "usv/n2k/can_id.hpp"
#include "usv/n2k/fast_packet.hpp"
#include "usv/n2k/messages.hpp"
#include "usv/sim/ais_transponder.hpp"
#include "usv/sim/runner.hpp"
#include "usv/sim/scenario.hpp"
#include "usv/sim/traffic.hpp"

namespace usv::sim {
namespace {

using control::deg_to_rad;

std::string data(const std::string& f) { return std::string(USV_SIM_TEST_DATA_DIR) + "/" + f; }

n2k::FastPacketMessage reassemble(const hal::CanFrame* frames, std::size_t n) {
  n2k::FastPacketAssembler fp(1);
  n2k::FastPacketMessage m;
  for (std::size_t i = 0; i < n; ++i) {
    const n2k::FastPacketStatus s = fp.accept(frames[i], m);
    EXPECT_EQ(s,
              i + 1 == n ? n2k::FastPacketStatus::kComplete : n2k::FastPacketStatus::kInProgress);
  }
  return m;
}

template <std::size_t N>
n2k::FastPacketMessage as_message(n2k::Pgn pgn, const std::array<std::uint8_t, N>& payload,
                                  std::size_t len) {
  std::array<hal::CanFrame, 32> frames{};
  std::size_t n = 0;
  EXPECT_EQ(n2k::split_fast_packet(pgn, 4, 60, n2k::kGlobalAddress, 3, payload.data(), len,
                                   frames.data(), frames.size(), n),
            n2k::EncodeStatus::kOk);
  return reassemble(frames.data(), n);
}

TEST(AisEncoders, PositionReportsRoundTrip) {
  AisPositionFix p;
  p.mmsi = 999999999;
  p.latitude_deg = -33.0272951;
  p.longitude_deg = -71.6257190;
  p.cog_rad = deg_to_rad(359.99);
  p.sog_mps = 12.34;
  p.heading_rad = deg_to_rad(0.01);
  p.utc_second = 42;
  p.nav_status = TrafficNavStatus::kAtAnchor;
  std::array<std::uint8_t, 32> buf{};
  for (const bool class_a : {true, false}) {
    const std::size_t len =
        class_a ? encode_class_a_position(p, buf) : encode_class_b_position(p, buf);
    ASSERT_EQ(len, class_a ? 28u : 27u);
    const n2k::FastPacketMessage m =
        as_message(class_a ? n2k::pgn::kAisClassAPosition : n2k::pgn::kAisClassBPosition, buf, len);
    n2k::AisPositionReport r;
    n2k::DecodeDiagnostics d;
    ASSERT_EQ(n2k::decode(m, r, d), n2k::DecodeStatus::kOk);
    EXPECT_EQ(r.ais_class, class_a ? n2k::AisClass::kA : n2k::AisClass::kB);
    EXPECT_EQ(r.message_id, class_a ? 1 : 18);
    EXPECT_EQ(r.repeat_indicator, 0);
    EXPECT_EQ(r.mmsi, 999999999u);
    ASSERT_TRUE(r.latitude_deg && r.longitude_deg && r.cog_rad && r.sog_mps && r.heading_rad);
    EXPECT_NEAR(*r.latitude_deg, p.latitude_deg, 0.5e-7);
    EXPECT_NEAR(*r.longitude_deg, p.longitude_deg, 0.5e-7);
    EXPECT_NEAR(*r.cog_rad, p.cog_rad, 0.5e-4);
    EXPECT_NEAR(*r.sog_mps, 12.34, 0.005);
    EXPECT_NEAR(*r.heading_rad, p.heading_rad, 0.5e-4);
    EXPECT_EQ(r.time_stamp, 42);
    EXPECT_TRUE(r.position_accuracy_high);
    ASSERT_TRUE(r.sequence_id.has_value() == false);
    if (class_a) {
      ASSERT_TRUE(r.rate_of_turn_radps.has_value());
      EXPECT_EQ(*r.rate_of_turn_radps, 0.0);
      ASSERT_TRUE(r.nav_status.has_value());
      EXPECT_EQ(*r.nav_status, n2k::AisNavStatus::kAtAnchor);
    } else {
      ASSERT_TRUE(r.unit_is_cs.has_value());
      EXPECT_TRUE(*r.unit_is_cs);
      EXPECT_FALSE(r.nav_status.has_value());
    }
  }
  // A course that rounds to 2*pi goes out as 0, not as 360 = "not available".
  p.cog_rad = 2.0 * 3.14159265358979323846 - 1e-6;
  ASSERT_EQ(encode_class_a_position(p, buf), 28u);
  n2k::AisPositionReport r;
  n2k::DecodeDiagnostics d;
  ASSERT_EQ(n2k::decode(as_message(n2k::pgn::kAisClassAPosition, buf, 28), r, d),
            n2k::DecodeStatus::kOk);
  ASSERT_TRUE(r.cog_rad.has_value());
  EXPECT_EQ(*r.cog_rad, 0.0);
}

TEST(AisEncoders, RefuseWhatDoesNotFit) {
  AisPositionFix p;
  p.mmsi = 257000001;
  std::array<std::uint8_t, 32> buf{};
  EXPECT_EQ(encode_class_a_position(p, buf), 28u);
  p.mmsi = 0;
  EXPECT_EQ(encode_class_a_position(p, buf), 0u);
  p.mmsi = 1000000000;
  EXPECT_EQ(encode_class_b_position(p, buf), 0u);
  p.mmsi = 257000001;
  p.latitude_deg = 90.5;
  EXPECT_EQ(encode_class_a_position(p, buf), 0u);
  p.latitude_deg = 0.0;
  p.longitude_deg = std::nan("");
  EXPECT_EQ(encode_class_b_position(p, buf), 0u);
  TrafficSpec v;
  v.mmsi = 257000001;
  v.length_m = 7000.0;  // beyond the 6553.2 m of the field
  v.beam_m = 3.0;
  std::array<std::uint8_t, 80> sa{};
  EXPECT_EQ(encode_class_a_static(v, sa), 0u);
  std::array<std::uint8_t, 40> sb{};
  EXPECT_EQ(encode_class_b_static_b(v, sb), 0u);
  v.length_m = 8.0;
  v.name = std::string(21, 'X');
  EXPECT_EQ(encode_class_a_static(v, sa), 0u);
  std::array<std::uint8_t, 32> s24a{};
  EXPECT_EQ(encode_class_b_static_a(v, s24a), 0u);
}

TEST(AisEncoders, StaticDataRoundTrip) {
  TrafficSpec v;
  v.mmsi = 725000001;
  v.name = "ABCDEFGHIJKLMNOPQRST";  // all 20 characters
  v.length_m = 120.5;
  v.beam_m = 18.2;
  std::array<std::uint8_t, 80> a{};
  ASSERT_EQ(encode_class_a_static(v, a), 76u);
  n2k::DecodeDiagnostics d;
  n2k::AisClassAStatic s;
  ASSERT_EQ(n2k::decode(as_message(n2k::pgn::kAisClassAStatic, a, 76), s, d),
            n2k::DecodeStatus::kOk);
  EXPECT_EQ(s.message_id, 5);
  EXPECT_EQ(s.mmsi, 725000001u);
  EXPECT_EQ(std::string(s.name.data()), v.name);
  EXPECT_EQ(std::string(s.callsign.data()), "");
  EXPECT_EQ(std::string(s.destination.data()), "");
  EXPECT_FALSE(s.imo_number.has_value());
  EXPECT_FALSE(s.draught_m.has_value());
  ASSERT_TRUE(s.dimensions.length_m && s.dimensions.beam_m);
  EXPECT_NEAR(*s.dimensions.length_m, 120.5, 0.05);
  EXPECT_NEAR(*s.dimensions.beam_m, 18.2, 0.05);
  ASSERT_TRUE(s.dimensions.ref_from_bow_m && s.dimensions.ref_from_starboard_m);
  EXPECT_NEAR(*s.dimensions.ref_from_bow_m, 60.25, 0.051);  // the reference is the centre
  EXPECT_NEAR(*s.dimensions.ref_from_starboard_m, 9.1, 0.051);

  v.name = "YACHT-3";
  v.length_m = 12.3;
  v.beam_m = 4.1;
  std::array<std::uint8_t, 32> ba{};
  ASSERT_EQ(encode_class_b_static_a(v, ba), 27u);
  n2k::AisClassBStaticA sa;
  ASSERT_EQ(n2k::decode(as_message(n2k::pgn::kAisClassBStaticA, ba, 27), sa, d),
            n2k::DecodeStatus::kOk);
  EXPECT_EQ(sa.message_id, 24);
  EXPECT_EQ(sa.mmsi, 725000001u);
  EXPECT_EQ(std::string(sa.name.data()), "YACHT-3");
  std::array<std::uint8_t, 40> bb{};
  ASSERT_EQ(encode_class_b_static_b(v, bb), 35u);
  n2k::AisClassBStaticB sb;
  ASSERT_EQ(n2k::decode(as_message(n2k::pgn::kAisClassBStaticB, bb, 35), sb, d),
            n2k::DecodeStatus::kOk);
  EXPECT_EQ(sb.message_id, 24);
  EXPECT_EQ(std::string(sb.vendor_id.data()), "USVSIM");
  ASSERT_TRUE(sb.dimensions.length_m && sb.dimensions.beam_m);
  EXPECT_NEAR(*sb.dimensions.length_m, 12.3, 0.05);
  EXPECT_NEAR(*sb.dimensions.beam_m, 4.1, 0.05);
  EXPECT_FALSE(sb.mothership_mmsi.has_value());
}

// --- the fixture scenario -----------------------------------------------------------

struct Sent {
  std::uint64_t t_us = 0;
  n2k::FastPacketMessage msg;
};

struct FixtureRun {
  Scenario sc;
  std::vector<std::string> lines;  // candump lines of every AIS frame
  std::vector<Sent> messages;
};

// The transponder driven as the lock-step runner drives it: at t = 0 and after every
// 10 ms integration step up to the scenario's duration.
const FixtureRun& fixture_run() {
  static const FixtureRun run = [] {
    FixtureRun r;
    ScenarioError err;
    EXPECT_EQ(load_scenario(data("ais-traffic.toml"), r.sc, err), ScenarioStatus::kOk)
        << err.message;
    AisTransponder ais(r.sc.traffic, r.sc.route, 60, 2046);
    n2k::FastPacketAssembler fp(4);
    const auto end_us = static_cast<std::uint64_t>(std::llround(r.sc.duration_s * 1e6));
    for (std::uint64_t t = 0; t <= end_us; t += 10000) {
      std::array<hal::CanFrame, kAisMaxFramesPerStep> out{};
      const std::size_t n = ais.due(t, out);
      for (std::size_t i = 0; i < n; ++i) {
        r.lines.push_back(candump_line(out[i], t, "sim0"));
        hal::CanFrame f = out[i];
        f.timestamp_us = t;
        n2k::FastPacketMessage m;
        if (fp.accept(f, m) == n2k::FastPacketStatus::kComplete) r.messages.push_back({t, m});
      }
    }
    EXPECT_EQ(ais.encode_failures, 0u);
    EXPECT_EQ(ais.messages_sent, r.messages.size());
    return r;
  }();
  return run;
}

TEST(AisTransponderOutput, OutputEqualsTheRecordedFrames) {
  const FixtureRun& r = fixture_run();
  std::ifstream in(data("ais-traffic.candump.log"));
  ASSERT_TRUE(in.good());
  std::vector<std::string> recorded;
  for (std::string l; std::getline(in, l);) recorded.push_back(l);
  ASSERT_EQ(r.lines.size(), recorded.size())
      << "the encoders changed: re-record with tests/sim_host/data/make_ais_traffic_fixture.sh";
  for (std::size_t i = 0; i < recorded.size(); ++i) {
    EXPECT_EQ(r.lines[i], recorded[i]) << "line " << i + 1;
  }
}

// What the scenario says of a vessel at time t, in the units the decoders give.
struct Expected {
  const TrafficSpec* v = nullptr;
  double lat_deg = 0.0, lon_deg = 0.0, cog_rad = 0.0, sog_mps = 0.0;
};

Expected expected(const Scenario& sc, std::uint32_t mmsi, std::uint64_t t_us) {
  Expected e;
  for (const TrafficSpec& v : sc.traffic) {
    if (v.mmsi == mmsi) e.v = &v;
  }
  if (e.v == nullptr) return e;
  const TrafficState s = traffic_state(*e.v, static_cast<double>(t_us) * 1e-6);
  control::GeodeticDatum datum;
  EXPECT_EQ(control::make_datum(deg_to_rad(sc.route.datum_lat_deg),
                                deg_to_rad(sc.route.datum_lon_deg), 0.0, datum),
            control::GeodesyStatus::kOk);
  control::GeodeticPoint g;
  EXPECT_EQ(control::local_to_geodetic(datum, s.x_m, s.y_m, g), control::GeodesyStatus::kOk);
  e.lat_deg = control::rad_to_deg(g.lat_rad);
  e.lon_deg = control::rad_to_deg(g.lon_rad);
  // A flat-earth check of the geodesy on the way (metres per degree at this latitude
  // within 0.5 %): the position is where the scenario put the vessel.
  const double m_per_deg_lat = 110574.0 + 1110.0 * std::pow(std::sin(g.lat_rad), 2);
  EXPECT_NEAR((e.lat_deg - sc.route.datum_lat_deg) * m_per_deg_lat, s.y_m,
              0.005 * std::fabs(s.y_m) + 0.5);
  EXPECT_NEAR((e.lon_deg - sc.route.datum_lon_deg) * 111320.0 * std::cos(g.lat_rad), s.x_m,
              0.005 * std::fabs(s.x_m) + 0.5);
  e.cog_rad = s.course_rad;
  e.sog_mps = s.speed_mps;
  return e;
}

TEST(AisTransponderOutput, MessagesCarryTheScenario) {
  const FixtureRun& r = fixture_run();
  n2k::DecodeDiagnostics d;
  for (const Sent& s : r.messages) {
    EXPECT_EQ(s.msg.source, 60);
    switch (s.msg.pgn) {
      case n2k::pgn::kAisClassAPosition:
      case n2k::pgn::kAisClassBPosition: {
        n2k::AisPositionReport p;
        ASSERT_EQ(n2k::decode(s.msg, p, d), n2k::DecodeStatus::kOk);
        const Expected e = expected(r.sc, p.mmsi, s.t_us);
        ASSERT_NE(e.v, nullptr) << p.mmsi;
        EXPECT_TRUE(e.v->ais);
        EXPECT_EQ(p.ais_class == n2k::AisClass::kA, e.v->ais_class == AisClassSpec::kA);
        EXPECT_NEAR(*p.latitude_deg, e.lat_deg, 0.51e-7);
        EXPECT_NEAR(*p.longitude_deg, e.lon_deg, 0.51e-7);
        EXPECT_NEAR(control::wrap_pi(*p.cog_rad - e.cog_rad), 0.0, 0.51e-4);
        EXPECT_NEAR(control::wrap_pi(*p.heading_rad - e.cog_rad), 0.0, 0.51e-4);
        EXPECT_NEAR(*p.sog_mps, e.sog_mps, 0.0051);
        EXPECT_EQ(p.time_stamp, (s.t_us / 1000000u) % 60u);
        if (p.ais_class == n2k::AisClass::kA) {
          EXPECT_EQ(*p.nav_status, e.v->nav_status == TrafficNavStatus::kAtAnchor
                                       ? n2k::AisNavStatus::kAtAnchor
                                       : n2k::AisNavStatus::kUnderWayUsingEngine);
        }
        break;
      }
      case n2k::pgn::kAisClassAStatic: {
        n2k::AisClassAStatic a;
        ASSERT_EQ(n2k::decode(s.msg, a, d), n2k::DecodeStatus::kOk);
        const Expected e = expected(r.sc, a.mmsi, s.t_us);
        ASSERT_NE(e.v, nullptr);
        EXPECT_EQ(std::string(a.name.data()), e.v->name);
        EXPECT_NEAR(*a.dimensions.length_m, e.v->length_m, 0.05);
        EXPECT_NEAR(*a.dimensions.beam_m, e.v->beam_m, 0.05);
        break;
      }
      case n2k::pgn::kAisClassBStaticA: {
        n2k::AisClassBStaticA a;
        ASSERT_EQ(n2k::decode(s.msg, a, d), n2k::DecodeStatus::kOk);
        const Expected e = expected(r.sc, a.mmsi, s.t_us);
        ASSERT_NE(e.v, nullptr);
        EXPECT_EQ(std::string(a.name.data()), e.v->name);
        break;
      }
      case n2k::pgn::kAisClassBStaticB: {
        n2k::AisClassBStaticB b;
        ASSERT_EQ(n2k::decode(s.msg, b, d), n2k::DecodeStatus::kOk);
        const Expected e = expected(r.sc, b.mmsi, s.t_us);
        ASSERT_NE(e.v, nullptr);
        EXPECT_NEAR(*b.dimensions.length_m, e.v->length_m, 0.05);
        EXPECT_NEAR(*b.dimensions.beam_m, e.v->beam_m, 0.05);
        break;
      }
      default:
        ADD_FAILURE() << "unexpected PGN " << s.msg.pgn;
    }
  }
}

// Times (s) of one vessel's messages of one PGN.
std::vector<double> times(const FixtureRun& r, n2k::Pgn pgn, std::uint32_t mmsi) {
  std::vector<double> out;
  n2k::DecodeDiagnostics d;
  for (const Sent& s : r.messages) {
    if (s.msg.pgn != pgn) continue;
    std::uint32_t m = 0;
    for (unsigned i = 0; i < 4; ++i) m |= static_cast<std::uint32_t>(s.msg.data[1 + i]) << (8 * i);
    if (m == mmsi) out.push_back(static_cast<double>(s.t_us) * 1e-6);
  }
  return out;
}

TEST(AisTransponderOutput, ReportsAtTheRatesOfM1371) {
  const FixtureRun& r = fixture_run();
  // CARGO ONE, class A under way at 9.7 kn: every 10 s; for 30 s after its course change at
  // t = 20 s ("changing course") every 3 1/3 s. Each interval is the nominal one plus at
  // most the wait for a free slot (10 ms steps, one message each).
  const std::vector<double> a = times(r, n2k::pgn::kAisClassAPosition, 725000001);
  ASSERT_GE(a.size(), 2u);
  EXPECT_LT(a.front(), 0.1);
  std::size_t turning = 0;
  for (std::size_t i = 1; i < a.size(); ++i) {
    const bool turn = a[i - 1] >= 20.0 && a[i - 1] < 50.0;
    turning += turn ? 1u : 0u;
    const double nominal = turn ? 10.0 / 3.0 : 10.0;
    EXPECT_GE(a[i] - a[i - 1], nominal - 1e-9) << "report " << i;
    EXPECT_LE(a[i] - a[i - 1], nominal + 0.05) << "report " << i;
  }
  EXPECT_EQ(turning, 9u);  // 20.0 .. 50.0 s at 3 1/3 s
  // AT ANCHOR, class A at anchor and still: every 3 min, so once in 70 s.
  EXPECT_EQ(times(r, n2k::pgn::kAisClassAPosition, 725000002).size(), 1u);
  // YACHT-3, class B at 5.8 kn: every 30 s.
  const std::vector<double> b = times(r, n2k::pgn::kAisClassBPosition, 725000003);
  ASSERT_EQ(b.size(), 3u);
  EXPECT_NEAR(b[1] - b[0], 30.0, 0.05);
  EXPECT_NEAR(b[2] - b[1], 30.0, 0.05);
  // SLOW B, class B at 1 kn: every 3 min.
  EXPECT_EQ(times(r, n2k::pgn::kAisClassBPosition, 725000004).size(), 1u);
  // DARK has no transponder: nothing from it.
  for (n2k::Pgn p :
       {n2k::pgn::kAisClassAPosition, n2k::pgn::kAisClassBPosition, n2k::pgn::kAisClassAStatic}) {
    EXPECT_TRUE(times(r, p, 725000005).empty());
  }
  // Static data once at the start (every 6 min), before the vessel's first position, and
  // class B part B right after part A.
  for (std::uint32_t m : {725000001u, 725000002u}) {
    const auto s = times(r, n2k::pgn::kAisClassAStatic, m);
    ASSERT_EQ(s.size(), 1u);
    EXPECT_LT(s[0], times(r, n2k::pgn::kAisClassAPosition, m).front());
  }
  for (std::uint32_t m : {725000003u, 725000004u}) {
    const auto sa = times(r, n2k::pgn::kAisClassBStaticA, m);
    const auto sb = times(r, n2k::pgn::kAisClassBStaticB, m);
    ASSERT_EQ(sa.size(), 1u);
    ASSERT_EQ(sb.size(), 1u);
    EXPECT_NEAR(sb[0] - sa[0], 0.01, 1e-9);
    EXPECT_LT(sb[0], times(r, n2k::pgn::kAisClassBPosition, m).front());
  }
}

// --- canboat's reading of the recorded frames -----------------------------------------

struct CanboatLine {
  std::uint64_t line = 0;  // candump line of the message's last frame
  n2k::Pgn pgn = 0;
  unsigned source = 0;
  std::map<std::string, std::string> f;
};

std::string unpercent(const std::string& s) {
  if (s == "%" || s == "-") return "";
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '%' && i + 2 < s.size() + 0) {
      out += static_cast<char>(std::stoi(s.substr(i + 1, 2), nullptr, 16));
      i += 2;
    } else {
      out += s[i];
    }
  }
  return out;
}

double num(const CanboatLine& c, const std::string& k) {
  const auto it = c.f.find(k);
  EXPECT_NE(it, c.f.end()) << k;
  if (it == c.f.end() || it->second == "-") return std::nan("");
  return std::strtod(it->second.c_str(), nullptr);
}

TEST(AisTransponderOutput, CanboatReadsTheScenario) {
  const FixtureRun& r = fixture_run();
  // Time of each recorded line, from its "(seconds.micros)" stamp.
  std::vector<std::uint64_t> line_us;
  {
    std::ifstream in(data("ais-traffic.candump.log"));
    for (std::string l; std::getline(in, l);) {
      const double t = std::strtod(l.c_str() + 1, nullptr);
      line_us.push_back(static_cast<std::uint64_t>(std::llround(t * 1e6)));
    }
  }
  std::ifstream in(data("ais-traffic-canboat.txt"));
  ASSERT_TRUE(in.good());
  std::vector<CanboatLine> msgs;
  std::map<std::string, std::string> claim;
  for (std::string l; std::getline(in, l);) {
    if (l.empty() || l[0] == '#') continue;
    std::istringstream s(l);
    std::string rec;
    s >> rec;
    std::map<std::string, std::string>* into = &claim;
    if (rec != "claim") {
      msgs.emplace_back();
      s >> msgs.back().line >> msgs.back().pgn >> msgs.back().source;
      into = &msgs.back().f;
    }
    for (std::string kv; s >> kv;) {
      const auto eq = kv.find('=');
      (*into)[kv.substr(0, eq)] = kv.substr(eq + 1);
    }
  }
  // canboat found every message the transponder sent, no more.
  ASSERT_EQ(msgs.size(), r.messages.size());
  std::size_t positions = 0;
  for (const CanboatLine& c : msgs) {
    ASSERT_GE(c.line, 1u);
    ASSERT_LE(c.line, line_us.size());
    const std::uint64_t t = line_us[c.line - 1];
    const auto mmsi = static_cast<std::uint32_t>(num(c, "UserID"));
    const Expected e = expected(r.sc, mmsi, t);
    ASSERT_NE(e.v, nullptr) << mmsi;
    EXPECT_EQ(c.source, 60u);
    const bool class_a = e.v->ais_class == AisClassSpec::kA;
    if (c.pgn == n2k::pgn::kAisClassAPosition || c.pgn == n2k::pgn::kAisClassBPosition) {
      ++positions;
      EXPECT_EQ(c.pgn == n2k::pgn::kAisClassAPosition, class_a);
      EXPECT_EQ(num(c, "MessageID"), class_a ? 1.0 : 18.0);
      // canboat prints 1e-7 deg, 1e-4 rad and 0.01 m/s: within half a step.
      EXPECT_NEAR(num(c, "Latitude"), e.lat_deg, 0.51e-7);
      EXPECT_NEAR(num(c, "Longitude"), e.lon_deg, 0.51e-7);
      EXPECT_NEAR(control::wrap_pi(num(c, "COG") - e.cog_rad), 0.0, 0.51e-4);
      EXPECT_NEAR(control::wrap_pi(num(c, "Heading") - e.cog_rad), 0.0, 0.51e-4);
      EXPECT_NEAR(num(c, "SOG"), e.sog_mps, 0.0051);
      EXPECT_EQ(num(c, "TimeStamp"), static_cast<double>((t / 1000000u) % 60u));
      if (class_a) {
        EXPECT_EQ(num(c, "NavStatus"), e.v->nav_status == TrafficNavStatus::kAtAnchor ? 1.0 : 0.0);
        EXPECT_EQ(num(c, "RateofTurn"), 0.0);
      } else {
        EXPECT_EQ(num(c, "Unittype"), 1.0);  // CS
      }
    } else if (c.pgn == n2k::pgn::kAisClassAStatic) {
      EXPECT_TRUE(class_a);
      EXPECT_EQ(num(c, "MessageID"), 5.0);
      EXPECT_EQ(unpercent(c.f.at("Name")), e.v->name);
      EXPECT_NEAR(num(c, "Length"), e.v->length_m, 0.051);
      EXPECT_NEAR(num(c, "Beam"), e.v->beam_m, 0.051);
      EXPECT_NEAR(num(c, "PositionreferencefromBow"), 0.5 * e.v->length_m, 0.051);
      EXPECT_NEAR(num(c, "PositionreferencefromStarboard"), 0.5 * e.v->beam_m, 0.051);
    } else if (c.pgn == n2k::pgn::kAisClassBStaticA) {
      EXPECT_FALSE(class_a);
      EXPECT_EQ(num(c, "MessageID"), 24.0);
      EXPECT_EQ(unpercent(c.f.at("Name")), e.v->name);
    } else if (c.pgn == n2k::pgn::kAisClassBStaticB) {
      EXPECT_FALSE(class_a);
      EXPECT_EQ(num(c, "MessageID"), 24.0);
      EXPECT_NEAR(num(c, "Length"), e.v->length_m, 0.051);
      EXPECT_NEAR(num(c, "Beam"), e.v->beam_m, 0.051);
    } else {
      ADD_FAILURE() << "unexpected PGN " << c.pgn;
    }
  }
  EXPECT_GT(positions, 15u);
  // The transponder's NAME as canboat reads it: class 60 "Navigation", function 195
  // "Automatic Identification System (AIS)", marine.
  const n2k::AddressClaim ours =
      n2k::address_claim_of(AisTransponder({}, r.sc.route, 60, 2046).name());
  ASSERT_FALSE(claim.empty()) << "no claim line in the fixture";
  EXPECT_EQ(claim.at("source"), "60");
  EXPECT_EQ(claim.at("DeviceClass"), "60");
  EXPECT_EQ(claim.at("DeviceFunction"), "195");
  EXPECT_EQ(claim.at("IndustryGroup"), "4");
  EXPECT_EQ(claim.at("UniqueNumber"), std::to_string(0x5100 + 60));
  EXPECT_EQ(ours.device_class, 60);
  EXPECT_EQ(ours.device_function, 195);
  EXPECT_EQ(ours.unique_number, 0x5100u + 60u);
}

}  // namespace
}  // namespace usv::sim

namespace usv::sim {
namespace {

// The transponder sends from the board's [sources] ais address when the firmware's board
// loader has that role (before it does, such a board is refused and the default 60 holds).
TEST(AisTransponderOutput, AddressFromTheBoardsAisRole) {
  std::ifstream in(std::string(USV_SOURCE_DIR) + "/boards/host-sim/board.toml");
  ASSERT_TRUE(in.good());
  std::stringstream text;
  text << in.rdbuf();
  std::string board = text.str();
  // Whatever ais line the board has goes; ours follows the command role.
  for (std::size_t at = board.find("\nais ="); at != std::string::npos;
       at = board.find("\nais =")) {
    board.erase(at + 1, board.find('\n', at + 1) - at);
  }
  const std::string anchor = "\ncommand = [50]";
  const auto at = board.find(anchor);
  ASSERT_NE(at, std::string::npos);
  board.insert(at + anchor.size(), "\nais = [61]  # the AIS transponder\n");
  const std::string path = std::string(USV_TEST_TMP_DIR) + "/board-ais-61.toml";
  std::ofstream(path) << board;
  SimAddresses a;
  EXPECT_EQ(a.ais, 60);
  std::string error;
  if (!load_sim_addresses(path, a, error)) {
    ASSERT_NE(error.find("sources.ais"), std::string::npos) << error;
    ASSERT_NE(error.find("unknown"), std::string::npos) << error;
    GTEST_SKIP() << "the firmware's board loader has no ais role yet: " << error;
  }
  EXPECT_EQ(a.ais, 61);
  EXPECT_EQ(a.ais_name, 0u);
}

}  // namespace
}  // namespace usv::sim
