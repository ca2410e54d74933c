#pragma once
// The per-target functions of the AIS target table (ais_targets.hpp), pure: what a target's
// last report implies (its M.1371 reporting interval, its safety domain), where it is now
// (dead reckoning), and how dangerous it is to us (the CPA and control::traffic_risk). No
// state, no heap, no OS calls, no exceptions, nothing fails: a non-finite input gives a
// non-finite position or a CPA marked kNonFinite (control/cpa.hpp), never a trap.
//
//   const control::MovingPoint m = ais::predict(t, vx, vy, now_us);
//   control::Cpa c;
//   const double risk = ais::risk_of(ais::own_point(own), m, domain_m, horizon_s, c);
//
// Context: any thread (no shared state).
#include <cstdint>
#include <optional>

#include "usv/control/cpa.hpp"
#include "usv/fw/ais_targets.hpp"
#include "usv/n2k/ais.hpp"

namespace usv::fw::ais {

// Seconds from from_us to to_us, 0 when to_us is not later. O(1).
[[nodiscard]] inline double seconds_between(std::uint64_t from_us, std::uint64_t to_us) noexcept {
  return to_us > from_us ? static_cast<double>(to_us - from_us) * 1e-6 : 0.0;
}

// Our own vessel as a control::MovingPoint. O(1).
[[nodiscard]] inline control::MovingPoint own_point(const OwnShip& own) noexcept {
  return control::MovingPoint{
      static_cast<control::Scalar>(own.x_m), static_cast<control::Scalar>(own.y_m),
      static_cast<control::Scalar>(own.vx_mps), static_cast<control::Scalar>(own.vy_mps)};
}

// Target t dead-reckoned to now_us from its last report with the velocity (vx, vy) its report
// implies (sog sin(cog), sog cos(cog), computed once per report by the table). A now_us
// before the report gives the reported position. O(1), no trigonometry.
[[nodiscard]] inline control::MovingPoint predict(const AisTarget& t, double vx_mps, double vy_mps,
                                                  std::uint64_t now_us) noexcept {
  const double dt = seconds_between(t.report_us, now_us);
  control::MovingPoint m;
  m.x_m = static_cast<control::Scalar>(t.x_m + vx_mps * dt);
  m.y_m = static_cast<control::Scalar>(t.y_m + vy_mps * dt);
  m.vx_mps = static_cast<control::Scalar>(vx_mps);
  m.vy_mps = static_cast<control::Scalar>(vy_mps);
  return m;
}

// The same with the velocity computed from the report. O(1): a sine and a cosine.
[[nodiscard]] control::MovingPoint predict(const AisTarget& t, std::uint64_t now_us) noexcept;

// The M.1371 reporting interval t's last report implies (ais_targets.hpp, the top), s;
// 180 for a target known only from static data. O(1).
[[nodiscard]] double reporting_interval_s(const AisTarget& t) noexcept;

// Its safety domain radius (control::safety_domain_radius_m) at its reported speed, with its
// size from static data or cfg's default size. O(1): a hypot or two.
[[nodiscard]] double domain_radius_m(const AisTarget& t, const AisTargetConfig& cfg) noexcept;

// Rule 18: not under command, restricted in manoeuvrability, constrained by draught, fishing
// or sailing. False without a navigational status. O(1).
[[nodiscard]] bool privileged(const std::optional<n2k::AisNavStatus>& s) noexcept;

// control::traffic_risk of `m` seen from `us` with this domain and horizon, [0, 1]; `cpa` is
// its CPA (control::compute_cpa, no horizon). O(1): two hypot. Non-finite input gives the
// CPA kNonFinite and the risk traffic_risk gives it.
[[nodiscard]] double risk_of(const control::MovingPoint& us, const control::MovingPoint& m,
                             double domain_m, double horizon_s, control::Cpa& cpa) noexcept;

// The relevance that decides which target a full table evicts: t's risk_of dead-reckoned to
// now_us, or -1 for a target without a position or without our own position. O(1): a sine,
// a cosine and three or four hypot.
[[nodiscard]] double relevance(const AisTarget& t, const OwnShip& own, std::uint64_t now_us,
                               const AisTargetConfig& cfg) noexcept;

}  // namespace usv::fw::ais
