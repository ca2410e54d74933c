#pragma once
// The risk model: the paper's artificial potential fields (eqs. 8-11) and the risk input
// sequence p_0..p_{Np-1} of the MPC (U_sum' = -xi e + w k_r p), computed along the
// vessel's PREDICTED motion with the obstacles' predicted positions. The formulation and
// why it is stable: docs/guidance-and-risk.md.
#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <limits>

#include "usv/control/guidance.hpp"
#include "usv/control/obstacle.hpp"
#include "usv/control/scalar.hpp"
#include "usv/control/side_rule.hpp"
#include "usv/control/tuning_defaults.hpp"

namespace usv::control {

// ---- Potential fields (eqs. 8-11) --------------------------------------------------------

// U_att = 1/2 xi e^2 (eq. 8).
[[nodiscard]] inline Scalar attractive_potential(Scalar xi, Scalar e_m) noexcept {
  return Scalar(0.5) * xi * e_m * e_m;
}
// F_att = -dU_att/de = -xi e (eq. 9).
[[nodiscard]] inline Scalar attractive_force(Scalar xi, Scalar e_m) noexcept { return -xi * e_m; }

// Below this gap to the obstacle edge the field is held at its value here: the paper's
// field is infinite at the edge, and a finite input is needed even after a collision.
inline constexpr Scalar kDefaultMinGap_m = Scalar(0.05);

// U_rep(d) = 1/2 eta (1/(d-a) - 1/d0)^2 for d - a <= d0, else 0 (eq. 10); d = distance
// from the vessel to the obstacle centre. Cost: a few flops.
[[nodiscard]] inline Scalar repulsive_potential(const Obstacle& o, Scalar d_m,
                                                Scalar min_gap_m = kDefaultMinGap_m) noexcept {
  const Scalar d0 = influence_distance_m(o);
  Scalar gap = d_m - o.radius_m;
  if (gap > d0) return Scalar(0);
  if (gap < min_gap_m) gap = min_gap_m;
  const Scalar k = Scalar(1) / gap - Scalar(1) / d0;
  return Scalar(0.5) * o.eta * k * k;
}

// rho(d) = -dU_rep/dd = eta/(d-a)^2 (1/(d-a) - 1/d0) >= 0 (eq. 11's magnitude; the force
// points from the obstacle to the vessel). Held at its min_gap value below min_gap.
[[nodiscard]] inline Scalar repulsive_force_magnitude(
    const Obstacle& o, Scalar d_m, Scalar min_gap_m = kDefaultMinGap_m) noexcept {
  const Scalar d0 = influence_distance_m(o);
  Scalar gap = d_m - o.radius_m;
  if (gap > d0) return Scalar(0);
  if (gap < min_gap_m) gap = min_gap_m;
  return o.eta / (gap * gap) * (Scalar(1) / gap - Scalar(1) / d0);
}

// Repulsive force vector (east, north) on a vessel at (x, y) from obstacle o at time t_s
// ahead (constant-velocity prediction): rho(d) * unit(X - X_c) (eq. 11). At the centre
// itself (no direction) the force is zero. Cost: one sqrt.
inline void repulsive_force(const Obstacle& o, Scalar x_m, Scalar y_m, Scalar t_s, Scalar& fx,
                            Scalar& fy, Scalar min_gap_m = kDefaultMinGap_m) noexcept {
  Scalar cx = 0, cy = 0;
  predicted_centre(o, t_s, cx, cy);
  const Scalar dx = x_m - cx, dy = y_m - cy;
  const Scalar d = std::sqrt(dx * dx + dy * dy);
  fx = fy = Scalar(0);
  if (!(d > Scalar(0))) return;
  const Scalar rho = repulsive_force_magnitude(o, d, min_gap_m);
  fx = rho * dx / d;
  fy = rho * dy / d;
}

// Component of a force (east, north) along the starboard normal of leg l (the SF frame's
// lateral axis, + = towards larger e). The along-track component is leg.tx*fx + leg.ty*fy.
[[nodiscard]] inline Scalar lateral_component(const Leg& l, Scalar fx, Scalar fy) noexcept {
  return fx * l.ty - fy * l.tx;
}

// ---- Risk sequence over the horizon ------------------------------------------------------

struct RiskParams {
  // Obstacles whose centre is within this of the path are passed to starboard (m).
  Scalar side_deadband_m = Scalar(0.5);
  // The risk push on U_sum stops at obstacle edge + this margin (m): the "clip a few metres
  // beyond the obstacle edge" that keeps the avoidance from growing without bound.
  Scalar clearance_margin_m = Scalar(3.0);
  // Field held constant below this gap (m); see kDefaultMinGap_m.
  Scalar min_gap_m = kDefaultMinGap_m;
  // Ticks out of the release band before a side is forgotten.
  int release_ticks = 12;
  // Hard bound on |U_sum| (m), whatever the obstacles.
  Scalar max_offset_m = Scalar(30.0);
};

enum class RiskStatus : std::uint8_t {
  kOk = 0,
  kObstacleRejected,  // at least one obstacle was invalid and ignored (counted)
  kBadParams,
};

struct RiskDiagnostics {
  std::uint32_t obstacles_rejected = 0;  // invalid obstacles ignored
  std::uint32_t push_clipped_steps = 0;  // horizon steps whose push was cut at the clip
};

// Per-tick summary (for telemetry and the tests).
struct RiskSummary {
  int obstacles_valid = 0;
  int obstacles_engaged = 0;
  Scalar offset_high_m = 0;                  // U_sum push limit to starboard this tick (>= 0)
  Scalar offset_low_m = 0;                   // ... to port (<= 0)
  Scalar min_predicted_gap_m = Scalar(1e9);  // smallest vessel-to-edge gap over the horizon
  Scalar current_gap_m = Scalar(1e9);        // now
  bool push_starboard = false;  // an engaged obstacle wants the vessel to starboard of it
  bool push_port = false;       // ... to port
};

// Inputs describing the predicted motion, all in the SF frame of the active leg.
template <int Np>
struct RiskRollout {
  Leg leg{};             // the active leg (extended as a line)
  Scalar along0_m = 0;   // vessel's along-track distance now
  Scalar speed_mps = 0;  // surge speed used for the along-track advance
  Scalar Ts_s = Scalar(tuning::kTs_s);
  StateVec x0 = StateVec::Zero();                                        // state now
  Eigen::Matrix<Scalar, kNx, Np> x_pred = decltype(x_pred)::Zero();      // x(1..Np)
  Eigen::Matrix<Scalar, Np, 1> risk_used = decltype(risk_used)::Zero();  // p behind x_pred
  // Discrete U_sum response to one step of p (D_risk(3) = Ts w k_r): used to apply the clip.
  Scalar risk_to_offset = 0;
};

template <int Np>
class RiskModel {
 public:
  [[nodiscard]] RiskStatus configure(const RiskParams& p) noexcept {
    if (!(p.side_deadband_m >= Scalar(0)) || !(p.clearance_margin_m >= Scalar(0)) ||
        !(p.min_gap_m > Scalar(0)) || p.release_ticks < 1 || !(p.max_offset_m > Scalar(0)))
      return RiskStatus::kBadParams;
    params_ = p;
    return RiskStatus::kOk;
  }

  void reset() noexcept { sides_.reset(); }

  // Computes p_k for k = 0..Np-1 along the rollout, engaging/holding/releasing each
  // obstacle's side. p_k = sum over engaged obstacles, not yet behind the vessel, of
  // sigma_i * rho_i(d_ik), cut where the predicted U_sum would pass the clip. Cost, on
  // x86-64 with SSE2 (docs/performance.md): the predicted positions, Np cosines (about
  // 75 instructions each); per obstacle not engaged and out of reach of the horizon (its
  // path's box farther than d0 from the box of the predicted positions) about 180
  // instructions whatever Np, and once a tick, for the summary's smallest predicted gap,
  // the gaps of at least one of them at every step (about 1.8 k at Np = 60); per obstacle
  // in reach or engaged about 25 instructions a step for the gaps (one square root a step)
  // and, engaged, about 17 a step for its push over the steps from the first to the last in
  // its field and not past it (a few a step to find them); scripts/callgrind-risk.sh
  // measures these. Invalid obstacles are ignored and counted (kObstacleRejected);
  // n > kMaxObstacles uses the first kMaxObstacles. The result is the same bits as
  // evaluating every obstacle at every step.
  [[nodiscard]] RiskStatus compute(const RiskRollout<Np>& ro, const Obstacle* obs, int n,
                                   Eigen::Matrix<Scalar, Np, 1>& risk,
                                   RiskSummary& summary) noexcept {
    risk.setZero();
    summary = RiskSummary{};
    RiskStatus status = RiskStatus::kOk;
    if (n > kMaxObstacles) n = kMaxObstacles;
    if (obs == nullptr) n = 0;

    // Predicted vessel positions in SF coordinates: along s_k, lateral e_k; t_k = k Ts.
    // The times only when Ts changes (compared bit for bit: a -0 gives other times than a
    // +0).
    s_(0) = ro.along0_m;
    e_(0) = ro.x0(2);
    Scalar psi = ro.x0(1);
    for (int k = 1; k < Np; ++k) {
      s_(k) = s_(k - 1) + ro.Ts_s * ro.speed_mps * std::cos(psi);
      e_(k) = ro.x_pred(2, k - 1);
      psi = ro.x_pred(1, k - 1);
    }
    if (!t_set_ || !same_bits(ro.Ts_s, t_for_Ts_s_)) {
      t_(0) = Scalar(0);
      for (int k = 1; k < Np; ++k) t_(k) = Scalar(k) * ro.Ts_s;
      t_for_Ts_s_ = ro.Ts_s;
      t_set_ = true;
    }
    // The box the predicted positions stay in: an obstacle whose own path over the horizon
    // stays farther than its influence distance from the box cannot engage this tick, and
    // (not engaged already) needs no step-by-step gaps. A NaN makes the box NaN and every
    // test against it false: nothing is skipped.
    Box box{s_.template minCoeff<Eigen::PropagateNaN>(),
            s_.template maxCoeff<Eigen::PropagateNaN>(),
            e_.template minCoeff<Eigen::PropagateNaN>(),
            e_.template maxCoeff<Eigen::PropagateNaN>(), 0};
    box.size = std::fabs(ro.leg.x0_m) + std::fabs(ro.leg.y0_m) + std::fabs(box.s_lo) +
               std::fabs(box.s_hi) + std::fabs(box.e_lo) + std::fabs(box.e_hi);
    sides_.begin_tick();
    Scalar hi = 0, lo = 0;
    int engaged_count = 0;
    for (int i = 0; i < n; ++i) {
      const Obstacle& o = obs[i];
      active_[i] = false;
      skipped_[i] = false;
      if (validate(o) != ObstacleStatus::kOk) {
        ++diag_.obstacles_rejected;
        status = RiskStatus::kObstacleRejected;
        continue;
      }
      ++summary.obstacles_valid;
      const Scalar d0 = influence_distance_m(o);
      // Looked up first where this obstacle's index found it at the last tick: the
      // obstacles mostly come in the same order.
      SideRule::Slot* slot = sides_.find_or_add(o.id, slot_hint_[i]);
      if (slot == nullptr) {  // cannot happen with n <= kMaxObstacles
        Scalar min_gap = 0, lat_at_min = 0;
        gaps(ro, o, i, min_gap, lat_at_min);
        if (gap_(0, i) < summary.current_gap_m) summary.current_gap_m = gap_(0, i);
        if (min_gap < summary.min_predicted_gap_m) summary.min_predicted_gap_m = min_gap;
        continue;
      }
      slot_hint_[i] = static_cast<std::int8_t>(sides_.index_of(*slot));
      if (!slot->engaged) {
        const Scalar lower = gap_lower_bound(ro, o, box);
        if (lower > d0) {
          // Out of reach: not engaged (update() with no band changes nothing), no push. Its
          // gap now and its smallest gap are wanted only if they could be the smallest of
          // all (after the loop).
          skipped_[i] = true;
          lower_[i] = lower;
          continue;
        }
      }
      Scalar min_gap = 0, lat_at_min = 0;
      gaps(ro, o, i, min_gap, lat_at_min);
      if (gap_(0, i) < summary.current_gap_m) summary.current_gap_m = gap_(0, i);
      if (min_gap < summary.min_predicted_gap_m) summary.min_predicted_gap_m = min_gap;
      const bool engaged =
          sides_.update(*slot, min_gap <= d0, min_gap <= Scalar(1.2) * d0, lat_at_min,
                        params_.side_deadband_m, params_.release_ticks, o.side_hint);
      if (!engaged) continue;
      active_[i] = true;
      sigma_[i] = slot->sigma;
      ++engaged_count;
      if (slot->sigma > 0) {
        const Scalar h = lat_at_min + o.radius_m + params_.clearance_margin_m;
        if (h > hi) hi = h;
        if (h > Scalar(0)) summary.push_starboard = true;
      } else {
        const Scalar l = lat_at_min - o.radius_m - params_.clearance_margin_m;
        if (l < lo) lo = l;
        if (l < Scalar(0)) summary.push_port = true;
      }
    }
    // The gap now and the smallest predicted gap over the skipped ones too: exactly, where
    // the bound (below every step's gap, the first too) does not already show it larger
    // than the smallest found (the minimum does not depend on the order it is taken in).
    for (int i = 0; i < n; ++i) {
      if (!skipped_[i]) continue;
      if (!(lower_[i] > summary.current_gap_m)) {
        const Scalar g0 = gap_now(ro, obs[i]);
        if (g0 < summary.current_gap_m) summary.current_gap_m = g0;
      }
      if (lower_[i] > summary.min_predicted_gap_m) continue;
      Scalar min_gap = 0, lat_at_min = 0;
      gaps(ro, obs[i], i, min_gap, lat_at_min);
      if (min_gap < summary.min_predicted_gap_m) summary.min_predicted_gap_m = min_gap;
    }
    sides_.end_tick();
    if (hi > params_.max_offset_m) hi = params_.max_offset_m;
    if (lo < -params_.max_offset_m) lo = -params_.max_offset_m;
    summary.obstacles_engaged = engaged_count;
    summary.offset_high_m = hi;
    summary.offset_low_m = lo;
    if (engaged_count == 0) return status;

    // Accumulate the pushes, then cut each step where the predicted offset would pass the
    // clip. The rollout's U_sum used risk_used; with the inputs fixed, U_sum does not feed
    // back into r, psi_bar, e, so the new U_sum is the old one plus D * cumsum(p - p_used).
    // p_k, obstacle by obstacle: each step's sum is taken in the same order (obstacle
    // index) as step by step, so the bits are the same, and each obstacle's constants are
    // computed once. A step behind the vessel or out of the field adds nothing.
    p_.setZero();
    int k_stop = 0;  // no obstacle acts from this step on
    for (int i = 0; i < n; ++i) {
      if (!active_[i]) continue;
      const Obstacle& o = obs[i];
      const Scalar r = o.radius_m, d0 = influence_distance_m(o);
      const Scalar inv_d0 = Scalar(1) / d0, sg = Scalar(sigma_[i]);
      const Scalar floor_m = params_.min_gap_m, eta = o.eta;
      const Scalar* const gap = &gap_(0, i);
      const Scalar* const ds = &ds_(0, i);
      // As repulsive_force_magnitude(o, gap + a): the distance to the centre and back. A
      // step past the obstacle or out of its field adds nothing.
      const auto acts = [&](int k) {
        const Scalar g_k = (gap[k] + r) - r;
        return !((ds[k] > r) | (g_k > d0));
      };
      // Only the steps from the first to the last it acts on are computed: before and
      // after them it would add zeros, which leave the sum's bits as they are (and a push
      // that is not finite there would only send the sum to push_step_by_step, which adds
      // nothing there either). An engaged obstacle acting on no step adds nothing.
      int k_begin = 0;
      while (k_begin < Np && !acts(k_begin)) ++k_begin;
      if (k_begin == Np) continue;
      int k_end = Np;
      while (!acts(k_end - 1)) --k_end;
      if (k_end > k_stop) k_stop = k_end;
      // Between them every step computed, and the push added times 1 where it acts and
      // times 0 where it does not: a finite push times 0 is a zero, and adding a zero
      // leaves the sum's bits as they are (the sum starts at +0 and is never -0). Two
      // loops, the 0/1 factors first, so that g++ vectorises both (with the selection in
      // one loop it computes the push only where it is added, step by step).
      for (int k = k_begin; k < k_end; ++k) keep_(k) = acts(k) ? Scalar(1) : Scalar(0);
      for (int k = k_begin; k < k_end; ++k) {
        const Scalar g_k = (gap[k] + r) - r;
        const Scalar g = g_k < floor_m ? floor_m : g_k;
        p_(k) += keep_(k) * (sg * (eta / (g * g) * (Scalar(1) / g - inv_d0)));
      }
    }
    // A push that is not finite (a NaN rollout; a floor so small the field overflows) times
    // 0 is NaN where nothing was to be added: then the sum is redone step by step with the
    // selection itself.
    if (!p_.allFinite()) push_step_by_step(obs, n);
    // From k_stop on p_k is +0 (push_step_by_step too adds nothing where none acts): the
    // cut leaves it as it is, risk holds +0 there already, and the sum is not needed after
    // the last step computed.
    Scalar cum = 0;  // sum over j < k of (p_j - p_used_j)
    const Scalar D = ro.risk_to_offset;
    for (int k = 0; k < k_stop; ++k) {
      const Scalar p = p_(k);
      // Predicted U_sum(k+1) without and with this push.
      const Scalar base = ro.x_pred(3, k) + D * (cum - ro.risk_used(k));
      const Scalar next = base + D * p;
      Scalar p_cut = p;
      if (D > Scalar(0)) {
        if (p > Scalar(0) && next > hi) {
          p_cut = (hi - base) / D;
          if (p_cut < Scalar(0)) p_cut = 0;
          ++diag_.push_clipped_steps;
        } else if (p < Scalar(0) && next < lo) {
          p_cut = (lo - base) / D;
          if (p_cut > Scalar(0)) p_cut = 0;
          ++diag_.push_clipped_steps;
        }
      }
      risk(k) = p_cut;
      cum += p_cut - ro.risk_used(k);
    }
    return status;
  }

  [[nodiscard]] const RiskParams& params() const noexcept { return params_; }
  [[nodiscard]] const RiskDiagnostics& diagnostics() const noexcept { return diag_; }
  [[nodiscard]] const SideRule& side_rule() const noexcept { return sides_; }

 private:
  // Bounds of the predicted vessel positions over the horizon, SF frame.
  struct Box {
    Scalar s_lo, s_hi, e_lo, e_hi;
    Scalar size;  // the leg start's and the box's magnitudes, for the bound's margin
  };

  // The obstacle's centre relative to the leg start at step k, along-track and lateral,
  // with the operations (and so the bits) of the step-by-step form.
  static void centre_sf(const RiskRollout<Np>& ro, const Obstacle& o, Scalar t_s, Scalar& so,
                        Scalar& co) noexcept {
    const Scalar dx = (o.x_m + o.vx_mps * t_s) - ro.leg.x0_m;
    const Scalar dy = (o.y_m + o.vy_mps * t_s) - ro.leg.y0_m;
    so = dx * ro.leg.tx + dy * ro.leg.ty;
    co = dx * ro.leg.ty - dy * ro.leg.tx;
  }

  // The vessel-to-edge gap now (step 0), as gaps() computes it. Cost: one sqrt.
  [[nodiscard]] Scalar gap_now(const RiskRollout<Np>& ro, const Obstacle& o) const noexcept {
    Scalar so = 0, co = 0;
    centre_sf(ro, o, t_(0), so, co);
    const Scalar ds = s_(0) - so, dl = e_(0) - co;
    return std::sqrt(ds * ds + dl * dl) - o.radius_m;
  }

  // A lower bound of every step's gap: the distance from the box of the vessel's positions
  // to the box of the obstacle's (its straight path's two ends), less the radius and a
  // margin for rounding (1 mm, and 1024 epsilon of the coordinates' size: far above the
  // few roundings by which a computed gap can differ from the exact one, in double and in
  // float). Cost: a few flops, one sqrt.
  [[nodiscard]] Scalar gap_lower_bound(const RiskRollout<Np>& ro, const Obstacle& o,
                                       const Box& b) const noexcept {
    Scalar so0 = 0, co0 = 0, so1 = 0, co1 = 0;
    centre_sf(ro, o, t_(0), so0, co0);
    centre_sf(ro, o, t_(Np - 1), so1, co1);
    const Scalar so_lo = so0 < so1 ? so0 : so1, so_hi = so0 < so1 ? so1 : so0;
    const Scalar co_lo = co0 < co1 ? co0 : co1, co_hi = co0 < co1 ? co1 : co0;
    Scalar a = 0, l = 0;
    if (so_lo - b.s_hi > a) a = so_lo - b.s_hi;
    if (b.s_lo - so_hi > a) a = b.s_lo - so_hi;
    if (co_lo - b.e_hi > l) l = co_lo - b.e_hi;
    if (b.e_lo - co_hi > l) l = b.e_lo - co_hi;
    const Scalar t_end = t_(Np - 1);
    // The obstacle's magnitudes, then the tick's (summed once per tick).
    const Scalar size = std::fabs(o.x_m) + std::fabs(o.y_m) +
                        (std::fabs(o.vx_mps) + std::fabs(o.vy_mps)) * t_end + std::fabs(so0) +
                        std::fabs(so1) + std::fabs(co0) + std::fabs(co1) + b.size;
    const Scalar margin =
        Scalar(1e-3) + Scalar(1024) * std::numeric_limits<Scalar>::epsilon() * size;
    return std::sqrt(a * a + l * l) - o.radius_m - margin;
  }

  // Every step's gap (gap_.col(i)) and along-track distance past the centre (ds_.col(i)),
  // the smallest gap and the obstacle's lateral offset at its first step. One fused pass
  // over the horizon (vectorised; element by element the operations of one step alone, so
  // the same bits), the square roots in a second. Cost: about 15 instructions a step.
  void gaps(const RiskRollout<Np>& ro, const Obstacle& o, int i, Scalar& min_gap,
            Scalar& lat_at_min) noexcept {
    const Scalar ox = o.x_m, oy = o.y_m, vx = o.vx_mps, vy = o.vy_mps;
    const Scalar x0 = ro.leg.x0_m, y0 = ro.leg.y0_m, tx = ro.leg.tx, ty = ro.leg.ty;
    Scalar* const ds = &ds_(0, i);
    for (int k = 0; k < Np; ++k) {
      const Scalar dx = (ox + vx * t_(k)) - x0;
      const Scalar dy = (oy + vy * t_(k)) - y0;
      const Scalar so = dx * tx + dy * ty;  // obstacle along-track
      const Scalar co = dx * ty - dy * tx;  // obstacle lateral offset from the path
      const Scalar a = s_(k) - so;          // along-track, vessel minus obstacle
      const Scalar l = e_(k) - co;          // lateral, vessel minus obstacle
      ds[k] = a;
      q_(k) = a * a + l * l;
    }
    gap_.col(i) = q_.sqrt() - o.radius_m;
    // The first step of the smallest gap: a vector minimum, then the first step equal to
    // it. A NaN gap makes the minimum NaN, and the step-by-step search, whose comparisons
    // skip NaN, decides.
    min_gap = Scalar(1e9);
    lat_at_min = 0;
    const Scalar m = gap_.col(i).template minCoeff<Eigen::PropagateNaN>();
    int k_min = -1;
    if (m < min_gap) {
      for (int k = 0; k < Np; ++k) {
        if (gap_(k, i) == m) {
          k_min = k;
          break;
        }
      }
    } else {
      for (int k = 0; k < Np; ++k) {
        if (gap_(k, i) < min_gap) {
          min_gap = gap_(k, i);
          k_min = k;
        }
      }
    }
    if (k_min >= 0) {
      min_gap = gap_(k_min, i);
      Scalar so = 0;
      centre_sf(ro, o, t_(k_min), so, lat_at_min);
    }
  }

  // The pushes as compute() sums them, with the selection as a branch: the same bits
  // whatever the push (also an infinite or NaN one). Cost: about 15 instructions a step.
  void push_step_by_step(const Obstacle* obs, int n) noexcept {
    p_.setZero();
    for (int i = 0; i < n; ++i) {
      if (!active_[i]) continue;
      const Obstacle& o = obs[i];
      const Scalar r = o.radius_m, d0 = influence_distance_m(o);
      const Scalar inv_d0 = Scalar(1) / d0, sg = Scalar(sigma_[i]);
      const Scalar floor_m = params_.min_gap_m;
      for (int k = 0; k < Np; ++k) {
        const Scalar gap = (gap_(k, i) + r) - r;
        const Scalar g = gap < floor_m ? floor_m : gap;
        const Scalar push = sg * (o.eta / (g * g) * (Scalar(1) / g - inv_d0));
        const bool none = ds_(k, i) > r || gap > d0;  // past it, or out of its field
        p_(k) += none ? Scalar(0) : push;
      }
    }
  }

  RiskParams params_{};
  SideRule sides_{};
  RiskDiagnostics diag_{};
  // Per step of the horizon; arrays, so the per-obstacle pass is element-wise.
  using ArrNp = Eigen::Array<Scalar, Np, 1>;
  ArrNp s_ = ArrNp::Zero(), e_ = ArrNp::Zero(), t_ = ArrNp::Zero();
  Scalar t_for_Ts_s_ = 0;  // the Ts that t_ holds the step times of, once t_set_
  bool t_set_ = false;
  ArrNp q_ = ArrNp::Zero();  // squared distance to the centre, per step (scratch)
  ArrNp p_ = ArrNp::Zero();
  ArrNp keep_ = ArrNp::Zero();  // 1 where one obstacle's push acts, else 0 (scratch)
  // Vessel-to-edge gap and along-track distance past the obstacle's centre, per step (row)
  // and obstacle (column).
  Eigen::Array<Scalar, Np, kMaxObstacles> gap_ = decltype(gap_)::Zero();
  Eigen::Array<Scalar, Np, kMaxObstacles> ds_ = decltype(ds_)::Zero();
  bool active_[kMaxObstacles]{};
  bool skipped_[kMaxObstacles]{};  // out of reach this tick: no step-by-step gaps
  Scalar lower_[kMaxObstacles]{};  // ... and the bound of its gaps
  int sigma_[kMaxObstacles]{};
  std::int8_t slot_hint_[kMaxObstacles]{};  // side rule slot of obstacle i at the last tick
};

}  // namespace usv::control
