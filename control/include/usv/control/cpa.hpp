#pragma once
// Closest point of approach (CPA) of two vessels on constant velocities, the safety domain
// kept around another vessel, and the risk score that ranks other vessels. Pure functions:
// no heap, no I/O; local frame (x east, y north, m), velocities over ground (m/s).
//
// CPA: with the target's position relative to ours p = p_t - p_o and relative velocity
// v = v_t - v_o, the distance |p + v t| is smallest at t* = -(p.v)/(v.v) (a parabola in t);
// TCPA = t* clamped to [0, horizon], DCPA = |p + v TCPA|. A target whose range is already
// opening has TCPA 0 and DCPA = its range now.
#include <cmath>
#include <cstdint>
#include <limits>

#include "usv/control/scalar.hpp"

namespace usv::control {

struct MovingPoint {
  Scalar x_m = 0, y_m = 0;        // position, local frame
  Scalar vx_mps = 0, vy_mps = 0;  // ground velocity (east, north)
};

enum class CpaStatus : std::uint8_t {
  kOk = 0,
  kNonFinite,  // a NaN or infinite input (or horizon): the result is the worst case
};

struct Cpa {
  Scalar tcpa_s = 0;          // [0, horizon]: time from now to the closest approach
  Scalar dcpa_m = 0;          // distance at the closest approach
  Scalar range_m = 0;         // distance now
  Scalar range_rate_mps = 0;  // d(range)/dt now, + = opening (0 when the range is 0)
  CpaStatus status = CpaStatus::kOk;
};

// Relative speeds below this (m/s) are "the same velocity": the range is constant, TCPA 0.
inline constexpr Scalar kCpaMinRelativeSpeed_mps = Scalar(1e-4);

// CPA within [0, horizon_s] (horizon_s may be +infinity: any future time). Cost: about 20
// flops and two square roots. Failure: non-finite positions or velocities, or a NaN or
// negative horizon, give status kNonFinite with TCPA 0 and DCPA 0 and range 0, the worst
// case, so a caller that ignores the status still treats the target as closest.
[[nodiscard]] inline Cpa compute_cpa(const MovingPoint& own, const MovingPoint& target,
                                     Scalar horizon_s) noexcept {
  Cpa c;
  const Scalar px = target.x_m - own.x_m, py = target.y_m - own.y_m;
  const Scalar vx = target.vx_mps - own.vx_mps, vy = target.vy_mps - own.vy_mps;
  if (!std::isfinite(px) || !std::isfinite(py) || !std::isfinite(vx) || !std::isfinite(vy) ||
      std::isnan(horizon_s) || horizon_s < Scalar(0)) {
    c.status = CpaStatus::kNonFinite;
    return c;
  }
  c.range_m = std::hypot(px, py);
  const Scalar pv = px * vx + py * vy;
  const Scalar vv = vx * vx + vy * vy;
  c.range_rate_mps = c.range_m > Scalar(0) ? pv / c.range_m : Scalar(0);
  Scalar t = 0;
  if (vv > kCpaMinRelativeSpeed_mps * kCpaMinRelativeSpeed_mps) t = -pv / vv;
  if (t < Scalar(0)) t = 0;
  if (t > horizon_s) t = horizon_s;
  c.tcpa_s = t;
  c.dcpa_m = std::hypot(px + vx * t, py + vy * t);
  return c;
}

// CPA at any future time. Cost and failures as above.
[[nodiscard]] inline Cpa compute_cpa(const MovingPoint& own, const MovingPoint& target) noexcept {
  return compute_cpa(own, target, std::numeric_limits<Scalar>::infinity());
}

// The safety domain around another vessel: a circle about its reported position that our
// hull must stay out of.
//
//   R = d_min + R_hull + v_t * t_margin
//
// - d_min: the clearance wanted between hulls (ColregParams::min_cpa_m, about 20 m for a
//   1 m USV among small craft).
// - R_hull: the farthest point of the other hull from its reported position. AIS reports
//   the position of the GNSS antenna, which may be anywhere on board: with the antenna's
//   offsets from bow and starboard side known it is the distance to the farthest corner,
//   sqrt(max(A, B)^2 + max(C, D)^2); without them sqrt(L^2 + W^2), the farthest a corner
//   can be from an antenna somewhere on the hull.
// - v_t * t_margin: a faster vessel's true position is farther from its dead-reckoned one
//   (reports arrive 2 s to 3 min apart and a manoeuvre since the last one is unseen) and it
//   closes more distance while we react; both grow with its speed. t_margin defaults to 3 s.
struct DomainParams {
  Scalar min_clearance_m = 20;  // d_min
  Scalar speed_margin_s = 3;    // t_margin
};

// Hull size as AIS gives it; offsets empty when the static data does not give them.
struct HullSize {
  Scalar length_m = 0;
  Scalar beam_m = 0;
  bool have_offsets = false;
  Scalar ref_from_bow_m = 0;        // A
  Scalar ref_from_starboard_m = 0;  // D
};

// Cost: a few flops and a sqrt. Non-finite or negative sizes and speeds count as 0, a
// non-finite or negative parameter as 0 (the result is then at least what remains).
[[nodiscard]] inline Scalar safety_domain_radius_m(const HullSize& hull, Scalar speed_mps,
                                                   const DomainParams& p) noexcept {
  const auto nonneg = [](Scalar v) { return std::isfinite(v) && v > Scalar(0) ? v : Scalar(0); };
  const Scalar l = nonneg(hull.length_m), w = nonneg(hull.beam_m);
  Scalar r_hull = std::hypot(l, w);
  if (hull.have_offsets) {
    const Scalar a = nonneg(hull.ref_from_bow_m), d = nonneg(hull.ref_from_starboard_m);
    const Scalar b = l > a ? l - a : Scalar(0), c = w > d ? w - d : Scalar(0);
    r_hull = std::hypot(a > b ? a : b, c > d ? c : d);
  }
  return nonneg(p.min_clearance_m) + r_hull + nonneg(speed_mps) * nonneg(p.speed_margin_s);
}

// Risk of a target in [0, 1], the order in which targets are kept and given to the
// controller: the larger of
//   proximity   = R / max(range, R)                  (1 inside the domain now)
//   approach    = R / max(DCPA, R) * (1 - TCPA / T)  (1 for a domain violation now)
// with R the domain radius and T the horizon. It grows as the predicted miss distance
// shrinks and as the closest approach comes sooner; an opening target keeps only its
// proximity. Cost: a few flops. A non-finite CPA, R <= 0 or T <= 0 gives 1 (the worst).
[[nodiscard]] inline Scalar traffic_risk(const Cpa& c, Scalar domain_m, Scalar horizon_s) noexcept {
  if (c.status != CpaStatus::kOk || !(domain_m > Scalar(0)) || !(horizon_s > Scalar(0)) ||
      !std::isfinite(domain_m))
    return Scalar(1);
  const Scalar proximity = domain_m / (c.range_m > domain_m ? c.range_m : domain_m);
  Scalar urgency = Scalar(1) - c.tcpa_s / horizon_s;
  if (urgency < Scalar(0)) urgency = 0;
  const Scalar approach = domain_m / (c.dcpa_m > domain_m ? c.dcpa_m : domain_m) * urgency;
  return proximity > approach ? proximity : approach;
}

}  // namespace usv::control
