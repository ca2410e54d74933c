// Prints the closed-loop metrics of the control-level scenarios for the compiled horizon
// pairs (the evidence behind the firmware's default horizons). Not a test: run by hand,
//   [HORIZONS=60,80,20,10] [ONLY=substring] [TRACE=file.csv] [CURRENT_MODE=off|drift]
//   usv_closed_loop_sweep [q_r q_psi q_e R xi k_r margin]
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "closed_loop_harness.hpp"

using namespace usv::control;
using namespace usv::control::test;

namespace {
TrackControllerConfig g_base;
bool g_have_base = false;

TrackControllerConfig config_for(double speed) {
  TrackControllerConfig c = default_config(speed);
  if (g_have_base) {
    c.weights = g_base.weights;
    c.model.xi_per_s = g_base.model.xi_per_s;
    c.model.risk_gain = g_base.model.risk_gain;
    c.risk.clearance_margin_m = g_base.risk.clearance_margin_m;
  }
  if (const char* mode = std::getenv("CURRENT_MODE")) {
    if (std::strcmp(mode, "off") == 0) c.current_mode = CurrentCompensation::kOff;
    if (std::strcmp(mode, "drift") == 0) c.current_mode = CurrentCompensation::kDriftInput;
  }
  return c;
}

template <int Np, int Nc>
void sweep(const char* only) {
  for (double v : {1.0, 2.0, 4.0}) {
    Scenario scs[] = {scenario1(v),
                      scenario2(v),
                      scenario3(v),
                      scenario_on_path(v),
                      scenario_crossing(v),
                      scenario_cross_current(v, 0.4),
                      scenario_heading_hold_current(v, 0.3)};
    for (const Scenario& sc : scs) {
      if (only && !std::strstr(sc.name, only)) continue;
      char label[96];
      std::snprintf(label, sizeof label, "Np=%d Nc=%d %s v=%.0f", Np, Nc, sc.name, v);
      std::FILE* tr = nullptr;
      if (const char* path = std::getenv("TRACE")) tr = std::fopen(path, "w");
      print_metrics(stdout, label, run_closed_loop<Np, Nc>(sc, config_for(v), tr));
      if (tr) std::fclose(tr);
    }
  }
}
}  // namespace

int main(int argc, char** argv) {
  const char* only = std::getenv("ONLY");
  if (argc >= 8) {
    g_base = default_config(2.0);
    g_base.weights.q_r = static_cast<Scalar>(std::atof(argv[1]));
    g_base.weights.q_psi = static_cast<Scalar>(std::atof(argv[2]));
    g_base.weights.q_e = static_cast<Scalar>(std::atof(argv[3]));
    g_base.weights.R = static_cast<Scalar>(std::atof(argv[4]));
    g_base.model.xi_per_s = static_cast<Scalar>(std::atof(argv[5]));
    g_base.model.risk_gain = static_cast<Scalar>(std::atof(argv[6]));
    g_base.risk.clearance_margin_m = static_cast<Scalar>(std::atof(argv[7]));
    g_have_base = true;
  }
  const char* h = std::getenv("HORIZONS");
  if (!h || std::strstr(h, "60")) sweep<60, 10>(only);
  if (!h || std::strstr(h, "80")) sweep<80, 10>(only);
  if (!h || std::strstr(h, "20")) sweep<20, 20>(only);
  if (!h || std::strstr(h, "10")) sweep<10, 10>(only);
  return 0;
}
