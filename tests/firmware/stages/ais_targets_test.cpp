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
  const control::MovingPoint p = AisTargetTable::predict(*t, 25 * kS);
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
    EXPECT_EQ(AisTargetTable::reporting_interval_s(*tab.find(244000010)), c.interval_s);
    const double life = std::max(3.0 * c.interval_s, 10.0);
    tab.expire(100 * kS + static_cast<std::uint64_t>((life - 0.5) * 1e6));
    EXPECT_EQ(tab.size(), 1u) << c.interval_s;
    tab.expire(100 * kS + static_cast<std::uint64_t>((life + 0.5) * 1e6));
    EXPECT_EQ(tab.size(), 0u) << c.interval_s;
    EXPECT_EQ(tab.diagnostics().stale_dropped, 1u);
  }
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
  EXPECT_NEAR(tab.domain_radius_m(*t), 20 + std::hypot(7.0, 2.0) + 3, 1e-5);
  // A vessel without static data gets the default 15 x 5 m, offsets unknown.
  ASSERT_EQ(tab.ingest(report(244000021, -200, 0, 0, 0.0), d, own, 7 * kS), AisIngest::kAdded);
  EXPECT_NEAR(tab.domain_radius_m(*tab.find(244000021)), 20 + std::hypot(15.0, 5.0), 1e-5);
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

// select() against one stable sort of every positioned target, each dead-reckoned with
// predict() and ranked with control::compute_cpa and traffic_risk directly (what select
// computed before it kept velocities, domains and stale limits per report and bounded the
// risks first): the same targets in the same order, every field the same bits, tick after
// tick of reports, static data, expiry and a full table, with ties (vessels reported at
// the same place and speed) and max below, at and above the table's count.
template <typename T>
bool same_bits(T a, T b) {
  using Bits = std::conditional_t<sizeof(T) == 8, std::uint64_t, std::uint32_t>;
  static_assert(sizeof(Bits) == sizeof(T), "a float or a double");
  Bits ua = 0, ub = 0;
  std::memcpy(&ua, &a, sizeof a);
  std::memcpy(&ub, &b, sizeof b);
  return ua == ub;
}

TEST(AisTargets, SelectGivesWhatOneStableSortOfAllWould) {
  std::mt19937 rng(20);
  const auto U = [&rng](double a, double b) {
    return std::uniform_real_distribution<double>(a, b)(rng);
  };
  AisTargetTable tab;
  const auto d = datum();
  int compared = 0, full_ticks = 0, tie_ticks = 0;
  for (int tick = 1; tick <= 3000; ++tick) {
    const std::uint64_t now = static_cast<std::uint64_t>(tick) * kS / 4;
    const OwnShip own = own_at(U(-50, 50), U(-50, 50), U(-3, 3), U(-3, 3));
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t mmsi = 245000000u + static_cast<std::uint32_t>(rng() % 90);
      const int kind = static_cast<int>(rng() % 10);
      if (kind == 0) {
        n2k::AisClassAStatic st;
        st.mmsi = mmsi;
        st.dimensions.length_m = U(5, 200);
        st.dimensions.beam_m = U(2, 30);
        (void)tab.ingest(st, now);
      } else if (kind == 1) {
        // Twins: two vessels reported at once at the same place, course and speed (equal
        // risk and range, ranked in table order).
        const double e = 100.0 * static_cast<double>(rng() % 5), n = 200.0;
        (void)tab.ingest(report(mmsi, e, n, 90, 2), d, own_at(0, 0), now);
        (void)tab.ingest(report(mmsi + 100, e, n, 90, 2), d, own_at(0, 0), now);
      } else {
        auto r = report(mmsi, U(-3000, 3000), U(-3000, 3000), U(0, 359), U(0, 12),
                        rng() % 4 == 0 ? n2k::AisClass::kB : n2k::AisClass::kA);
        if (rng() % 8 == 0) r.nav_status = n2k::AisNavStatus::kEngagedInFishing;
        if (rng() % 3 == 0) r.heading_rad = U(0, 6.28);
        (void)tab.ingest(r, d, own, now);
      }
    }
    tab.expire(now);
    full_ticks += tab.size() == AisTargetTable::kCapacity ? 1 : 0;

    std::vector<RankedTarget> all;
    for (const AisTarget& t : tab.slots()) {
      if (!t.used || !t.have_position) continue;
      RankedTarget r;
      r.mmsi = t.mmsi;
      r.motion = AisTargetTable::predict(t, now);
      r.heading_rad = t.heading_rad ? *t.heading_rad : t.cog_rad;
      r.domain_radius_m = tab.domain_radius_m(t);
      const control::MovingPoint us{control::Scalar(own.x_m), control::Scalar(own.y_m),
                                    control::Scalar(own.vx_mps), control::Scalar(own.vy_mps)};
      r.cpa = control::compute_cpa(us, r.motion);
      r.risk = double(control::traffic_risk(r.cpa, control::Scalar(r.domain_radius_m),
                                            control::Scalar(tab.config().risk_horizon_s)));
      r.age_s = double(now - t.report_us) * 1e-6;
      const auto s = t.nav_status;
      r.privileged = s && (*s == n2k::AisNavStatus::kEngagedInFishing ||
                           *s == n2k::AisNavStatus::kUnderWaySailing ||
                           *s == n2k::AisNavStatus::kNotUnderCommand ||
                           *s == n2k::AisNavStatus::kRestrictedManoeuvrability ||
                           *s == n2k::AisNavStatus::kConstrainedByDraught);
      all.push_back(r);
    }
    std::stable_sort(all.begin(), all.end(), [](const RankedTarget& a, const RankedTarget& b) {
      if (a.risk != b.risk) return a.risk > b.risk;
      return a.cpa.range_m < b.cpa.range_m;
    });
    for (std::size_t i = 1; i < all.size(); ++i) {
      if (all[i].risk == all[i - 1].risk && all[i].cpa.range_m == all[i - 1].cpa.range_m) {
        ++tie_ticks;
        break;
      }
    }
    const std::size_t max = tick % 7 == 0 ? 5 : AisTargetTable::kMaxSelected;
    RankedTarget out[AisTargetTable::kMaxSelected];
    const std::size_t n = tab.select(now, own, out, max);
    ASSERT_EQ(n, std::min(all.size(), max)) << tick;
    for (std::size_t i = 0; i < n; ++i) {
      const RankedTarget &a = out[i], &b = all[i];
      ASSERT_EQ(a.mmsi, b.mmsi) << "tick " << tick << " rank " << i;
      ASSERT_TRUE(same_bits(a.motion.x_m, b.motion.x_m) && same_bits(a.motion.y_m, b.motion.y_m) &&
                  same_bits(a.motion.vx_mps, b.motion.vx_mps) &&
                  same_bits(a.motion.vy_mps, b.motion.vy_mps))
          << tick << " " << i;
      ASSERT_TRUE(same_bits(a.heading_rad, b.heading_rad)) << tick << " " << i;
      ASSERT_TRUE(same_bits(a.domain_radius_m, b.domain_radius_m)) << tick << " " << i;
      ASSERT_TRUE(same_bits(a.cpa.tcpa_s, b.cpa.tcpa_s) && same_bits(a.cpa.dcpa_m, b.cpa.dcpa_m) &&
                  same_bits(a.cpa.range_m, b.cpa.range_m) &&
                  same_bits(a.cpa.range_rate_mps, b.cpa.range_rate_mps) &&
                  a.cpa.status == b.cpa.status)
          << tick << " " << i;
      ASSERT_TRUE(same_bits(a.risk, b.risk)) << tick << " " << i;
      ASSERT_TRUE(same_bits(a.age_s, b.age_s)) << tick << " " << i;
      ASSERT_EQ(a.privileged, b.privileged) << tick << " " << i;
      ++compared;
    }
  }
  // The run must have filled the table and met ties, or it shows little.
  EXPECT_GT(full_ticks, 1000);
  EXPECT_GT(tie_ticks, 100);
  EXPECT_GT(compared, 30000);
}

}  // namespace
}  // namespace usv::fw::test::ais_targets_test
