// AisTargetTable through its own API: placement and dead reckoning, every kind of bad
// input ignored and counted, staleness at the M.1371 reporting rates, static data before
// and after the first position, a full table (least relevant displaced, or the newcomer
// refused), the ranking, the rate-of-turn filter, no heap.
#include "usv/fw/ais_targets.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>
#include <type_traits>
#include <vector>

#include "alloc_counter.hpp"
#include "usv/control/angles.hpp"
#include "usv/control/scalar.hpp"
#include "usv/fw/ais_risk.hpp"

namespace usv::fw::test::ais_targets_test {
namespace {

constexpr double kDeg = control::kPi / 180.0;
constexpr double kLat0 = 52.53, kLon0 = 5.44;  // near the recordings' boats
constexpr std::uint64_t kS = 1'000'000;        // 1 s in us
// Metres per degree at kLat0 (spherical approximation, independent of the geodesy code;
// good to ~0.5 % which the tests allow for).
constexpr double kMPerDegLat = 111'250.0;
const double kMPerDegLon = 111'320.0 * std::cos(kLat0 * kDeg);

control::GeodeticDatum datum() {
  control::GeodeticDatum d;
  EXPECT_EQ(control::make_datum(kLat0 * kDeg, kLon0 * kDeg, 0.0, d), control::GeodesyStatus::kOk);
  return d;
}

OwnShip own_at(double x, double y, double vx = 0, double vy = 0) {
  OwnShip o;
  o.valid = true;
  o.x_m = x;
  o.y_m = y;
  o.vx_mps = vx;
  o.vy_mps = vy;
  return o;
}

// A report of a vessel at (east_m, north_m) from the datum.
n2k::AisPositionReport report(std::uint32_t mmsi, double east_m, double north_m,
                              std::optional<double> cog_deg, std::optional<double> sog_mps,
                              n2k::AisClass cls = n2k::AisClass::kA) {
  n2k::AisPositionReport r;
  r.ais_class = cls;
  r.message_id = cls == n2k::AisClass::kA ? 1 : 18;
  r.mmsi = mmsi;
  r.latitude_deg = kLat0 + north_m / kMPerDegLat;
  r.longitude_deg = kLon0 + east_m / kMPerDegLon;
  if (cog_deg) r.cog_rad = *cog_deg * kDeg;
  r.sog_mps = sog_mps;
  r.nav_status = n2k::AisNavStatus::kUnderWayUsingEngine;
  return r;
}

TEST(AisTargets, PlacedInTheLocalFrameAndDeadReckonedAlongCogAtSog) {
  AisTargetTable tab;
  const auto d = datum();
  const OwnShip own = own_at(0, 0);
  EXPECT_EQ(tab.ingest(report(244000001, 300, 400, 90, 2.0), d, own, 10 * kS), AisIngest::kAdded);
  const AisTarget* t = tab.find(244000001);
  ASSERT_NE(t, nullptr);
  EXPECT_NEAR(t->x_m, 300, 2.0);
  EXPECT_NEAR(t->y_m, 400, 2.5);
  const control::MovingPoint p = ais::predict(*t, 25 * kS);
  EXPECT_NEAR(double(p.x_m), t->x_m + 2.0 * 15, 1e-6);
  EXPECT_NEAR(double(p.y_m), t->y_m, 1e-6);
  EXPECT_NEAR(double(p.vx_mps), 2.0, 1e-9);
  // A second report of the same MMSI updates it.
  EXPECT_EQ(tab.ingest(report(244000001, 330, 400, 90, 2.0), d, own, 25 * kS), AisIngest::kUpdated);
  EXPECT_EQ(tab.size(), 1u);
}

TEST(AisTargets, BadInputIsIgnoredAndCounted) {
  AisTargetConfig cfg;
  cfg.own_mmsi = 257999999;
  AisTargetTable tab(cfg);
  const auto d = datum();
  const OwnShip own = own_at(100, 100);
  EXPECT_EQ(tab.ingest(report(0, 300, 400, 90, 2), d, own, kS), AisIngest::kIgnored);
  EXPECT_EQ(tab.ingest(report(257999999, 300, 400, 90, 2), d, own, kS), AisIngest::kIgnored);
  auto own_info = report(244000002, 300, 400, 90, 2);
  own_info.transceiver = 4;  // "own information not broadcast"
  EXPECT_EQ(tab.ingest(own_info, d, own, kS), AisIngest::kIgnored);
  auto no_pos = report(244000003, 300, 400, 90, 2);
  no_pos.latitude_deg.reset();
  EXPECT_EQ(tab.ingest(no_pos, d, own, kS), AisIngest::kIgnored);
  EXPECT_EQ(tab.ingest(report(244000004, 300, 400, std::nullopt, 2.0), d, own, kS),
            AisIngest::kIgnored);  // making way without a course
  EXPECT_EQ(tab.ingest(report(244000005, 300, 400, 90, std::nullopt), d, own, kS),
            AisIngest::kIgnored);  // no speed
  EXPECT_EQ(tab.ingest(report(244000006, 300, 400, 90, 2), control::GeodeticDatum{}, own, kS),
            AisIngest::kIgnored);  // no datum
  EXPECT_EQ(tab.ingest(report(244000007, 60'000, 0, 90, 2), d, own, kS), AisIngest::kIgnored);
  EXPECT_EQ(tab.ingest(report(244000008, 102, 101, 90, 2), d, own, kS),
            AisIngest::kIgnored);  // at our own position
  const AisTargetDiagnostics& g = tab.diagnostics();
  EXPECT_EQ(g.mmsi_zero, 1u);
  EXPECT_EQ(g.own_vessel, 2u);
  EXPECT_EQ(g.no_position, 1u);
  EXPECT_EQ(g.no_course, 2u);
  EXPECT_EQ(g.out_of_area, 2u);
  EXPECT_EQ(g.own_position, 1u);
  EXPECT_EQ(g.position_reports, 9u);
  EXPECT_EQ(tab.size(), 0u);
  // A vessel at rest without a course is accepted, standing still.
  EXPECT_EQ(tab.ingest(report(244000009, 300, 400, std::nullopt, 0.0), d, own, kS),
            AisIngest::kAdded);
  EXPECT_EQ(tab.find(244000009)->sog_mps, 0.0);
}

TEST(AisTargets, StaleAfterMissedReportsAtTheM1371Rates) {
  const auto d = datum();
  const OwnShip own = own_at(0, 0);
  struct Case {
    n2k::AisClass cls = n2k::AisClass::kA;
    double sog = 0;
    std::optional<n2k::AisNavStatus> status;
    double interval_s = 0;
  };
  const Case cases[] = {
      {n2k::AisClass::kA, 5.0, n2k::AisNavStatus::kUnderWayUsingEngine, 10},  // <= 14 kn
      {n2k::AisClass::kA, 9.0, n2k::AisNavStatus::kUnderWayUsingEngine, 6},   // 14..23 kn
      {n2k::AisClass::kA, 13.0, n2k::AisNavStatus::kUnderWayUsingEngine, 2},  // > 23 kn
      {n2k::AisClass::kA, 0.5, n2k::AisNavStatus::kMoored, 180},
      {n2k::AisClass::kB, 3.0, std::nullopt, 30},
      {n2k::AisClass::kB, 0.5, std::nullopt, 180},
  };
  for (const Case& c : cases) {
    AisTargetTable tab;
    auto r = report(244000010, 500, 500, 45, c.sog, c.cls);
    r.nav_status = c.status;
    ASSERT_EQ(tab.ingest(r, d, own, 100 * kS), AisIngest::kAdded);
    EXPECT_EQ(ais::reporting_interval_s(*tab.find(244000010)), c.interval_s);
    const double life = std::max(3.0 * c.interval_s, 10.0);
    tab.expire(100 * kS + static_cast<std::uint64_t>((life - 0.5) * 1e6));
    EXPECT_EQ(tab.size(), 1u) << c.interval_s;
    tab.expire(100 * kS + static_cast<std::uint64_t>((life + 0.5) * 1e6));
    EXPECT_EQ(tab.size(), 0u) << c.interval_s;
    EXPECT_EQ(tab.diagnostics().stale_dropped, 1u);
  }
}

// expire() skips its pass while no target can be stale: a newcomer with a shorter limit
// than every target already there must bring that time forward, and a dropped target must
// leave the ranking.
TEST(AisTargets, ExpireSkipsItsPassOnlyWhileNoTargetCanBeStale) {
  AisTargetTable tab;
  const auto d = datum();
  const OwnShip own = own_at(0, 0);
  auto moored = report(244000020, 500, 500, std::nullopt, 0.0);
  moored.nav_status = n2k::AisNavStatus::kMoored;  // 180 s interval: 540 s
  ASSERT_EQ(tab.ingest(moored, d, own, 100 * kS), AisIngest::kAdded);
  tab.expire(101 * kS);  // a full pass: nothing stale before 640 s
  EXPECT_EQ(tab.size(), 1u);
  ASSERT_EQ(tab.ingest(report(244000021, -500, 500, 45, 13.0), d, own, 102 * kS),
            AisIngest::kAdded);  // 2 s interval: 10 s
  tab.expire(111 * kS + kS / 2);
  EXPECT_EQ(tab.size(), 2u);
  tab.expire(112 * kS + kS / 2);
  EXPECT_EQ(tab.size(), 1u);
  EXPECT_EQ(tab.find(244000021), nullptr);
  RankedTarget out[AisTargetTable::kMaxSelected];
  ASSERT_EQ(tab.select(113 * kS, own, out, AisTargetTable::kMaxSelected), 1u);
  EXPECT_EQ(out[0].mmsi, 244000020u);
  tab.expire(639 * kS + kS / 2);
  EXPECT_EQ(tab.size(), 1u);
  tab.expire(640 * kS + kS / 2);
  EXPECT_EQ(tab.size(), 0u);
  EXPECT_EQ(tab.select(641 * kS, own, out, AisTargetTable::kMaxSelected), 0u);
  EXPECT_EQ(tab.diagnostics().stale_dropped, 2u);
}

TEST(AisTargets, StaticDataBeforeAndAfterThePositionGivesTheSize) {
  AisTargetTable tab;
  const auto d = datum();
  const OwnShip own = own_at(0, 0);
  n2k::AisClassBStaticB b;
  b.mmsi = 244000020;
  b.dimensions.length_m = 12.0;
  b.dimensions.beam_m = 4.0;
  b.dimensions.ref_from_bow_m = 7.0;
  b.dimensions.ref_from_starboard_m = 2.0;
  EXPECT_EQ(tab.ingest(b, 5 * kS), AisIngest::kAdded);
  ASSERT_NE(tab.find(244000020), nullptr);
  EXPECT_FALSE(tab.find(244000020)->have_position);
  RankedTarget out[16];
  EXPECT_EQ(tab.select(6 * kS, own, out, 16), 0u);  // no position yet: not ranked
  n2k::AisClassBStaticA a;
  a.mmsi = 244000020;
  const char name[] = "VLIEGER";
  for (std::size_t i = 0; i < sizeof(name); ++i) a.name[i] = name[i];
  EXPECT_EQ(tab.ingest(a, 6 * kS), AisIngest::kUpdated);
  EXPECT_EQ(tab.ingest(report(244000020, 200, 0, 0, 1.0, n2k::AisClass::kB), d, own, 7 * kS),
            AisIngest::kAdded);
  const AisTarget* t = tab.find(244000020);
  ASSERT_TRUE(t->size_known);
  EXPECT_STREQ(t->name.data(), "VLIEGER");
  // Domain: 20 m + farthest corner from the antenna (7 m to the bow / 5 m to the stern,
  // 2 m to starboard / 2 m to port) + 1 m/s x 3 s.
  EXPECT_NEAR(ais::domain_radius_m(*t, tab.config()), 20 + std::hypot(7.0, 2.0) + 3, 1e-5);
  // A vessel without static data gets the default 15 x 5 m, offsets unknown.
  ASSERT_EQ(tab.ingest(report(244000021, -200, 0, 0, 0.0), d, own, 7 * kS), AisIngest::kAdded);
  EXPECT_NEAR(ais::domain_radius_m(*tab.find(244000021), tab.config()), 20 + std::hypot(15.0, 5.0),
              1e-5);
  // Dimensions of 0 are "not available" in M.1371: the default stays.
  n2k::AisClassAStatic s;
  s.mmsi = 244000021;
  s.dimensions.length_m = 0.0;
  s.dimensions.beam_m = 0.0;
  EXPECT_EQ(tab.ingest(s, 8 * kS), AisIngest::kUpdated);
  EXPECT_FALSE(tab.find(244000021)->size_known);
}

TEST(AisTargets, FullTableDisplacesTheLeastRelevantOrRefusesTheNewcomer) {
  AisTargetTable tab;
  const auto d = datum();
  const OwnShip own = own_at(0, 0, 0, 2);  // heading north at 2 m/s
  // 64 vessels at rest, 2..8.3 km away to the east: low risk, farther = lower.
  for (std::uint32_t i = 0; i < AisTargetTable::kCapacity; ++i) {
    ASSERT_EQ(tab.ingest(report(244100000 + i, 2000 + 100.0 * i, 0, std::nullopt, 0.0), d, own, kS),
              AisIngest::kAdded);
  }
  EXPECT_EQ(tab.size(), AisTargetTable::kCapacity);
  // A vessel on a collision course 400 m ahead displaces the farthest one.
  EXPECT_EQ(tab.ingest(report(244200000, 0, 400, 180, 2), d, own, kS), AisIngest::kAdded);
  EXPECT_EQ(tab.find(244100000 + 63), nullptr);
  EXPECT_NE(tab.find(244200000), nullptr);
  EXPECT_EQ(tab.diagnostics().evicted, 1u);
  // One farther than every tracked vessel is refused.
  EXPECT_EQ(tab.ingest(report(244200001, 20000, 0, std::nullopt, 0.0), d, own, kS),
            AisIngest::kDroppedFull);
  EXPECT_EQ(tab.diagnostics().refused_full, 1u);
  // Static data of an unknown vessel never displaces a positioned one.
  n2k::AisClassBStaticA a;
  a.mmsi = 244200002;
  EXPECT_EQ(tab.ingest(a, kS), AisIngest::kDroppedFull);
  EXPECT_EQ(tab.size(), AisTargetTable::kCapacity);
}

TEST(AisTargets, SelectRanksByRiskAndGivesAtMostSixteen) {
  AisTargetTable tab;
  const auto d = datum();
  const OwnShip own = own_at(0, 0, 0, 2);
  // 20 vessels at rest to the east at growing distance, and one crossing on a collision
  // course from starboard, and one head-on passing 300 m off.
  for (std::uint32_t i = 0; i < 20; ++i) {
    ASSERT_EQ(
        tab.ingest(report(244300000 + i, 500 + 200.0 * i, -300, std::nullopt, 0.0), d, own, kS),
        AisIngest::kAdded);
  }
  ASSERT_EQ(tab.ingest(report(244400000, 300, 300, 270, 3), d, own, kS), AisIngest::kAdded);
  ASSERT_EQ(tab.ingest(report(244400001, 300, 1500, 180, 3), d, own, kS), AisIngest::kAdded);
  RankedTarget out[AisTargetTable::kMaxSelected + 4];
  const std::size_t n = tab.select(kS, own, out, AisTargetTable::kMaxSelected + 4);
  ASSERT_EQ(n, AisTargetTable::kMaxSelected);
  EXPECT_EQ(out[0].mmsi, 244400000u);
  for (std::size_t i = 1; i < n; ++i) {
    EXPECT_GE(out[i - 1].risk, out[i].risk) << i;
    // Every risk is the control:: risk of its CPA and domain.
    EXPECT_NEAR(out[i].risk,
                double(control::traffic_risk(out[i].cpa, control::Scalar(out[i].domain_radius_m),
                                             control::Scalar(120))),
                1e-9);
  }
  // The 16 kept are the nearest at-rest vessels (lower risk for farther ones) plus the
  // movers: the farthest at-rest ones are the ones left out.
  int movers = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (out[i].mmsi >= 244400000u) {
      ++movers;
    } else {
      EXPECT_LT(out[i].mmsi, 244300000u + 14u) << out[i].mmsi;
    }
  }
  EXPECT_EQ(movers, 2);
  OwnShip none;
  EXPECT_EQ(tab.select(kS, none, out, 16), 0u);
}

TEST(AisTargets, RateOfTurnKeptOnlyWithAHeadingAndBelowTheNoIndicatorCode) {
  AisTargetTable tab;
  const auto d = datum();
  const OwnShip own = own_at(0, 0);
  auto r = report(244500000, 300, 300, 90, 2);
  r.rate_of_turn_radps = 0.03709;  // the NAIS 500's value whenever the heading is missing
  ASSERT_EQ(tab.ingest(r, d, own, kS), AisIngest::kAdded);
  EXPECT_FALSE(tab.find(244500000)->rate_of_turn_radps.has_value());
  r.heading_rad = 1.6;
  r.rate_of_turn_radps = 0.01;
  ASSERT_EQ(tab.ingest(r, d, own, 2 * kS), AisIngest::kUpdated);
  EXPECT_NEAR(*tab.find(244500000)->rate_of_turn_radps, 0.01, 1e-12);
  r.rate_of_turn_radps = 0.20944;  // M.1371 +127: turning, rate unknown
  ASSERT_EQ(tab.ingest(r, d, own, 3 * kS), AisIngest::kUpdated);
  EXPECT_FALSE(tab.find(244500000)->rate_of_turn_radps.has_value());
}

TEST(AisTargets, SailingOrFishingVesselsArePrivileged) {
  AisTargetTable tab;
  const auto d = datum();
  const OwnShip own = own_at(0, 0);
  auto r = report(244600000, 300, 300, 270, 2);
  r.nav_status = n2k::AisNavStatus::kUnderWaySailing;
  ASSERT_EQ(tab.ingest(r, d, own, kS), AisIngest::kAdded);
  r = report(244600001, -300, 300, 90, 2);
  ASSERT_EQ(tab.ingest(r, d, own, kS), AisIngest::kAdded);
  RankedTarget out[4];
  ASSERT_EQ(tab.select(kS, own, out, 4), 2u);
  for (std::size_t i = 0; i < 2; ++i) EXPECT_EQ(out[i].privileged, out[i].mmsi == 244600000u);
}

TEST(AisTargets, IngestExpireAndSelectAllocateNothing) {
  AisTargetTable tab;
  const auto d = datum();
  const OwnShip own = own_at(0, 0, 0, 2);
  RankedTarget out[16];
  usv::test::AllocScope scope;
  for (std::uint32_t i = 0; i < 100; ++i) {
    (void)tab.ingest(report(244700000 + i, 100.0 * i, 500, 180, 2), d, own, i * kS);
    tab.expire(i * kS);
    (void)tab.select(i * kS, own, out, 16);
  }
  EXPECT_EQ(scope.allocations(), 0u);
}

// select() against references computed here from the table's slots with predict(),
// control::compute_cpa and traffic_risk directly (what select computed before it kept
// velocities, domains and stale limits per report and amortised the ranking).
using usv::control::same_bits;

::testing::AssertionResult same_target(const RankedTarget& a, const RankedTarget& b) {
  if (a.mmsi != b.mmsi) return ::testing::AssertionFailure() << a.mmsi << " vs " << b.mmsi;
  const bool same =
      same_bits(a.motion.x_m, b.motion.x_m) && same_bits(a.motion.y_m, b.motion.y_m) &&
      same_bits(a.motion.vx_mps, b.motion.vx_mps) && same_bits(a.motion.vy_mps, b.motion.vy_mps) &&
      same_bits(a.heading_rad, b.heading_rad) && same_bits(a.domain_radius_m, b.domain_radius_m) &&
      same_bits(a.cpa.tcpa_s, b.cpa.tcpa_s) && same_bits(a.cpa.dcpa_m, b.cpa.dcpa_m) &&
      same_bits(a.cpa.range_m, b.cpa.range_m) &&
      same_bits(a.cpa.range_rate_mps, b.cpa.range_rate_mps) && a.cpa.status == b.cpa.status &&
      same_bits(a.risk, b.risk) && same_bits(a.age_s, b.age_s) && a.privileged == b.privileged;
  if (!same) return ::testing::AssertionFailure() << "mmsi " << a.mmsi << ": a field differs";
  return ::testing::AssertionSuccess();
}

// Target t of the table ranked at now_us from `own`, every field computed here.
RankedTarget reference(const AisTargetTable& tab, const AisTarget& t, const OwnShip& own,
                       std::uint64_t now_us) {
  RankedTarget r;
  r.mmsi = t.mmsi;
  r.motion = ais::predict(t, now_us);
  r.heading_rad = t.heading_rad ? *t.heading_rad : t.cog_rad;
  r.domain_radius_m = ais::domain_radius_m(t, tab.config());
  const control::MovingPoint us{control::Scalar(own.x_m), control::Scalar(own.y_m),
                                control::Scalar(own.vx_mps), control::Scalar(own.vy_mps)};
  r.cpa = control::compute_cpa(us, r.motion);
  r.risk = double(control::traffic_risk(r.cpa, control::Scalar(r.domain_radius_m),
                                        control::Scalar(tab.config().risk_horizon_s)));
  r.age_s = now_us > t.report_us ? double(now_us - t.report_us) * 1e-6 : 0.0;
  const auto s = t.nav_status;
  r.privileged = s && (*s == n2k::AisNavStatus::kEngagedInFishing ||
                       *s == n2k::AisNavStatus::kUnderWaySailing ||
                       *s == n2k::AisNavStatus::kNotUnderCommand ||
                       *s == n2k::AisNavStatus::kRestrictedManoeuvrability ||
                       *s == n2k::AisNavStatus::kConstrainedByDraught);
  return r;
}

// One stable sort of `all` (in table order) by risk, then range: the exact ranking.
void rank(std::vector<RankedTarget>& all) {
  std::stable_sort(all.begin(), all.end(), [](const RankedTarget& a, const RankedTarget& b) {
    if (a.risk != b.risk) return a.risk > b.risk;
    return a.cpa.range_m < b.cpa.range_m;
  });
}

// Every positioned target of the table ranked exactly at now_us.
std::vector<RankedTarget> exact_ranking(const AisTargetTable& tab, const OwnShip& own,
                                        std::uint64_t now_us) {
  std::vector<RankedTarget> all;
  for (const AisTarget& t : tab.slots()) {
    if (t.used && t.have_position) all.push_back(reference(tab, t, own, now_us));
  }
  rank(all);
  return all;
}

// The amortised rule of select() (ais_targets.hpp, the top) written again from its statement,
// over the table's slots: each slot keeps the ranking of its last evaluation; a call evaluates
// the last call's choice, the slots reported since (the test says which) and the sweep's
// kSweep slots; chooses kMaxSelected by one stable sort of those keys; if a chosen one's key
// is older, evaluates those and chooses again, and if that still holds an older one,
// evaluates all and chooses again.
class SelectModel {
 public:
  static constexpr std::size_t kN = AisTargetTable::kCapacity;

  // An accepted ingest (kAdded, kUpdated) of `mmsi`: its slot is evaluated at the next call.
  void reported(const AisTargetTable& tab, std::uint32_t mmsi) {
    for (std::size_t j = 0; j < kN; ++j) {
      if (tab.slots()[j].used && tab.slots()[j].mmsi == mmsi) pending_[j] = true;
    }
  }

  std::vector<RankedTarget> select(const AisTargetTable& tab, std::uint64_t now_us,
                                   const OwnShip& own, std::size_t max) {
    if (!own.valid || max == 0) return {};
    max = std::min(max, AisTargetTable::kMaxSelected);
    ++call_;
    const auto& t = tab.slots();
    const auto positioned = [&t](std::size_t j) { return t[j].used && t[j].have_position; };
    const auto evaluate = [&](std::size_t j) {
      key_[j] = reference(tab, t[j], own, now_us);
      call_of_[j] = call_;
      pending_[j] = false;
    };
    std::vector<bool> now(kN, false);
    for (std::size_t j : chosen_) now[j] = true;
    for (std::size_t j = 0; j < kN; ++j) now[j] = now[j] || pending_[j];
    for (std::size_t k = 0; k < AisTargetTable::kSweep; ++k) now[(sweep_at_ + k) % kN] = true;
    sweep_at_ = (sweep_at_ + AisTargetTable::kSweep) % kN;
    for (std::size_t j = 0; j < kN; ++j) {
      if (now[j] && positioned(j)) evaluate(j);
    }
    const auto choose = [&] {
      std::vector<std::size_t> order;
      for (std::size_t j = 0; j < kN; ++j) {
        if (positioned(j)) order.push_back(j);
      }
      std::stable_sort(order.begin(), order.end(), [this](std::size_t a, std::size_t b) {
        if (key_[a].risk != key_[b].risk) return key_[a].risk > key_[b].risk;
        return key_[a].cpa.range_m < key_[b].cpa.range_m;
      });
      if (order.size() > AisTargetTable::kMaxSelected) order.resize(AisTargetTable::kMaxSelected);
      return order;
    };
    const auto older = [&](const std::vector<std::size_t>& c) {
      std::vector<std::size_t> o;
      for (std::size_t j : c) {
        if (call_of_[j] != call_) o.push_back(j);
      }
      return o;
    };
    chosen_ = choose();
    if (!older(chosen_).empty()) {
      ++rechosen_;
      for (std::size_t j : older(chosen_)) evaluate(j);
      chosen_ = choose();
      if (!older(chosen_).empty()) {
        ++all_evaluated_;
        for (std::size_t j = 0; j < kN; ++j) {
          if (positioned(j) && call_of_[j] != call_) evaluate(j);
        }
        chosen_ = choose();
      }
    }
    std::vector<RankedTarget> out;
    for (std::size_t i = 0; i < chosen_.size() && i < max; ++i) out.push_back(key_[chosen_[i]]);
    return out;
  }

  int rechosen_ = 0, all_evaluated_ = 0;  // how often the run met each

 private:
  std::array<RankedTarget, kN> key_{};
  std::array<std::uint64_t, kN> call_of_{};
  std::array<bool, kN> pending_ = [] {
    std::array<bool, kN> a{};
    a.fill(true);
    return a;
  }();
  std::vector<std::size_t> chosen_;
  std::size_t sweep_at_ = 0;
  std::uint64_t call_ = 0;
};

// The eviction rule (ais_targets.hpp, the top) written again: the positioned target of lowest
// exact risk now (ties: reported longest ago, then table order) gives way to a positioned
// newcomer of higher risk. Returns its MMSI, or 0 when the newcomer is refused.
std::uint32_t expected_eviction(const AisTargetTable& tab, const OwnShip& own, std::uint64_t now_us,
                                double newcomer_risk) {
  const AisTarget* least = nullptr;
  double least_risk = 0;
  for (const AisTarget& t : tab.slots()) {
    const double r = t.have_position ? reference(tab, t, own, now_us).risk : -1.0;
    if (least == nullptr || r < least_risk || (r == least_risk && t.report_us < least->report_us)) {
      least = &t;
      least_risk = r;
    }
  }
  return least != nullptr && least_risk < newcomer_risk ? least->mmsi : 0;
}

// Tick after tick of reports, static data, expiry and a full table, with ties (vessels
// reported at the same place and speed), calls without our position, and max below, at and
// above the table's count: select() gives what the amortised rule gives, every field the
// same bits; what it gives is the exact ranking of now of the targets it chose; with at most
// kMaxSelected targets it is the exact ranking of all; and a full table evicts the least
// relevant target (or refuses the newcomer) as the exact risks of now say.
TEST(AisTargets, SelectGivesWhatTheAmortisedRuleAndOneStableSortWould) {
  std::mt19937 rng(20);
  const auto U = [&rng](double a, double b) {
    return std::uniform_real_distribution<double>(a, b)(rng);
  };
  AisTargetTable tab;
  SelectModel model;
  const auto d = datum();
  int compared = 0, full_ticks = 0, tie_ticks = 0, evictions = 0, refusals = 0, small = 0;
  const auto position = [&](const n2k::AisPositionReport& r, const OwnShip& own,
                            std::uint64_t now) {
    // A new vessel the table accepts (as a table of its own does: placed by the datum, not
    // our echo) into a full table: its risk as the table computes it decides.
    AisTargetTable one;
    const bool full = tab.size() == AisTargetTable::kCapacity && tab.find(r.mmsi) == nullptr &&
                      one.ingest(r, d, own, now) == AisIngest::kAdded;
    const std::uint32_t expect =
        full ? expected_eviction(tab, own, now, reference(one, one.slots()[0], own, now).risk) : 0;
    const AisTargetDiagnostics before = tab.diagnostics();
    const AisIngest res = tab.ingest(r, d, own, now);
    if (res == AisIngest::kAdded || res == AisIngest::kUpdated) model.reported(tab, r.mmsi);
    if (!full) return;
    if (expect != 0) {
      ASSERT_EQ(res, AisIngest::kAdded);
      ASSERT_EQ(tab.find(expect), nullptr) << expect;
      ASSERT_EQ(tab.diagnostics().evicted, before.evicted + 1);
      ++evictions;
    } else {
      ASSERT_EQ(res, AisIngest::kDroppedFull);
      ASSERT_EQ(tab.diagnostics().refused_full, before.refused_full + 1);
      ++refusals;
    }
  };
  for (int tick = 1; tick <= 3000; ++tick) {
    const std::uint64_t now = static_cast<std::uint64_t>(tick) * kS / 4;
    OwnShip own = own_at(U(-50, 50), U(-50, 50), U(-3, 3), U(-3, 3));
    for (int k = 0; k < 3; ++k) {
      // The first 300 ticks at most 16 vessels (8 and their twins), then up to 180.
      const std::uint32_t mmsi =
          245000000u + static_cast<std::uint32_t>(rng() % (tick <= 300 ? 8 : 90));
      const int kind = static_cast<int>(rng() % 10);
      if (kind == 0) {
        n2k::AisClassAStatic st;
        st.mmsi = mmsi;
        st.dimensions.length_m = U(5, 200);
        st.dimensions.beam_m = U(2, 30);
        const AisIngest res = tab.ingest(st, now);
        if (res == AisIngest::kAdded || res == AisIngest::kUpdated) model.reported(tab, mmsi);
      } else if (kind == 1) {
        // Twins: two vessels reported at once at the same place, course and speed (equal
        // risk and range, ranked in table order).
        const double e = 100.0 * static_cast<double>(rng() % 5), n = 200.0;
        position(report(mmsi, e, n, 90, 2), own_at(0, 0), now);
        position(report(mmsi + 100, e, n, 90, 2), own_at(0, 0), now);
      } else {
        auto r = report(mmsi, U(-3000, 3000), U(-3000, 3000), U(0, 359), U(0, 12),
                        rng() % 4 == 0 ? n2k::AisClass::kB : n2k::AisClass::kA);
        if (rng() % 8 == 0) r.nav_status = n2k::AisNavStatus::kEngagedInFishing;
        if (rng() % 3 == 0) r.heading_rad = U(0, 6.28);
        position(r, own, now);
      }
      if (::testing::Test::HasFatalFailure()) return;
    }
    tab.expire(now);
    full_ticks += tab.size() == AisTargetTable::kCapacity ? 1 : 0;
    if (tick % 13 == 0) own.valid = false;  // no position estimate: nothing ranked

    const std::vector<RankedTarget> all = exact_ranking(tab, own, now);
    for (std::size_t i = 1; i < all.size(); ++i) {
      if (all[i].risk == all[i - 1].risk && all[i].cpa.range_m == all[i - 1].cpa.range_m) {
        ++tie_ticks;
        break;
      }
    }
    const std::size_t max = tick % 7 == 0 ? 5 : AisTargetTable::kMaxSelected;
    RankedTarget out[AisTargetTable::kMaxSelected];
    const std::size_t n = tab.select(now, own, out, max);
    const std::vector<RankedTarget> want = model.select(tab, now, own, max);
    ASSERT_EQ(n, want.size()) << tick;
    ASSERT_EQ(n, own.valid ? std::min(all.size(), max) : 0u) << tick;
    // out is in the exact ranking's order, every field of now: its CPA is compute_cpa
    // against own_point(own) of this call, bit for bit, which Traffic hands to the COLREG
    // tracker in place of computing it again.
    std::size_t at = 0;
    for (std::size_t i = 0; i < n; ++i) {
      ASSERT_TRUE(same_target(out[i], want[i])) << "tick " << tick << " rank " << i;
      while (at < all.size() && all[at].mmsi != out[i].mmsi) ++at;
      ASSERT_LT(at, all.size()) << "tick " << tick << " rank " << i;
      ASSERT_TRUE(same_target(out[i], all[at])) << "tick " << tick << " rank " << i;
      if (all.size() <= AisTargetTable::kMaxSelected) {
        ASSERT_EQ(at, i) << tick;
      }
      ++compared;
    }
    small += all.size() <= AisTargetTable::kMaxSelected && n > 0 ? 1 : 0;
  }
  // The run must have filled the table, met ties, evictions, refusals, choices made again
  // and small tables, or it shows little.
  EXPECT_GT(full_ticks, 1000);
  EXPECT_GT(tie_ticks, 100);
  EXPECT_GT(compared, 30000);
  EXPECT_GT(evictions, 50);
  EXPECT_GT(refusals, 50);
  EXPECT_GT(model.rechosen_, 10);
  EXPECT_GT(small, 200);
}

// A full table of low-risk vessels at rest 2-8 km away (the 16 nearest chosen), then, at
// every phase of the sweep, a report moves one of the others onto a collision course 300 m
// ahead, or a new vessel appears there: it is ranked first by the very next select(), with
// the position of its new report. Without the evaluation of what was reported since the
// last call, it waits for the sweep (up to kReevaluateCalls calls) and this fails.
TEST(AisTargets, ANewReportOfADangerousVesselIsChosenAtTheNextCall) {
  AisTargetTable tab;
  const auto d = datum();
  const OwnShip own = own_at(0, 0, 0, 2);
  std::uint64_t now = kS;
  const auto far = [](std::uint32_t i) {
    return report(244800000 + i, 2000 + 100.0 * i, 0, std::nullopt, 0.0);
  };
  for (std::uint32_t i = 0; i < AisTargetTable::kCapacity; ++i) {
    ASSERT_EQ(tab.ingest(far(i), d, own, now), AisIngest::kAdded);
  }
  RankedTarget out[AisTargetTable::kMaxSelected];
  for (int k = 0; k < 3; ++k) {
    ASSERT_EQ(tab.select(now, own, out, 16), 16u);
    now += 80'000;
  }
  for (std::uint32_t trial = 0; trial < 2 * AisTargetTable::kCapacity; ++trial) {
    const std::uint32_t i = 16 + trial % 47;  // never among the 16 nearest, nor the farthest
    const bool fresh = trial % 5 == 4;        // a new vessel, displacing the farthest
    const std::uint32_t mmsi = fresh ? 244900000 + trial : 244800000 + i;
    if (fresh) {
      ASSERT_EQ(tab.ingest(report(mmsi, 0, 300, 180, 3), d, own, now), AisIngest::kAdded);
    } else {
      ASSERT_EQ(tab.ingest(report(mmsi, 0, 300, 180, 3), d, own, now), AisIngest::kUpdated);
    }
    ASSERT_EQ(tab.select(now, own, out, 16), 16u);
    EXPECT_EQ(out[0].mmsi, mmsi) << "trial " << trial;
    EXPECT_GT(out[0].risk, 0.4) << "trial " << trial;
    EXPECT_NEAR(double(out[0].cpa.range_m), 300, 3) << "trial " << trial;
    now += 80'000;
    // Back where it was, or a newcomer the farthest of all (the next one displaces it), and
    // out of the choice again by the next call.
    const auto back = fresh ? report(mmsi, 9000.0 + trial, 0, std::nullopt, 0.0) : far(i);
    ASSERT_EQ(tab.ingest(back, d, own, now), AisIngest::kUpdated);
    ASSERT_EQ(tab.select(now, own, out, 16), 16u);
    for (const RankedTarget& r : out) EXPECT_NE(r.mmsi, mmsi) << "trial " << trial;
    now += 80'000;
  }
}

// Vessels at rest 100-415 m around us, our own vessel at rest (the 16 nearest chosen); then
// we get under way towards the far side, where the vessels become the dangerous ones without
// a report. Within kReevaluateCalls calls, and from then on, select() gives the exact ranking
// (one stable sort of all); without the sweep those vessels are never evaluated again.
TEST(AisTargets, EveryTargetIsEvaluatedWithinTheSweepBound) {
  AisTargetTable tab;
  const auto d = datum();
  const OwnShip at_rest = own_at(0, 0);
  std::uint64_t now = kS;
  for (std::uint32_t i = 0; i < AisTargetTable::kCapacity; ++i) {
    const double a = 2.39996 * i, r = 100.0 + 5.0 * i;
    ASSERT_EQ(tab.ingest(report(244950000 + i, r * std::sin(a), r * std::cos(a), std::nullopt, 0.0),
                         d, at_rest, now),
              AisIngest::kAdded);
  }
  RankedTarget out[AisTargetTable::kMaxSelected];
  for (int k = 0; k < 3; ++k) {
    ASSERT_EQ(tab.select(now, at_rest, out, 16), 16u);
    now += 80'000;
  }
  // Towards the farthest vessel at 5 m/s (its neighbours in bearing come close too).
  const double a = 2.39996 * 63;
  const OwnShip moving = own_at(0, 0, 5 * std::sin(a), 5 * std::cos(a));
  int differed = 0;
  for (std::size_t call = 1; call <= 3 * AisTargetTable::kReevaluateCalls; ++call) {
    const std::size_t n = tab.select(now, moving, out, 16);
    const std::vector<RankedTarget> all = exact_ranking(tab, moving, now);
    ASSERT_EQ(n, 16u);
    bool same = true;
    for (std::size_t i = 0; i < n; ++i) same = same && same_target(out[i], all[i]);
    if (call >= AisTargetTable::kReevaluateCalls) {
      EXPECT_TRUE(same) << "call " << call;
    } else {
      differed += same ? 0 : 1;
    }
    now += 80'000;
  }
  // The vessels ahead rose in the ranking: the exact one differs from the last choice at
  // first (or this test shows nothing).
  EXPECT_GT(differed, 0);
}

}  // namespace
}  // namespace usv::fw::test::ais_targets_test
