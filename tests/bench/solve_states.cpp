// Per-state cost of the constrained solve, for callgrind (scripts/callgrind-states.sh).
// Solves each of the 1000 states of one bench_mpc set cold, one at a time (the closed-loop
// set: each tick in order, warm-started from the previous one, as on the boat), and brackets
// each solve with callgrind client requests (zero the counters, dump them), so callgrind
// writes one profile per state; the script reads the instruction totals back. Outside
// valgrind the requests are no-ops and the tool only prints the per-state table.
// Time per solve on a shared host moves by 25-40 % between runs; the instruction count of
// one solve does not, which is why the worst-state figures are measured this way.
//
// Usage: solve_states SET RATE METHOD PAIR [STATE]
//   SET    0 saturated, 1 mix (bench_mpc's sets, same seeds), 2 the closed-loop sequence
//   RATE   0 amplitude bounds only, 1 amplitude and rate bounds
//   METHOD auto | primal | dual
//   PAIR   10/10 | 20/20 | 60/10 | 80/10
//   STATE  optional: solve only this state (0-999), e.g. to profile it line by line (set 2:
//          the ticks before it are replayed uncounted, for the warm start)
// Output, one line per state: index iterations active_bounds method(P|D) certified(1|0);
// exit status 3 if any solve is not certified.
#include <valgrind/callgrind.h>

#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "bench_sets.hpp"
#include "mpc_test_config.hpp"

namespace {
using namespace usv::control;

// Out of line so that the callgrind toggle can name it and nothing else is counted.
template <int Np, int Nc>
__attribute__((noinline)) void solve_one(Mpc<Np, Nc>& mpc, const MpcInput<Np>& in,
                                         MpcSolution<Nc>& sol) {
  (void)mpc.solve(in, sol);
}

template <int Np, int Nc>
int run(int set, bool rate, SolverMethod method, int only) {
  auto mpc = std::make_unique<Mpc<Np, Nc>>();
  MpcSettings st;
  st.method = method;
  if (mpc->configure(testcfg::model(), testcfg::weights(), testcfg::limits(rate),
                     OutputSelection::kTrackOffset, st) != MpcStatus::kOk) {
    std::fprintf(stderr, "solve_states: configure failed\n");
    return 1;
  }
  const bool sequence = set == benchsets::kClosedLoop;
  const std::vector<MpcInput<Np>> inputs =
      sequence ? testcfg::closed_loop_inputs(*mpc, 1000)
               : benchsets::random_set<Np>(
                     set, static_cast<double>(testcfg::limits(rate).rudder_limit_rad));
  mpc->reset_warm_start();
  MpcSolution<Nc> sol;
  int uncertified = 0;
  for (int i = 0; i < 1000; ++i) {
    if (only >= 0 && i != only) {
      if (sequence && i < only) solve_one(*mpc, inputs[static_cast<std::size_t>(i)], sol);
      continue;
    }
    if (!sequence) mpc->reset_warm_start();
    const auto primal_before = mpc->diagnostics().primal_solves;
    CALLGRIND_ZERO_STATS;
    solve_one(*mpc, inputs[static_cast<std::size_t>(i)], sol);
    CALLGRIND_DUMP_STATS;
    std::printf("%d %d %d %c %d\n", i, sol.iterations, sol.active_count,
                mpc->diagnostics().primal_solves != primal_before ? 'P' : 'D',
                sol.certified ? 1 : 0);
    if (!sol.certified) ++uncertified;
  }
  if (uncertified > 0) {
    std::fprintf(stderr, "solve_states: %d of 1000 solves not certified\n", uncertified);
    return 3;
  }
  return 0;
}
}  // namespace

int main(int argc, char** argv) {
  if (argc != 5 && argc != 6) {
    std::fprintf(stderr,
                 "usage: solve_states SET(0|1|2) RATE(0|1) METHOD(auto|primal|dual) "
                 "PAIR(10/10|20/20|60/10|80/10) [STATE(0-999)]\n");
    return 2;
  }
  const std::string set_s = argv[1], rate_s = argv[2], meth = argv[3], pair = argv[4];
  if ((set_s != "0" && set_s != "1" && set_s != "2") || (rate_s != "0" && rate_s != "1")) {
    std::fprintf(stderr, "solve_states: SET must be 0, 1 or 2 and RATE 0 or 1\n");
    return 2;
  }
  SolverMethod method;
  if (meth == "auto")
    method = SolverMethod::kAuto;
  else if (meth == "primal")
    method = SolverMethod::kPrimalActiveSet;
  else if (meth == "dual")
    method = SolverMethod::kDualActiveSet;
  else {
    std::fprintf(stderr, "solve_states: unknown METHOD '%s' (auto, primal, dual)\n", argv[3]);
    return 2;
  }
  int only = -1;
  if (argc == 6) {
    char* end = nullptr;
    const long v = std::strtol(argv[5], &end, 10);
    if (end == argv[5] || *end != '\0' || v < 0 || v > 999) {
      std::fprintf(stderr, "solve_states: STATE must be 0-999, got '%s'\n", argv[5]);
      return 2;
    }
    only = static_cast<int>(v);
  }
  const int set = set_s[0] - '0';
  const bool rate = rate_s == "1";
  if (pair == "10/10") return run<10, 10>(set, rate, method, only);
  if (pair == "20/20") return run<20, 20>(set, rate, method, only);
  if (pair == "60/10") return run<60, 10>(set, rate, method, only);
  if (pair == "80/10") return run<80, 10>(set, rate, method, only);
  std::fprintf(stderr, "solve_states: unknown PAIR '%s' (10/10, 20/20, 60/10, 80/10)\n", argv[4]);
  return 2;
}
