#include "usv/fw/ais_targets.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "usv/control/angles.hpp"
#include "usv/fw/ais_risk.hpp"

namespace usv::fw {
namespace {
using ais::own_point;
using ais::predict;
using ais::seconds_between;

constexpr double kDegToRad = control::kPi / 180.0;

template <std::size_t N>
void copy_name(n2k::AisName& out, const std::array<char, N>& in) noexcept {
  out.fill('\0');
  for (std::size_t i = 0; i < N && i + 1 < out.size() && in[i] != '\0'; ++i) out[i] = in[i];
}
}  // namespace

void AisTargetTable::refresh(const AisTarget& t) noexcept {
  Derived& d = derived_[static_cast<std::size_t>(&t - t_.data())];
  d.vx_mps = t.sog_mps * std::sin(t.cog_rad);
  d.vy_mps = t.sog_mps * std::cos(t.cog_rad);
  d.domain_m = ais::domain_radius_m(t, cfg_);
  if (t.have_position) {
    d.stale_s = cfg_.missed_reports * ais::reporting_interval_s(t);
    if (d.stale_s < cfg_.min_stale_s) d.stale_s = cfg_.min_stale_s;
  } else {
    d.stale_s = cfg_.static_only_stale_s;
  }
}

AisTarget* AisTargetTable::find_mut(std::uint32_t mmsi) noexcept {
  for (AisTarget& t : t_) {
    if (t.used && t.mmsi == mmsi) return &t;
  }
  return nullptr;
}

const AisTarget* AisTargetTable::find(std::uint32_t mmsi) const noexcept {
  for (const AisTarget& t : t_) {
    if (t.used && t.mmsi == mmsi) return &t;
  }
  return nullptr;
}

std::size_t AisTargetTable::size() const noexcept {
  std::size_t n = 0;
  for (const AisTarget& t : t_) n += t.used ? 1u : 0u;
  return n;
}

AisTarget* AisTargetTable::make_room(double new_relevance, bool positioned, const OwnShip* own,
                                     std::uint64_t now_us) noexcept {
  AisTarget* least = nullptr;
  double least_rel = 0;
  for (AisTarget& t : t_) {
    if (!t.used) return &t;
    double r = t.have_position ? 0.0 : -1.0;
    if (own != nullptr && own->valid && t.have_position) {
      const Derived& d = derived_[static_cast<std::size_t>(&t - t_.data())];
      control::Cpa c;
      r = ais::risk_of(own_point(*own), predict(t, d.vx_mps, d.vy_mps, now_us), d.domain_m,
                       cfg_.risk_horizon_s, c);
    } else if (own != nullptr) {
      r = -1.0;
    }
    // Ties: the one reported longest ago goes first.
    if (least == nullptr || r < least_rel || (r == least_rel && t.report_us < least->report_us)) {
      least = &t;
      least_rel = r;
    }
  }
  // A static-only newcomer never displaces a positioned target.
  if (least == nullptr || !(least_rel < new_relevance) || (!positioned && least->have_position)) {
    ++diag_.refused_full;
    return nullptr;
  }
  ++diag_.evicted;
  *least = AisTarget{};
  return least;
}

AisIngest AisTargetTable::ingest(const n2k::AisPositionReport& r,
                                 const control::GeodeticDatum& datum, const OwnShip& own,
                                 std::uint64_t rx_us) noexcept {
  ++diag_.position_reports;
  if (r.mmsi == 0) {
    ++diag_.mmsi_zero;
    return AisIngest::kIgnored;
  }
  // Transceiver code 4 is "own information, not broadcast": the transponder's own vessel.
  if ((cfg_.own_mmsi != 0 && r.mmsi == cfg_.own_mmsi) || r.transceiver == 4) {
    ++diag_.own_vessel;
    return AisIngest::kIgnored;
  }
  if (!r.latitude_deg || !r.longitude_deg) {
    ++diag_.no_position;
    return AisIngest::kIgnored;
  }
  double cog = 0, sog = 0;
  if (r.cog_rad && r.sog_mps) {
    cog = *r.cog_rad;
    sog = *r.sog_mps;
  } else if (!r.cog_rad && r.sog_mps && *r.sog_mps < cfg_.stationary_speed_mps) {
    sog = 0;  // at rest: no course needed
  } else {
    ++diag_.no_course;
    return AisIngest::kIgnored;
  }
  control::LocalPoint p;
  if (control::geodetic_to_local(datum, *r.latitude_deg * kDegToRad, *r.longitude_deg * kDegToRad,
                                 p) != control::GeodesyStatus::kOk) {
    ++diag_.out_of_area;
    return AisIngest::kIgnored;
  }
  if (own.valid && std::hypot(p.east_m - own.x_m, p.north_m - own.y_m) < cfg_.own_echo_radius_m) {
    ++diag_.own_position;
    return AisIngest::kIgnored;
  }
  last_own_ = own;
  last_us_ = rx_us;

  AisTarget fresh;
  fresh.used = true;
  fresh.have_position = true;
  fresh.mmsi = r.mmsi;
  fresh.ais_class = r.ais_class;
  fresh.x_m = p.east_m;
  fresh.y_m = p.north_m;
  fresh.cog_rad = cog;
  fresh.sog_mps = sog;
  fresh.heading_rad = r.heading_rad;
  fresh.nav_status = r.nav_status;
  // A rate of turn only with a heading (the recorded transponders send a false constant
  // without one) and below M.1371's "no turn indicator" code.
  if (r.rate_of_turn_radps && r.heading_rad &&
      std::fabs(*r.rate_of_turn_radps) < n2k::kAisRotNoIndicator_radps) {
    fresh.rate_of_turn_radps = r.rate_of_turn_radps;
  }
  fresh.report_us = rx_us;

  AisIngest result = AisIngest::kUpdated;
  AisTarget* t = find_mut(r.mmsi);
  if (t == nullptr) {
    t = make_room(ais::relevance(fresh, own, rx_us, cfg_), true, &own, rx_us);
    if (t == nullptr) return AisIngest::kDroppedFull;
    result = AisIngest::kAdded;
  } else {
    // Keep what static data gave.
    fresh.static_us = t->static_us;
    fresh.size_known = t->size_known;
    fresh.length_m = t->length_m;
    fresh.beam_m = t->beam_m;
    fresh.have_offsets = t->have_offsets;
    fresh.ref_from_bow_m = t->ref_from_bow_m;
    fresh.ref_from_starboard_m = t->ref_from_starboard_m;
    fresh.ship_type = t->ship_type;
    fresh.name = t->name;
    if (!t->have_position) result = AisIngest::kAdded;
  }
  *t = fresh;
  refresh(*t);
  return result;
}

AisTarget* AisTargetTable::static_slot(std::uint32_t mmsi, std::uint64_t rx_us,
                                       AisIngest& result) noexcept {
  ++diag_.static_reports;
  result = AisIngest::kIgnored;
  if (mmsi == 0) {
    ++diag_.mmsi_zero;
    return nullptr;
  }
  if (cfg_.own_mmsi != 0 && mmsi == cfg_.own_mmsi) {
    ++diag_.own_vessel;
    return nullptr;
  }
  AisTarget* t = find_mut(mmsi);
  result = AisIngest::kUpdated;
  if (t == nullptr) {
    t = make_room(-1.0, false, last_own_.valid ? &last_own_ : nullptr, last_us_);
    if (t == nullptr) {
      result = AisIngest::kDroppedFull;
      return nullptr;
    }
    t->used = true;
    t->mmsi = mmsi;
    t->report_us = rx_us;
    result = AisIngest::kAdded;
  }
  t->static_us = rx_us;
  return t;
}

void AisTargetTable::set_size(AisTarget& t, const n2k::AisDimensions& d) const noexcept {
  // M.1371: dimensions of 0 are "not available".
  if (d.length_m && d.beam_m && *d.length_m > 0 && *d.beam_m > 0) {
    t.size_known = true;
    t.length_m = *d.length_m;
    t.beam_m = *d.beam_m;
    t.have_offsets = d.ref_from_bow_m && d.ref_from_starboard_m &&
                     *d.ref_from_bow_m <= *d.length_m && *d.ref_from_starboard_m <= *d.beam_m;
    t.ref_from_bow_m = t.have_offsets ? *d.ref_from_bow_m : 0.0;
    t.ref_from_starboard_m = t.have_offsets ? *d.ref_from_starboard_m : 0.0;
  }
}

AisIngest AisTargetTable::ingest(const n2k::AisClassAStatic& s, std::uint64_t rx_us) noexcept {
  AisIngest result = AisIngest::kIgnored;
  AisTarget* t = static_slot(s.mmsi, rx_us, result);
  if (t == nullptr) return result;
  if (!t->have_position) t->ais_class = n2k::AisClass::kA;
  set_size(*t, s.dimensions);
  t->ship_type = s.ship_type;
  copy_name(t->name, s.name);
  refresh(*t);
  return result;
}

AisIngest AisTargetTable::ingest(const n2k::AisClassBStaticA& s, std::uint64_t rx_us) noexcept {
  AisIngest result = AisIngest::kIgnored;
  AisTarget* t = static_slot(s.mmsi, rx_us, result);
  if (t == nullptr) return result;
  if (!t->have_position) t->ais_class = n2k::AisClass::kB;
  copy_name(t->name, s.name);
  refresh(*t);
  return result;
}

AisIngest AisTargetTable::ingest(const n2k::AisClassBStaticB& s, std::uint64_t rx_us) noexcept {
  AisIngest result = AisIngest::kIgnored;
  AisTarget* t = static_slot(s.mmsi, rx_us, result);
  if (t == nullptr) return result;
  if (!t->have_position) t->ais_class = n2k::AisClass::kB;
  set_size(*t, s.dimensions);
  t->ship_type = s.ship_type;
  refresh(*t);
  return result;
}

void AisTargetTable::expire(std::uint64_t now_us) noexcept {
  for (std::size_t j = 0; j < kCapacity; ++j) {
    AisTarget& t = t_[j];
    if (!t.used) continue;
    // The limit was set with the report (refresh): the one reporting_interval_s implies.
    const double age = seconds_between(t.have_position ? t.report_us : t.static_us, now_us);
    if (age > derived_[j].stale_s) {
      t = AisTarget{};
      ++diag_.stale_dropped;
    }
  }
}

std::size_t AisTargetTable::select(std::uint64_t now_us, const OwnShip& own, RankedTarget* out,
                                   std::size_t max) const noexcept {
  if (!own.valid || out == nullptr) return 0;
  if (max > kMaxSelected) max = kMaxSelected;
  if (max == 0) return 0;
  const control::MovingPoint us = own_point(own);
  // First every target's risk with sqrt(x^2 + y^2) for the two hypot of its CPA: within a
  // few ulps of the exact risk (range and miss distance within 2 ulps, the rest the same
  // operations). A target whose approximation is below the max-th largest by more than
  // that margin has a smaller exact risk than max others and cannot be chosen; only the
  // others are ranked exactly. An approximation that could over- or underflow is no bound:
  // that target is always ranked exactly.
  std::array<double, kCapacity> approx{};
  std::array<bool, kCapacity> bound{};
  std::array<double, kCapacity> bounds{};  // the bounds alone, for the max-th largest
  std::size_t n_bounds = 0, n_positioned = 0;
  for (std::size_t j = 0; j < kCapacity; ++j) {
    const AisTarget& t = t_[j];
    if (!t.used || !t.have_position) continue;
    ++n_positioned;
    const Derived& d = derived_[j];
    bound[j] = ais::approximate_risk(us, predict(t, d.vx_mps, d.vy_mps, now_us), d.domain_m,
                                     cfg_.risk_horizon_s, approx[j]);
    if (bound[j]) bounds[n_bounds++] = approx[j];
  }
  if (n_positioned == 0) return 0;
  constexpr double kMargin =
      256.0 * static_cast<double>(std::numeric_limits<control::Scalar>::epsilon());
  double cut = -1.0;
  if (n_bounds >= max) {
    const auto kth = bounds.begin() + static_cast<std::ptrdiff_t>(max - 1);
    std::nth_element(bounds.begin(), kth, bounds.begin() + static_cast<std::ptrdiff_t>(n_bounds),
                     [](double a, double b) { return a > b; });
    cut = *kth * (1.0 - kMargin);
  }

  // The chosen, ranked exactly as one stable sort of all would (higher risk first, then
  // nearer, then table order): each candidate is written to a free place of out (or over the
  // last-ranked one when out is full and it ranks before it), its key kept in order by
  // insertion; out is put in that order at the end.
  struct Key {
    double risk;
    control::Scalar range_m;
    std::size_t at;  // its place in out
  };
  const auto before = [](double risk, control::Scalar range_m, const Key& b) {
    if (risk != b.risk) return risk > b.risk;
    return range_m < b.range_m;
  };
  std::array<Key, kMaxSelected> keys{};
  std::size_t n = 0;
  for (std::size_t j = 0; j < kCapacity; ++j) {
    const AisTarget& t = t_[j];
    if (!t.used || !t.have_position) continue;
    if (bound[j] && approx[j] < cut) continue;
    const Derived& d = derived_[j];
    const control::MovingPoint motion = predict(t, d.vx_mps, d.vy_mps, now_us);
    control::Cpa cpa;
    const double risk = ais::risk_of(us, motion, d.domain_m, cfg_.risk_horizon_s, cpa);
    std::size_t k = n;
    while (k > 0 && before(risk, cpa.range_m, keys[k - 1])) --k;
    if (k >= max) continue;
    // Its place in out: the next free one, or the one of the key pushed out.
    const std::size_t at = n < max ? n : keys[max - 1].at;
    const std::size_t last = n < max ? n : max - 1;
    for (std::size_t m = last; m > k; --m) keys[m] = keys[m - 1];
    keys[k] = Key{risk, cpa.range_m, at};
    if (n < max) ++n;
    RankedTarget& r = out[at];
    r.mmsi = t.mmsi;
    r.motion = motion;
    r.heading_rad = t.heading_rad ? *t.heading_rad : t.cog_rad;
    r.domain_radius_m = d.domain_m;
    r.cpa = cpa;
    r.risk = risk;
    r.age_s = seconds_between(t.report_us, now_us);
    r.privileged = ais::privileged(t.nav_status);
  }
  // Rank i's entry is at out[keys[i].at]: follow each cycle of the permutation once.
  std::array<bool, kMaxSelected> placed{};
  for (std::size_t i = 0; i < n; ++i) {
    if (placed[i] || keys[i].at == i) continue;
    const RankedTarget held = out[i];
    std::size_t dst = i;
    for (;;) {
      const std::size_t src = keys[dst].at;
      placed[dst] = true;
      if (src == i) {
        out[dst] = held;
        break;
      }
      out[dst] = out[src];
      dst = src;
    }
  }
  return n;
}

}  // namespace usv::fw
