// DAQP vs the repository's Mpc solver on the bench_mpc state sets (BM_WorstState method).
// Built outside CMake by build.sh (it needs DAQP's C sources, which are not in this repository).
//
// Usage:
//   harness time [rounds] [sets]         -> sets (a)-(f), round robin, 15 rounds default;
//                                            sets: letters of the sets to run (default all)
//   harness cg daqp|ours SET RATE PAIR   -> one solve per state bracketed by callgrind requests
//                                            (SET 0 saturated, 1 mix, 2 closed loop; RATE 0/1;
//                                             PAIR 20/20 | 60/10)
#include <valgrind/callgrind.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "bench_sets.hpp"
#include "mpc_test_config.hpp"
#include "usv/control/horizons.hpp"

extern "C" {
#include "daqp_glue.h"
}

namespace {
using namespace usv::control;

template <class T>
inline void keep(T const& v) {
  asm volatile("" : : "r,m"(v) : "memory");
}

struct Qp {  // one state's QP data in DAQP's layout
  std::vector<double> f, lb, ub;
};

template <int Np, int Nc>
struct SetData {
  std::unique_ptr<Mpc<Np, Nc>> mpc = std::make_unique<Mpc<Np, Nc>>();
  std::vector<MpcInput<Np>> inputs;
  std::vector<Qp> qp;
  std::vector<double> H, A;  // row-major
  int ms = Nc, mA = 0;
  bool sequence = false;

  SetData(int set, bool rate) {
    MpcSettings st;
    st.method = SolverMethod::kAuto;  // BM_WorstState's method 3
    if (mpc->configure(testcfg::model(), testcfg::weights(), testcfg::limits(rate),
                       OutputSelection::kTrackOffset, st) != MpcStatus::kOk) {
      std::fprintf(stderr, "configure failed\n");
      std::exit(1);
    }
    const double umax = static_cast<double>(testcfg::limits(rate).rudder_limit_rad);
    sequence = set == benchsets::kClosedLoop;
    if (sequence) {
      inputs = testcfg::closed_loop_inputs(*mpc, 1000);
      mpc->reset_warm_start();
    } else {
      inputs = benchsets::random_set<Np>(set, umax);
    }
    // QP data exactly as Mpc::solve builds it: Hs = hessian(), f = linear_term(),
    // |u_k| <= umax, first move's box narrowed by the rate bound around clamp(u_prev),
    // rate rows -dmax <= u_k - u_(k-1) <= dmax for k = 1..Nc-1.
    const auto& Hs = mpc->hessian();
    H.resize(static_cast<size_t>(Nc * Nc));
    for (int i = 0; i < Nc; ++i)
      for (int j = 0; j < Nc; ++j) H[static_cast<size_t>(i * Nc + j)] = Hs(i, j);
    const double rate_radps = static_cast<double>(mpc->limits().rudder_rate_limit_radps);
    const bool rate_on = rate_radps > 0;
    const double dmax = rate_on ? rate_radps * static_cast<double>(mpc->model_params().Ts_s) : 0;
    mA = rate_on ? Nc - 1 : 0;
    A.assign(static_cast<size_t>(std::max(mA, 1) * Nc), 0.0);
    for (int r = 0; r < mA; ++r) {  // row r: u_(r+1) - u_r
      A[static_cast<size_t>(r * Nc + r + 1)] = 1.0;
      A[static_cast<size_t>(r * Nc + r)] = -1.0;
    }
    const double um = static_cast<double>(mpc->limits().rudder_limit_rad);
    for (const auto& in : inputs) {
      Qp q;
      typename Mpc<Np, Nc>::VecNc f;
      mpc->linear_term(in, f);
      q.f.assign(f.data(), f.data() + Nc);
      q.lb.assign(static_cast<size_t>(Nc + mA), 0.0);
      q.ub.assign(static_cast<size_t>(Nc + mA), 0.0);
      for (int k = 0; k < Nc; ++k) {
        q.lb[static_cast<size_t>(k)] = -um;
        q.ub[static_cast<size_t>(k)] = um;
      }
      if (rate_on) {
        const double up = std::clamp(static_cast<double>(in.u_prev_rad), -um, um);
        q.lb[0] = std::max(-um, up - dmax);
        q.ub[0] = std::min(um, up + dmax);
        for (int r = 0; r < mA; ++r) {
          q.lb[static_cast<size_t>(Nc + r)] = -dmax;
          q.ub[static_cast<size_t>(Nc + r)] = dmax;
        }
      }
      qp.push_back(std::move(q));
    }
  }
};

struct Stats {
  double med, p99, max;
  int worst;
};
Stats stats(const std::vector<double>& v) {
  std::vector<double> s = v;
  const int worst = static_cast<int>(std::max_element(v.begin(), v.end()) - v.begin());
  std::sort(s.begin(), s.end());
  return {s[s.size() / 2], s[(s.size() * 99) / 100], s.back(), worst};
}

template <int Np, int Nc>
void time_set(const char* label, int set, bool rate, int rounds) {
  SetData<Np, Nc> d(set, rate);
  const size_t n = d.inputs.size();
  int setup_flag = 0;
  DaqpGlue* g = daqp_glue_create(Nc, d.ms, d.mA, d.H.data(), d.A.data(), d.qp[0].f.data(),
                                 d.qp[0].lb.data(), d.qp[0].ub.data(), &setup_flag);
  if (!g) {
    std::printf("%s: DAQP setup failed, flag %d\n", label, setup_flag);
    return;
  }
  std::vector<double> best_ours(n, 1e30), best_daqp(n, 1e30), best_f(n, 1e30), best_upd(n, 1e30);
  std::vector<int> it_daqp(n, 0), it_ours(n, 0), flag_daqp(n, 0);
  std::vector<double> diff(n, 0.0), viol_daqp(n, 0.0);
  std::vector<int> uncert(n, 0);
  MpcSolution<Nc> sol;
  double x[Nc];
  const bool cold = !d.sequence;
  for (int r = 0; r < rounds; ++r) {
    d.mpc->reset_warm_start();
    daqp_glue_cold(g);
    const bool ours_first = (r % 2) == 0;  // alternate the order within a state
    for (size_t i = 0; i < n; ++i) {
      const Qp& q = d.qp[i];
      int iters = 0, flag = 0;
      auto run_ours = [&] {
        if (cold) d.mpc->reset_warm_start();
        const auto t0 = std::chrono::steady_clock::now();
        const SolveStatus st = d.mpc->solve(d.inputs[i], sol);
        const auto t1 = std::chrono::steady_clock::now();
        keep(st);
        best_ours[i] =
            std::min(best_ours[i], std::chrono::duration<double, std::micro>(t1 - t0).count());
      };
      auto run_daqp = [&] {
        if (cold) daqp_glue_cold(g);
        const auto t0 = std::chrono::steady_clock::now();
        flag = daqp_glue_solve_one(g, q.f.data(), q.lb.data(), q.ub.data(), x, &iters);
        const auto t1 = std::chrono::steady_clock::now();
        keep(flag);
        keep(x[0]);
        best_daqp[i] =
            std::min(best_daqp[i], std::chrono::duration<double, std::micro>(t1 - t0).count());
      };
      if (ours_first) {
        run_ours();
        run_daqp();
      } else {
        run_daqp();
        run_ours();
      }
      if (r == 0) {
        it_daqp[i] = iters;
        flag_daqp[i] = flag;
        it_ours[i] = sol.iterations;
        uncert[i] = sol.certified ? 0 : 1;
        double md = 0, mv = 0;
        for (int k = 0; k < Nc; ++k) {
          md = std::max(md, std::abs(x[k] - static_cast<double>(sol.U(k))));
          mv = std::max(mv, std::max(q.lb[static_cast<size_t>(k)] - x[k],
                                     x[k] - q.ub[static_cast<size_t>(k)]));
        }
        for (int rr = 0; rr < d.mA; ++rr) {
          const double dv = x[rr + 1] - x[rr];
          mv = std::max(mv, std::max(q.lb[static_cast<size_t>(Nc + rr)] - dv,
                                     dv - q.ub[static_cast<size_t>(Nc + rr)]));
        }
        diff[i] = md;
        viol_daqp[i] = mv;
      }
      // cost of building f from the state (inside our solve(), outside DAQP's timing)
      if (r < 3) {
        typename Mpc<Np, Nc>::VecNc fv;
        const auto t0 = std::chrono::steady_clock::now();
        d.mpc->linear_term(d.inputs[i], fv);
        const auto t1 = std::chrono::steady_clock::now();
        keep(fv(0));
        best_f[i] = std::min(best_f[i], std::chrono::duration<double, std::micro>(t1 - t0).count());
        // DAQP's update_ldp(UPDATE_v + UPDATE_d) alone (part of the DAQP time above); the
        // working set is untouched by it, so the sequence's hot start is unaffected.
        const auto u0 = std::chrono::steady_clock::now();
        const int uf = daqp_glue_update_only(g, q.f.data(), q.lb.data(), q.ub.data());
        const auto u1 = std::chrono::steady_clock::now();
        keep(uf);
        best_upd[i] =
            std::min(best_upd[i], std::chrono::duration<double, std::micro>(u1 - u0).count());
      }
    }
  }
  const Stats so = stats(best_ours), sd = stats(best_daqp), sf = stats(best_f),
              su = stats(best_upd);
  std::vector<double> itd(it_daqp.begin(), it_daqp.end()), ito(it_ours.begin(), it_ours.end());
  const Stats si = stats(itd), sio = stats(ito), sdf = stats(diff), sv = stats(viol_daqp);
  if (d.sequence) {  // the first tick of each round is a cold start for both solvers
    const std::vector<double> t_o(best_ours.begin() + 1, best_ours.end()),
        t_d(best_daqp.begin() + 1, best_daqp.end());
    const Stats so1 = stats(t_o), sd1 = stats(t_d);
    std::printf(
        "%-34s ticks 1..999 only: ours max %.2f us (tick %d), DAQP max %.2f us (tick %d); tick 0: "
        "ours %.2f, DAQP %.2f us (%d iters)\n",
        label, so1.max, so1.worst + 1, sd1.max, sd1.worst + 1, best_ours[0], best_daqp[0],
        it_daqp[0]);
  }
  int disagree = 0, badflag = 0, nunc = 0;
  std::string dis_list, flag_list;
  for (size_t i = 0; i < n; ++i) {
    if (diff[i] >= 1e-6) {
      ++disagree;
      if (dis_list.size() < 200)
        dis_list += " " + std::to_string(i) + "(" + std::to_string(diff[i]) + ",flag " +
                    std::to_string(flag_daqp[i]) + ")";
    }
    if (flag_daqp[i] != 1) {
      ++badflag;
      if (flag_list.size() < 200)
        flag_list += " " + std::to_string(i) + ":" + std::to_string(flag_daqp[i]);
    }
    nunc += uncert[i];
  }
  std::printf(
      "%-34s ours %6.2f / %6.2f / %6.2f us (worst state %d, iters med %g max %g, uncertified %d) | "
      "DAQP %6.2f / %6.2f / %6.2f us (worst state %d) iters med %g max %g | max|dU| %.2e "
      "(state %d) | DAQP max viol %.1e | disagree(>=1e-6) %d%s | exitflag!=1: %d%s | f-term med "
      "%.3f us | "
      "DAQP update_ldp med %.3f us\n",
      label, so.med, so.p99, so.max, so.worst, sio.med, sio.max, nunc, sd.med, sd.p99, sd.max,
      sd.worst, si.med, si.max, sdf.max, sdf.worst, sv.max, disagree, dis_list.c_str(), badflag,
      flag_list.c_str(), sf.med, su.med);
  std::fflush(stdout);
  daqp_glue_free(g);
}

template <int Np, int Nc>
__attribute__((noinline)) void ours_solve_one(Mpc<Np, Nc>& mpc, const MpcInput<Np>& in,
                                              MpcSolution<Nc>& sol) {
  (void)mpc.solve(in, sol);
}

template <int Np, int Nc>
int cg_set(bool daqp, int set, bool rate) {
  SetData<Np, Nc> d(set, rate);
  int setup_flag = 0;
  DaqpGlue* g = daqp_glue_create(Nc, d.ms, d.mA, d.H.data(), d.A.data(), d.qp[0].f.data(),
                                 d.qp[0].lb.data(), d.qp[0].ub.data(), &setup_flag);
  if (!g) return 1;
  MpcSolution<Nc> sol;
  double x[Nc];
  d.mpc->reset_warm_start();
  for (size_t i = 0; i < d.inputs.size(); ++i) {
    int iters = 0, flag = 1;
    if (daqp) {
      if (!d.sequence) daqp_glue_cold(g);
      CALLGRIND_ZERO_STATS;
      flag =
          daqp_glue_solve_one(g, d.qp[i].f.data(), d.qp[i].lb.data(), d.qp[i].ub.data(), x, &iters);
      CALLGRIND_DUMP_STATS;
    } else {
      if (!d.sequence) d.mpc->reset_warm_start();
      CALLGRIND_ZERO_STATS;
      ours_solve_one(*d.mpc, d.inputs[i], sol);  // toggle '*solve_one*'
      CALLGRIND_DUMP_STATS;
      iters = sol.iterations;
      flag = sol.certified ? 1 : 0;
    }
    // same columns as solve_states: index iterations active method certified
    std::printf("%zu %d %d %c %d\n", i, iters, daqp ? daqp_glue_n_active(g) : sol.active_count,
                daqp ? 'Q' : 'O', flag == 1 ? 1 : 0);
  }
  daqp_glue_free(g);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string mode = argc > 1 ? argv[1] : "time";
  if (mode == "time") {
    const int rounds = argc > 2 ? std::atoi(argv[2]) : 15;
    const std::string sets = argc > 3 ? argv[3] : "abcdef";
    auto want = [&](char c) { return sets.find(c) != std::string::npos; };
    {
      DaqpGlueSettings s{};
      SetData<20, 20> d(1, true);
      int fl = 0;
      DaqpGlue* g = daqp_glue_create(20, d.ms, d.mA, d.H.data(), d.A.data(), d.qp[0].f.data(),
                                     d.qp[0].lb.data(), d.qp[0].ub.data(), &fl);
      daqp_glue_settings(g, &s);
      std::printf(
          "DAQP settings: primal_tol %g dual_tol %g zero_tol %g pivot_tol %g progress_tol %g "
          "cycle_tol %d iter_limit %d fval_bound %g (eps_prox 0: plain dual active set)\n",
          s.primal_tol, s.dual_tol, s.zero_tol, s.pivot_tol, s.progress_tol, s.cycle_tol,
          s.iter_limit, s.fval_bound);
      daqp_glue_free(g);
    }
    std::printf(
        "rounds %d; figures: median / p99 / max over 1000 states of each state's fastest time\n",
        rounds);
    if (want('a')) time_set<20, 20>("(a) 20/20 mix, rate bound", benchsets::kMix, true, rounds);
    if (want('b'))
      time_set<20, 20>("(b) 20/20 mix, amplitude only", benchsets::kMix, false, rounds);
    if (want('c'))
      time_set<20, 20>("(c) 20/20 saturated, amplitude only", benchsets::kSaturated, false, rounds);
    if (want('d')) time_set<60, 10>("(d) 60/10 mix, rate bound", benchsets::kMix, true, rounds);
    if (want('e'))
      time_set<20, 20>("(e) 20/20 closed loop (warm), rate", benchsets::kClosedLoop, true, rounds);
    if (want('f'))
      time_set<60, 10>("(f) 60/10 closed loop (warm), rate", benchsets::kClosedLoop, true, rounds);
    return 0;
  }
  if (mode == "cg" && argc == 6) {
    const bool daqp = std::string(argv[2]) == "daqp";
    const int set = std::atoi(argv[3]);
    const bool rate = std::atoi(argv[4]) != 0;
    const std::string pair = argv[5];
    if (pair == "20/20") return cg_set<20, 20>(daqp, set, rate);
    if (pair == "60/10") return cg_set<60, 10>(daqp, set, rate);
  }
  std::fprintf(stderr,
               "usage: harness time [rounds] [sets] | harness cg daqp|ours SET RATE PAIR\n");
  return 2;
}
