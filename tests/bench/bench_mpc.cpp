// Explicit path and constrained solve at Np = Nc = 10, 20 and the default horizons, on
// fixed state sets: "saturated" (nearly all bounds active), "mix" (random states, a
// quarter near the path) and "closedloop" (the inputs of a closed-loop run, replayed in
// order, warm-started). The random states are independent of each other, so each of them
// is solved cold (warm start forgotten before the solve: a shifted active set of an
// unrelated state is no guess at all). Each benchmark iteration is one solve, timed
// individually, so the counters give the median and maximum per solve, the iteration
// counts, the worst KKT residual and the heap allocations per solve.
// Methods: 0 = dual active set, range-space form, 1 = the same in QR form, 2 = plain
// Hildreth, 3 = kAuto (the default: 4 or 0 per solve in double), 4 = primal active set on
// chains of moves.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <memory>
#include <vector>

#include "alloc_counter.hpp"
#include "bench_sets.hpp"
#include "mpc_reference.hpp"
#include "mpc_test_config.hpp"
#include "usv/control/horizons.hpp"

namespace {
using namespace usv::control;

using namespace usv::control::benchsets;

template <int Np, int Nc>
struct Fixture {
  std::unique_ptr<Mpc<Np, Nc>> mpc = std::make_unique<Mpc<Np, Nc>>();
  std::vector<MpcInput<Np>> inputs;
  Fixture(int set, bool rate, SolverMethod method) {
    MpcSettings st;
    st.method = method;
    (void)mpc->configure(testcfg::model(), testcfg::weights(), testcfg::limits(rate),
                         OutputSelection::kTrackOffset, st);
    const double umax = static_cast<double>(testcfg::limits(rate).rudder_limit_rad);
    if (set == kClosedLoop) {
      inputs = testcfg::closed_loop_inputs(*mpc, 1000);
      mpc->reset_warm_start();
    } else {
      inputs = benchsets::random_set<Np>(set, umax);
    }
  }
};

void report(benchmark::State& state, std::vector<double>& t_us, double iters_sum, int iters_max,
            double kkt_max, double active_sum, std::uint64_t allocs, std::size_t solves,
            int uncertified) {
  std::sort(t_us.begin(), t_us.end());
  const double n = static_cast<double>(solves ? solves : 1);
  state.counters["median_us"] = t_us.empty() ? 0.0 : t_us[t_us.size() / 2];
  state.counters["p99_us"] = t_us.empty() ? 0.0 : t_us[(t_us.size() * 99) / 100];
  state.counters["max_us"] = t_us.empty() ? 0.0 : t_us.back();
  state.counters["iters_mean"] = iters_sum / n;
  state.counters["iters_max"] = iters_max;
  state.counters["active_mean"] = active_sum / n;
  state.counters["kkt_max"] = kkt_max;
  state.counters["allocs_per_solve"] = static_cast<double>(allocs) / n;
  state.counters["uncertified"] = uncertified;
}

template <int Np, int Nc>
void BM_Solve(benchmark::State& state) {
  const int set = static_cast<int>(state.range(0));
  const bool rate = state.range(1) != 0;
  const SolverMethod method = state.range(2) == 4   ? SolverMethod::kPrimalActiveSet
                              : state.range(2) == 3 ? SolverMethod::kAuto
                              : state.range(2) == 2 ? SolverMethod::kHildreth
                              : state.range(2) == 1 ? SolverMethod::kDualActiveSetQR
                                                    : SolverMethod::kDualActiveSet;
  const bool cold = set != kClosedLoop;
  Fixture<Np, Nc> fx(set, rate, method);
  std::vector<double> t_us;
  t_us.reserve(1 << 20);
  MpcSolution<Nc> sol;
  double iters_sum = 0, kkt_max = 0, active_sum = 0;
  int iters_max = 0, uncertified = 0;
  std::size_t i = 0, solves = 0;
  usv::test::AllocScope scope;
  for (auto _ : state) {
    if (i == fx.inputs.size()) {
      i = 0;
      fx.mpc->reset_warm_start();
    }
    if (cold) fx.mpc->reset_warm_start();
    const auto t0 = std::chrono::steady_clock::now();
    const SolveStatus st = fx.mpc->solve(fx.inputs[i], sol);
    const auto t1 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(st);
    benchmark::DoNotOptimize(sol.u0_rad);
    if (t_us.size() < t_us.capacity())
      t_us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    iters_sum += sol.iterations;
    iters_max = std::max(iters_max, sol.iterations);
    active_sum += sol.active_count;
    kkt_max = std::max(kkt_max, static_cast<double>(sol.kkt_residual));
    if (!sol.certified) ++uncertified;
    ++i;
    ++solves;
  }
  const std::uint64_t allocs = scope.allocations();  // includes t_us growth: none (reserved)
  report(state, t_us, iters_sum, iters_max, kkt_max, active_sum, allocs, solves, uncertified);
}

// Worst case per state without the machine's preemption: each of the 1000 states is solved
// cold once per round for 15 rounds and its fastest time kept (a state's own cost); the
// counters give the median and the maximum of these over the set, and which state is the
// worst. On the closed-loop set a round replays the whole sequence in order, warm-started
// as on the boat (the warm start is forgotten only at the start of a round), so the figure
// is the slowest tick of the run.
template <int Np, int Nc>
void BM_WorstState(benchmark::State& state) {
  const int set = static_cast<int>(state.range(0));
  const bool rate = state.range(1) != 0;
  const SolverMethod method =
      state.range(2) == 4
          ? SolverMethod::kPrimalActiveSet
          : (state.range(2) == 0 ? SolverMethod::kDualActiveSet : SolverMethod::kAuto);
  Fixture<Np, Nc> fx(set, rate, method);
  std::vector<double> best(fx.inputs.size(), 1e30);
  MpcSolution<Nc> sol;
  for (auto _ : state) {
    // Round robin: each round solves every state once, so a state's branches meet a
    // predictor trained on the others, as on the boat (15 solves of one state in a row
    // measured up to 45 % less, on the slowest rate-limited states).
    const bool cold = set != kClosedLoop;
    for (int r = 0; r < 15; ++r) {
      fx.mpc->reset_warm_start();
      for (std::size_t i = 0; i < fx.inputs.size(); ++i) {
        if (cold) fx.mpc->reset_warm_start();
        const auto t0 = std::chrono::steady_clock::now();
        const SolveStatus st = fx.mpc->solve(fx.inputs[i], sol);
        const auto t1 = std::chrono::steady_clock::now();
        benchmark::DoNotOptimize(st);
        best[i] = std::min(best[i], std::chrono::duration<double, std::micro>(t1 - t0).count());
      }
    }
  }
  const auto worst = std::max_element(best.begin(), best.end());
  state.counters["worst_state"] = static_cast<double>(worst - best.begin());
  state.counters["worst_us"] = *worst;
  std::sort(best.begin(), best.end());
  state.counters["median_us"] = best[best.size() / 2];
  state.counters["p99_us"] = best[(best.size() * 99) / 100];
}

template <int Np, int Nc>
void BM_Explicit(benchmark::State& state) {
  Fixture<Np, Nc> fx(kMix, true, SolverMethod::kDualActiveSet);
  std::size_t i = 0;
  usv::test::AllocScope scope;
  for (auto _ : state) {
    const Scalar u = fx.mpc->explicit_control(fx.inputs[i]);
    benchmark::DoNotOptimize(u);
    if (++i == fx.inputs.size()) i = 0;
  }
  state.counters["allocs"] = static_cast<double>(scope.allocations());
}

void solve_args(benchmark::internal::Benchmark* b) {
  b->ArgNames({"set", "rate", "method"});
  for (int method : {3, 4, 0, 1}) {
    for (int set : {kSaturated, kMix, kClosedLoop}) b->Args({set, 1, method});
    b->Args({kSaturated, 0, method});
    b->Args({kMix, 0, method});
  }
}

BENCHMARK_TEMPLATE(BM_Explicit, 10, 10);
BENCHMARK_TEMPLATE(BM_Explicit, 20, 20);
BENCHMARK_TEMPLATE(BM_Explicit, 60, 10);
BENCHMARK_TEMPLATE(BM_Explicit, 80, 10);
BENCHMARK_TEMPLATE(BM_Solve, 10, 10)->Apply(solve_args);
BENCHMARK_TEMPLATE(BM_Solve, 20, 20)->Apply(solve_args);
BENCHMARK_TEMPLATE(BM_Solve, 60, 10)->Apply(solve_args);
BENCHMARK_TEMPLATE(BM_Solve, 80, 10)->Apply(solve_args);
// Per-state worst case (kAuto, then the dual range-space form): the mixed random sets and
// the closed-loop sequence.
BENCHMARK_TEMPLATE(BM_WorstState, 10, 10)
    ->ArgNames({"set", "rate", "method"})
    ->Args({kMix, 1, 3})
    ->Args({kClosedLoop, 1, 3})
    ->Iterations(1);
BENCHMARK_TEMPLATE(BM_WorstState, 20, 20)
    ->ArgNames({"set", "rate", "method"})
    ->Args({kMix, 1, 3})
    ->Args({kClosedLoop, 1, 3})
    ->Args({kMix, 0, 3})
    ->Args({kSaturated, 0, 3})
    ->Args({kMix, 1, 0})
    ->Iterations(1);
BENCHMARK_TEMPLATE(BM_WorstState, 60, 10)
    ->ArgNames({"set", "rate", "method"})
    ->Args({kMix, 1, 3})
    ->Args({kClosedLoop, 1, 3})
    ->Args({kSaturated, 1, 3})
    ->Args({kMix, 1, 0})
    ->Iterations(1);
BENCHMARK_TEMPLATE(BM_WorstState, 80, 10)
    ->ArgNames({"set", "rate", "method"})
    ->Args({kMix, 1, 3})
    ->Args({kClosedLoop, 1, 3})
    ->Iterations(1);
// The paper's method, for comparison (capped at the default 2000 sweeps: reported, not hidden).
BENCHMARK_TEMPLATE(BM_Solve, 20, 20)
    ->ArgNames({"set", "rate", "method"})
    ->Args({kSaturated, 0, 2})
    ->Iterations(200);
BENCHMARK_TEMPLATE(BM_Solve, 60, 10)
    ->ArgNames({"set", "rate", "method"})
    ->Args({kMix, 1, 2})
    ->Iterations(50);

}  // namespace

BENCHMARK_MAIN();
