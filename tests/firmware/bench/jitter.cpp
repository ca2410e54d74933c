// usv-fw-jitter: the real-time runner (run_realtime: absolute deadlines on CLOCK_MONOTONIC,
// TickScheduler) driving the real Autopilot in HEADING_HOLD for a given time, with the
// boat's sensors played into an in-process loopback bus after each tick (so the loop does
// its full work without needing a kernel CAN bus). Prints the tick-start jitter
// percentiles, overruns, skipped ticks and the worst compute time.
//
// usage: usv-fw-jitter [SECONDS] [RT_PRIORITY]   (defaults 60, 0 = normal scheduling)
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>

#include "usv/control/angles.hpp"
#include "usv/fw/autopilot.hpp"
#include "usv/fw/platform.hpp"
#include "usv/fw/runners.hpp"
#include "usv/hal/loopback_bus.hpp"
#include "usv/hal/posix_clock.hpp"
#include "usv/n2k/messages.hpp"
#include "usv/n2k/proprietary.hpp"

namespace {

using namespace usv;

// After each tick: read the autopilot's rudder order, move the boat, send its sensors.
class SensorPlayer final : public fw::TickObserver {
 public:
  SensorPlayer(const fw::BoardConfig& b, hal::LoopbackBus& peer) : b_(b), peer_(peer) {}
  void after_tick(const fw::Autopilot&, const fw::TickStart&) noexcept override {
    hal::CanFrame f;
    n2k::DecodeDiagnostics d;
    while (peer_.receive(f) == hal::CanStatus::kOk) {
      n2k::Rudder r;
      if (n2k::parse_id(f.id).pgn == n2k::pgn::kRudder &&
          n2k::decode(f, r, d) == n2k::DecodeStatus::kOk && r.angle_order_rad) {
        order_ = *r.angle_order_rad;
      }
    }
    rate_ += 0.08 * (b_.vessel_K_per_s * order_ - rate_) / b_.vessel_T_s;
    heading_ = control::wrap_two_pi(heading_ + 0.08 * rate_);
    n2k::VesselHeading h;
    h.heading_rad = heading_;
    h.reference = n2k::DirectionReference::kTrue;
    if (n2k::encode(h, b_.sources.heading.address[0], f) == n2k::EncodeStatus::kOk)
      (void)peer_.send(f);
    n2k::RateOfTurn rt;
    rt.rate_radps = rate_;
    if (n2k::encode(rt, b_.sources.rate_of_turn.address[0], f) == n2k::EncodeStatus::kOk)
      (void)peer_.send(f);
    n2k::CogSogRapid c;
    c.cog_rad = heading_;
    c.sog_mps = 2.0;
    c.cog_reference = n2k::DirectionReference::kTrue;
    if (n2k::encode(c, b_.sources.cog_sog.address[0], f) == n2k::EncodeStatus::kOk)
      (void)peer_.send(f);
    if (!engaged_) {
      n2k::AutopilotCommand cmd;
      cmd.command = n2k::AutopilotCommandKind::kHeadingHold;
      cmd.sequence = 1;
      cmd.heading_rad = 1.0;
      n2k::ProprietaryConfig cfg;
      cfg.manufacturer_code = b_.proprietary_manufacturer_code;
      if (n2k::encode(cmd, cfg, b_.sources.command.address[0], f) == n2k::EncodeStatus::kOk) {
        (void)peer_.send(f);
      }
      engaged_ = true;
    }
  }

 private:
  const fw::BoardConfig& b_;
  hal::LoopbackBus& peer_;
  double heading_ = 0.3, rate_ = 0, order_ = 0;
  bool engaged_ = false;
};

}  // namespace

int main(int argc, char** argv) {
  const double seconds = argc > 1 ? std::atof(argv[1]) : 60.0;
  const int prio = argc > 2 ? std::atoi(argv[2]) : 0;
  auto board = std::make_unique<fw::BoardConfig>();
  auto mission = std::make_unique<fw::MissionConfig>();
  fw::ConfigError err;
  if (fw::load_board(USV_SOURCE_DIR "/boards/host-sim/board.toml", *board, err) !=
          fw::ConfigStatus::kOk ||
      fw::load_mission(USV_SOURCE_DIR "/boards/host-sim/mission.toml", *mission, err) !=
          fw::ConfigStatus::kOk) {
    std::fprintf(stderr, "%s\n", err.message.c_str());
    return 1;
  }
  hal::PosixMonotonicClock clock;
  hal::LoopbackNetwork net(clock);
  hal::LoopbackBus ap_bus(net, 1024), peer(net, 1024);
  fw::platform::StderrLogger log;
  fw::Autopilot ap(*board, *mission, ap_bus, log);
  char why[256];
  if (ap.init(why, sizeof why) != fw::AutopilotStatus::kOk) {
    std::fprintf(stderr, "init: %s\n", why);
    return 1;
  }
  fw::platform::enter_realtime(prio, log);
  (void)fw::platform::install_stop_handlers();
  SensorPlayer player(*board, peer);
  fw::RunLimits lim;
  lim.max_ticks = static_cast<std::uint64_t>(seconds / 0.08);
  const fw::RunSummary s = fw::run_realtime(ap, clock, fw::platform::g_stop, &player, lim);
  std::printf(
      "ticks=%llu overruns=%llu skipped=%llu controller_calls=%llu\n"
      "tick-start lateness us: p50=%llu p90=%llu p99=%llu p99.9=%llu max=%llu\n"
      "worst compute us: %llu\n",
      static_cast<unsigned long long>(s.stats.ticks),
      static_cast<unsigned long long>(s.stats.overruns),
      static_cast<unsigned long long>(s.stats.skipped_ticks),
      static_cast<unsigned long long>(ap.diagnostics().controller_calls),
      static_cast<unsigned long long>(s.late_p50_us),
      static_cast<unsigned long long>(s.late_p90_us),
      static_cast<unsigned long long>(s.late_p99_us),
      static_cast<unsigned long long>(s.late_p999_us),
      static_cast<unsigned long long>(s.stats.max_late_us),
      static_cast<unsigned long long>(s.stats.max_compute_us));
  // A measurement, not a pass/fail check: on a shared host skipped ticks are reported, and
  // the ctest smoke run only proves the real-time loop runs.
  return s.stats.ticks == lim.max_ticks ? 0 : 3;
}
