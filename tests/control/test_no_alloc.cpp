// No heap in solve / predict / explicit_control over thousands of calls, checked two ways:
// Eigen's runtime malloc guard (this TU instantiates Mpc itself with
// EIGEN_RUNTIME_NO_MALLOC) and the replaced operator new / malloc of usv_test_alloc_counter
// (which also sees the library's explicit instantiations, used through configure here).
#define EIGEN_RUNTIME_NO_MALLOC
#include <gtest/gtest.h>

#include <memory>

#include "alloc_counter.hpp"
#include "mpc_reference.hpp"
#include "mpc_test_config.hpp"
#include "usv/control/analysis.hpp"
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

TEST(NoHeap, CounterSeesAnAllocation) {
  usv::test::AllocScope scope;
  auto p = std::make_unique<int>(3);
  EXPECT_GE(scope.allocations(), 1u);
  EXPECT_EQ(*p, 3);
}

}  // namespace
}  // namespace usv::control
