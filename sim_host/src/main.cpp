// usv-sim: the vessel simulator on the far side of the bus.
//
//   usv-sim run SCENARIO.toml --out DIR [--loopback | --can IFACE [--autopilot PATH]]
//                [--board FILE] [--seed N] [--realtime] [--progress] [--no-plot]
//                [--tick-timeout-ms N] [--startup-timeout-ms N] [--step-us N]
//   usv-sim sweep SCENARIO.toml --out DIR [--seeds A-B|a,b,c] [--vary KEY=v1,v2,...]
//                [--jobs N] [--board FILE]
//   usv-sim check SCENARIO.toml...
//
// Exit status: 0 ok (goal reached, no collision); 1 collision; 2 usage or scenario
// error; 3 no answer from the autopilot / bus error; 4 output error; 5 the run ended
// without reaching the goal. sweep: 0 when every case exited 0, else 1.
#include <getopt.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <toml++/toml.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "usv/control/tuning_defaults.hpp"
#include "usv/fw/bounded_file.hpp"
#include "usv/hal/loopback_bus.hpp"
#include "usv/hal/manual_clock.hpp"
#include "usv/hal/posix_clock.hpp"
#include "usv/sim/runner.hpp"
#include "usv/sim/scenario.hpp"
#if defined(USV_SIM_HAVE_SOCKETCAN)
#include "usv/hal/socketcan_bus.hpp"
#endif
#if defined(USV_SIM_HAVE_FIRMWARE)
#include "usv/sim/loopback_peer.hpp"
#endif

namespace {

using namespace usv;

constexpr const char* kDefaultBoard = USV_SOURCE_DIR "/boards/host-sim/board.toml";

void usage(std::FILE* out) {
  std::fprintf(
      out,
      "usage:\n"
      "  usv-sim run SCENARIO.toml --out DIR [--loopback | --can IFACE [--autopilot PATH]]\n"
      "              [--board FILE] [--seed N] [--realtime] [--progress] [--no-plot]\n"
      "              [--tick-timeout-ms N] [--startup-timeout-ms N] [--step-us N]\n"
      "  usv-sim sweep SCENARIO.toml --out DIR [--seeds A-B|a,b,c] [--vary KEY=v1,v2,...]\n"
      "              [--jobs N] [--board FILE]\n"
      "  usv-sim check SCENARIO.toml...\n"
      "--loopback (default): the firmware linked in, over an in-process CAN bus.\n"
      "--can IFACE: a real SocketCAN interface; usv-autopilot runs as its own process,\n"
      "  started by usv-sim with --autopilot PATH (recommended: it is then listening\n"
      "  before the autopilot claims its address), or by the caller AFTER usv-sim.\n"
      "Outputs in DIR: trajectory.csv, metrics.json, candump.log, plot.png, autopilot.log\n"
      "  (the firmware's log: in-process, or the one --autopilot starts).\n"
      "Exit status of run: 0 goal reached; 1 collision; 2 usage or scenario error; 3 no\n"
      "  answer from the autopilot / bus error; 4 output error; 5 goal not reached.\n"
      "  sweep: 0 when every case exited 0, else 1.\n");
}

// At most this many runs in one sweep: each writes a directory of outputs.
constexpr long long kMaxSweepCases = 10000;

// A whole decimal integer in [lo, hi], or a message naming the option and the range.
bool parse_int(const char* option, const char* text, long long lo, long long hi, long long& out) {
  errno = 0;
  char* end = nullptr;
  const long long v = std::strtoll(text, &end, 10);
  const bool whole = end != text && *end == '\0' && errno != ERANGE;
  if (!whole || v < lo || v > hi) {
    std::fprintf(stderr, "usv-sim: %s %s: %s (accepted: an integer from %lld to %lld)\n", option,
                 text, whole ? "out of range" : "not an integer", lo, hi);
    return false;
  }
  out = v;
  return true;
}

bool make_dir(const std::string& d) {
  std::string cur;
  std::stringstream ss(d);
  std::string part;
  if (!d.empty() && d[0] == '/') cur = "/";
  while (std::getline(ss, part, '/')) {
    if (part.empty()) continue;
    cur += part + "/";
    if (::mkdir(cur.c_str(), 0755) != 0 && errno != EEXIST) return false;
  }
  return true;
}

struct RunArgs {
  std::string scenario;
  std::string out;
  std::string can;
  std::string autopilot;
  std::string board = kDefaultBoard;
  bool loopback = false;
  bool plot = true;
  long long seed = -1;
  sim::RunOptions opt;
};

// DIR/plot.png through sim_host/tools/plot_run.py (python3 + matplotlib). A missing
// python or matplotlib is a warning, not a failed run.
void plot_run(const std::string& out, const std::string& scenario) {
  const char* env = std::getenv("USV_SIM_PLOT_SCRIPT");
  const std::string script = env != nullptr ? env : USV_SOURCE_DIR "/sim_host/tools/plot_run.py";
  std::fflush(nullptr);  // a forked child must not repeat buffered output
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::FILE* devnull = std::freopen("/dev/null", "w", stdout);
    (void)devnull;
    const char* py = "/usr/bin/python3";
    ::execl(py, py, script.c_str(), out.c_str(), scenario.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  int st = 0;
  if (pid < 0 || ::waitpid(pid, &st, 0) < 0 || !WIFEXITED(st) || WEXITSTATUS(st) != 0) {
    std::fprintf(stderr,
                 "usv-sim: warning: no plot.png (needs /usr/bin/python3 with matplotlib)\n");
  }
}

int do_run(RunArgs& a) {
  sim::Scenario sc;
  sim::ScenarioError err;
  if (sim::load_scenario(a.scenario, sc, err) != sim::ScenarioStatus::kOk) {
    std::fprintf(stderr, "usv-sim: %s\n", err.message.c_str());
    return 2;
  }
  if (a.seed >= 0) sc.seed = static_cast<std::uint64_t>(a.seed);
  if (a.out.empty()) {
    std::fprintf(stderr, "usv-sim: --out DIR is required\n");
    return 2;
  }
  if (!make_dir(a.out)) {
    std::fprintf(stderr, "usv-sim: %s: cannot create: %s\n", a.out.c_str(), std::strerror(errno));
    return 4;
  }
  a.opt.out_dir = a.out;
  sim::SimAddresses addr;
  std::string aerr;
  if (!sim::load_sim_addresses(a.board, addr, aerr)) {
    std::fprintf(stderr, "usv-sim: %s\n", aerr.c_str());
    return 2;
  }
  hal::PosixMonotonicClock wall;
  sim::RunResult res;
  if (a.can.empty()) {
#if defined(USV_SIM_HAVE_FIRMWARE)
    hal::ManualClock stamp;
    hal::LoopbackNetwork net(stamp);
    hal::LoopbackBus sim_bus(net, 8192);
    std::string ferr;
    // The firmware's log, as --can --autopilot writes it.
    const std::string log_path = a.out + "/autopilot.log";
    std::unique_ptr<std::FILE, int (*)(std::FILE*)> log(std::fopen(log_path.c_str(), "w"),
                                                        &std::fclose);
    if (!log) {
      std::fprintf(stderr, "usv-sim: %s: cannot write: %s\n", log_path.c_str(),
                   std::strerror(errno));
      return 4;
    }
    auto fw = sim::LoopbackFirmware::create(a.board, a.scenario, net, log.get(), ferr);
    if (!fw) {
      std::fprintf(stderr, "usv-sim: %s\n", ferr.c_str());
      return 2;
    }
    a.opt.iface = "sim0";
    a.opt.bus_mode = "loopback";
    res = sim::run_lockstep(sc, addr, sim_bus, wall, &stamp, fw.get(), a.opt);
#else
    std::fprintf(stderr, "usv-sim: built without usv_firmware: --loopback unavailable\n");
    return 2;
#endif
  } else {
#if defined(USV_SIM_HAVE_SOCKETCAN)
    hal::SocketCanBus bus;
    const hal::SocketCanOpenResult o = bus.open(a.can.c_str());
    if (o.status != hal::CanStatus::kOk) {
      std::fprintf(stderr, "usv-sim: %s: %s\n", a.can.c_str(), o.message);
      return 3;
    }
    a.opt.iface = a.can;
    a.opt.bus_mode = "socketcan";
    pid_t child = -1;
    if (!a.autopilot.empty()) {
      const std::string log = a.out + "/autopilot.log";
      std::fflush(nullptr);
      child = ::fork();
      if (child == 0) {
        std::FILE* lf = std::freopen(log.c_str(), "w", stdout);
        if (lf != nullptr) ::dup2(::fileno(stdout), 2);
        std::vector<std::string> args = {a.autopilot, "--board", a.board, "--mission",
                                         a.scenario,  "--can",   a.can,   "--lockstep"};
        std::vector<char*> argv;
        argv.reserve(args.size() + 1);
        for (auto& s : args) argv.push_back(s.data());
        argv.push_back(nullptr);
        ::execv(argv[0], argv.data());
        std::fprintf(stderr, "usv-sim: exec %s: %s\n", argv[0], std::strerror(errno));
        ::_exit(127);
      }
      if (child < 0) {
        std::fprintf(stderr, "usv-sim: fork: %s\n", std::strerror(errno));
        return 3;
      }
    }
    res = sim::run_lockstep(sc, addr, bus, wall, nullptr, nullptr, a.opt);
    if (child > 0) {
      // SIGTERM: the autopilot centres the rudder and exits; SIGKILL if it has not
      // within 10 s, so a hung child never hangs the simulator.
      ::kill(child, SIGTERM);
      int st = 0;
      pid_t w = 0;
      for (int i = 0; i < 1000 && (w = ::waitpid(child, &st, WNOHANG)) == 0; ++i) ::usleep(10000);
      if (w == 0) {
        std::fprintf(stderr, "usv-sim: the autopilot ignored SIGTERM; killing it\n");
        ::kill(child, SIGKILL);
        ::waitpid(child, &st, 0);
      }
    }
#else
    std::fprintf(stderr, "usv-sim: built without usv_hal_socketcan: --can unavailable\n");
    return 2;
#endif
  }
  const sim::Metrics& m = res.metrics;
  char goal_buf[32] = "-";  // no time to a goal never reached
  if (m.goal_reached) std::snprintf(goal_buf, sizeof goal_buf, "%.1f s", m.time_to_goal_s);
  const std::string goal_time = goal_buf;
  std::printf(
      "%s: %s  goal=%s t=%s  min_clearance=%s m  max|xte|=%.2f m  rms_xte=%.2f m  "
      "max|rudder|=%.1f deg  timeouts=%llu\n",
      sc.name.c_str(),
      res.status == sim::RunStatus::kOk && !m.goal_reached ? "goal-not-reached"
                                                           : sim::to_string(res.status),
      m.goal_reached ? "yes" : "no", goal_time.c_str(),
      m.has_obstacles ? std::to_string(m.min_clearance_m).c_str() : "-", m.max_abs_xte_m,
      m.rms_xte_m, m.max_abs_rudder_deg, static_cast<unsigned long long>(m.fw.lockstep_timeouts));
  for (std::size_t i = 0; i < m.traffic.size() && i < sc.traffic.size(); ++i) {
    const sim::TrafficEncounter& e = m.traffic[i];
    std::printf("  traffic %u %s: %s  cpa=%.1f m at t=%.1f s  target %s  crossed %s\n",
                static_cast<unsigned>(sc.traffic[i].mmsi), sc.traffic[i].name.c_str(),
                e.encounter.c_str(), e.min_distance_m, e.min_distance_t_s,
                e.target_bearing_at_cpa_deg < 0.0 ? "port" : "starboard", e.crossed.c_str());
  }
  if (!res.message.empty()) std::fprintf(stderr, "usv-sim: %s\n", res.message.c_str());
  if (a.plot && res.status != sim::RunStatus::kOutputError) plot_run(a.out, a.scenario);
  switch (res.status) {
    case sim::RunStatus::kOk:
      return m.goal_reached ? 0 : 5;
    case sim::RunStatus::kCollision:
      return 1;
    case sim::RunStatus::kNoFirmware:
    case sim::RunStatus::kBusError:
      return 3;
    case sim::RunStatus::kOutputError:
      return 4;
  }
  return 4;
}

// --- sweep ------------------------------------------------------------------------------

std::vector<std::string> split(const std::string& s, char c) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string p;
  while (std::getline(ss, p, c)) out.push_back(p);
  return out;
}

// Sets a dotted key ("vessel.K", "environment.current_mps", "seed") in a parsed file.
bool set_key(toml::table& root, const std::string& dotted, const std::string& value,
             std::string& err) {
  std::vector<std::string> parts = split(dotted, '.');
  toml::table* t = &root;
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    toml::node* n = t->get(parts[i]);
    if (n == nullptr) {
      t->insert(parts[i], toml::table{});
      n = t->get(parts[i]);
    }
    t = n != nullptr ? n->as_table() : nullptr;
    if (t == nullptr) {
      err = dotted + ": " + parts[i] + " is not a table";
      return false;
    }
  }
  char* end = nullptr;
  const double v = std::strtod(value.c_str(), &end);
  if (end != nullptr && *end == '\0' && !value.empty()) {
    if (value.find_first_of(".eE") == std::string::npos) {
      t->insert_or_assign(parts.back(), static_cast<std::int64_t>(std::llround(v)));
    } else {
      t->insert_or_assign(parts.back(), v);
    }
  } else {
    t->insert_or_assign(parts.back(), value);
  }
  return true;
}

std::map<std::string, std::string> read_json_flat(const std::string& path) {
  std::map<std::string, std::string> kv;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    const auto q1 = line.find('"');
    const auto q2 = line.find('"', q1 + 1);
    const auto colon = line.find(':', q2);
    if (q1 == std::string::npos || q2 == std::string::npos || colon == std::string::npos) continue;
    std::string v = line.substr(colon + 1);
    while (!v.empty() && (v.back() == ',' || v.back() == ' ')) v.pop_back();
    while (!v.empty() && v.front() == ' ') v.erase(0, 1);
    if (v.size() >= 2 && v.front() == '"') v = v.substr(1, v.size() - 2);
    for (char& c : v) {
      if (c == ',') c = ';';
    }
    kv[line.substr(q1 + 1, q2 - q1 - 1)] = v;
  }
  return kv;
}

int do_sweep(const std::string& self, const std::string& scenario, const std::string& out,
             const std::string& seeds, const std::vector<std::string>& varies, long long jobs,
             const std::string& board) {
  std::string text;
  std::string why;
  if (fw::read_bounded_file(scenario, fw::InputKind::kScenario, text, why) !=
      fw::FileReadStatus::kOk) {
    std::fprintf(stderr, "usv-sim: %s\n", why.c_str());
    return 2;
  }
  toml::parse_result base = toml::parse(text, scenario);
  if (!base) {
    std::fprintf(stderr, "usv-sim: %s: not valid TOML: %s\n", scenario.c_str(),
                 std::string(base.error().description()).c_str());
    return 2;
  }
  // Cases: the cartesian product of the --vary lists, times the seeds.
  std::vector<std::vector<std::pair<std::string, std::string>>> cases = {{}};
  for (const std::string& v : varies) {
    const auto eq = v.find('=');
    if (eq == std::string::npos) {
      std::fprintf(stderr, "usv-sim: --vary %s: expected KEY=v1,v2,...\n", v.c_str());
      return 2;
    }
    std::vector<std::vector<std::pair<std::string, std::string>>> next;
    for (const auto& c : cases) {
      for (const std::string& val : split(v.substr(eq + 1), ',')) {
        auto d = c;
        d.emplace_back(v.substr(0, eq), val);
        next.push_back(d);
      }
    }
    cases = next;
    if (static_cast<long long>(cases.size()) > kMaxSweepCases) {
      std::fprintf(stderr, "usv-sim: --vary: more than %lld cases\n", kMaxSweepCases);
      return 2;
    }
  }
  std::vector<long long> seed_list;
  if (!seeds.empty()) {
    const auto dash = seeds.find('-');
    if (dash != std::string::npos) {
      long long a = 0;
      long long b = 0;
      if (!parse_int("--seeds", seeds.substr(0, dash).c_str(), 0, sim::kMaxSeed, a) ||
          !parse_int("--seeds", seeds.substr(dash + 1).c_str(), 0, sim::kMaxSeed, b)) {
        return 2;
      }
      if (b < a || b - a + 1 > kMaxSweepCases) {
        std::fprintf(stderr,
                     "usv-sim: --seeds %s: %s (accepted: A-B with A <= B and at most %lld seeds)\n",
                     seeds.c_str(), b < a ? "empty range" : "too many seeds", kMaxSweepCases);
        return 2;
      }
      for (long long s = a; s <= b; ++s) seed_list.push_back(s);
    } else {
      for (const std::string& s : split(seeds, ',')) {
        long long v = 0;
        if (!parse_int("--seeds", s.c_str(), 0, sim::kMaxSeed, v)) return 2;
        seed_list.push_back(v);
      }
    }
  }
  if (seed_list.empty()) seed_list.push_back(-1);
  if (static_cast<long long>(cases.size()) * static_cast<long long>(seed_list.size()) >
      kMaxSweepCases) {
    std::fprintf(stderr, "usv-sim: sweep: %zu cases (accepted: at most %lld)\n",
                 cases.size() * seed_list.size(), kMaxSweepCases);
    return 2;
  }
  if (!make_dir(out)) {
    std::fprintf(stderr, "usv-sim: %s: cannot create\n", out.c_str());
    return 4;
  }
  struct Case {
    std::string dir, file, label;
  };
  std::vector<Case> all;
  for (std::size_t ci = 0; ci < cases.size(); ++ci) {
    for (long long seed : seed_list) {
      toml::table t = base.table();
      std::string label;
      for (const auto& kv : cases[ci]) {
        std::string e;
        if (!set_key(t, kv.first, kv.second, e)) {
          std::fprintf(stderr, "usv-sim: --vary: %s\n", e.c_str());
          return 2;
        }
        label += kv.first + "=" + kv.second + " ";
      }
      if (seed >= 0) {
        t.insert_or_assign("seed", static_cast<std::int64_t>(seed));
        label += "seed=" + std::to_string(seed);
      }
      Case c;
      c.dir = out + "/case-" + std::to_string(all.size());
      c.file = c.dir + "/scenario.toml";
      c.label = label;
      if (!make_dir(c.dir)) return 4;
      std::ofstream f(c.file);
      f << t << "\n";
      all.push_back(c);
    }
  }
  if (jobs <= 0) jobs = std::max(1L, ::sysconf(_SC_NPROCESSORS_ONLN));
  std::vector<int> exit_code(all.size(), -1);
  std::map<pid_t, std::size_t> running;
  std::size_t next = 0;
  while (next < all.size() || !running.empty()) {
    while (next < all.size() && static_cast<long long>(running.size()) < jobs) {
      const Case& c = all[next];
      std::fflush(nullptr);  // a forked child must not repeat buffered output
      const pid_t pid = ::fork();
      if (pid == 0) {
        const std::string log = c.dir + "/sim.log";
        std::FILE* lf = std::freopen(log.c_str(), "w", stdout);
        if (lf != nullptr) ::dup2(::fileno(stdout), 2);
        std::vector<std::string> args = {self,         "run",     c.file, "--out",    c.dir,
                                         "--loopback", "--board", board,  "--no-plot"};
        std::vector<char*> argv;
        argv.reserve(args.size() + 1);
        for (auto& s : args) argv.push_back(s.data());
        argv.push_back(nullptr);
        ::execv(argv[0], argv.data());
        ::_exit(127);
      }
      if (pid < 0) {
        std::fprintf(stderr, "usv-sim: fork: %s\n", std::strerror(errno));
        return 3;
      }
      running[pid] = next++;
    }
    int st = 0;
    const pid_t done = ::wait(&st);
    if (done < 0) break;
    const auto it = running.find(done);
    if (it == running.end()) continue;
    exit_code[it->second] = WIFEXITED(st) ? WEXITSTATUS(st) : 128;
    std::fprintf(stderr, "usv-sim sweep: %zu/%zu done\n",
                 all.size() - running.size() + 1 - (all.size() - next), all.size());
    running.erase(it);
  }
  static const char* const kCols[] = {"collided",           "min_clearance_m",
                                      "max_abs_xte_m",      "rms_xte_m",
                                      "final_xte_m",        "goal_reached",
                                      "time_to_goal_s",     "rudder_saturation_fraction",
                                      "max_abs_rudder_deg", "rudder_reversals_per_min",
                                      "qp_iterations_max",  "qp_fallbacks",
                                      "failsafe_entries",   "lockstep_timeouts"};
  const std::string summary = out + "/summary.csv";
  std::FILE* f = std::fopen(summary.c_str(), "w");
  if (f == nullptr) return 4;
  std::fprintf(f, "case,parameters,exit_code");
  for (const char* c : kCols) std::fprintf(f, ",%s", c);
  std::fprintf(f, "\n");
  int worst = 0;
  for (std::size_t i = 0; i < all.size(); ++i) {
    const auto kv = read_json_flat(all[i].dir + "/metrics.json");
    std::fprintf(f, "case-%zu,%s,%d", i, all[i].label.c_str(), exit_code[i]);
    for (const char* c : kCols) {
      const auto it = kv.find(c);
      std::fprintf(f, ",%s", it == kv.end() ? "" : it->second.c_str());
    }
    std::fprintf(f, "\n");
    if (exit_code[i] != 0) worst = 1;
  }
  std::fclose(f);
  std::printf("usv-sim sweep: %zu cases, summary in %s\n", all.size(), summary.c_str());
  return worst;
}

std::string self_path(const char* argv0) {
  char buf[4096];
  const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n > 0) return std::string(buf, static_cast<std::size_t>(n));
  return argv0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0) {
    usage(argc < 2 ? stderr : stdout);
    return argc < 2 ? 2 : 0;
  }
  const std::string cmd = argv[1];
  if (cmd == "check") {
    int rc = 0;
    for (int i = 2; i < argc; ++i) {
      sim::Scenario sc;
      sim::ScenarioError err;
      if (sim::load_scenario(argv[i], sc, err) != sim::ScenarioStatus::kOk) {
        std::fprintf(stderr, "usv-sim: %s\n", err.message.c_str());
        rc = 2;
      } else {
        std::printf("%s: ok (%s)\n", argv[i], sc.name.c_str());
      }
    }
    return rc;
  }
  if (cmd != "run" && cmd != "sweep") {
    std::fprintf(stderr, "usv-sim: unknown command \"%s\"\n", cmd.c_str());
    usage(stderr);
    return 2;
  }
  RunArgs a;
  std::string seeds;
  std::vector<std::string> varies;
  long long jobs = 0;
  long long v = 0;
  static const option kLong[] = {{"out", required_argument, nullptr, 'o'},
                                 {"can", required_argument, nullptr, 'c'},
                                 {"loopback", no_argument, nullptr, 'l'},
                                 {"autopilot", required_argument, nullptr, 'a'},
                                 {"board", required_argument, nullptr, 'b'},
                                 {"seed", required_argument, nullptr, 's'},
                                 {"seeds", required_argument, nullptr, 'S'},
                                 {"vary", required_argument, nullptr, 'v'},
                                 {"jobs", required_argument, nullptr, 'j'},
                                 {"realtime", no_argument, nullptr, 'r'},
                                 {"progress", no_argument, nullptr, 'p'},
                                 {"tick-timeout-ms", required_argument, nullptr, 't'},
                                 {"startup-timeout-ms", required_argument, nullptr, 'T'},
                                 {"step-us", required_argument, nullptr, 'd'},
                                 {"no-plot", no_argument, nullptr, 'P'},
                                 {"help", no_argument, nullptr, 'h'},
                                 {nullptr, 0, nullptr, 0}};
  optind = 2;
  int c;
  while ((c = getopt_long(argc, argv, "o:c:la:b:s:S:v:j:rpt:T:d:h", kLong, nullptr)) != -1) {
    switch (c) {
      case 'o':
        a.out = optarg;
        break;
      case 'c':
        a.can = optarg;
        break;
      case 'l':
        a.loopback = true;
        break;
      case 'a':
        a.autopilot = optarg;
        break;
      case 'b':
        a.board = optarg;
        break;
      case 's':
        if (!parse_int("--seed", optarg, 0, sim::kMaxSeed, a.seed)) return 2;
        break;
      case 'S':
        seeds = optarg;
        break;
      case 'v':
        varies.emplace_back(optarg);
        break;
      case 'j':
        if (!parse_int("--jobs", optarg, 1, 256, jobs)) return 2;
        break;
      case 'r':
        a.opt.realtime = true;
        break;
      case 'p':
        a.opt.progress = true;
        break;
      case 't':
        if (!parse_int("--tick-timeout-ms", optarg, 1, 3600000, v)) return 2;
        a.opt.tick_timeout_ms = static_cast<std::uint32_t>(v);
        break;
      case 'T':
        if (!parse_int("--startup-timeout-ms", optarg, 1, 3600000, v)) return 2;
        a.opt.startup_timeout_ms = static_cast<std::uint32_t>(v);
        break;
      case 'd':
        if (!parse_int("--step-us", optarg, 1, 10000, v)) return 2;
        a.opt.step_us = static_cast<std::uint64_t>(v);
        break;
      case 'P':
        a.plot = false;
        break;
      case 'h':
        usage(stdout);
        return 0;
      default:
        usage(stderr);
        return 2;
    }
  }
  if (optind != argc - 1) {
    std::fprintf(stderr, "usv-sim: exactly one SCENARIO.toml expected\n");
    usage(stderr);
    return 2;
  }
  a.scenario = argv[optind];
  if (a.loopback && !a.can.empty()) {
    std::fprintf(stderr, "usv-sim: --loopback and --can exclude each other\n");
    return 2;
  }
  constexpr std::uint64_t kTick_us = usv::control::tuning::kTickPeriod_us;
  if (a.opt.step_us == 0 || a.opt.step_us > 10000 || kTick_us % a.opt.step_us != 0) {
    std::fprintf(stderr, "usv-sim: --step-us must divide the %llu us tick and be at most 10000\n",
                 static_cast<unsigned long long>(kTick_us));
    return 2;
  }
  if (cmd == "sweep") {
    if (a.out.empty()) {
      std::fprintf(stderr, "usv-sim: --out DIR is required\n");
      return 2;
    }
    return do_sweep(self_path(argv[0]), a.scenario, a.out, seeds, varies, jobs, a.board);
  }
  return do_run(a);
}
