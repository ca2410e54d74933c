// Cost of the risk rollout (RiskModel<60>::compute) per call, for callgrind
// (scripts/callgrind-risk.sh): the figures per obstacle out of reach and per obstacle
// engaged that the function's comment and docs/performance.md section 3 state.
// One call first (the side rule takes its slots, the step times are set), then 40 calls on
// the same inputs between callgrind client requests (zero the counters, dump them), so the
// dump holds the steady cost of 40 calls. Outside valgrind the requests are no-ops.
//
// Usage: risk_cost CASE N
//   CASE  out      N obstacles along the route beyond the 9.6 m the horizon covers at
//                  2 m/s (none can come within its influence distance this tick)
//         engaged  N obstacles beside the predicted path, each engaged
//   N     0-16
// Output: "obstacles N valid V engaged E" from the last call's summary; exit status 2 on bad
// arguments, 3 when the case did not come out as named (an obstacle engaged in "out", one
// not engaged in "engaged").
#include <valgrind/callgrind.h>

#include <cstdio>
#include <cstdlib>
#include <string>

#include "usv/control/risk.hpp"

namespace {
using namespace usv::control;
constexpr int kNp = 60;

__attribute__((noinline)) void compute_one(RiskModel<kNp>& model, const RiskRollout<kNp>& ro,
                                           const Obstacle* obs, int n,
                                           Eigen::Matrix<Scalar, kNp, 1>& risk,
                                           RiskSummary& summary) {
  (void)model.compute(ro, obs, n, risk, summary);
}
}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: risk_cost out|engaged N (0-16)\n");
    return 2;
  }
  const std::string kind = argv[1];
  char* end = nullptr;
  const long n_arg = std::strtol(argv[2], &end, 10);
  if ((kind != "out" && kind != "engaged") || end == argv[2] || *end != '\0' || n_arg < 0 ||
      n_arg > 16) {
    std::fprintf(stderr, "risk_cost: CASE must be out or engaged and N 0-16\n");
    return 2;
  }
  const int n = static_cast<int>(n_arg);
  RiskModel<kNp> model;
  if (model.configure(RiskParams{}) != RiskStatus::kOk) return 1;
  // A north-going leg at 2 m/s, the vessel 0.5 m off it, its heading and offset drifting
  // slowly over the horizon (so the positions are not all on one line).
  RiskRollout<kNp> ro;
  ro.leg.length_m = Scalar(500);
  ro.speed_mps = Scalar(2);
  ro.x0(2) = Scalar(0.5);
  for (int k = 0; k < kNp; ++k) {
    ro.x_pred(1, k) = Scalar(0.002 * k);
    ro.x_pred(2, k) = Scalar(0.5 + 0.01 * k);
  }
  Obstacle obs[16];
  for (int i = 0; i < 16; ++i) {
    Obstacle& o = obs[i];
    o.id = 100U + static_cast<std::uint32_t>(i);
    o.radius_m = Scalar(1);  // influence distance 5 m (lambda0 5)
    if (kind == "out") {
      o.x_m = Scalar(3 * (i % 4));
      o.y_m = Scalar(30 + 10 * i);
    } else {
      const double side = i % 2 == 0 ? 1 : -1;
      o.x_m = Scalar(0.5 + side * (3.0 + 0.05 * i));
      o.y_m = Scalar(3 + 0.3 * i);
    }
  }
  Eigen::Matrix<Scalar, kNp, 1> risk;
  RiskSummary summary;
  compute_one(model, ro, obs, n, risk, summary);
  CALLGRIND_ZERO_STATS;
  for (int t = 0; t < 40; ++t) compute_one(model, ro, obs, n, risk, summary);
  CALLGRIND_DUMP_STATS;
  std::printf("obstacles %d valid %d engaged %d\n", n, summary.obstacles_valid,
              summary.obstacles_engaged);
  const bool as_named =
      kind == "out" ? summary.obstacles_engaged == 0 : summary.obstacles_engaged == n;
  return as_named && summary.obstacles_valid == n ? 0 : 3;
}
