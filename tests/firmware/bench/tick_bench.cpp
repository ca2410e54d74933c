// One whole autopilot tick, as run_tick does it on the boat: drain and decode a typical
// frame set (heading, rate of turn, position, COG/SOG, rudder feedback, two obstacle
// detections), trust and freshness, guidance, risk over the horizon with 2 or 16 obstacles,
// the constrained MPC at the firmware default horizons (fw::ControllerConfig's defaults,
// 60/10 today) and the paper's 10/10, encode and send 127245 (plus 127237/status/129283
// on their ticks).
//
// Reported per benchmark: median_us, p99_us and max_us of run_tick (wall clock, manual
// timing of run_tick only; frame injection and the peer's reads are outside the timing),
// the same for the thread's CPU time (cpu_*), which a loaded host does not inflate, and
// the heap allocations inside run_tick (allocs_per_tick, allocs_max_tick: both must be 0),
// the index of the worst tick (max_at_tick) and the worst after the first 10 ticks
// (max_us_after_10, cpu_max_us_after_10: without the engage and the first gain build).
//
// `usv_fw_tick_bench --ticks=N --np=NP --nc=NC --obst=K [--ais=T] [--dump-per-tick=1]` runs
// N ticks of the same rig without Google Benchmark and prints the allocation count (with
// --ais=T, T AIS class A targets around the route fill the target table before the first
// tick and one of them reports per tick after, round robin; the traffic stage ranks them
// and decides the encounters of the chosen ones every tick):
// scripts/callgrind-tick.sh runs it under callgrind (--toggle-collect on run_tick; with
// --dump-per-tick=1 a profile dump after every tick) for the instruction count of a tick.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <memory>
#include <string>
#include <vector>

#if __has_include(<valgrind/callgrind.h>)
#include <valgrind/callgrind.h>  // client requests: a few no-op instructions natively
#define USV_TICK_DUMP() CALLGRIND_DUMP_STATS
#else
#define USV_TICK_DUMP() ((void)0)
#endif

#include "alloc_counter.hpp"
#include "usv/control/angles.hpp"
#include "usv/control/geodesy.hpp"
#include "usv/control/horizons.hpp"
#include "usv/fw/autopilot.hpp"
#include "usv/hal/loopback_bus.hpp"
#include "usv/hal/manual_clock.hpp"
#include "usv/n2k/fast_packet.hpp"
#include "usv/n2k/messages.hpp"
#include "usv/n2k/proprietary.hpp"

namespace {

using namespace usv;

// A class A position report (129038) from the transponder: the payload as canboat's PGN
// database lays it out (28 bytes; the same layout as the autopilot tests' ais_frames.hpp,
// which AisFrames.RoundTrip checks against the decoder), in fast-packet frames. The rig
// checks that the table holds every target it sent, so a layout error fails the run.
void send_class_a(hal::LoopbackBus& bus, std::uint8_t source, std::uint8_t seq, std::uint32_t mmsi,
                  const control::GeodeticPoint& g, double cog_rad, double sog_mps) {
  std::array<std::uint8_t, 28> d{};
  const auto put = [&d](std::size_t at, std::uint64_t v, int bytes) {
    for (int i = 0; i < bytes; ++i)
      d[at + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(v >> (8 * i));
  };
  const auto fixed = [](double v) {
    return static_cast<std::uint32_t>(static_cast<std::int32_t>(std::lround(v)));
  };
  d[0] = 1;  // message 1, not repeated
  put(1, mmsi, 4);
  put(5, fixed(control::rad_to_deg(g.lon_rad) * 1e7), 4);
  put(9, fixed(control::rad_to_deg(g.lat_rad) * 1e7), 4);
  d[13] = static_cast<std::uint8_t>(60u << 2);  // accuracy 0, RAIM 0, time stamp n/a
  put(14, static_cast<std::uint64_t>(std::lround(cog_rad * 1e4)), 2);
  put(16, static_cast<std::uint64_t>(std::lround(sog_mps * 100.0)), 2);
  put(21, static_cast<std::uint64_t>(std::lround(cog_rad * 1e4)), 2);  // heading = COG
  put(23, 0x7FFFu, 2);                                                 // rate of turn not available
  d[26] = 0xFF;                                                        // reserved
  std::array<hal::CanFrame, n2k::kFastPacketMaxFrames> frames{};
  std::size_t n = 0;
  if (n2k::split_fast_packet(n2k::pgn::kAisClassAPosition, 4, source, n2k::kGlobalAddress, seq,
                             d.data(), d.size(), frames.data(), frames.size(),
                             n) != n2k::EncodeStatus::kOk) {
    std::fprintf(stderr, "usv_fw_tick_bench: 129038 did not split\n");
    std::abort();
  }
  for (std::size_t i = 0; i < n; ++i) (void)bus.send(frames[i]);
}

struct Rig {
  Rig(int np, int nc, int obstacles, int ais = 0)
      : net(clock), ap_bus(net, 1024), peer(net, 4096), ais_targets(ais) {
    fw::ConfigError err;
    board = std::make_unique<fw::BoardConfig>();
    mission = std::make_unique<fw::MissionConfig>();
    if (fw::load_board(USV_SOURCE_DIR "/boards/host-sim/board.toml", *board, err) !=
            fw::ConfigStatus::kOk ||
        fw::load_mission(USV_SOURCE_DIR "/boards/host-sim/mission.toml", *mission, err) !=
            fw::ConfigStatus::kOk) {
      std::fprintf(stderr, "%s\n", err.message.c_str());
      std::abort();
    }
    mission->controller.Np = np;
    mission->controller.Nc = nc;
    if (np == 10) {
      // The paper's horizons with the paper's scenario-2 weights: the project's default
      // tuning is not closed-loop stable at 10/10 above ~4 m/s, and start-up refuses it.
      mission->controller.q_r = mission->controller.q_psi = mission->controller.q_e = 200.0;
      mission->controller.R = 1.0;
    }
    // Obstacles staggered along both sides of the route ahead, 14 m to 53 m off: a few in
    // reach of the horizon at a time, the rest farther along the route (docs/performance.md
    // gives the cost when all of them are in reach and engaged).
    // Total = mission obstacles + the 2 detections the perception node sends every tick.
    const int from_mission = obstacles > 2 ? obstacles - 2 : 0;
    mission->obstacle_count = static_cast<std::size_t>(from_mission);
    for (int i = 0; i < from_mission; ++i) {
      fw::MissionObstacle& o = mission->obstacles[static_cast<std::size_t>(i)];
      const double along = 14.0 + 3.0 * i, side = (i % 2 ? 1.0 : -1.0) * (6.0 + 0.5 * i);
      o.x_m = along / std::sqrt(2.0) + side / std::sqrt(2.0);
      o.y_m = along / std::sqrt(2.0) - side / std::sqrt(2.0);
      o.diameter_m = 2.0;
      o.safety_factor = 8.0;
      o.eta = 10.0;
      o.xi = 0.001;
    }
    cfg.manufacturer_code = board->proprietary_manufacturer_code;
    (void)control::make_datum(control::deg_to_rad(mission->datum_lat_deg),
                              control::deg_to_rad(mission->datum_lon_deg), 0.0, datum);
    ap = std::make_unique<fw::Autopilot>(*board, *mission, ap_bus, log);
    char why[256];
    if (ap->init(why, sizeof why) != fw::AutopilotStatus::kOk) {
      std::fprintf(stderr, "init: %s\n", why);
      std::abort();
    }
    clock.set_us(1000000);
    ap->start(clock.now_us());
    for (int t = 0; t < ais_targets; ++t) send_ais(t);
    inject();
    n2k::AutopilotCommand c;
    c.command = n2k::AutopilotCommandKind::kTrack;
    c.sequence = 1;
    hal::CanFrame f;
    (void)n2k::encode(c, cfg, board->sources.command.address[0], f);
    (void)peer.send(f);
    step();
  }

  // Target t: on a ring of 150-400 m around the route's middle, heading across it at
  // 2-6 m/s, so some close on us and are ranked above the others.
  void send_ais(int t) {
    const double a = 2.39996 * t, r = 150.0 + 4.0 * (t % 64);
    control::GeodeticPoint g;
    (void)control::local_to_geodetic(datum, 45.0 + r * std::sin(a), 45.0 + r * std::cos(a), g);
    send_class_a(peer, board->sources.ais.address[0], static_cast<std::uint8_t>(ais_seq++ & 7),
                 static_cast<std::uint32_t>(211000000 + t), g,
                 control::wrap_two_pi(a + control::deg_to_rad(180.0 + 20.0 * (t % 5))),
                 2.0 + 0.5 * (t % 9));
  }

  void inject() {
    if (ais_targets > 0) send_ais(ais_next++ % ais_targets);
    hal::CanFrame f;
    n2k::VesselHeading h;
    h.heading_rad = heading;
    h.reference = n2k::DirectionReference::kTrue;
    (void)n2k::encode(h, board->sources.heading.address[0], f);
    (void)peer.send(f);
    n2k::RateOfTurn r;
    r.rate_radps = rate;
    (void)n2k::encode(r, board->sources.rate_of_turn.address[0], f);
    (void)peer.send(f);
    control::GeodeticPoint g;
    (void)control::local_to_geodetic(datum, x, y, g);
    n2k::PositionRapid p;
    p.latitude_deg = control::rad_to_deg(g.lat_rad);
    p.longitude_deg = control::rad_to_deg(g.lon_rad);
    (void)n2k::encode(p, board->sources.position.address[0], f);
    (void)peer.send(f);
    n2k::CogSogRapid cs;
    cs.cog_rad = heading;
    cs.sog_mps = 2.0;
    cs.cog_reference = n2k::DirectionReference::kTrue;
    (void)n2k::encode(cs, board->sources.cog_sog.address[0], f);
    (void)peer.send(f);
    n2k::Rudder rd;
    rd.instance = 0;
    rd.direction_order = n2k::RudderDirectionOrder::kNoOrder;
    rd.position_rad = rudder;
    (void)n2k::encode(rd, board->sources.rudder.address[0], f);
    (void)peer.send(f);
    for (std::uint8_t id = 0; id < 2; ++id) {
      n2k::ObstacleDetection o;
      o.obstacle_id = id;
      o.range_m = 40.0 + 10.0 * id;
      o.bearing_rad = control::deg_to_rad(id ? 60.0 : 30.0);
      o.radius_m = 1.0;
      (void)n2k::encode(o, cfg, board->sources.perception.address[0], f);
      (void)peer.send(f);
    }
  }

  // Vessel motion between ticks (first-order Nomoto) and the autopilot's outputs read.
  void step() {
    const double K = board->vessel_K_per_s, T = board->vessel_T_s;
    for (int i = 0; i < 8; ++i) {
      rudder += std::clamp(order - rudder, -0.007, 0.007);
      rate += 0.01 * (K * rudder - rate) / T;
      heading = control::wrap_two_pi(heading + 0.01 * rate);
      x += 0.02 * std::sin(heading);
      y += 0.02 * std::cos(heading);
    }
    // Restart from the beginning of the route now and then: keeps the obstacles ahead.
    if (x + y > 90.0) {
      x = -3.0;
      y = 3.0;
      heading = control::deg_to_rad(45.0);
    }
    hal::CanFrame f;
    n2k::DecodeDiagnostics d;
    while (peer.receive(f) == hal::CanStatus::kOk) {
      n2k::Rudder r;
      if (n2k::parse_id(f.id).pgn == n2k::pgn::kRudder &&
          n2k::decode(f, r, d) == n2k::DecodeStatus::kOk && r.angle_order_rad) {
        order = *r.angle_order_rad;
      }
    }
  }

  hal::ManualClock clock;
  hal::LoopbackNetwork net;
  hal::LoopbackBus ap_bus;
  hal::LoopbackBus peer;
  fw::NullLogger log;
  std::unique_ptr<fw::BoardConfig> board;
  std::unique_ptr<fw::MissionConfig> mission;
  std::unique_ptr<fw::Autopilot> ap;
  n2k::ProprietaryConfig cfg;
  control::GeodeticDatum datum;
  double x = -3.0, y = 3.0, heading = control::deg_to_rad(45.0), rate = 0, rudder = 0, order = 0;
  int ais_targets = 0, ais_next = 0, ais_seq = 0;
};

void BM_WholeTick(benchmark::State& state) {
  Rig rig(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)),
          static_cast<int>(state.range(2)));
  std::vector<double> us, cpu_us;
  us.reserve(1 << 20);
  cpu_us.reserve(1 << 20);
  const auto thread_cpu_s = [] {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
  };
  std::uint64_t allocs = 0, allocs_max = 0, ticks = 0;
  for (auto _ : state) {
    rig.inject();
    rig.clock.advance_us(80000);
    const double c0 = thread_cpu_s();
    const auto t0 = std::chrono::steady_clock::now();
    const test::AllocScope heap;
    rig.ap->run_tick(rig.clock.now_us());
    const std::uint64_t a = heap.allocations();
    const auto t1 = std::chrono::steady_clock::now();
    const double c1 = thread_cpu_s();
    allocs += a;
    allocs_max = std::max(allocs_max, a);
    ++ticks;
    const double dt = std::chrono::duration<double>(t1 - t0).count();
    state.SetIterationTime(dt);
    if (us.size() < us.capacity()) {
      us.push_back(dt * 1e6);
      cpu_us.push_back((c1 - c0) * 1e6);
    }
    rig.step();
  }
  if (us.empty()) return;
  // Where the worst tick fell: the first ticks include the engage (TRACK command) and a
  // cold solve; later maxima on a shared host are mostly preemption (compare cpu_*).
  const auto worst = std::max_element(us.begin(), us.end());
  state.counters["max_at_tick"] = static_cast<double>(worst - us.begin());
  constexpr std::size_t kWarmup = 10;
  if (us.size() > kWarmup) {
    state.counters["max_us_after_10"] = *std::max_element(us.begin() + kWarmup, us.end());
    state.counters["cpu_max_us_after_10"] =
        *std::max_element(cpu_us.begin() + kWarmup, cpu_us.end());
  }
  std::sort(us.begin(), us.end());
  state.counters["median_us"] = us[us.size() / 2];
  state.counters["p99_us"] =
      us[static_cast<std::size_t>(0.99 * static_cast<double>(us.size() - 1))];
  state.counters["max_us"] = us.back();
  // Thread CPU time per tick (excludes time the OS gave to other processes; includes the
  // two clock_gettime calls, ~0.3 us): the worst case of the code itself on a loaded host.
  std::sort(cpu_us.begin(), cpu_us.end());
  state.counters["cpu_median_us"] = cpu_us[cpu_us.size() / 2];
  state.counters["cpu_p99_us"] =
      cpu_us[static_cast<std::size_t>(0.99 * static_cast<double>(cpu_us.size() - 1))];
  state.counters["cpu_max_us"] = cpu_us.back();
  state.counters["allocs_per_tick"] = static_cast<double>(allocs) / static_cast<double>(ticks);
  state.counters["allocs_max_tick"] = static_cast<double>(allocs_max);
  state.counters["mode_track"] = rig.ap->mode() == fw::Mode::kTrack ? 1 : 0;
  state.counters["obstacles_in"] = rig.ap->last_tick().obstacles;
  state.counters["fallbacks"] = static_cast<double>(rig.ap->diagnostics().solver_fallbacks);
}

// The firmware's default horizons, from the same member initialisers the mission loader
// uses, so the bench follows a change of the default.
const int kDefaultNp = fw::ControllerConfig{}.Np;
const int kDefaultNc = fw::ControllerConfig{}.Nc;

BENCHMARK(BM_WholeTick)
    ->ArgNames({"Np", "Nc", "obst"})
    ->Args({kDefaultNp, kDefaultNc, 2})
    ->Args({kDefaultNp, kDefaultNc, 16})
    ->Args({10, 10, 2})
    ->Args({10, 10, 16})
    ->UseManualTime()
    ->Unit(benchmark::kMicrosecond);

// --ticks mode (for callgrind): N whole ticks, nothing else timed or printed per tick.
int run_ticks(int n, int np, int nc, int obstacles, int ais, bool per_tick_dumps) {
  Rig rig(np, nc, obstacles, ais);
  std::uint64_t allocs = 0;
  for (int i = 0; i < n; ++i) {
    rig.inject();
    rig.clock.advance_us(80000);
    const test::AllocScope heap;
    rig.ap->run_tick(rig.clock.now_us());
    allocs += heap.allocations();
    // Under callgrind: one profile dump per tick, so each tick's own count is known
    // (scripts/callgrind-tick.sh takes the maximum).
    if (per_tick_dumps) USV_TICK_DUMP();
    rig.step();
  }
  const std::size_t in_table = rig.ap->traffic().table().size();
  std::printf(
      "ticks=%d Np=%d Nc=%d obstacles=%u ais_targets=%zu ais_chosen=%zu mode_track=%d allocs=%llu "
      "fallbacks=%llu\n",
      n, np, nc, static_cast<unsigned>(rig.ap->last_tick().obstacles), in_table,
      rig.ap->traffic().count(), rig.ap->mode() == fw::Mode::kTrack ? 1 : 0,
      static_cast<unsigned long long>(allocs),
      static_cast<unsigned long long>(rig.ap->diagnostics().solver_fallbacks));
  if (ais > 0 && in_table != static_cast<std::size_t>(ais)) {
    std::fprintf(stderr, "usv_fw_tick_bench: %zu of %d AIS targets in the table\n", in_table, ais);
    return 1;
  }
  return allocs == 0 ? 0 : 1;
}

bool int_flag(const char* arg, const char* name, int& out) {
  const std::string a(arg), prefix = std::string("--") + name + "=";
  if (a.compare(0, prefix.size(), prefix) != 0) return false;
  out = std::atoi(a.c_str() + prefix.size());
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  int ticks = 0, np = kDefaultNp, nc = kDefaultNc, obst = 16, ais = 0, dumps = 0;
  for (int i = 1; i < argc; ++i) {
    (void)(int_flag(argv[i], "ticks", ticks) || int_flag(argv[i], "np", np) ||
           int_flag(argv[i], "nc", nc) || int_flag(argv[i], "obst", obst) ||
           int_flag(argv[i], "ais", ais) || int_flag(argv[i], "dump-per-tick", dumps));
  }
  {
    // The counter must see this allocation, or a zero below would prove nothing.
    const test::AllocScope probe;
    auto* p = new int(1);
    benchmark::DoNotOptimize(p);
    delete p;
    if (probe.allocations() == 0) {
      std::fprintf(stderr, "usv_fw_tick_bench: the allocation counter is not active\n");
      return 1;
    }
  }
  if (ticks > 0) return run_ticks(ticks, np, nc, obst, ais, dumps != 0);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
