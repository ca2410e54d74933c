#include "usv/fw/ais_targets.hpp"

#include <cmath>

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
  // expire()'s integer pre-test. For a <= fresh_us (< 2^53, so exact in a double),
  // a * 1e-6 rounds to at most a * 1e-6 * (1 + 2^-52) < stale_s: the 1e-9 margin and the
  // 2 us cover every rounding. 0 (no pre-test) for a limit not in [0, 1e9) s.
  d.fresh_us = 0;
  if (d.stale_s >= 0.0 && d.stale_s < 1e9) {
    d.fresh_us = static_cast<std::uint64_t>(d.stale_s * 1e6 * (1.0 - 1e-9));
    d.fresh_us = d.fresh_us > 2 ? d.fresh_us - 2 : 0;
  }
  // For a time up to from + fresh_us expire() keeps the slot: after `from` by the
  // pre-test, at or before it because an age of 0 is not above a limit >= 0.
  d.fresh_before_us = 0;
  if (d.stale_s >= 0.0) {
    const std::uint64_t from = t.have_position ? t.report_us : t.static_us;
    constexpr std::uint64_t kMax = ~0ull;
    d.fresh_before_us = from < kMax - d.fresh_us ? from + d.fresh_us + 1 : kMax;
  }
  if (d.fresh_before_us < all_fresh_before_us_) all_fresh_before_us_ = d.fresh_before_us;
  const std::uint64_t bit = 1ull << static_cast<std::size_t>(&t - t_.data());
  pending_ |= bit;
  positioned_mask_ = t.used && t.have_position ? positioned_mask_ | bit : positioned_mask_ & ~bit;
  mmsi_[static_cast<std::size_t>(&t - t_.data())] = t.used ? t.mmsi : 0;
}

void AisTargetTable::forget(std::size_t j) noexcept {
  t_[j] = AisTarget{};
  positioned_mask_ &= ~(1ull << j);
  mmsi_[j] = 0;
}

AisTarget* AisTargetTable::find_mut(std::uint32_t mmsi) noexcept {
  const AisTarget* t = find(mmsi);
  return t == nullptr ? nullptr : &t_[static_cast<std::size_t>(t - t_.data())];
}

const AisTarget* AisTargetTable::find(std::uint32_t mmsi) const noexcept {
  if (mmsi == 0) return nullptr;  // never a used slot's
  for (std::size_t j = 0; j < kCapacity; ++j) {
    if (mmsi_[j] == mmsi) return &t_[j];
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
  forget(static_cast<std::size_t>(least - t_.data()));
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
  if (now_us < all_fresh_before_us_) return;  // every slot below its limit for certain
  std::uint64_t fresh_before = ~0ull;
  for (std::size_t j = 0; j < kCapacity; ++j) {
    AisTarget& t = t_[j];
    if (!t.used) continue;
    // The limit was set with the report (refresh): the one reporting_interval_s implies.
    const std::uint64_t from = t.have_position ? t.report_us : t.static_us;
    const bool fresh = now_us > from && now_us - from <= derived_[j].fresh_us;  // certainly not
    if (!fresh && seconds_between(from, now_us) > derived_[j].stale_s) {
      forget(j);
      ++diag_.stale_dropped;
      continue;
    }
    if (derived_[j].fresh_before_us < fresh_before) fresh_before = derived_[j].fresh_before_us;
  }
  all_fresh_before_us_ = fresh_before;
}

void AisTargetTable::evaluate(std::size_t j, const control::MovingPoint& us,
                              std::uint64_t now_us) noexcept {
  const Derived& d = derived_[j];
  Evaluated& e = eval_[j];
  e.motion = predict(t_[j], d.vx_mps, d.vy_mps, now_us);
  e.risk = ais::risk_of(us, e.motion, d.domain_m, cfg_.risk_horizon_s, e.cpa);
  e.call = calls_;
}

std::size_t AisTargetTable::choose(std::array<std::size_t, kMaxSelected>& top) const noexcept {
  // Higher risk first, then nearer, then table order: a total order, so the result does not
  // depend on the order of insertion, and ties come out as one stable sort of all would
  // give them. The last call's choice goes in first (nearly in order already): most of the
  // others then fail the first compare, with the last-ranked one.
  const auto before = [this](std::size_t a, std::size_t b) {
    const Evaluated &x = eval_[a], &y = eval_[b];
    if (x.risk != y.risk) return x.risk > y.risk;
    if (x.cpa.range_m != y.cpa.range_m) return x.cpa.range_m < y.cpa.range_m;
    return a < b;
  };
  std::size_t n = 0;
  const auto insert = [&](std::size_t j) {
    std::size_t k = n < kMaxSelected ? n++ : n - 1;
    for (; k > 0 && before(j, top[k - 1]); --k) top[k] = top[k - 1];
    top[k] = j;
  };
  for (std::size_t i = 0; i < n_chosen_; ++i) {
    if (positioned(chosen_[i])) insert(chosen_[i]);
  }
  std::uint64_t rest = positioned_mask_ & ~chosen_mask_;
  // Until the choice is full every one goes in.
  for (; rest != 0 && n < kMaxSelected; rest &= rest - 1) {
    insert(static_cast<std::size_t>(__builtin_ctzll(rest)));
  }
  if (rest == 0) return n;
  // Then only one ranked before the last chosen, whose key is held here (before() on it).
  std::size_t last = top[kMaxSelected - 1];
  double last_risk = eval_[last].risk;
  control::Scalar last_range = eval_[last].cpa.range_m;
  for (; rest != 0; rest &= rest - 1) {
    const auto j = static_cast<std::size_t>(__builtin_ctzll(rest));
    const Evaluated& x = eval_[j];
    const bool ahead = x.risk != last_risk           ? x.risk > last_risk
                       : x.cpa.range_m != last_range ? x.cpa.range_m < last_range
                                                     : j < last;
    if (!ahead) continue;
    insert(j);
    last = top[kMaxSelected - 1];
    last_risk = eval_[last].risk;
    last_range = eval_[last].cpa.range_m;
  }
  return n;
}

std::size_t AisTargetTable::select(std::uint64_t now_us, const OwnShip& own, RankedTarget* out,
                                   std::size_t max) noexcept {
  if (!own.valid || out == nullptr) return 0;
  if (max > kMaxSelected) max = kMaxSelected;
  if (max == 0) return 0;
  const control::MovingPoint us = own_point(own);
  ++calls_;
  // The last call's choice, what was reported since, and the sweep's slots.
  constexpr std::uint64_t kSlots = kCapacity == 64 ? ~0ull : (1ull << kCapacity) - 1;
  constexpr std::uint64_t kSweepBits = (1ull << kSweep) - 1;
  const std::uint64_t sweep = ((kSweepBits << sweep_at_) & kSlots) |
                              (sweep_at_ == 0 ? 0 : kSweepBits >> (kCapacity - sweep_at_));
  sweep_at_ = (sweep_at_ + kSweep) % kCapacity;
  std::size_t evaluated = 0;
  for (std::uint64_t m = pending_ | chosen_mask_ | sweep; m != 0; m &= m - 1) {
    const auto j = static_cast<std::size_t>(__builtin_ctzll(m));
    if (positioned(j)) {
      evaluate(j, us, now_us);
      ++evaluated;
    }
  }
  // Static data alone: its position report will mark it again.
  pending_ = 0;
  // A positioned target is chosen, or was reported since the last call, unless that call
  // chose kMaxSelected: none evaluated and none chosen is an empty table.
  if (evaluated == 0 && n_chosen_ == 0) return 0;

  // A target chosen on an older key is evaluated and the choice made again; if that still
  // chooses one on an older key, every target is evaluated (the choice then exact).
  std::array<std::size_t, kMaxSelected> top{};
  std::size_t n = choose(top);
  for (int round = 0; round < 2; ++round) {
    bool current = true;
    for (std::size_t i = 0; i < n; ++i) {
      if (eval_[top[i]].call == calls_) continue;
      current = false;
      if (round == 0) evaluate(top[i], us, now_us);
    }
    if (current) break;
    if (round == 1) {
      for (std::size_t j = 0; j < kCapacity; ++j) {
        if (positioned(j) && eval_[j].call != calls_) evaluate(j, us, now_us);
      }
    }
    n = choose(top);
  }

  chosen_mask_ = 0;
  for (std::size_t i = 0; i < n; ++i) chosen_mask_ |= 1ull << top[i];
  chosen_ = top;
  n_chosen_ = n;
  if (n > max) n = max;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t j = top[i];
    const AisTarget& t = t_[j];
    const Evaluated& e = eval_[j];
    RankedTarget& r = out[i];
    r.mmsi = t.mmsi;
    r.motion = e.motion;
    r.heading_rad = t.heading_rad ? *t.heading_rad : t.cog_rad;
    r.domain_radius_m = derived_[j].domain_m;
    r.cpa = e.cpa;
    r.risk = e.risk;
    r.age_s = seconds_between(t.report_us, now_us);
    r.privileged = ais::privileged(t.nav_status);
  }
  return n;
}

}  // namespace usv::fw
