#pragma once
// The other vessels the AIS transponder reports: a fixed table of up to kCapacity targets
// keyed by MMSI, filled from the decoded AIS PGNs (usv/n2k/ais.hpp), each dead-reckoned
// from its last report, dropped when stale, and ranked by collision risk so that the most
// relevant kMaxSelected can be handed to the COLREG unit and the controller. The per-target
// functions (reporting interval, dead reckoning, safety domain, risk) are ais_risk.hpp's.
//
//   AisTargetTable ais(config);
//   ais.ingest(position_report, datum, own, rx_us);   // 129038 / 129039
//   ais.ingest(static_a, rx_us);                      // 129794, 129809, 129810
//   ais.expire(now_us);                               // each tick
//   n = ais.select(now_us, own, out, kMaxSelected);   // each tick: ranked, dead-reckoned
//
// Positions are stored in the local frame (x east, y north) of the datum given with each
// report. Dead reckoning is a straight line along the reported COG at the reported SOG
// from the report's receive time. The rate of turn is kept (when plausible) but not used
// to bend the prediction: on the recorded buses a transponder sends a constant, false rate
// whenever the vessel's heading is not available (tests/data/real-n2k/README.md), and a
// false turn would move a target off its true track.
//
// Stale: M.1371 (Annex 1, table 1 and 2) gives the reporting interval by class and speed;
// a target is dropped after `missed_reports` intervals without a position report (and at
// least `min_stale_s`):
//   class A at anchor or moored and <= 3 kn: 180 s; <= 14 kn: 10 s; <= 23 kn: 6 s; else 2 s
//   class B (the carrier-sense rates, the slower ones): <= 2 kn: 180 s; else 30 s
//   SOG not available: the slowest (180 s).
// With the defaults (3 missed reports) a moving class A target lives 30 s without a report,
// a moving class B 90 s, a slow or moored one 9 min.
//
// Bad input is ignored and counted (AisTargetDiagnostics): MMSI 0 or our own MMSI, a report
// the transponder marks as our own ("own information", transceiver code 4), a target
// within own_echo_radius_m of our own position, no position, no course while making way
// (a report with COG not available is accepted only as a vessel at rest: SOG known and
// below stationary_speed_mps), a position the datum cannot place (no datum, beyond 50 km).
// When the table is full, a new target displaces the least relevant one (lowest risk;
// targets known only from static data first) if it is more relevant, else it is refused;
// both are counted.
//
// The ranking is amortised: reports come every 2-10 s (class A) or 30 s-3 min (class B),
// a tick every 80 ms, so select() does not evaluate every target every call. It evaluates
// exactly (dead reckoning to now, control::compute_cpa, traffic_risk) the targets the last
// call chose, every target reported (or given static data) since its last evaluation, and
// a sweep of kSweep table slots, round robin; the others keep the risk and range of their
// last evaluation. The kMaxSelected with the highest of these keys are chosen; a chosen one
// whose key is not of this call is then evaluated and the choice made again, and if that
// still chooses one not evaluated, every target is evaluated (the choice then exact). So:
//   - a target reported since the last call is ranked with its new report at once: a new
//     report of a close, dangerous vessel is chosen (and its encounter decided) in the tick
//     the report arrives in;
//   - every target is evaluated at least once every kReevaluateCalls calls (the sweep),
//     whatever else happens: a target that becomes dangerous without a report (our own
//     course changed, or it closes on us) is chosen within kReevaluateCalls ticks;
//   - the chosen are evaluated every call: their positions, CPAs and risks, and their order
//     (highest risk first, then nearer, then table order), are those of now;
//   - with at most kMaxSelected targets in the table every one is chosen every call: the
//     result is then exactly one stable sort of all by risk and range.
// Nothing is dropped: a target not chosen stays in the table, and is counted when expire()
// or a more relevant newcomer drops it (the newcomer's relevance and the eviction compare
// exact risks of every target now, not the amortised keys).
//
// Cost: ingest O(kCapacity) (the MMSI lookup; a full table also ranks every target exactly
// when a new vessel arrives), expire O(1) while no target can be stale, else O(kCapacity),
// select O(kCapacity x kMaxSelected) compares plus, typically, kMaxSelected + kSweep + the
// reports since the last call exact evaluations (about 270 instructions each on x86-64:
// two hypot), at most kCapacity of them; docs/performance.md. No heap, no OS calls, no
// exceptions.
// Context: one thread.
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>

#include "usv/control/cpa.hpp"
#include "usv/control/geodesy.hpp"
#include "usv/n2k/ais.hpp"

namespace usv::fw {

struct AisTargetConfig {
  std::uint32_t own_mmsi = 0;  // 0: none (the vessel carries no transponder)
  // A target reported this close to our own position is our own transponder's echo.
  double own_echo_radius_m = 5.0;
  // Size assumed until static data gives one (and when it gives 0 = not available): a
  // class-B-sized craft, the commonest vessel a small USV meets (AIS static data comes
  // only every 6 min, so most targets are first seen without it).
  double default_length_m = 15.0;
  double default_beam_m = 5.0;
  // Stale after this many reporting intervals without a position report, at least min_stale_s.
  double missed_reports = 3.0;
  double min_stale_s = 10.0;
  // A target known only from static data is dropped after this.
  double static_only_stale_s = 540.0;
  // Below this SOG a report without a COG is a vessel at rest.
  double stationary_speed_mps = 0.25;
  // Risk horizon (traffic_risk's T) and the safety domain (control/cpa.hpp).
  double risk_horizon_s = 120.0;
  control::DomainParams domain{};
};

enum class AisIngest : std::uint8_t {
  kAdded,       // a new target
  kUpdated,     // a known target
  kIgnored,     // bad input, counted (see AisTargetDiagnostics)
  kDroppedFull  // table full and the report's vessel the least relevant, counted
};

// Counters only grow.
struct AisTargetDiagnostics {
  std::uint64_t position_reports = 0;  // position reports offered
  std::uint64_t static_reports = 0;    // static data reports offered
  std::uint64_t mmsi_zero = 0;
  std::uint64_t own_vessel = 0;     // our MMSI, or marked "own information"
  std::uint64_t own_position = 0;   // within own_echo_radius_m of us
  std::uint64_t no_position = 0;    // latitude or longitude not available
  std::uint64_t no_course = 0;      // COG not available while making way (or SOG unknown)
  std::uint64_t out_of_area = 0;    // no datum, or beyond the local frame's range
  std::uint64_t stale_dropped = 0;  // dropped by expire()
  std::uint64_t evicted = 0;        // displaced by a more relevant new target
  std::uint64_t refused_full = 0;   // new target refused: the least relevant
};

struct AisTarget {
  bool used = false;
  bool have_position = false;  // false: known from static data only
  std::uint32_t mmsi = 0;
  n2k::AisClass ais_class = n2k::AisClass::kA;
  // The last position report, in the local frame, at report_us.
  double x_m = 0, y_m = 0;
  double cog_rad = 0, sog_mps = 0;  // a vessel at rest without COG: 0, 0
  std::optional<double> heading_rad;
  std::optional<double> rate_of_turn_radps;  // only a plausible one (see the top)
  std::optional<n2k::AisNavStatus> nav_status;
  std::uint64_t report_us = 0;
  std::uint64_t static_us = 0;  // last static data (0: none)
  // Size: from static data when it gave one, else the configured default.
  bool size_known = false;
  double length_m = 0, beam_m = 0;
  bool have_offsets = false;
  double ref_from_bow_m = 0, ref_from_starboard_m = 0;
  std::optional<std::uint8_t> ship_type;
  n2k::AisName name{};
};

// Our own vessel, for the own-position check and the ranking.
struct OwnShip {
  bool valid = false;  // false: no position estimate (nothing is placed or ranked)
  double x_m = 0, y_m = 0, vx_mps = 0, vy_mps = 0;
};

// A target as handed on: dead-reckoned to the query time, with its CPA and risk.
struct RankedTarget {
  std::uint32_t mmsi = 0;
  control::MovingPoint motion;  // at the query time
  double heading_rad = 0;       // its heading, or its COG without one
  double domain_radius_m = 0;   // control::safety_domain_radius_m
  control::Cpa cpa;             // against our present velocity
  double risk = 0;              // control::traffic_risk, [0, 1]
  double age_s = 0;             // since its last position report
  // Rule 18: not under command, restricted in manoeuvrability, constrained by draught,
  // fishing or sailing: a power-driven vessel keeps out of its way.
  bool privileged = false;
};

class AisTargetTable {
 public:
  static constexpr std::size_t kCapacity = 64;
  static constexpr std::size_t kMaxSelected = 16;
  // select()'s round-robin sweep: slots evaluated per call, and so the calls within which
  // every target is evaluated at least once (8 ticks, 0.64 s at the 80 ms tick).
  static constexpr std::size_t kSweep = 8;
  static constexpr std::size_t kReevaluateCalls = kCapacity / kSweep;
  static_assert(kCapacity % kSweep == 0, "the sweep visits every slot in whole calls");

  explicit AisTargetTable(const AisTargetConfig& cfg = AisTargetConfig{}) noexcept : cfg_(cfg) {}

  // A position report received at rx_us, placed with `datum`. Checks, in order: MMSI 0,
  // own vessel, no position, no course, datum, own position (needs own.valid).
  AisIngest ingest(const n2k::AisPositionReport& r, const control::GeodeticDatum& datum,
                   const OwnShip& own, std::uint64_t rx_us) noexcept;
  // Static data: size, name, type. A vessel not yet in the table is entered without a
  // position (if there is room without displacing a positioned one).
  AisIngest ingest(const n2k::AisClassAStatic& s, std::uint64_t rx_us) noexcept;
  AisIngest ingest(const n2k::AisClassBStaticA& s, std::uint64_t rx_us) noexcept;
  AisIngest ingest(const n2k::AisClassBStaticB& s, std::uint64_t rx_us) noexcept;

  // Drops the stale targets (see the top). Cost: O(1) until the first time a target could
  // be stale, then O(kCapacity).
  void expire(std::uint64_t now_us) noexcept;

  // The most relevant targets with a position, highest risk first (ties: nearer first,
  // then table order), at most min(max, kMaxSelected), dead-reckoned to now_us, their CPA
  // and risk against `own` now: the first of the kMaxSelected the amortised ranking chooses
  // (see the top). Returns the number written. Call once per tick (each call advances the
  // sweep). Nothing is written or evaluated without own.valid, a null `out` or max 0. Cost:
  // see the top; no trigonometry.
  std::size_t select(std::uint64_t now_us, const OwnShip& own, RankedTarget* out,
                     std::size_t max) noexcept;

  [[nodiscard]] const AisTarget* find(std::uint32_t mmsi) const noexcept;
  [[nodiscard]] std::size_t size() const noexcept;
  // Every slot, for --scan and the log (skip the unused ones).
  [[nodiscard]] const std::array<AisTarget, kCapacity>& slots() const noexcept { return t_; }
  [[nodiscard]] const AisTargetDiagnostics& diagnostics() const noexcept { return diag_; }
  [[nodiscard]] const AisTargetConfig& config() const noexcept { return cfg_; }

 private:
  AisTarget* find_mut(std::uint32_t mmsi) noexcept;
  // A slot for a new vessel of relevance `relevance` (a static-only entry: -1): a free one,
  // else the least relevant if below it. nullptr: refused.
  AisTarget* make_room(double relevance, bool positioned, const OwnShip* own,
                       std::uint64_t now_us) noexcept;
  AisTarget* static_slot(std::uint32_t mmsi, std::uint64_t rx_us, AisIngest& result) noexcept;
  void set_size(AisTarget& t, const n2k::AisDimensions& d) const noexcept;
  // What a slot's report implies, computed when the report (or its static data) arrives
  // rather than every tick: its velocity, safety domain and stale limit (t in t_).
  struct Derived {
    double vx_mps = 0, vy_mps = 0;  // sog sin(cog), sog cos(cog)
    double domain_m = 0;            // domain_radius_m
    double stale_s = 0;             // expire()'s limit for its age
    std::uint64_t fresh_us = 0;     // an age up to this is below stale_s for certain
    // Before this time the slot is not stale for certain (its time plus fresh_us, plus 1;
    // 0: no such time, a limit below 0 or NaN).
    std::uint64_t fresh_before_us = 0;
  };
  void refresh(const AisTarget& t) noexcept;
  // A slot's last exact evaluation by select(): its key for the choice, and what it hands on.
  struct Evaluated {
    control::MovingPoint motion;  // dead-reckoned to that call's time
    control::Cpa cpa;
    double risk = 0;
    std::uint64_t call = 0;  // the select() call that made it (0: none)
  };
  static_assert(kCapacity <= 64, "one bit a slot in the masks below");
  [[nodiscard]] bool positioned(std::size_t j) const noexcept {
    return (positioned_mask_ >> j & 1u) != 0;
  }
  // Slot j emptied (expired or evicted): out of the masks.
  void forget(std::size_t j) noexcept;
  void evaluate(std::size_t j, const control::MovingPoint& us, std::uint64_t now_us) noexcept;
  // The slots of the kMaxSelected highest keys, in rank order; returns how many.
  std::size_t choose(std::array<std::size_t, kMaxSelected>& top) const noexcept;

  AisTargetConfig cfg_;
  std::array<AisTarget, kCapacity> t_{};
  std::array<Derived, kCapacity> derived_{};
  std::array<Evaluated, kCapacity> eval_{};
  std::uint64_t calls_ = 0;        // select() calls that evaluated
  std::uint64_t pending_ = 0;      // bit j: slot j reported (or static data) since evaluated
  std::uint64_t chosen_mask_ = 0;  // bit j: slot j among the last call's choice
  // Bit j: t_[j].used && t_[j].have_position, set by refresh() and cleared by forget().
  std::uint64_t positioned_mask_ = 0;
  // t_[j].mmsi of a used slot, else 0 (an MMSI the table never holds), packed for the
  // lookup: set by refresh(), cleared by forget().
  std::array<std::uint32_t, kCapacity> mmsi_{};
  // Before this time no used slot is stale (each is below its Derived::fresh_before_us):
  // at most the smallest of the slots' limits, lowered by refresh() and made exact again by
  // each full pass of expire(), which it lets skip the pass.
  std::uint64_t all_fresh_before_us_ = 0;
  std::array<std::size_t, kMaxSelected> chosen_{};  // that choice, in rank order
  std::size_t n_chosen_ = 0;
  std::size_t sweep_at_ = 0;  // the first slot of the next call's sweep
  AisTargetDiagnostics diag_{};
  // Own ship at the last position report: the ranking used when making room for static data.
  OwnShip last_own_{};
  std::uint64_t last_us_ = 0;
};

}  // namespace usv::fw
