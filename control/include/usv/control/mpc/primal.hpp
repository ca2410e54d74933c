#pragma once
// The primal active set on chains of rate-linked moves: kAuto's choice, the start point
// (sequential clamping and the saturated candidates), the block iterations for amplitude
// bounds only, and the chain method itself.
// (Included by usv/control/mpc.hpp; do not include directly.)
#include <functional>

#include "usv/control/mpc/kernels.hpp"

namespace usv::control {

template <int Np, int Nc>
void MpcWorkspace<Np, Nc>::primal_start(const VecNc& target, VecNc& x) noexcept {
  // Sequential clamping of target; what clamps a move enters the working set (an
  // amplitude bound pins the move, a rate bound links it to the previous one, and where
  // the two are equal the amplitude bound). The first move's box already holds its rate
  // bound to u_prev; the others' amplitude bounds are +-umax, so the loop over them needs no
  // test of k and keeps the previous move in a register (clamping was a fifth of a warm
  // solve at 60/10; this form saved 3-5 % of a solve).
  const Scalar snap = kScalarIsFloat ? Scalar(1e-6) : Scalar(1e-10);
  const auto finite = [&target](int k) { return std::isfinite(target(k)) ? target(k) : Scalar(0); };
  const Scalar v0 = finite(0);
  std::int8_t a0 = 0;
  Scalar prev = v0;
  if (v0 <= lb0_ + snap) {
    prev = lb0_;
    a0 = -1;
  } else if (v0 >= ub0_ - snap) {
    prev = ub0_;
    a0 = 1;
  }
  x(0) = prev;
  amp_[0] = a0;
  rt_[0] = 0;
  const Scalar alo = -umax_, ahi = umax_;
  for (int k = 1; k < Nc; ++k) {
    Scalar lo = alo, hi = ahi;
    bool lo_rate = false, hi_rate = false;
    if (rate_on_) {
      const Scalar rlo = prev - dmax_, rhi = prev + dmax_;
      lo_rate = rlo > alo;
      hi_rate = rhi < ahi;
      if (lo_rate) lo = rlo;
      if (hi_rate) hi = rhi;
    }
    const Scalar v = finite(k);
    std::int8_t a = 0, r = 0;
    if (v <= lo + snap) {
      prev = lo;
      (lo_rate ? r : a) = -1;
    } else if (v >= hi - snap) {
      prev = hi;
      (hi_rate ? r : a) = 1;
    } else {
      prev = v;
    }
    x(k) = prev;
    amp_[k] = a;
    rt_[k] = r;
  }
}

// Start point for the primal method. The unconstrained optimum of a saturated problem is
// a large pulse and counter-pulse (|u| >> umax), so clamping it pins most moves on the
// wrong side; the saturated optimum instead holds the first move's side and switches at
// most near the end of the horizon. Candidates, each made feasible by sequential clamping,
// the cheapest by the QP cost wins: the clamped optimum, the first move's side held
// throughout and that side until the last sign change of the unconstrained optimum (cold),
// or the previous plan shifted one move ahead (warm: from one tick to the next it is
// nearly always the best, and the two saturated shapes cost more to evaluate than the
// changes they would save; measured in docs/control.md; with the rate bound primal_pick
// starts a warm tick from the shifted plan alone and does not call this). Cost 3 (Nc^2 +
// Nc) cold, 2 warm; with amplitude bounds only, two of the cold costs take O(Nc).
template <int Np, int Nc>
void MpcWorkspace<Np, Nc>::primal_cold_start(const VecNc& f, const VecNc& u_unc, VecNc& x,
                                             const VecNc* shifted, bool x_clamped) noexcept {
  if (!x_clamped) primal_start(u_unc, x);
  VecNc hv;  // Hs v of the last candidate costed by a product
  auto cost_of = [&](const VecNc& v) {
    detail::matvec(c_->H_, v, hv);
    return Scalar(0.5) * v.dot(hv) + f.dot(v);
  };
  Scalar best = cost_of(x);
  hx_ = hv;
  hx_valid_ = true;
  const Scalar big = Scalar(4) * umax_;
  const Scalar s0 = u_unc(0) >= Scalar(0) ? big : -big;
  int last_change = Nc;
  for (int k = Nc - 1; k >= 1; --k) {
    if ((u_unc(k) >= Scalar(0)) != (u_unc(k - 1) >= Scalar(0))) {
      last_change = k;
      break;
    }
  }
  VecNc t, cand;
  std::int8_t amp_best[kNcU], rt_best[kNcU];
  for (int variant = shifted != nullptr ? 2 : 0; variant < 3; ++variant) {
    if (variant == 0) {
      t.setConstant(s0);
    } else if (variant == 1) {
      if (last_change == Nc || last_change <= 1) continue;
      for (int k = 0; k < Nc; ++k) t(k) = k < last_change ? s0 : -s0;
    } else {
      if (shifted == nullptr) continue;
      t = *shifted;
    }
    for (int k = 0; k < Nc; ++k) {
      amp_best[k] = amp_[k];
      rt_best[k] = rt_[k];
    }
    primal_start(t, cand);
    Scalar c;
    bool has_hv = true;
    if (!rate_on_ && variant < 2) {
      // Amplitude bounds only: the clamped shape is +-umax on each side of one switch, so
      // Hs cand is a combination of two column prefix sums of Hs (no product).
      const int k1 = variant == 0 ? Nc : last_change;
      const Scalar su = s0 > Scalar(0) ? umax_ : -umax_;
      VecNc hs = su * (Scalar(2) * c_->Hcum_.col(k1) - c_->Hcum_.col(Nc));
      c = Scalar(0.5) * cand.dot(hs) + f.dot(cand);
      has_hv = false;
    } else {
      c = cost_of(cand);
    }
    if (c < best) {
      best = c;
      x = cand;
      hx_valid_ = has_hv;
      if (has_hv) hx_ = hv;
    } else {
      for (int k = 0; k < Nc; ++k) {
        amp_[k] = amp_best[k];
        rt_[k] = rt_best[k];
      }
    }
  }
}

// kAuto's choice between the primal and the dual method, and the primal start point.
// The primal method refactors its reduced Hessian (one row per free chain) per change, so
// it wins where most moves end on a bound; the dual method starts from the unconstrained
// optimum and wins where few do. The predictor is the share of moves that sequential
// clamping of the unconstrained optimum (cold) or the previous plan (warm) puts on a
// bound: 60 % or more selects the primal method (measured split, docs/control.md).
template <int Np, int Nc>
bool MpcWorkspace<Np, Nc>::primal_pick(const VecNc& f, const VecNc& u_unc, VecNc& x) noexcept {
  const bool warm = warm_ok_ && prev_u_valid_;
  hx_valid_ = false;
  VecNc shifted;
  if (warm) {
    for (int k = 0; k + 1 < Nc; ++k) shifted(k) = prev_U_(k + 1);
    shifted(Nc - 1) = prev_U_(Nc - 1);
  }
  if (!rate_on_) {
    // Amplitude bounds only, the block iterations make the primal method the cheaper one
    // on every measured set and horizon (docs/control.md).
    primal_cold_start(f, u_unc, x, warm ? &shifted : nullptr, false);
    return true;
  }
  primal_start(warm ? shifted : u_unc, x);
  if (c_->settings_.method == SolverMethod::kAuto) {
    int on_bound = 0;
    for (int k = 0; k < Nc; ++k)
      if (amp_[k] != 0 || rt_[k] != 0) ++on_bound;
    if (5 * on_bound < 3 * Nc) return false;
  }
  // Warm, the shifted plan clamped is the start (x and the working set hold it): costing
  // the clamped unconstrained optimum beside it, a clamp and two Nc^2 products, cost more
  // than the changes it saved on the few ticks it won (docs/control.md).
  if (!warm) primal_cold_start(f, u_unc, x, nullptr, true);
  return true;
}

// Amplitude bounds only, where every move is its own chain: primal-dual active-set
// iterations (Hintermueller, Ito and Kunisch 2003; semismooth Newton on the box) from the
// primal start; "block" because they change many bounds at once. Each solves the QP with
// the working set as equalities, in whichever form is smaller (Hs on the free moves, or
// the precomputed Hs^-1 on the pinned ones), and then corrects at once every bound whose
// status is wrong: a free move beyond its bound enters, a pinned move whose multiplier is
// negative leaves. On the 20/20 bench states that takes 2-9 iterations where the
// one-bound-at-a-time primal method needs 15-25 changes (docs/control.md). It is not
// monotone and can cycle where Hs is not an M-matrix, so it stops after max_iterations;
// the pinned moves then go onto their bounds, which leaves a feasible point on a
// consistent working set for solve_primal_chains to finish exactly (and prove). Each
// iteration counts as one change. Cost per iteration min(m, Nc-m)^3/6 + Nc^2 flops, m the
// free moves. Needs rt_ all zero (no rate bound).
template <int Np, int Nc>
bool MpcWorkspace<Np, Nc>::primal_block(const VecNc& f, const VecNc& u_unc, VecNc& x,
                                        int& iterations, int max_iterations) noexcept {
  const Scalar scale = Scalar(1) + f.cwiseAbs().maxCoeff() + c_->h_scale_ * umax_;
  const Scalar drop_tol = (kScalarIsFloat ? Scalar(1e-5) : Scalar(1e-12)) * scale;
  int fr[kNcU] = {}, ac[kNcU] = {};
  Scalar y[kNcU] = {}, dinv[kNcU] = {};
  Scalar L[kNcU * kNcU];  // written before read (row i, columns <= i)
  VecNc g;                // only its pinned entries are used
  hx_valid_ = false;      // x moves: the start's Hs x no longer applies
  for (int it = 0;; ++it) {
    int m = 0, a = 0;
    for (int k = 0; k < Nc; ++k) {
      if (amp_[k] == 0) {
        fr[m++] = k;
      } else {
        ac[a++] = k;
        x(k) = amp_[k] > 0 ? amp_hi(k) : amp_lo(k);
      }
    }
    // The QP with the pinned moves fixed, in whichever form is smaller.
    if (a < m) {
      // Range space: Hs^-1 restricted to the pins, (Hs^-1)_AA nu = x_A - u_unc_A; then
      // x = u_unc + (Hs^-1)_:A nu and the gradient on the pins is nu.
      for (int i = 0; i < a; ++i) {
        for (int j = 0; j <= i; ++j) L[i * Nc + j] = c_->Hinv_(ac[j], ac[i]);
        y[i] = x(ac[i]) - u_unc(ac[i]);
      }
      if (!detail::chol_and_solve<Nc>(L, a, dinv, y)) return false;  // cannot: Hs^-1 > 0
      // Whole-column updates: contiguous and vectorised, cheaper at these sizes than
      // gathering the free rows of Hs^-1 (the same for Hs below).
      VecNc xs = u_unc;
      for (int j = 0; j < a; ++j) xs.noalias() += y[j] * c_->Hinv_.col(ac[j]);
      for (int i = 0; i < m; ++i) x(fr[i]) = xs(fr[i]);
      for (int i = 0; i < a; ++i) g(ac[i]) = y[i];
    } else {
      // Null space: Hs_FF x_F = -(f_F + Hs_FA x_A); then the gradient on the pins, from
      // hA = f + Hs x built up column by column.
      VecNc hA = f;
      for (int j = 0; j < a; ++j) hA.noalias() += x(ac[j]) * c_->H_.col(ac[j]);
      for (int i = 0; i < m; ++i) {
        const int k = fr[i];
        for (int j = 0; j <= i; ++j) L[i * Nc + j] = c_->H_(fr[j], k);
        y[i] = -hA(k);
      }
      if (!detail::chol_and_solve<Nc>(L, m, dinv, y)) return false;  // cannot happen: Hs > 0
      for (int i = 0; i < m; ++i) {
        x(fr[i]) = y[i];
        hA.noalias() += y[i] * c_->H_.col(fr[i]);
      }
      for (int i = 0; i < a; ++i) g(ac[i]) = hA(ac[i]);
    }
    // Every wrong status at once, judged at this point.
    bool changed = false;
    for (int i = 0; i < m; ++i) {
      const int k = fr[i];
      if (x(k) > amp_hi(k)) {
        amp_[k] = 1;
        changed = true;
      } else if (x(k) < amp_lo(k)) {
        amp_[k] = -1;
        changed = true;
      }
    }
    for (int i = 0; i < a; ++i) {
      const int k = ac[i];
      if ((amp_[k] > 0 ? -g(k) : g(k)) < -drop_tol) {
        amp_[k] = 0;
        changed = true;
      }
    }
    if (!changed) {
      q_ = 0;
      for (int i = 0; i < a; ++i) {
        const int k = ac[i];
        active_[q_] = 2 * k + (amp_[k] > 0 ? 1 : 0);
        u_[q_++] = std::max(Scalar(0), amp_[k] > 0 ? -g(k) : g(k));
      }
      return true;
    }
    ++iterations;
    if (it + 1 >= max_iterations) break;
  }
  // Not settled: hand a feasible point on a consistent working set to the one-at-a-time
  // method. Pinned moves (those just pinned included) go onto their bounds; a released
  // move keeps its bound value; the other free moves were inside the box.
  for (int k = 0; k < Nc; ++k) {
    if (amp_[k] != 0) x(k) = amp_[k] > 0 ? amp_hi(k) : amp_lo(k);
  }
  return false;
}

// Primal active set on chains of rate-linked moves (docs/control.md). The working set
// holds at most one amplitude bound per chain of moves joined by active rate bounds, so
// its null space is spanned by one indicator vector per unpinned chain: the reduced
// Hessian is a sum of blocks of Hs (m^3/6 to factor with m the number of free chains) and
// the multipliers follow by a running sum along each chain.
// A change edits the chains in place (a pin set or released, two chains merged by a rate
// bound, one split where a rate bound leaves) and keeps Hs Z (HZ_) and the reduced
// Hessian (Hr_) by slot, one slot per free chain: a merge adds one slot's column and row
// into the other's; a chain that becomes free gets its column of Hs Z from two column
// prefix sums of Hs and its row of Hr_ by sums over the free chains' moves; a split fills
// its shorter part so and takes the longer one as the whole less the shorter. Each change
// then costs O(Nc) bookkeeping and the m x m factor (tens of multiply-adds at the usual
// m <= 6), where rebuilding the chains and every entry of Hr_ cost O(Nc m). The ratio
// test reads one room per free chain and side (a free chain moves rigidly). The slots,
// and so the factor's rows, are not in chain order once chains change: the rounding then
// differs from a rebuild in the last bits, the decisions only at exact ties.
// Saturated solutions leave few free chains, which is where the dual method is slowest.
// Sets x, active_, u_, q_; returns false at the cap (x then feasible, not optimal).
// Cost per change O(Nc) plus m^3/6 + m^2 for the factor and the solve, per stationary
// pass O(Nc).
template <int Np, int Nc>
bool MpcWorkspace<Np, Nc>::solve_primal_chains(const VecNc& f, VecNc& x, int& iterations) noexcept {
  const Scalar scale = Scalar(1) + f.cwiseAbs().maxCoeff() + c_->h_scale_ * umax_;
  const Scalar drop_tol = (kScalarIsFloat ? Scalar(1e-5) : Scalar(1e-12)) * scale;
  const int cap = c_->cap_;  // shared with primal_block's iterations
  VecNc g;
  if (hx_valid_) {
    g = hx_;  // the start's cost computed it: the same product, not repeated
  } else {
    detail::matvec(c_->H_, x, g);
  }
  hx_valid_ = false;
  g += f;
  // Chain c: moves start[c] .. start[c+1]-1; pin[c] its pinned move or -1; slot[c] its
  // slot if free, else -1. Slot s: moves sa[s] .. se[s]-1, column s of HZ_, row and
  // column s of Hr_. The slots in use are 0 .. m-1 (a released slot takes the last one's
  // place), so Hr_'s leading columns are the reduced Hessian as the factor reads it (row
  // i of a row-major lower triangle is column i of Hr_). The arrays below without an
  // initialiser are written before they are read.
  int start[kNcU + 1] = {}, pin[kNcU] = {}, slot[kNcU];
  int sa[kNcU], se[kNcU];
  // Per slot, the least room to the upper and to the lower amplitude bound over its moves
  // and the move that has it. A free chain moves rigidly, so a step changes every room of
  // it by the same amount: the ratio test reads one room per chain and side instead of
  // scanning the moves.
  Scalar rh[kNcU], rl[kNcU];
  int ih[kNcU], il[kNcU];
  // Each side is found when a ratio test first needs it and kept until a change edits
  // the chain.
  bool vh[kNcU], vl[kNcU];
  auto room_hi = [&](int s) {
    Scalar h = amp_hi(sa[s]) - x(sa[s]);
    int kh = sa[s];
    for (int k = sa[s] + 1; k < se[s]; ++k) {
      const Scalar hk = umax_ - x(k);  // amp_hi(k) for k > 0
      if (hk < h) {
        h = hk;
        kh = k;
      }
    }
    rh[s] = h;
    ih[s] = kh;
    vh[s] = true;
  };
  auto room_lo = [&](int s) {
    Scalar l = x(sa[s]) - amp_lo(sa[s]);
    int kl = sa[s];
    for (int k = sa[s] + 1; k < se[s]; ++k) {
      const Scalar lk = x(k) + umax_;  // x(k) - amp_lo(k) for k > 0
      if (lk < l) {
        l = lk;
        kl = k;
      }
    }
    rl[s] = l;
    il[s] = kl;
    vl[s] = true;
  };
  Scalar dt[kNcU] = {}, gr[kNcU] = {}, nu[kNcU + 1] = {}, dinv[kNcU] = {};
  Scalar L[kNcU * kNcU];  // written before read (row i, columns <= i)
  int nch = 0, m = 0;
  for (int k = 0; k < Nc; ++k) {
    if (k == 0 || rt_[k] == 0) {
      start[nch] = k;
      pin[nch] = -1;
      ++nch;
    }
    if (amp_[k] != 0) pin[nch - 1] = k;
  }
  start[nch] = Nc;
  for (int c = 0; c < nch; ++c) {
    slot[c] = -1;
    if (pin[c] >= 0) continue;
    // The first fill: slots in chain order, the lower triangle summed as in a rebuild.
    const int s = m++;
    slot[c] = s;
    sa[s] = start[c];
    se[s] = start[c + 1];
    HZ_.col(s) = c_->Hcum_.col(se[s]) - c_->Hcum_.col(sa[s]);
    vh[s] = false;
    vl[s] = false;
    const Scalar* hz = &HZ_(0, s);
    for (int t = 0; t <= s; ++t) {
      Scalar sh = hz[sa[t]];
      for (int k = sa[t] + 1; k < se[t]; ++k) sh += hz[k];
      Hr_(s, t) = sh;
      Hr_(t, s) = sh;
    }
  }
  // Slot s leaves (its chain no longer refers to it): the last slot moves into its place.
  auto release = [&](int s) {
    const int last = --m;
    if (s == last) return;
    HZ_.col(s) = HZ_.col(last);
    for (int t = 0; t < m; ++t) {
      if (t == s) continue;
      const Scalar v = Hr_(last, t);
      Hr_(s, t) = v;
      Hr_(t, s) = v;
    }
    Hr_(s, s) = Hr_(last, last);
    sa[s] = sa[last];
    se[s] = se[last];
    rh[s] = rh[last];
    rl[s] = rl[last];
    ih[s] = ih[last];
    il[s] = il[last];
    vh[s] = vh[last];
    vl[s] = vl[last];
    for (int c = 0; c < nch; ++c)
      if (slot[c] == last) slot[c] = s;
  };
  // A slot's column of Hs Z and its row of Hr_ against every free chain (itself included).
  auto fill = [&](int s) {
    HZ_.col(s) = c_->Hcum_.col(se[s]) - c_->Hcum_.col(sa[s]);
    vh[s] = false;
    vl[s] = false;
    const Scalar* hz = &HZ_(0, s);
    for (int c = 0; c < nch; ++c) {
      const int t = slot[c];
      if (t < 0) continue;
      Scalar sh = hz[sa[t]];
      for (int k = sa[t] + 1; k < se[t]; ++k) sh += hz[k];
      Hr_(s, t) = sh;
      Hr_(t, s) = sh;
    }
  };
  // Slot dst's column of Hs Z and its row and column of Hr_ against the other free slots
  // become op(its own, those of slot src): std::plus for a merge, std::minus for a split;
  // the entries between the two and the diagonal are the caller's. (The operation is a
  // type, not a flag: a flag tested in the loop cost 0.8 k on the slowest state.)
  auto combine = [&](int dst, int src, auto op) {
    HZ_.col(dst) = op(HZ_.col(dst), HZ_.col(src));
    for (int e = 0; e < nch; ++e) {
      const int t = slot[e];
      if (t < 0 || t == dst || t == src) continue;
      const Scalar v = op(Hr_(dst, t), Hr_(src, t));
      Hr_(dst, t) = v;
      Hr_(t, dst) = v;
    }
  };
  auto chain_of = [&](int k) {
    int c = 0;
    while (start[c + 1] <= k) ++c;
    return c;
  };
  // g is updated along every step; it is recomputed from x only to confirm optimality,
  // so that the certificate and the refinement step see no accumulated rounding. At the
  // start it has just been computed from x, so a start point that is already optimal is
  // confirmed without a second product.
  bool stationary = false, refining = false, fresh = true;
  // factored: L holds the factor of the current working set's reduced Hessian. The
  // refinement step keeps the working set, so it reuses the factor of the step before it.
  bool factored = false;
  for (;;) {
    if (!stationary) {
      if (m == 0) {
        stationary = true;
        continue;
      }
      // Newton step on the free chains' levels: Hr dt = -Z' g, Hr = Z' Hs Z.
      for (int i = 0; i < m; ++i) {
        const int s = i;
        Scalar sg = g(sa[s]);
        for (int k = sa[s] + 1; k < se[s]; ++k) sg += g(k);
        gr[i] = -sg;
      }
      if (!factored) {
        for (int i = 0; i < m; ++i) {
          const Scalar* hr = &Hr_(0, i);
          for (int j = 0; j <= i; ++j) L[i * Nc + j] = hr[j];  // lower triangle, row i
        }
        if (!detail::chol_factor<Nc>(L, m, dinv)) return false;  // cannot happen: Hs > 0
        factored = true;
      }
      for (int i = 0; i < m; ++i) dt[i] = gr[i];
      detail::chol_solve<Nc>(L, m, dinv, dt);
      if (refining) {
        // The last step: x only (the certificate computes its own gradient).
        for (int i = 0; i < m; ++i) {
          const Scalar d = dt[i];
          for (int k = sa[i]; k < se[i]; ++k) x(k) += d;
        }
        return true;
      }
      // Ratio test over the bounds the step can reach: amplitude bounds of moving moves,
      // rate bounds across chain boundaries.
      Scalar alpha = Scalar(1);
      int block = -1, block_side = 0;  // block: move k (amplitude) or Nc + k (rate k)
      for (int i = 0; i < m; ++i) {
        const int s = i;
        const Scalar d = dt[i];
        if (d == Scalar(0)) continue;
        // room < alpha d, i.e. room / d < alpha, divides only for a new minimum.
        const Scalar ad = std::abs(d);
        if (d > Scalar(0) && !vh[s]) room_hi(s);
        if (d < Scalar(0) && !vl[s]) room_lo(s);
        const Scalar room = d > Scalar(0) ? rh[s] : rl[s];
        if (room < alpha * ad) {
          alpha = std::max(Scalar(0), room / ad);
          block = d > Scalar(0) ? ih[s] : il[s];
          block_side = d > Scalar(0) ? 1 : -1;
        }
      }
      if (rate_on_) {
        for (int c = 1; c < nch; ++c) {
          const int k = start[c];
          const Scalar dk = slot[c] >= 0 ? dt[slot[c]] : Scalar(0);
          const Scalar dkm = slot[c - 1] >= 0 ? dt[slot[c - 1]] : Scalar(0);
          const Scalar dd = dk - dkm;
          if (dd == Scalar(0)) continue;
          const Scalar dx = x(k) - x(k - 1);
          const Scalar room = dd > Scalar(0) ? dmax_ - dx : dmax_ + dx;
          const Scalar abs_dd = std::abs(dd);
          if (room < alpha * abs_dd) {
            alpha = std::max(Scalar(0), room / abs_dd);
            block = Nc + k;
            block_side = dd > Scalar(0) ? 1 : -1;
          }
        }
      }
      for (int i = 0; i < m; ++i) {
        const int s = i;
        const Scalar st = alpha * dt[i];
        for (int k = sa[s]; k < se[s]; ++k) x(k) += st;
        rh[s] -= st;  // meaningful only where valid
        rl[s] += st;
        g += st * HZ_.col(s);
      }
      fresh = false;
      if (block < 0) {
        stationary = true;
        continue;
      }
      if (iterations >= cap) return false;
      ++iterations;
      factored = false;
      if (block < Nc) {
        // A pin: snap the move onto its bound (its chain moves rigidly with it); the chain
        // leaves the free set.
        const int k = block;
        const Scalar b = block_side > 0 ? amp_hi(k) : amp_lo(k);
        const int c = chain_of(k);
        const Scalar corr = b - x(k);
        for (int i = start[c]; i < start[c + 1]; ++i) x(i) += corr;
        amp_[k] = static_cast<std::int8_t>(block_side);
        pin[c] = k;
        const int s = slot[c];
        slot[c] = -1;
        release(s);
      } else {
        // A rate bound joins chain c to chain c - 1 (at least one of them free, or the
        // step would not move the difference; at most one pinned).
        const int k = block - Nc;
        rt_[k] = static_cast<std::int8_t>(block_side);
        int c = 1;
        while (start[c] != k) ++c;
        const int s1 = slot[c - 1], s2 = slot[c];
        if (s1 >= 0 && s2 >= 0) {
          // Both free: slot s1 takes s2's moves, its row and column of Hr_ the sum.
          const Scalar h12 = Hr_(s1, s2);
          const Scalar h11 = Hr_(s1, s1) + h12 + (h12 + Hr_(s2, s2));
          combine(s1, s2, std::plus<>());
          Hr_(s1, s1) = h11;
          se[s1] = se[s2];
          vh[s1] = vh[s1] && vh[s2];
          vl[s1] = vl[s1] && vl[s2];
          if (rh[s2] < rh[s1]) {
            rh[s1] = rh[s2];
            ih[s1] = ih[s2];
          }
          if (rl[s2] < rl[s1]) {
            rl[s1] = rl[s2];
            il[s1] = il[s2];
          }
          slot[c] = -1;
          release(s2);
        } else {
          // One pinned: the joined chain is pinned.
          slot[c - 1] = -1;
          slot[c] = -1;
          release(s1 >= 0 ? s1 : s2);
          if (pin[c - 1] < 0) pin[c - 1] = pin[c];
        }
        for (int e = c; e < nch; ++e) {
          start[e] = start[e + 1];
          if (e + 1 < nch) {
            pin[e] = pin[e + 1];
            slot[e] = slot[e + 1];
          }
        }
        --nch;
      }
      continue;
    }

    // Stationary on the working set: multipliers by running sums along each chain, then
    // drop the most negative one. The active set and its multipliers are recorded on the
    // confirming pass (fresh gradient) only.
    Scalar worst = -drop_tol;
    int worst_k = -1;  // move k (amplitude) or Nc + k (rate k)
    q_ = 0;
    for (int c = 0; c < nch; ++c) {
      const int a = start[c], b = start[c + 1] - 1, p = pin[c];
      nu[a] = Scalar(0);
      const int left_end = p >= 0 ? p : b;
      for (int k = a; k < left_end; ++k) nu[k + 1] = nu[k] - g(k);
      if (p >= 0) {
        nu[b + 1] = Scalar(0);
        for (int k = b; k > p; --k) nu[k] = g(k) + nu[k + 1];
        const Scalar alpha_p = g(p) - nu[p] + nu[p + 1];
        const Scalar lam = amp_[p] < 0 ? alpha_p : -alpha_p;
        if (lam < worst) {
          worst = lam;
          worst_k = p;
        }
        if (fresh) {
          active_[q_] = 2 * p + (amp_[p] > 0 ? 1 : 0);
          u_[q_++] = std::max(Scalar(0), lam);
        }
      }
      for (int k = a + 1; k <= b; ++k) {
        const Scalar lam = rt_[k] < 0 ? nu[k] : -nu[k];
        if (lam < worst) {
          worst = lam;
          worst_k = Nc + k;
        }
        if (fresh) {
          active_[q_] = 2 * Nc + 2 * (k - 1) + (rt_[k] > 0 ? 1 : 0);
          u_[q_++] = std::max(Scalar(0), lam);
        }
      }
    }
    if (worst_k < 0) {
      if (!fresh) {
        // Confirm on the gradient recomputed from x (then nothing has drifted).
        detail::matvec(c_->H_, x, g);
        g += f;
        fresh = true;
        continue;
      }
      // Optimal. One more Newton step from the fresh gradient (iterative refinement):
      // the accumulated steps leave ~cond(Hs) eps in the free levels otherwise.
      if (m == 0) {
        // No free chain: x is final and g is Hs x + f computed from it, the certificate's
        // gradient before its multiplier terms.
        grad_ = g;
        grad_valid_ = true;
        return true;
      }
      refining = true;
      stationary = false;
      continue;
    }
    if (iterations >= cap) return false;
    ++iterations;
    factored = false;
    if (worst_k < Nc) {
      // A pin leaves: its chain becomes free.
      const int p = worst_k;
      amp_[p] = 0;
      const int c = chain_of(p);
      const int s = m++;
      pin[c] = -1;
      slot[c] = s;
      sa[s] = start[c];
      se[s] = start[c + 1];
      fill(s);
    } else {
      // A rate bound leaves: its chain splits at move k; each part without the pin is free.
      const int k = worst_k - Nc;
      rt_[k] = 0;
      const int c = chain_of(k);
      for (int e = nch + 1; e >= c + 2; --e) start[e] = start[e - 1];
      for (int e = nch; e >= c + 2; --e) {
        pin[e] = pin[e - 1];
        slot[e] = slot[e - 1];
      }
      start[c + 1] = k;
      ++nch;
      const int p = pin[c], s = slot[c];
      pin[c + 1] = -1;
      slot[c + 1] = -1;
      if (p >= k) {
        pin[c] = -1;
        pin[c + 1] = p;
      }
      if (s >= 0) {
        // Both parts free: a new slot takes the shorter part, filled while s still spans
        // the whole chain (so its sum against s is the shorter part against the whole);
        // s keeps the longer part, whose column and row are the whole's less the shorter
        // part's (the larger entries stay computed, the smaller one subtracted).
        const int s2 = m++;
        const int near = k - start[c] <= start[c + 2] - k ? c : c + 1;
        const int far = near == c ? c + 1 : c;
        slot[near] = s2;
        slot[far] = s;
        sa[s2] = start[near];
        se[s2] = start[near + 1];
        fill(s2);
        const Scalar hnn = Hr_(s2, s2);
        const Scalar hnf = Hr_(s2, s) - hnn;
        combine(s, s2, std::minus<>());
        Hr_(s, s) = Hr_(s, s) - hnn - (hnf + hnf);
        Hr_(s, s2) = hnf;
        Hr_(s2, s) = hnf;
        sa[s] = start[far];
        se[s] = start[far + 1];
        vh[s] = false;
        vl[s] = false;
      } else {
        const int part = p >= k ? c : c + 1;
        const int s2 = m++;
        slot[part] = s2;
        sa[s2] = start[part];
        se[s2] = start[part + 1];
        fill(s2);
      }
    }
    stationary = false;
  }
}

}  // namespace usv::control
