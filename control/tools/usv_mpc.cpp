// usv-mpc: configure the MPC, run one constrained solve and the analysis, print JSON.
// A host tool (does I/O); not part of usv_control. Exit codes: 0 ok, 1 the configuration
// is valid but its closed loop is not stable (JSON still printed), 2 bad input, 3 the
// solve gave a non-finite result (JSON still printed, with null for each non-finite
// number and status "non-finite").
//
// The output is always valid JSON: a number JSON cannot carry (nan, inf) is printed as
// null, and the top-level status says so.
#include <getopt.h>

#include <Eigen/Eigenvalues>
#include <cerrno>
#include <cmath>
#include <complex>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "usv/control/analysis.hpp"
#include "usv/control/angles.hpp"
#include "usv/control/horizons.hpp"
#include "usv/control/model.hpp"
#include "usv/control/mpc.hpp"
#include "usv/control/track_controller.hpp"

namespace {
using namespace usv::control;

const char* kHelp =
    "usv-mpc: one solve of the risk-augmented MPC, with its analysis, as JSON on stdout.\n"
    "\n"
    "Model (x = [r, psi_bar, e, U_sum], rudder + = starboard):\n"
    "  --K <1/s>             Nomoto gain (default 0.6463, SL-20Y)\n"
    "  --T <s>               Nomoto time constant (default 1.0674)\n"
    "  --speed <m/s>         surge speed w, 0.3..5 (default 2)\n"
    "  --xi <1/s>            risk-state decay xi >= 0 (default 0.1)\n"
    "  --risk-gain <k_r>     risk input gain >= 0 (default 5)\n"
    "  --Ts <s>              sample period (default 0.08)\n"
    "  --discretisation zoh|euler   (default zoh)\n"
    "Horizons (compiled pairs: 10/10, 20/20, 60/10 default, 80/10):\n"
    "  --Np <n> --Nc <n>\n"
    "Weights:\n"
    "  --Q <q_r,q_psi,q_e>   output weights per step (default 200,200,200)\n"
    "  --R <r>               move weight (default 1)\n"
    "  --H <h>               risk weight (reported in the cost only; default 1)\n"
    "  --outputs track_offset|paper   y = [r, psi_bar, e - U_sum] (default) or [r, psi_bar, e]\n"
    "Limits:\n"
    "  --rudder-limit-deg <deg>      amplitude bound on every move (default 30)\n"
    "  --rate-limit-degps <deg/s>    rudder rate bound (omitted: amplitude bounds only)\n"
    "  --u-prev-deg <deg>            previous rudder, for the rate bound (default 0)\n"
    "Problem:\n"
    "  --state <r,psi_bar,e,U_sum>   rad/s, rad, m, m (required)\n"
    "  --risk <p0,p1,...>            risk input per step: 1 value (held) or up to Np values\n"
    "                                (missing steps are 0; omitted: no risk)\n"
    "  --drift <m/s>                 drift estimate d (default 0)\n"
    "Solver:\n"
    "  --method auto|primal|das|das-qr|hildreth\n"
    "                                auto (default, double): primal chain method when\n"
    "                                60 % or more of the moves start on a bound, else\n"
    "                                the dual range-space form (float: dual QR form);\n"
    "                                primal: primal active set on chains of moves;\n"
    "                                das: dual, range-space form; das-qr: dual, QR form;\n"
    "                                hildreth: plain Hildreth (the paper's reference, slow)\n"
    "  --max-iterations <n>          active-set change cap (default 8 Nc + 16)\n"
    "Other:\n"
    "  --sizes                       print the storage of the MPC parts and of the\n"
    "                                TrackController (its speed table) per compiled\n"
    "                                horizon pair, in bytes, and exit\n"
    "  --help                        this text\n"
    "\n"
    "Output: configuration, U (rad), u0, status, iterations, KKT residual, primal violation,\n"
    "certificate, multipliers, the explicit gain row (first row of (Phi'Q Phi+R)^-1 Phi'Q),\n"
    "its state/risk/drift gains, the Hessian condition number, closed-loop eigenvalues and\n"
    "verdict, and the poles/zeros for C = [1 1 1 1] and [1 1 1 0].\n"
    "Numbers JSON cannot carry (nan, inf) are printed as null; a solve with any of them in\n"
    "U, u0 or its residuals has status \"non-finite\" (the solver's own in solver_status).\n"
    "Every number argument is checked against its range (stated in the message).\n"
    "Exit: 0 ok; 1 closed loop not stable (JSON printed); 2 bad input (message on stderr);\n"
    "3 non-finite solve result (JSON printed).\n";

struct Options {
  ModelParams model = sl20y_default_model();
  int np = kDefaultNp, nc = kDefaultNc;
  MpcWeights w{200, 200, 200, 1, 1};
  OutputSelection sel = OutputSelection::kTrackOffset;
  double rudder_limit_deg = 30, rate_limit_degps = 0, u_prev_deg = 0;
  bool have_state = false;
  std::vector<double> state, risk;
  double drift = 0;
  SolverMethod method = MpcSettings{}.method;
  int max_iterations = 0;
};

[[noreturn]] void bad(const std::string& msg) {
  std::fprintf(stderr, "usv-mpc: %s (see --help)\n", msg.c_str());
  std::exit(2);
}

// A number in [lo, hi] (a closed range; open_lo excludes lo). A value too small for a
// double (strtod's underflow, e.g. 1e-400) is a number, refused by its range, not "not a
// number".
struct NumRange {
  double lo = 0;
  double hi = 0;
  const char* unit = "";
  bool open_lo = false;
};
double parse_num(const char* flag, const char* s, const NumRange& r) {
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(s, &end);
  const bool overflow = errno == ERANGE && std::fabs(v) > 1.0;
  if (end == s || *end != '\0' || overflow || !std::isfinite(v))
    bad(std::string("--") + flag + ": not a finite number: '" + s + "'");
  if (!(r.open_lo ? v > r.lo : v >= r.lo) || !(v <= r.hi)) {
    char range[160];
    std::snprintf(range, sizeof range, "%s %.15g to %.15g%s%s", r.open_lo ? "greater than" : "from",
                  r.lo, r.hi, r.unit[0] != '\0' ? " " : "", r.unit);
    bad(std::string("--") + flag + ": out of range: '" + s + "' (accepted: " + range + ")");
  }
  return v;
}
int parse_int(const char* flag, const char* s) {
  const double v = parse_num(flag, s, NumRange{0, 100000, ""});
  if (v != std::floor(v)) bad(std::string("--") + flag + ": not a count: '" + s + "'");
  return static_cast<int>(v);
}
std::vector<double> parse_list(const char* flag, const char* s, const NumRange& r) {
  std::vector<double> out;
  std::string str(s), item;
  size_t pos = 0;
  while (true) {
    const size_t c = str.find(',', pos);
    item = str.substr(pos, c == std::string::npos ? std::string::npos : c - pos);
    out.push_back(parse_num(flag, item.c_str(), r));
    if (c == std::string::npos) break;
    pos = c + 1;
  }
  return out;
}

// A JSON number, or null for one JSON has no spelling for.
// Full precision by default; `short_form` for residuals and condition numbers (6 digits).
std::string jnum(double v, bool short_form = false) {
  if (!std::isfinite(v)) return "null";
  char b[40];
  if (short_form) {
    std::snprintf(b, sizeof b, "%.6g", v);
  } else {
    std::snprintf(b, sizeof b, "%.17g", v);
  }
  return b;
}

void print_array(const char* name, const double* v, int n, bool comma = true) {
  std::printf("  \"%s\": [", name);
  for (int i = 0; i < n; ++i) std::printf("%s%s", i ? ", " : "", jnum(v[i]).c_str());
  std::printf("]%s\n", comma ? "," : "");
}
template <typename Derived>
void print_vec(const char* name, const Eigen::MatrixBase<Derived>& m, bool comma = true) {
  std::vector<double> v(static_cast<size_t>(m.size()));
  for (Eigen::Index i = 0; i < m.size(); ++i) v[static_cast<size_t>(i)] = static_cast<double>(m(i));
  print_array(name, v.data(), static_cast<int>(v.size()), comma);
}
void print_complex(const char* name, const std::complex<double>* z, int n, bool comma) {
  std::printf("    \"%s\": [", name);
  for (int i = 0; i < n; ++i)
    std::printf("%s{\"re\": %s, \"im\": %s}", i ? ", " : "", jnum(z[i].real()).c_str(),
                jnum(z[i].imag()).c_str());
  std::printf("]%s\n", comma ? "," : "");
}

void print_pz(const char* name, const ModelParams& p, const Row4& C, bool comma) {
  PolesZeros pz;
  const AnalysisStatus s = poles_zeros(p, C, pz);
  std::printf("  \"%s\": {\n    \"status\": \"%s\",\n", name, to_string(s));
  print_complex("poles", pz.poles, pz.num_poles, true);
  print_complex("zeros", pz.zeros, pz.num_zeros, true);
  int rhp = 0;
  for (int i = 0; i < pz.num_zeros; ++i)
    if (pz.zeros[i].real() > 0) ++rhp;
  std::printf("    \"rhp_zeros\": %d,\n    \"gain\": %s\n  }%s\n", rhp, jnum(pz.gain).c_str(),
              comma ? "," : "");
}

// Storage per compiled pair. TrackController::configure allocates nothing, so the heap a
// program spends on the controller at start-up is one allocation of this size.
template <int Np, int Nc>
void print_sizes(bool comma) {
  using Ctl = TrackController<Np, Nc>;
  std::printf(
      "  \"%d/%d\": {\"mpc\": %zu, \"mpc_cache\": %zu, \"mpc_workspace\": %zu, "
      "\"mpc_prediction\": %zu, \"speed_entries\": %d, \"track_controller\": %zu}%s\n",
      Np, Nc, sizeof(Mpc<Np, Nc>), sizeof(MpcCache<Np, Nc>), sizeof(MpcWorkspace<Np, Nc>),
      sizeof(MpcPrediction<Np, Nc>), Ctl::kSpeedCapacity, sizeof(Ctl), comma ? "," : "");
}
int print_all_sizes() {
  std::printf("{\n  \"scalar\": \"%s\",\n  \"unit\": \"bytes\",\n",
              kScalarIsFloat ? "float" : "double");
  print_sizes<10, 10>(true);
  print_sizes<20, 20>(true);
  print_sizes<60, 10>(true);
  print_sizes<80, 10>(false);
  std::printf("}\n");
  return 0;
}

template <int Np, int Nc>
int run(const Options& o) {
  auto mpc = std::make_unique<Mpc<Np, Nc>>();
  MpcSettings st;
  st.method = o.method;
  st.max_iterations = o.max_iterations;
  const MpcLimits lim{deg_to_rad(static_cast<Scalar>(o.rudder_limit_deg)),
                      deg_to_rad(static_cast<Scalar>(o.rate_limit_degps))};
  const MpcStatus cs = mpc->configure(o.model, o.w, lim, o.sel, st);
  if (cs != MpcStatus::kOk) {
    std::string why = to_string(cs);
    if (cs == MpcStatus::kModelInvalid) why += std::string(": ") + to_string(mpc->model_status());
    bad("configuration rejected: " + why);
  }
  MpcInput<Np> in;
  for (int i = 0; i < kNx; ++i) in.x0(i) = static_cast<Scalar>(o.state[static_cast<size_t>(i)]);
  if (o.risk.size() == 1) {
    in.risk.setConstant(static_cast<Scalar>(o.risk[0]));
  } else {
    if (static_cast<int>(o.risk.size()) > Np) bad("--risk: more values than Np");
    for (size_t k = 0; k < o.risk.size(); ++k)
      in.risk(static_cast<Eigen::Index>(k)) = static_cast<Scalar>(o.risk[k]);
  }
  in.drift_mps = static_cast<Scalar>(o.drift);
  in.u_prev_rad = deg_to_rad(static_cast<Scalar>(o.u_prev_deg));
  MpcSolution<Nc> sol;
  const SolveStatus ss = mpc->solve(in, sol);
  ClosedLoopReport rep;
  const AnalysisStatus as = check_closed_loop_stable(*mpc, rep);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, Nc, Nc>> es(
      mpc->hessian().template cast<double>());
  const double cond = es.eigenvalues().maxCoeff() / es.eigenvalues().minCoeff();

  // A rudder sequence JSON cannot carry is not "optimal", whatever the solver says. A
  // residual that is not finite (Hildreth stopped at its cap has none) is printed as null
  // and listed in "non_finite"; the solver's status says why.
  bool finite =
      std::isfinite(double(sol.u0_rad)) && std::isfinite(double(sol.u0_unconstrained_rad));
  for (Eigen::Index i = 0; i < sol.U.size(); ++i)
    finite = finite && std::isfinite(double(sol.U(i)));
  std::string non_finite;
  const auto note = [&non_finite](const char* name, double v) {
    if (!std::isfinite(v))
      non_finite += std::string(non_finite.empty() ? "" : ", ") + "\"" + name + "\"";
  };
  for (Eigen::Index i = 0; i < sol.U.size(); ++i) {
    if (!std::isfinite(double(sol.U(i)))) {
      note("U_rad", double(sol.U(i)));
      break;
    }
  }
  note("u0_rad", double(sol.u0_rad));
  note("u0_unconstrained_rad", double(sol.u0_unconstrained_rad));
  note("kkt_residual", double(sol.kkt_residual));
  note("primal_violation", double(sol.primal_violation));
  note("cost", double(mpc->cost(in, sol.U)));
  note("hessian_condition", cond);
  note("spectral_radius", rep.spectral_radius);
  const auto j = [](double v) { return jnum(v); };
  std::printf("{\n");
  std::printf("  \"horizons\": {\"Np\": %d, \"Nc\": %d},\n", Np, Nc);
  std::printf(
      "  \"model\": {\"K\": %s, \"T_s\": %s, \"speed_mps\": %s, \"xi_per_s\": %s, "
      "\"risk_gain\": %s, \"Ts_s\": %s, \"discretisation\": \"%s\"},\n",
      j(double(o.model.K)).c_str(), j(double(o.model.T_s)).c_str(),
      j(double(o.model.speed_mps)).c_str(), j(double(o.model.xi_per_s)).c_str(),
      j(double(o.model.risk_gain)).c_str(), j(double(o.model.Ts_s)).c_str(),
      o.model.discretisation == Discretisation::kEuler ? "euler" : "zoh");
  std::printf("  \"outputs\": \"%s\",\n", to_string(o.sel));
  std::printf("  \"scalar\": \"%s\",\n", kScalarIsFloat ? "float" : "double");
  std::printf("  \"rudder_limit_rad\": %s,\n  \"rate_limit_radps\": %s,\n",
              j(double(lim.rudder_limit_rad)).c_str(),
              j(double(lim.rudder_rate_limit_radps)).c_str());
  std::printf("  \"status\": \"%s\",\n  \"solver_status\": \"%s\",\n",
              finite ? to_string(ss) : "non-finite", to_string(ss));
  std::printf("  \"non_finite\": [%s],\n", non_finite.c_str());
  print_vec("U_rad", sol.U);
  std::printf("  \"u0_rad\": %s,\n  \"u0_unconstrained_rad\": %s,\n", j(double(sol.u0_rad)).c_str(),
              j(double(sol.u0_unconstrained_rad)).c_str());
  std::printf("  \"iterations\": %d,\n  \"iteration_cap\": %d,\n", sol.iterations,
              mpc->iteration_cap());
  std::printf("  \"kkt_residual\": %s,\n  \"primal_violation\": %s,\n",
              jnum(double(sol.kkt_residual), true).c_str(),
              jnum(double(sol.primal_violation), true).c_str());
  std::printf("  \"certified\": %s,\n  \"fallback\": %s,\n  \"active_count\": %d,\n",
              sol.certified ? "true" : "false", sol.fallback ? "true" : "false", sol.active_count);
  const int m = lim.rudder_rate_limit_radps > 0 ? mpc_num_constraints(Nc) : 2 * Nc;
  print_vec("multipliers", sol.multipliers.head(m));
  std::printf(
      "  \"multiplier_order\": \"for k=0..Nc-1: (u_k >= lb_k, u_k <= ub_k); then for k=1..Nc-1: "
      "(u_k-u_(k-1) >= -rate Ts, <= rate Ts)\",\n");
  std::printf("  \"cost\": %s,\n", j(double(mpc->cost(in, sol.U))).c_str());
  print_vec("gain_row", mpc->gain_row());
  print_vec("gain_x", mpc->gain_x());
  print_vec("gain_risk", mpc->gain_risk());
  std::printf("  \"gain_drift\": %s,\n", j(double(mpc->gain_drift())).c_str());
  std::printf("  \"hessian_condition\": %s,\n", jnum(cond, true).c_str());
  std::printf("  \"closed_loop\": {\n    \"status\": \"%s\",\n    \"stable\": %s,\n", to_string(as),
              as == AnalysisStatus::kOk ? "true" : "false");
  print_complex("eigenvalues", rep.eigenvalues, kNx, true);
  std::printf(
      "    \"spectral_radius\": %s,\n    \"risk_mode_excluded\": %s,\n    \"reason\": \"%s\"\n  "
      "},\n",
      j(rep.spectral_radius).c_str(), rep.risk_mode_excluded ? "true" : "false", rep.reason);
  print_pz("poles_zeros_C1111", o.model, Row4(1, 1, 1, 1), true);
  print_pz("poles_zeros_C1110", o.model, Row4(1, 1, 1, 0), false);
  std::printf("}\n");
  if (!finite) {
    std::fprintf(stderr, "usv-mpc: the solve gave a non-finite result (%s)\n", to_string(ss));
    return 3;
  }
  if (as != AnalysisStatus::kOk) {
    std::fprintf(stderr, "usv-mpc: closed loop not stable: %s\n", rep.reason);
    return 1;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  enum {
    kK = 256,
    kT,
    kSpeed,
    kXi,
    kRiskGain,
    kTs,
    kDisc,
    kNp,
    kNc,
    kQ,
    kR,
    kH,
    kOutputs,
    kRudder,
    kRate,
    kUprev,
    kState,
    kRisk,
    kDrift,
    kMethod,
    kMaxIt,
    kSizes,
    kHelpOpt
  };
  static const option longopts[] = {{"K", required_argument, nullptr, kK},
                                    {"T", required_argument, nullptr, kT},
                                    {"speed", required_argument, nullptr, kSpeed},
                                    {"xi", required_argument, nullptr, kXi},
                                    {"risk-gain", required_argument, nullptr, kRiskGain},
                                    {"Ts", required_argument, nullptr, kTs},
                                    {"discretisation", required_argument, nullptr, kDisc},
                                    {"Np", required_argument, nullptr, kNp},
                                    {"Nc", required_argument, nullptr, kNc},
                                    {"Q", required_argument, nullptr, kQ},
                                    {"R", required_argument, nullptr, kR},
                                    {"H", required_argument, nullptr, kH},
                                    {"outputs", required_argument, nullptr, kOutputs},
                                    {"rudder-limit-deg", required_argument, nullptr, kRudder},
                                    {"rate-limit-degps", required_argument, nullptr, kRate},
                                    {"u-prev-deg", required_argument, nullptr, kUprev},
                                    {"state", required_argument, nullptr, kState},
                                    {"risk", required_argument, nullptr, kRisk},
                                    {"drift", required_argument, nullptr, kDrift},
                                    {"method", required_argument, nullptr, kMethod},
                                    {"max-iterations", required_argument, nullptr, kMaxIt},
                                    {"sizes", no_argument, nullptr, kSizes},
                                    {"help", no_argument, nullptr, kHelpOpt},
                                    {nullptr, 0, nullptr, 0}};
  opterr = 0;
  bool have_u_prev = false;
  int c;
  while ((c = getopt_long(argc, argv, ":", longopts, nullptr)) != -1) {
    const char* a = optarg;
    switch (c) {
      case kK:
        o.model.K = static_cast<Scalar>(parse_num("K", a, NumRange{0.01, 10, "1/s"}));
        break;
      case kT:
        o.model.T_s = static_cast<Scalar>(parse_num("T", a, NumRange{0.01, 100, "s"}));
        break;
      case kSpeed:
        o.model.speed_mps = static_cast<Scalar>(parse_num("speed", a, NumRange{0.3, 5, "m/s"}));
        break;
      case kXi:
        o.model.xi_per_s = static_cast<Scalar>(parse_num("xi", a, NumRange{0, 10, "1/s"}));
        break;
      case kRiskGain:
        o.model.risk_gain = static_cast<Scalar>(parse_num("risk-gain", a, NumRange{0, 100, ""}));
        break;
      case kTs:
        o.model.Ts_s = static_cast<Scalar>(parse_num("Ts", a, NumRange{0.001, 10, "s"}));
        break;
      case kDisc:
        if (!std::strcmp(a, "zoh"))
          o.model.discretisation = Discretisation::kZeroOrderHold;
        else if (!std::strcmp(a, "euler"))
          o.model.discretisation = Discretisation::kEuler;
        else
          bad(std::string("--discretisation: expected zoh or euler, got '") + a + "'");
        break;
      case kNp:
        o.np = parse_int("Np", a);
        break;
      case kNc:
        o.nc = parse_int("Nc", a);
        break;
      case kQ: {
        const auto q = parse_list("Q", a, NumRange{0, 1e6, ""});
        if (q.size() != 3) bad("--Q: expected three weights q_r,q_psi,q_e");
        o.w.q_r = static_cast<Scalar>(q[0]);
        o.w.q_psi = static_cast<Scalar>(q[1]);
        o.w.q_e = static_cast<Scalar>(q[2]);
        break;
      }
      case kR:
        o.w.R = static_cast<Scalar>(parse_num("R", a, NumRange{1e-6, 1e6, ""}));
        break;
      case kH:
        o.w.H = static_cast<Scalar>(parse_num("H", a, NumRange{0, 1e6, ""}));
        break;
      case kOutputs:
        if (!std::strcmp(a, "track_offset"))
          o.sel = OutputSelection::kTrackOffset;
        else if (!std::strcmp(a, "paper"))
          o.sel = OutputSelection::kPaperRUpsiE;
        else
          bad(std::string("--outputs: expected track_offset or paper, got '") + a + "'");
        break;
      case kRudder:
        o.rudder_limit_deg = parse_num("rudder-limit-deg", a, NumRange{0, 90, "deg", true});
        break;
      case kRate:
        // Omit it for no rate bound.
        o.rate_limit_degps = parse_num("rate-limit-degps", a, NumRange{0, 1000, "deg/s", true});
        break;
      case kUprev:
        o.u_prev_deg = parse_num("u-prev-deg", a, NumRange{-90, 90, "deg"});
        have_u_prev = true;
        break;
      case kState:
        o.state = parse_list("state", a, NumRange{-HUGE_VAL, HUGE_VAL, ""});  // ranges below
        if (o.state.size() != 4) bad("--state: expected four values r,psi_bar,e,U_sum");
        o.have_state = true;
        break;
      case kRisk:
        o.risk = parse_list("risk", a, NumRange{0, 1e6, ""});
        break;
      case kDrift:
        o.drift = parse_num("drift", a, NumRange{-10, 10, "m/s"});
        break;
      case kMethod:
        if (!std::strcmp(a, "auto"))
          o.method = SolverMethod::kAuto;
        else if (!std::strcmp(a, "primal"))
          o.method = SolverMethod::kPrimalActiveSet;
        else if (!std::strcmp(a, "das"))
          o.method = SolverMethod::kDualActiveSet;
        else if (!std::strcmp(a, "das-qr"))
          o.method = SolverMethod::kDualActiveSetQR;
        else if (!std::strcmp(a, "hildreth"))
          o.method = SolverMethod::kHildreth;
        else
          bad(std::string("--method: expected auto, primal, das, das-qr or hildreth, got '") + a +
              "'");
        break;
      case kMaxIt:
        o.max_iterations = parse_int("max-iterations", a);
        break;
      case kHelpOpt:
        std::fputs(kHelp, stdout);
        return 0;
      case kSizes:
        return print_all_sizes();
      case ':':
        bad(std::string("missing value for ") + argv[optind - 1]);
      default:
        bad(std::string("unknown option ") + argv[optind - 1]);
    }
  }
  if (optind < argc) bad(std::string("unexpected argument '") + argv[optind] + "'");
  if (!o.have_state) bad("--state is required");
  // Each state component within what the model describes: a turn rate of a boat, an
  // angle, and offsets within the local frame's extent.
  static const char* const kStateNames[] = {"r", "psi_bar", "e", "U_sum"};
  static const NumRange kStateRanges[] = {
      {-10, 10, "rad/s"}, {-2 * kPi, 2 * kPi, "rad"}, {-1e5, 1e5, "m"}, {-1e5, 1e5, "m"}};
  for (size_t i = 0; i < 4; ++i) {
    const NumRange& r = kStateRanges[i];
    if (!(o.state[i] >= r.lo && o.state[i] <= r.hi)) {
      char msg[200];
      std::snprintf(msg, sizeof msg,
                    "--state: %s = %.15g out of range (accepted: %.15g to %.15g %s)",
                    kStateNames[i], o.state[i], r.lo, r.hi, r.unit);
      bad(msg);
    }
  }
  // The solver clamps a previous rudder beyond the limit; say so instead.
  if (have_u_prev && std::fabs(o.u_prev_deg) > o.rudder_limit_deg) {
    char msg[200];
    std::snprintf(msg, sizeof msg,
                  "--u-prev-deg: %.15g deg is beyond the rudder limit (accepted: -%.15g to %.15g "
                  "deg, --rudder-limit-deg)",
                  o.u_prev_deg, o.rudder_limit_deg, o.rudder_limit_deg);
    bad(msg);
  }
  if (o.np == 10 && o.nc == 10) return run<10, 10>(o);
  if (o.np == 20 && o.nc == 20) return run<20, 20>(o);
  if (o.np == 60 && o.nc == 10) return run<60, 10>(o);
  if (o.np == 80 && o.nc == 10) return run<80, 10>(o);
  bad("--Np/--Nc: " + std::to_string(o.np) + "/" + std::to_string(o.nc) +
      " is not a compiled pair (10/10, 20/20, 60/10, 80/10)");
}
