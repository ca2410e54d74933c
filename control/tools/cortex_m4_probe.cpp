// Cortex-M4F probe: instantiates the controller in float so scripts/build-cortex-m4.sh can
// prove control/ compiles bare-metal (-fno-exceptions -fno-rtti, no OS) and report its
// size. Static storage only, as on the microcontroller.
#include "usv/control/analysis.hpp"
#include "usv/control/horizons.hpp"
#include "usv/control/model.hpp"
#include "usv/control/mpc.hpp"
#if __has_include("usv/control/track_controller.hpp") && defined(USV_PROBE_TRACK_CONTROLLER)
#include "usv/control/track_controller.hpp"
#endif

namespace {
usv::control::DefaultMpc g_mpc;
usv::control::MpcInput<usv::control::kDefaultNp> g_in;
usv::control::MpcSolution<usv::control::kDefaultNc> g_sol;
}  // namespace

extern "C" int usv_probe_configure(void) {
  using namespace usv::control;
  const MpcStatus s = g_mpc.configure(sl20y_default_model(), MpcWeights{200, 200, 200, 1, 1},
                                      MpcLimits{0.5235988f, 0.5235988f});
  if (s != MpcStatus::kOk) return -1;
  ClosedLoopReport rep;
  return check_closed_loop_stable(g_mpc, rep) == AnalysisStatus::kOk ? 0 : -2;
}

extern "C" float usv_probe_tick(float e_m, float psi_bar_rad, float r_radps, float u_prev_rad) {
  g_in.x0 << r_radps, psi_bar_rad, e_m, 0.0f;
  g_in.u_prev_rad = u_prev_rad;
  (void)g_mpc.solve(g_in, g_sol);
  return g_sol.u0_rad;
}
