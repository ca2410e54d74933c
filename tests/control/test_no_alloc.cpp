// No heap in solve / predict / explicit_control over thousands of calls, checked two ways:
// Eigen's runtime malloc guard (this TU instantiates Mpc itself with
// EIGEN_RUNTIME_NO_MALLOC) and the replaced operator new / malloc of usv_test_alloc_counter
// (which also sees the library's explicit instantiations, used through configure here).
#define EIGEN_RUNTIME_NO_MALLOC
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

#include "alloc_counter.hpp"
#include "mpc_reference.hpp"
#include "mpc_test_config.hpp"
#include "usv/control/analysis.hpp"
#include "usv/control/identify.hpp"
#include "usv/control/mpc.hpp"

namespace usv::control {
namespace {

template <int Np, int Nc>
void run_without_heap() {
  auto mpc = std::make_unique<Mpc<Np, Nc>>();
  ASSERT_EQ(mpc->configure(testcfg::model(), testcfg::weights(), testcfg::limits(true)),
            MpcStatus::kOk);
  testref::StateSampler s(61);
  std::vector<MpcInput<Np>> inputs;
  inputs.reserve(400);
  for (int t = 0; t < 400; ++t)
    inputs.push_back(s.template sample<Np>(t % 2 ? 1.0 : 0.05, 0.5, true));
  const auto seq = testcfg::closed_loop_inputs(*mpc, 300);
  MpcSolution<Nc> sol;
  typename Mpc<Np, Nc>::StatePred xp;
  Scalar acc = 0;
  bool recomputed = false;
  usv::test::AllocScope scope;
  Eigen::internal::set_is_malloc_allowed(false);
  for (const auto& in : inputs) {
    (void)mpc->solve(in, sol);
    acc += sol.u0_rad + mpc->explicit_control(in);
    mpc->predict(in.x0, sol.U, in.risk, in.drift_mps, xp);
    acc += xp(2, Np - 1);
  }
  for (const auto& in : seq) {
    (void)mpc->solve(in, sol);
    acc += sol.u0_rad;
  }
  // A speed change recomputes the whole cache: also without heap.
  EXPECT_EQ(mpc->update_speed(Scalar(3.0), recomputed), MpcStatus::kOk);
  EXPECT_TRUE(recomputed);
  ClosedLoopReport rep;
  EXPECT_EQ(check_closed_loop_stable(*mpc, rep), AnalysisStatus::kOk);
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_EQ(scope.allocations(), 0u) << "Np " << Np << " Nc " << Nc;
  EXPECT_TRUE(std::isfinite(acc));
}

TEST(NoHeap, SolvePredictExplicitAndReconfigure) {
  run_without_heap<10, 10>();
  run_without_heap<20, 20>();
  run_without_heap<60, 10>();
  run_without_heap<80, 10>();
}

// The Nomoto identifier runs inside the tick (IDENTIFY mode): every add() and solve(), on
// every outcome (too few samples, not excited, the fit itself), allocates nothing. Its cost
// is measured and printed, and its state has a fixed size (no buffer grows with the data).
TEST(NoHeap, NomotoIdentifierAddAndSolve) {
  // A first-order plant r' = (K (delta + d0) - r) / T, exact ZOH at 0.1 s, on a square
  // rudder wave with a deterministic pseudo-noise on the rate (no RNG object in the loop).
  constexpr double h = 0.1, K = 0.6, T = 1.2, d0 = 0.02;
  const double a = std::exp(-h / T);
  constexpr int kRows = 20000;
  std::vector<double> r(kRows + 2), d(kRows + 2);
  double x = 0.0;
  for (int k = 0; k < kRows + 2; ++k) {
    d[static_cast<std::size_t>(k)] = (k / 60) % 2 == 0 ? 0.17 : -0.17;
    r[static_cast<std::size_t>(k)] = x + 1e-3 * std::sin(12.9898 * k);
    x = a * x + K * (1.0 - a) * (d[static_cast<std::size_t>(k)] + d0);
  }
  IdentifySettings s;
  s.period_s = h;
  NomotoIdentifier id;
  NomotoFit fit;
  usv::test::AllocScope scope;
  Eigen::internal::set_is_malloc_allowed(false);
  fit = id.solve(s);  // empty: too few samples
  const IdentifyStatus empty = fit.status;
  (void)id.add(0.0, std::nan(""), 0.0, 0.0);  // refused, counted
  for (int k = 1; k + 1 < 200; ++k) {         // constant rudder: not excited
    const auto u = static_cast<std::size_t>(k);
    (void)id.add(r[u - 1], r[u], 0.17, r[u + 1]);
  }
  fit = id.solve(s);
  const IdentifyStatus flat = fit.status;
  id.reset();
  const auto t0 = std::chrono::steady_clock::now();
  for (int k = 1; k + 1 < kRows + 2; ++k) {
    const auto u = static_cast<std::size_t>(k);
    (void)id.add(r[u - 1], r[u], d[u], r[u + 1]);
  }
  const auto t1 = std::chrono::steady_clock::now();
  constexpr int kSolves = 2000;
  double acc = 0.0;
  for (int i = 0; i < kSolves; ++i) {
    fit = id.solve(s);
    acc += fit.K_per_s;
  }
  const auto t2 = std::chrono::steady_clock::now();
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_EQ(scope.allocations(), 0u);
  EXPECT_EQ(empty, IdentifyStatus::kTooFewSamples);
  EXPECT_EQ(flat, IdentifyStatus::kNotExcited);
  ASSERT_EQ(fit.status, IdentifyStatus::kOk);
  EXPECT_NEAR(fit.K_per_s, K, 0.01 * K);
  EXPECT_NEAR(fit.T_s, T, 0.02 * T);
  EXPECT_TRUE(std::isfinite(acc));
  // Fixed state: the factor, the IV sums and a few scalars, whatever the number of rows.
  EXPECT_LE(sizeof(NomotoIdentifier), 512u);
  const double add_ns = std::chrono::duration<double, std::nano>(t1 - t0).count() / kRows;
  const double solve_us = std::chrono::duration<double, std::micro>(t2 - t1).count() / kSolves;
  std::printf(
      "NomotoIdentifier: %zu bytes of state, add() %.0f ns, solve() %.2f us "
      "(this host, %d rows)\n",
      sizeof(NomotoIdentifier), add_ns, solve_us, kRows);
}

TEST(NoHeap, CounterSeesAnAllocation) {
  usv::test::AllocScope scope;
  auto p = std::make_unique<int>(3);
  EXPECT_GE(scope.allocations(), 1u);
  EXPECT_EQ(*p, 3);
}

}  // namespace
}  // namespace usv::control
