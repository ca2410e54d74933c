// The constrained QP solver against independent references: the KKT conditions of a QP
// rebuilt from simulated costs (long double), exhaustive active-set enumeration for a
// small Nc, plain Hildreth, cold vs warm starts, the iteration cap and its fallback.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <memory>
#include <random>

#include "mpc_reference.hpp"
#include "mpc_test_config.hpp"
#include "usv/control/horizons.hpp"

namespace usv::control {
namespace {

using testref::LD;
using testref::MatL;
using testref::VecL;

template <int A, int B>
struct Pair {
  static constexpr int np = A, nc = B;
};
template <typename P>
class Solver : public ::testing::Test {};
using Pairs = ::testing::Types<Pair<10, 10>, Pair<20, 20>, Pair<60, 10>, Pair<80, 10>>;
TYPED_TEST_SUITE(Solver, Pairs);

// Float: the KKT point is reproduced to ~cond(H) * eps_float in the multipliers; the
// stationarity residual relative to |f| stays below 1e-3 (see docs/control.md).
// At Np >= 60 the float-built Hessian and linear term themselves differ from the exact QP
// (60-step float products): stationarity against the exact QP is only ~0.15 relative there.
// This is where float is not enough (docs/control.md).
const double kStatTol = testref::tol(1e-9, 2e-3);
double stat_tol(int np) { return kScalarIsFloat && np > 20 ? 0.3 : kStatTol; }
const double kPrimalTol = testref::tol(1e-10, 2e-5);

TYPED_TEST(Solver, RandomStatesSatisfyIndependentKKT) {
  constexpr int Np = TypeParam::np, Nc = TypeParam::nc;
  if (kScalarIsFloat && Np > 20) {
    GTEST_SKIP() << "float at Np >= 60: the dual active set can cycle on near-ties and fall "
                    "back (reported); exactness is a double-only claim (docs/control.md)";
  }
  using M = Mpc<Np, Nc>;
  auto mpc = std::make_unique<M>();
  for (bool rate : {true, false}) {
    const ModelParams mp = testcfg::model();
    const MpcLimits lim = testcfg::limits(rate);
    ASSERT_EQ(mpc->configure(mp, testcfg::weights(), lim), MpcStatus::kOk);
    const testref::Problem pr =
        testref::make_problem(mpc->discrete_model(), testcfg::weights(), lim,
                              OutputSelection::kTrackOffset, mp.Ts_s, Np, Nc);
    const MatL H = testref::hessian_from_costs(pr);
    testref::StateSampler s(rate ? 21 : 22);
    const int n_states = rate ? 500 : 150;  // x 4 pairs: 2600 states
    int max_iter = 0, max_active = 0, many_active = 0, uncertified = 0;
    long sum_iter = 0;
    for (int t = 0; t < n_states; ++t) {
      const double spread = (t % 4 == 0) ? 0.05 : 1.0;  // a quarter near the path
      const MpcInput<Np> in = s.template sample<Np>(spread, lim.rudder_limit_rad, t % 2 == 0);
      MpcSolution<Nc> sol;
      ASSERT_EQ(mpc->solve(in, sol), SolveStatus::kOptimal) << "state " << t;
      const VecL f = testref::linear_from_costs(pr, H, in.x0.template cast<LD>(),
                                                in.risk.template cast<LD>(), in.drift_mps);
      const testref::Constraints c = testref::constraints(pr, in.u_prev_rad);
      const testref::KKT k =
          testref::kkt(H, f, c, sol.U.template cast<LD>(),
                       sol.multipliers.head(c.b.size()).template cast<LD>(), pr.umax);
      EXPECT_LE(static_cast<double>(k.stationarity), stat_tol(Np)) << "state " << t;
      EXPECT_LE(static_cast<double>(k.primal), kPrimalTol) << "state " << t;
      EXPECT_LE(static_cast<double>(k.dual), 0.0) << "state " << t;
      EXPECT_LE(static_cast<double>(k.complementarity), stat_tol(Np)) << "state " << t;
      // The first move never leaves the amplitude bound nor the rate bound.
      EXPECT_LE(std::abs(sol.u0_rad), lim.rudder_limit_rad);
      if (rate) {
        const Scalar up = std::clamp(in.u_prev_rad, -lim.rudder_limit_rad, lim.rudder_limit_rad);
        EXPECT_LE(std::abs(sol.u0_rad - up),
                  lim.rudder_rate_limit_radps * mp.Ts_s * Scalar(1 + 1e-6));
      }
      EXPECT_LE(sol.iterations, mpc->iteration_cap());
      if (!sol.certified) ++uncertified;
      max_iter = std::max(max_iter, sol.iterations);
      sum_iter += sol.iterations;
      max_active = std::max(max_active, sol.active_count);
      if (sol.active_count >= Nc - 1) ++many_active;
    }
    if (!kScalarIsFloat) {
      EXPECT_EQ(uncertified, 0);
    }
    EXPECT_GT(many_active, n_states / 10) << "the sample must exercise many active bounds";
    std::cout << "[ figures ] Np=" << Np << " Nc=" << Nc << (rate ? " amp+rate" : " amp only")
              << ": states " << n_states << ", iterations mean "
              << static_cast<double>(sum_iter) / n_states << " max " << max_iter << " (cap "
              << mpc->iteration_cap() << "), max active " << max_active << ", >= Nc-1 active in "
              << many_active << ", uncertified " << uncertified << "\n";
  }
}

// The test configuration with the rate bound, warm-started in `warm`, cold in `cold`.
template <int Np, int Nc>
bool configure_warm_and_cold(Mpc<Np, Nc>& warm, Mpc<Np, Nc>& cold) {
  MpcSettings cs;
  cs.warm_start = false;
  return warm.configure(testcfg::model(), testcfg::weights(), testcfg::limits(true)) ==
             MpcStatus::kOk &&
         cold.configure(testcfg::model(), testcfg::weights(), testcfg::limits(true),
                        OutputSelection::kTrackOffset, cs) == MpcStatus::kOk;
}

TYPED_TEST(Solver, WarmStartEqualsColdStartOnAClosedLoopSequence) {
  constexpr int Np = TypeParam::np, Nc = TypeParam::nc;
  if (kScalarIsFloat && Np > 20) {
    GTEST_SKIP() << "float at Np >= 60: the dual active set can cycle on near-ties and fall "
                    "back (reported); exactness is a double-only claim (docs/control.md)";
  }
  auto warm = std::make_unique<Mpc<Np, Nc>>();
  auto cold = std::make_unique<Mpc<Np, Nc>>();
  ASSERT_TRUE(configure_warm_and_cold(*warm, *cold));
  const auto seq = testcfg::closed_loop_inputs(*warm, 400);
  warm->reset_warm_start();
  long it_w = 0, it_c = 0;
  int max_w = 0, max_c = 0;
  // Before the primal chain method, the dual range-space form cycled on one tick of this
  // sequence at 80/10 on aarch64 (fused multiply-adds); now no tick may fall back anywhere.
  const int allowed_fallbacks = 0;
  int fallbacks = 0;
  for (const auto& in : seq) {
    MpcSolution<Nc> a, b;
    const SolveStatus sa = warm->solve(in, a);
    const SolveStatus sb = cold->solve(in, b);
    if (sa != SolveStatus::kOptimal || sb != SolveStatus::kOptimal) {
      ASSERT_TRUE(sa == SolveStatus::kOptimal || a.fallback);
      ASSERT_TRUE(sb == SolveStatus::kOptimal || b.fallback);
      ++fallbacks;
      continue;
    }
    EXPECT_LE((a.U - b.U).cwiseAbs().maxCoeff(), testref::tol(1e-9, 2e-3));
    it_w += a.iterations;
    it_c += b.iterations;
    max_w = std::max(max_w, a.iterations);
    max_c = std::max(max_c, b.iterations);
  }
  EXPECT_LE(fallbacks, allowed_fallbacks);
  EXPECT_EQ(warm->diagnostics().state_jumps, 0u);  // a smooth sequence never looks like a jump
  // The warm start tries the shifted plan only (the cold start's two saturated shapes cost
  // more to evaluate than the changes they save from one tick to the next: docs/control.md,
  // "Warm ticks"), so its total of changes may exceed the cold start's; its slowest tick
  // must not need more changes than the cold start's slowest.
  EXPECT_LE(max_w, max_c);
  std::cout << "[ figures ] Np=" << Np << " Nc=" << Nc << " closed loop 400 ticks: iterations warm "
            << static_cast<double>(it_w) / 400 << " (max " << max_w << ") cold "
            << static_cast<double>(it_c) / 400 << " (max " << max_c << "), fallbacks " << fallbacks
            << "\n";
}

// A warm tick starts from the previous plan shifted, alone; after a disturbance that plan
// is a poor start, so a tick on which the state jumped is solved cold. The closed-loop
// sequence with every 25th tick disturbed (a jump, and a jump back on the tick after it),
// two kinds in turn: a random state (the previous rudder jumps too), and the state alone
// with the previous rudder continuous as on the boat (the cross-track error by +10, -25 or
// +8 m, the heading error by 0.8 or -1.2 rad: a GNSS jump, a leg switch). Warm and cold
// give the same U, every solve is certified, and on the disturbed ticks the warm solver
// needs no more changes than the cold one (from the shifted plan it needed up to 59 against
// 18 at 20/20 and 20 against 8 at 60/10; docs/control.md, "Warm ticks").
TYPED_TEST(Solver, WarmStartAfterAJumpStaysExact) {
  constexpr int Np = TypeParam::np, Nc = TypeParam::nc;
  if (kScalarIsFloat && Np > 20) {
    GTEST_SKIP() << "float at Np >= 60: the dual active set can cycle on near-ties and fall "
                    "back (reported); exactness is a double-only claim (docs/control.md)";
  }
  auto warm = std::make_unique<Mpc<Np, Nc>>();
  auto cold = std::make_unique<Mpc<Np, Nc>>();
  ASSERT_TRUE(configure_warm_and_cold(*warm, *cold));
  auto seq = testcfg::closed_loop_inputs(*warm, 400);
  warm->reset_warm_start();
  testref::StateSampler sampler(31);
  const double umax = static_cast<double>(testcfg::limits(true).rudder_limit_rad);
  int max_w[2] = {}, max_c[2] = {}, disturbed = 0;
  for (int t = 0; t < 400; ++t) {
    const int kind = (t / 25) % 2;  // 0: a random state, 1: the state alone
    if (t % 25 == 12) {
      MpcInput<Np>& in = seq[static_cast<std::size_t>(t)];
      if (kind == 0) {
        in = sampler.template sample<Np>(1.0, umax, t % 2 == 0);
      } else {
        const int v = (t / 50) % 4;
        in.x0(2) += v == 0 ? Scalar(10) : v == 1 ? Scalar(-25) : v == 3 ? Scalar(8) : Scalar(0);
        in.x0(1) += v == 2 ? Scalar(0.8) : v == 3 ? Scalar(-1.2) : Scalar(0);
      }
    }
    MpcSolution<Nc> a, b;
    ASSERT_EQ(warm->solve(seq[static_cast<std::size_t>(t)], a), SolveStatus::kOptimal) << t;
    ASSERT_EQ(cold->solve(seq[static_cast<std::size_t>(t)], b), SolveStatus::kOptimal) << t;
    if (!kScalarIsFloat) {
      EXPECT_TRUE(a.certified) << "tick " << t;
      EXPECT_TRUE(b.certified) << "tick " << t;
    }
    EXPECT_LE((a.U - b.U).cwiseAbs().maxCoeff(), testref::tol(1e-9, 2e-3)) << "tick " << t;
    if (t % 25 == 12 || t % 25 == 13) {
      ++disturbed;
      max_w[kind] = std::max(max_w[kind], a.iterations);
      max_c[kind] = std::max(max_c[kind], b.iterations);
    }
  }
  for (int kind = 0; kind < 2; ++kind) EXPECT_LE(max_w[kind], max_c[kind]) << "kind " << kind;
  const std::uint32_t jumps = warm->diagnostics().state_jumps;
  EXPECT_GE(jumps, static_cast<std::uint32_t>(disturbed / 2));
  EXPECT_LE(jumps, static_cast<std::uint32_t>(disturbed));
  std::cout << "[ figures ] Np=" << Np << " Nc=" << Nc << " " << disturbed
            << " disturbed ticks, most changes warm / cold: random states " << max_w[0] << " / "
            << max_c[0] << ", state jumps " << max_w[1] << " / " << max_c[1] << "; " << jumps
            << " solved cold\n";
}

// The range-space and the null-space (QR) forms run the same Goldfarb-Idnani iteration:
// on random states, cold and warm, they return the same optimum, and the same number of
// active-set changes except where rounding breaks a near-tie differently.
TYPED_TEST(Solver, RangeSpaceAndQrFormsAgree) {
  constexpr int Np = TypeParam::np, Nc = TypeParam::nc;
  if (kScalarIsFloat) {
    GTEST_SKIP() << "the range-space form is the double build's: its pivots lose cond(S) "
                    "eps_float, so float builds use the QR form only (docs/control.md)";
  }
  using M = Mpc<Np, Nc>;
  auto range = std::make_unique<M>();
  auto qr = std::make_unique<M>();
  MpcSettings rs, qs;
  rs.method = SolverMethod::kDualActiveSet;
  qs.method = SolverMethod::kDualActiveSetQR;
  const MpcLimits lim = testcfg::limits(true);
  ASSERT_EQ(range->configure(testcfg::model(), testcfg::weights(), lim,
                             OutputSelection::kTrackOffset, rs),
            MpcStatus::kOk);
  ASSERT_EQ(
      qr->configure(testcfg::model(), testcfg::weights(), lim, OutputSelection::kTrackOffset, qs),
      MpcStatus::kOk);
  testref::StateSampler s(23);
  const int n_states = 300;
  int same_iters = 0;
  for (int t = 0; t < n_states; ++t) {
    const MpcInput<Np> in =
        s.template sample<Np>(t % 4 == 0 ? 0.05 : 1.0, lim.rudder_limit_rad, t % 2 == 0);
    if (t % 3 != 0) {  // two thirds cold, a third warm from the previous (unrelated) state
      range->reset_warm_start();
      qr->reset_warm_start();
    }
    MpcSolution<Nc> a, b;
    ASSERT_EQ(range->solve(in, a), SolveStatus::kOptimal) << "state " << t;
    ASSERT_EQ(qr->solve(in, b), SolveStatus::kOptimal) << "state " << t;
    EXPECT_LE((a.U - b.U).cwiseAbs().maxCoeff(), testref::tol(1e-9, 2e-3)) << "state " << t;
    EXPECT_TRUE(a.certified) << "state " << t;
    if (a.iterations == b.iterations) ++same_iters;
  }
  EXPECT_GE(same_iters, n_states * 9 / 10);
  std::cout << "[ figures ] Np=" << Np << " Nc=" << Nc << ": range-space and QR forms, "
            << same_iters << " of " << n_states << " states with identical change counts\n";
}

// The primal chain method against the dual QR form (an independent algorithm: dual steps,
// Givens rotations), cold and warm, with and without the rate bound: the same optimum.
// Also checks that kAuto used both of its methods on this sample.
TYPED_TEST(Solver, PrimalChainsAndDualFormsAgree) {
  constexpr int Np = TypeParam::np, Nc = TypeParam::nc;
  if (kScalarIsFloat) {
    GTEST_SKIP() << "the primal chain method is the double build's (kAuto uses the QR form in "
                    "float; measured: 3 of 600 states at 20/20 differ by up to 0.03 rad)";
  }
  using M = Mpc<Np, Nc>;
  auto primal = std::make_unique<M>();
  auto qr = std::make_unique<M>();
  auto autom = std::make_unique<M>();
  MpcSettings ps, qs;
  ps.method = SolverMethod::kPrimalActiveSet;
  qs.method = SolverMethod::kDualActiveSetQR;
  int max_changes = 0;
  long sum_changes = 0;
  std::uint32_t primal_with_rate = 0;
  for (bool rate : {true, false}) {
    const MpcLimits lim = testcfg::limits(rate);
    ASSERT_EQ(primal->configure(testcfg::model(), testcfg::weights(), lim,
                                OutputSelection::kTrackOffset, ps),
              MpcStatus::kOk);
    ASSERT_EQ(
        qr->configure(testcfg::model(), testcfg::weights(), lim, OutputSelection::kTrackOffset, qs),
        MpcStatus::kOk);
    ASSERT_EQ(autom->configure(testcfg::model(), testcfg::weights(), lim), MpcStatus::kOk);
    testref::StateSampler s(rate ? 24 : 25);
    const int n_states = 300;
    for (int t = 0; t < n_states; ++t) {
      const double spread = t % 4 == 0 ? 0.05 : (t % 4 == 1 ? 3.0 : 1.0);
      const MpcInput<Np> in = s.template sample<Np>(spread, lim.rudder_limit_rad, t % 2 == 0);
      if (t % 3 != 0) {  // two thirds cold, a third warm from the previous (unrelated) plan
        primal->reset_warm_start();
        qr->reset_warm_start();
        autom->reset_warm_start();
      }
      MpcSolution<Nc> a, b, c;
      ASSERT_EQ(primal->solve(in, a), SolveStatus::kOptimal) << "state " << t;
      ASSERT_EQ(qr->solve(in, b), SolveStatus::kOptimal) << "state " << t;
      ASSERT_EQ(autom->solve(in, c), SolveStatus::kOptimal) << "state " << t;
      EXPECT_LE((a.U - b.U).cwiseAbs().maxCoeff(), testref::tol(1e-9, 2e-3)) << "state " << t;
      EXPECT_LE((c.U - b.U).cwiseAbs().maxCoeff(), testref::tol(1e-9, 2e-3)) << "state " << t;
      if (!kScalarIsFloat) {
        EXPECT_TRUE(a.certified) << "state " << t;
      }
      EXPECT_EQ(a.active_count, b.active_count) << "state " << t;
      max_changes = std::max(max_changes, a.iterations);
      sum_changes += a.iterations;
    }
    if (!rate && !kScalarIsFloat) {
      // Amplitude bounds only, kAuto always takes the primal method (block iterations).
      EXPECT_EQ(autom->diagnostics().primal_solves - primal_with_rate,
                static_cast<std::uint32_t>(n_states));
    }
    primal_with_rate = autom->diagnostics().primal_solves;
  }
  EXPECT_EQ(primal->diagnostics().rescues, 0u);
  EXPECT_EQ(autom->diagnostics().rescues, 0u);
  if (!kScalarIsFloat) {
    EXPECT_GT(autom->diagnostics().primal_solves, 0u);  // (kAuto's dual side: SolverBlock)
  }
  std::cout << "[ figures ] Np=" << Np << " Nc=" << Nc
            << ": primal chains, 600 states, changes mean "
            << static_cast<double>(sum_changes) / 600 << " max " << max_changes
            << "; kAuto chose it " << autom->diagnostics().primal_solves << " of "
            << autom->diagnostics().solves << "\n";
}

// Amplitude bounds only: the block (primal-dual active-set) iterations that precede the
// one-at-a-time primal method. Against the dual QR form, on saturated and mixed states:
// the default settles nearly every state within its iterations and needs far fewer changes
// than the one-at-a-time method alone; capped at one block iteration it hands off on most
// states, and the hand-off still ends at the same optimum, certified.
TEST(SolverBlock, BlockIterationsAgreeWithTheDualAndHandOffWhenCapped) {
  if (kScalarIsFloat) GTEST_SKIP() << "the primal method is the double build's";
  constexpr int Np = 20, Nc = 20;
  using M = Mpc<Np, Nc>;
  const MpcLimits lim = testcfg::limits(false);
  auto make = [&](SolverMethod method, int block) {
    auto mpc = std::make_unique<M>();
    MpcSettings st;
    st.method = method;
    st.block_iterations = block;
    st.warm_start = false;
    EXPECT_EQ(mpc->configure(testcfg::model(), testcfg::weights(), lim,
                             OutputSelection::kTrackOffset, st),
              MpcStatus::kOk);
    return mpc;
  };
  auto dflt = make(SolverMethod::kPrimalActiveSet, -1);
  auto off = make(SolverMethod::kPrimalActiveSet, 0);
  auto one = make(SolverMethod::kPrimalActiveSet, 1);
  auto qr = make(SolverMethod::kDualActiveSetQR, -1);
  testref::StateSampler s(77);
  const int n_states = 600;
  long changes_dflt = 0, changes_off = 0;
  int max_dflt = 0;
  for (int t = 0; t < n_states; ++t) {
    const double spread = t % 3 == 0 ? 3.0 : (t % 4 == 0 ? 0.05 : 1.0);
    const MpcInput<Np> in = s.sample<Np>(spread, lim.rudder_limit_rad, true);
    MpcSolution<Nc> a, b, c, r;
    ASSERT_EQ(dflt->solve(in, a), SolveStatus::kOptimal) << "state " << t;
    ASSERT_EQ(off->solve(in, b), SolveStatus::kOptimal) << "state " << t;
    ASSERT_EQ(one->solve(in, c), SolveStatus::kOptimal) << "state " << t;
    ASSERT_EQ(qr->solve(in, r), SolveStatus::kOptimal) << "state " << t;
    for (const MpcSolution<Nc>* p : {&a, &b, &c}) {
      EXPECT_LE((p->U - r.U).cwiseAbs().maxCoeff(), 1e-9) << "state " << t;
      EXPECT_TRUE(p->certified) << "state " << t;
      EXPECT_EQ(p->active_count, r.active_count) << "state " << t;
    }
    changes_dflt += a.iterations;
    changes_off += b.iterations;
    max_dflt = std::max(max_dflt, a.iterations);
  }
  const auto& dd = dflt->diagnostics();
  EXPECT_LE(dd.block_handoffs, static_cast<std::uint32_t>(n_states / 100));
  EXPECT_EQ(off->diagnostics().block_handoffs, 0u);  // off: never tried
  EXPECT_GT(one->diagnostics().block_handoffs, static_cast<std::uint32_t>(n_states / 2));
  EXPECT_LT(2 * changes_dflt, changes_off);
  EXPECT_LE(max_dflt, dflt->iteration_cap());
  // The start point: from the cheapest of the saturated shapes the one-at-a-time method
  // alone needs 3.8 changes a state here. A shape costed wrongly (the O(Nc) shortcut of the
  // two one-switch shapes with its sign flipped, a mutation this caught) gives 7.3.
  EXPECT_LT(changes_off, 5L * n_states);
  std::cout << "[ figures ] 20/20 amplitude only, " << n_states << " states: changes mean "
            << static_cast<double>(changes_dflt) / n_states << " max " << max_dflt
            << " with block iterations (" << dd.block_handoffs << " hand-offs), mean "
            << static_cast<double>(changes_off) / n_states
            << " without; capped at one: " << one->diagnostics().block_handoffs << " hand-offs\n";
}

// kAuto with the rate bound takes the dual method where few moves start on a bound. With
// the SL-20Y's rate limit (2.4 deg a tick) sequential clamping puts most moves on a rate
// bound and kAuto nearly always takes the primal method (2 of the 1000 mixed bench states
// at 20/20); with a fast actuator (300 deg/s) and states near the path few moves do. Both
// sides agree with the QR form.
TEST(SolverBlock, AutoTakesTheDualWhereFewMovesStartOnABound) {
  if (kScalarIsFloat) GTEST_SKIP() << "kAuto is the QR form alone in float";
  constexpr int Np = 20, Nc = 20;
  MpcLimits lim = testcfg::limits(true);
  lim.rudder_rate_limit_radps = deg_to_rad(Scalar(300));
  auto autom = std::make_unique<Mpc<Np, Nc>>();
  auto qr = std::make_unique<Mpc<Np, Nc>>();
  MpcSettings qs;
  qs.method = SolverMethod::kDualActiveSetQR;
  ASSERT_EQ(autom->configure(testcfg::model(), testcfg::weights(), lim), MpcStatus::kOk);
  ASSERT_EQ(
      qr->configure(testcfg::model(), testcfg::weights(), lim, OutputSelection::kTrackOffset, qs),
      MpcStatus::kOk);
  testref::StateSampler s(78);
  const int n_states = 400;
  for (int t = 0; t < n_states; ++t) {
    const MpcInput<Np> in = s.sample<Np>(t % 2 == 0 ? 0.05 : 1.0, lim.rudder_limit_rad, true);
    autom->reset_warm_start();
    qr->reset_warm_start();
    MpcSolution<Nc> a, r;
    ASSERT_EQ(autom->solve(in, a), SolveStatus::kOptimal) << "state " << t;
    ASSERT_EQ(qr->solve(in, r), SolveStatus::kOptimal) << "state " << t;
    EXPECT_LE((a.U - r.U).cwiseAbs().maxCoeff(), 1e-9) << "state " << t;
  }
  const std::uint32_t primal = autom->diagnostics().primal_solves;
  EXPECT_GT(primal, 0u);
  EXPECT_LT(primal, static_cast<std::uint32_t>(n_states));
  std::cout << "[ figures ] 20/20, rate bound 300 deg/s: kAuto took the primal method on " << primal
            << " of " << n_states << " states\n";
}

// The primal methods' small factor-and-solve (detail::chol_and_solve) at every size it is
// called with, unrolled kernels and loop kernels alike, against a long double LLT of the
// same matrix; and a matrix that is not positive definite refused at every size.
template <int Ld>
void check_small_factors() {
  constexpr auto kLdU = static_cast<std::size_t>(Ld);
  std::mt19937 rng(7u + static_cast<unsigned>(Ld));
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  for (int m = 1; m <= Ld; ++m) {
    for (int trial = 0; trial < 20; ++trial) {
      MatL a(m, m);
      for (int i = 0; i < m; ++i)
        for (int j = 0; j < m; ++j) a(i, j) = static_cast<LD>(uni(rng));
      MatL spd = a * a.transpose();
      // Shifted by 1 down to 1e-4, so ill-conditioned like the reduced Hessians; the
      // tolerance below scales with the inverse shift.
      spd += MatL::Identity(m, m) * static_cast<LD>(std::pow(10.0, -(trial % 5)));
      VecL rhs(m);
      for (int i = 0; i < m; ++i) rhs(i) = static_cast<LD>(uni(rng));
      Scalar L[kLdU * kLdU], dinv[kLdU], b[kLdU];
      for (int i = 0; i < Ld * Ld; ++i) L[i] = Scalar(1e30);  // unused entries: never read
      for (int i = 0; i < m; ++i) {
        for (int j = 0; j <= i; ++j) L[i * Ld + j] = static_cast<Scalar>(spd(i, j));
        b[i] = static_cast<Scalar>(rhs(i));
      }
      ASSERT_TRUE(detail::chol_and_solve<Ld>(L, m, dinv, b)) << "m " << m;
      const VecL ref = spd.llt().solve(rhs);
      const LD cond_scale = static_cast<LD>(std::pow(10.0, trial % 5));
      for (int i = 0; i < m; ++i)
        EXPECT_NEAR(static_cast<double>(b[i]), static_cast<double>(ref(i)),
                    testref::tol(1e-12, 1e-4) * static_cast<double>(cond_scale) *
                        (1.0 + static_cast<double>(ref.cwiseAbs().maxCoeff())))
            << "Ld " << Ld << " m " << m << " trial " << trial << " entry " << i;
    }
    // Not positive definite: a negative last pivot.
    Scalar L[kLdU * kLdU], dinv[kLdU], b[kLdU];
    for (int i = 0; i < m; ++i) {
      for (int j = 0; j < i; ++j) L[i * Ld + j] = Scalar(0);
      L[i * Ld + i] = i + 1 == m ? Scalar(-1) : Scalar(2);
      b[i] = Scalar(1);
    }
    EXPECT_FALSE(detail::chol_and_solve<Ld>(L, m, dinv, b)) << "Ld " << Ld << " m " << m;
  }
}

TEST(SolverKernels, SmallFactorsAgreeWithLongDoubleAtEverySize) {
  check_small_factors<10>();
  check_small_factors<20>();
}

// One factor serving two right-hand sides (the chain method's refinement step reuses
// the factor of the step before it) gives the bits of factoring afresh for each.
template <int Ld>
void check_factor_reuse() {
  constexpr auto kLdU = static_cast<std::size_t>(Ld);
  std::mt19937 rng(11u + static_cast<unsigned>(Ld));
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  for (int m = 1; m <= Ld; ++m) {
    Scalar a[kLdU * kLdU], spd[kLdU * kLdU] = {};
    for (int i = 0; i < m * m; ++i) a[i] = static_cast<Scalar>(uni(rng));
    for (int i = 0; i < m; ++i)
      for (int j = 0; j <= i; ++j) {
        Scalar v = i == j ? Scalar(1) : Scalar(0);
        for (int k = 0; k < m; ++k) v += a[i * m + k] * a[j * m + k];
        spd[i * Ld + j] = v;
      }
    Scalar b1[kLdU], b2[kLdU];
    for (int i = 0; i < m; ++i) {
      b1[i] = static_cast<Scalar>(uni(rng));
      b2[i] = static_cast<Scalar>(uni(rng));
    }
    Scalar L[kLdU * kLdU], dinv[kLdU], x1[kLdU], x2[kLdU];
    std::copy(spd, spd + Ld * Ld, L);
    std::copy(b1, b1 + m, x1);
    std::copy(b2, b2 + m, x2);
    ASSERT_TRUE(detail::chol_factor<Ld>(L, m, dinv));
    detail::chol_solve<Ld>(L, m, dinv, x1);
    detail::chol_solve<Ld>(L, m, dinv, x2);
    for (const Scalar* b : {b1, b2}) {
      Scalar L2[kLdU * kLdU], d2[kLdU], y[kLdU];
      std::copy(spd, spd + Ld * Ld, L2);
      std::copy(b, b + m, y);
      ASSERT_TRUE(detail::chol_and_solve<Ld>(L2, m, d2, y));
      const Scalar* x = b == b1 ? x1 : x2;
      for (int i = 0; i < m; ++i)
        EXPECT_EQ(x[i], y[i]) << "Ld " << Ld << " m " << m << " entry " << i;
    }
  }
}

TEST(SolverKernels, OneFactorForTwoSolvesGivesTheBitsOfTwoFactors) {
  check_factor_reuse<10>();
  check_factor_reuse<20>();
}

// detail::matvec against Eigen's own product: the same bits where the build rounds as
// written (USV_ROUNDS_AS_WRITTEN, the golden records' condition), and within a few ulps of
// the largest term elsewhere (a target that fuses multiply-adds may fuse the two
// differently).
template <int R, int C>
void check_matvec(std::mt19937& rng) {
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    Eigen::Matrix<Scalar, R, C> A;
    Eigen::Matrix<Scalar, C, 1> x;
    for (int i = 0; i < R * C; ++i)
      A(i) = static_cast<Scalar>(uni(rng) * std::pow(10.0, trial % 7 - 3));
    for (int j = 0; j < C; ++j) x(j) = static_cast<Scalar>(uni(rng));
    if (trial % 10 == 9) x(trial % C) = Scalar(0);
    Eigen::Matrix<Scalar, R, 1> ref, y;
    ref.noalias() = A * x;
    detail::matvec(A, x, y);
    constexpr bool kBits = USV_ROUNDS_AS_WRITTEN != 0 && !kScalarIsFloat;
    const double big = static_cast<double>((A.cwiseAbs() * x.cwiseAbs()).maxCoeff());
    for (int i = 0; i < R; ++i) {
      if (kBits)
        EXPECT_EQ(y(i), ref(i)) << R << "x" << C << " trial " << trial << " row " << i;
      else
        EXPECT_NEAR(static_cast<double>(y(i)), static_cast<double>(ref(i)),
                    8.0 * C * static_cast<double>(std::numeric_limits<Scalar>::epsilon()) * big)
            << R << "x" << C << " trial " << trial << " row " << i;
    }
  }
}

TEST(SolverKernels, MatrixVectorProductGivesEigensResult) {
  std::mt19937 rng(5u);
  check_matvec<20, 20>(rng);  // the Hessian and its inverse at 20/20
  check_matvec<10, 10>(rng);
  check_matvec<20, 4>(rng);   // the state map
  check_matvec<10, 4>(rng);   // (Eigen's coefficient-wise product at this size)
  check_matvec<10, 60>(rng);  // the risk map at 60/10
  check_matvec<10, 80>(rng);
}

// The finiteness test of the inputs finds an infinity or NaN in any position, and passes
// finite values of any size; the linear term skips the risk product only when every risk
// entry is zero (a subnormal one is kept, a NaN one reaches f).
TEST(SolverKernels, NonFiniteAndNonzeroRiskAreFoundInAnyPosition) {
  Eigen::Matrix<Scalar, 60, 1> r = Eigen::Matrix<Scalar, 60, 1>::Zero();
  EXPECT_TRUE(detail::all_finite(r));
  r(7) = std::numeric_limits<Scalar>::max();
  r(8) = -std::numeric_limits<Scalar>::max();
  r(9) = std::numeric_limits<Scalar>::denorm_min();
  EXPECT_TRUE(detail::all_finite(r));
  for (int k = 0; k < 60; ++k) {
    for (const Scalar bad :
         {std::numeric_limits<Scalar>::infinity(), -std::numeric_limits<Scalar>::infinity(),
          std::numeric_limits<Scalar>::quiet_NaN()}) {
      Eigen::Matrix<Scalar, 60, 1> v = r;
      v(k) = bad;
      EXPECT_FALSE(detail::all_finite(v)) << "entry " << k << " value " << bad;
    }
  }
  auto mpc = std::make_unique<Mpc<60, 10>>();
  ASSERT_EQ(mpc->configure(testcfg::model(), testcfg::weights(), testcfg::limits(true)),
            MpcStatus::kOk);
  MpcInput<60> in{};
  in.x0 << Scalar(0.01), Scalar(0.1), Scalar(2), Scalar(0);
  Mpc<60, 10>::VecNc f0, f;
  mpc->linear_term(in, f0);
  for (const int k : {0, 31, 59}) {
    MpcInput<60> one = in;
    one.risk(k) = Scalar(1);
    mpc->linear_term(one, f);
    Mpc<60, 10>::VecNc expect = f0 + mpc->linear_risk().col(k);
    EXPECT_LT((f - expect).cwiseAbs().maxCoeff(),
              testref::tol(1e-12, 1e-4) * (1 + expect.cwiseAbs().maxCoeff()))
        << "risk entry " << k;
    one.risk(k) = -std::numeric_limits<Scalar>::quiet_NaN();
    mpc->linear_term(one, f);
    EXPECT_FALSE(detail::all_finite(f)) << "NaN risk entry " << k;
  }
}

// Exhaustive enumeration over 3^7 active sets for Nc = 4 with both bounds.
TEST(SolverExhaustive, MatchesEnumerationForSmallNc) {
  constexpr int Np = 16, Nc = 4;
  auto mpc = std::make_unique<Mpc<Np, Nc>>();
  const ModelParams mp = testcfg::model();
  MpcLimits lim = testcfg::limits(true);
  lim.rudder_rate_limit_radps = deg_to_rad(Scalar(60));
  ASSERT_EQ(mpc->configure(mp, testcfg::weights(), lim), MpcStatus::kOk);
  const testref::Problem pr = testref::make_problem(mpc->discrete_model(), testcfg::weights(), lim,
                                                    OutputSelection::kTrackOffset, mp.Ts_s, Np, Nc);
  const MatL H = testref::hessian_from_costs(pr);
  testref::StateSampler s(31);
  int with_active = 0;
  for (int t = 0; t < 60; ++t) {
    const MpcInput<Np> in = s.sample<Np>(t % 3 == 0 ? 0.1 : 1.0, lim.rudder_limit_rad, true);
    MpcSolution<Nc> sol;
    ASSERT_EQ(mpc->solve(in, sol), SolveStatus::kOptimal);
    const VecL f =
        testref::linear_from_costs(pr, H, in.x0.cast<LD>(), in.risk.cast<LD>(), in.drift_mps);
    VecL Uref;
    ASSERT_TRUE(testref::enumerate_qp(H, f, testref::constraints(pr, in.u_prev_rad), Uref));
    EXPECT_LE(static_cast<double>((sol.U.cast<LD>() - Uref).cwiseAbs().maxCoeff()),
              testref::tol(1e-9, 1e-4))
        << "state " << t;
    if (sol.active_count > 0) ++with_active;
  }
  EXPECT_GT(with_active, 30);
}

TEST(SolverFallback, CapHitGivesAFeasibleReportedCommand) {
  // A cap of 1 change binds on most random states for every method; kAuto's worst case is
  // the chosen method's cap plus the QR form's rescue with its own.
  for (SolverMethod method : {SolverMethod::kAuto, SolverMethod::kPrimalActiveSet,
                              SolverMethod::kDualActiveSet, SolverMethod::kDualActiveSetQR}) {
    auto mpc = std::make_unique<Mpc<60, 10>>();
    MpcSettings st;
    st.max_iterations = 1;
    st.warm_start = false;
    st.method = method;
    const MpcLimits lim = testcfg::limits(true);
    ASSERT_EQ(mpc->configure(testcfg::model(), testcfg::weights(), lim,
                             OutputSelection::kTrackOffset, st),
              MpcStatus::kOk);
    testref::StateSampler s(41);
    int fallbacks = 0;
    for (int t = 0; t < 200; ++t) {
      const MpcInput<60> in = s.sample<60>(1.0, lim.rudder_limit_rad, true);
      MpcSolution<10> sol;
      const SolveStatus ss = mpc->solve(in, sol);
      EXPECT_TRUE(std::isfinite(sol.u0_rad));
      EXPECT_LE(std::abs(sol.u0_rad), lim.rudder_limit_rad);
      EXPECT_LE(std::abs(sol.u0_rad - in.u_prev_rad),
                lim.rudder_rate_limit_radps * Scalar(0.08) * Scalar(1 + 1e-6));
      EXPECT_LE(sol.primal_violation, Scalar(1e-6));
      if (ss == SolveStatus::kIterationCapFallback) {
        ++fallbacks;
        EXPECT_TRUE(sol.fallback);
        EXPECT_FALSE(sol.certified);
        EXPECT_GE(sol.iterations, 1);
        EXPECT_LE(sol.iterations, method == SolverMethod::kAuto && !kScalarIsFloat ? 2 : 1);
      } else {
        EXPECT_EQ(ss, SolveStatus::kOptimal);
        EXPECT_TRUE(sol.certified);
      }
    }
    EXPECT_GT(fallbacks, 20) << "method " << static_cast<int>(method);
    EXPECT_EQ(mpc->diagnostics().cap_fallbacks, static_cast<std::uint32_t>(fallbacks));
    if (method == SolverMethod::kAuto && !kScalarIsFloat) {  // float kAuto: QR form alone
      EXPECT_EQ(mpc->diagnostics().rescues, static_cast<std::uint32_t>(fallbacks));
    }
  }
}

TEST(SolverInput, NonFiniteInputHoldsThePreviousRudder) {
  auto mpc = std::make_unique<Mpc<10, 10>>();
  const MpcLimits lim = testcfg::limits(true);
  ASSERT_EQ(mpc->configure(testcfg::model(), testcfg::weights(), lim), MpcStatus::kOk);
  MpcInput<10> in;
  in.x0(2) = std::numeric_limits<Scalar>::quiet_NaN();
  in.u_prev_rad = Scalar(0.9);  // beyond the bound: held value is clamped
  MpcSolution<10> sol;
  EXPECT_EQ(mpc->solve(in, sol), SolveStatus::kInvalidInput);
  EXPECT_TRUE(sol.fallback);
  EXPECT_EQ(sol.u0_rad, lim.rudder_limit_rad);
  in.x0(2) = 0;
  in.risk(3) = std::numeric_limits<Scalar>::infinity();
  EXPECT_EQ(mpc->solve(in, sol), SolveStatus::kInvalidInput);
  in.risk(3) = 0;
  in.u_prev_rad = std::numeric_limits<Scalar>::quiet_NaN();
  EXPECT_EQ(mpc->solve(in, sol), SolveStatus::kInvalidInput);
  EXPECT_EQ(sol.u0_rad, 0);
  EXPECT_EQ(mpc->diagnostics().invalid_inputs, 3u);
  // u_prev outside the bound with valid states: clamped, reported, still optimal.
  in.u_prev_rad = Scalar(1.0);
  in.x0 << 0, 0, -10, 0;
  EXPECT_EQ(mpc->solve(in, sol), SolveStatus::kOptimal);
  EXPECT_TRUE(sol.u_prev_clamped);
  EXPECT_LE(std::abs(sol.u0_rad), lim.rudder_limit_rad);
}

// Plain Hildreth, the paper's method: converges on the well-conditioned amplitude-only
// problem but needs many sweeps, and does not converge in the cap on the long-horizon
// problem with rate bounds; then it reports a fallback instead of hiding it.
TEST(SolverHildreth, ReferenceMethodAgreesWhereItConvergesAndReportsWhereItDoesNot) {
  auto das = std::make_unique<Mpc<10, 10>>();
  auto hil = std::make_unique<Mpc<10, 10>>();
  MpcSettings hs;
  hs.method = SolverMethod::kHildreth;
  hs.hildreth_max_sweeps = 20000;
  hs.warm_start = false;
  const MpcLimits lim = testcfg::limits(false);
  ASSERT_EQ(das->configure(testcfg::model(), testcfg::weights(), lim), MpcStatus::kOk);
  ASSERT_EQ(
      hil->configure(testcfg::model(), testcfg::weights(), lim, OutputSelection::kTrackOffset, hs),
      MpcStatus::kOk);
  testref::StateSampler s(51);
  int converged = 0, max_sweeps = 0, max_das = 0;
  long sum_sweeps = 0;
  for (int t = 0; t < 20; ++t) {
    const MpcInput<10> in = s.sample<10>(1.0, lim.rudder_limit_rad, false);
    MpcSolution<10> a, b;
    ASSERT_EQ(das->solve(in, a), SolveStatus::kOptimal);
    const SolveStatus sb = hil->solve(in, b);
    max_das = std::max(max_das, a.iterations);
    if (sb == SolveStatus::kOptimal) {
      ++converged;
      sum_sweeps += b.iterations;
      max_sweeps = std::max(max_sweeps, b.iterations);
      EXPECT_LE((a.U - b.U).cwiseAbs().maxCoeff(), testref::tol(1e-6, 1e-3));
    } else {
      EXPECT_TRUE(b.fallback);
    }
  }
  EXPECT_GT(converged, 0);
  std::cout << "[ figures ] Hildreth Np=Nc=10 amplitude only: converged " << converged
            << "/20, sweeps mean " << (converged ? sum_sweeps / converged : 0) << " max "
            << max_sweeps << "; dual active set max " << max_das << " changes\n";

  auto das60 = std::make_unique<Mpc<60, 10>>();
  auto hil60 = std::make_unique<Mpc<60, 10>>();
  hs.hildreth_max_sweeps = 2000;
  ASSERT_EQ(das60->configure(testcfg::model(), testcfg::weights(), testcfg::limits(true)),
            MpcStatus::kOk);
  ASSERT_EQ(hil60->configure(testcfg::model(), testcfg::weights(), testcfg::limits(true),
                             OutputSelection::kTrackOffset, hs),
            MpcStatus::kOk);
  int hil_fail = 0;
  for (int t = 0; t < 8; ++t) {
    const MpcInput<60> in = s.sample<60>(1.0, testcfg::limits(true).rudder_limit_rad, true);
    MpcSolution<10> a, b;
    const SolveStatus sa = das60->solve(in, a);
    if (!kScalarIsFloat) {  // float can cycle on near-ties here and fall back (reported)
      ASSERT_EQ(sa, SolveStatus::kOptimal);
      EXPECT_TRUE(a.certified);
    }
    if (hil60->solve(in, b) != SolveStatus::kOptimal) {
      ++hil_fail;
      EXPECT_TRUE(b.fallback);
      EXPECT_LE(std::abs(b.u0_rad), testcfg::limits(true).rudder_limit_rad);
    } else if (!b.certified) {
      ++hil_fail;  // stalled: "converged" by step size but not a KKT point
    }
  }
  std::cout << "[ figures ] Hildreth Np=60 Nc=10 amp+rate, 2000 sweeps: not certified on "
            << hil_fail << "/8 states\n";
  EXPECT_GT(hil_fail, 4);
}

}  // namespace
}  // namespace usv::control
