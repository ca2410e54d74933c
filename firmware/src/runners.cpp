#include "usv/fw/runners.hpp"

#include <cmath>

#include "usv/control/angles.hpp"

namespace usv::fw {

RunSummary run_realtime(Autopilot& ap, hal::MonotonicClock& clock,
                        const volatile std::sig_atomic_t& stop, TickObserver* observer,
                        const RunLimits& limits) noexcept {
  RunSummary out;
  const std::uint64_t start = clock.now_us();
  ap.start(start);
  TickScheduler sched(start + kTickPeriodUs, kTickPeriodUs);
  while (stop == 0) {
    if (limits.max_ticks != 0 && sched.stats().ticks >= limits.max_ticks) break;
    clock.sleep_until_us(sched.next_due_us());
    if (stop != 0) break;
    const TickStart t = sched.begin(clock.now_us());
    ap.run_tick(t.now_us);
    (void)sched.end(clock.now_us());
    ap.note_tick_timing(sched.stats());
    if (observer != nullptr) observer->after_tick(ap, t);
  }
  ap.shutdown(clock.now_us());
  out.stats = sched.stats();
  out.late_p50_us = sched.lateness().percentile_us(0.5);
  out.late_p90_us = sched.lateness().percentile_us(0.9);
  out.late_p99_us = sched.lateness().percentile_us(0.99);
  out.late_p999_us = sched.lateness().percentile_us(0.999);
  return out;
}

namespace {

// The frames before the next clock frame, at the previous tick's time; then that clock
// frame, if it came.
bool lockstep_step(Autopilot& ap, LockstepBus& bus, std::uint64_t sim_now_us,
                   ClockMsg& clock) noexcept {
  ap.receive_frames(sim_now_us);
  return bus.take_clock(clock);
}

}  // namespace

RunSummary run_lockstep(Autopilot& ap, LockstepBus& bus, hal::MonotonicClock& clock,
                        const volatile std::sig_atomic_t& stop, TickObserver* observer,
                        const RunLimits& limits) noexcept {
  RunSummary out;
  std::uint64_t sim_now = 0;
  ap.start(sim_now);
  std::uint64_t last_clock_wall = clock.now_us();
  TickStats stats{};
  std::uint64_t expected_tick = 0;
  bool have_tick = false;
  while (stop == 0) {
    if (limits.max_ticks != 0 && stats.ticks >= limits.max_ticks) break;
    const hal::CanStatus w = bus.wait_readable(50000);
    if (w == hal::CanStatus::kDown || w == hal::CanStatus::kIoError) {
      // Keep the process alive while the interface is away; the bus recovers by itself.
      clock.sleep_until_us(clock.now_us() + 20000);
    }
    ClockMsg c;
    while (stop == 0 && lockstep_step(ap, bus, sim_now, c)) {
      const std::uint64_t begin = clock.now_us();
      if (have_tick && c.tick > expected_tick) stats.skipped_ticks += c.tick - expected_tick;
      expected_tick = c.tick + 1;
      have_tick = true;
      if (c.time_us >= sim_now) sim_now = c.time_us;
      ap.run_tick(sim_now);
      const std::uint64_t end = clock.now_us();
      ++stats.ticks;
      stats.last_compute_us = end - begin;
      if (stats.last_compute_us > stats.max_compute_us)
        stats.max_compute_us = stats.last_compute_us;
      // No overruns here: the simulator waits for every tick, so a tick's time on this host
      // (an emulated guest, a loaded machine) is no deadline missed on the water. Counted, it
      // would raise the overrun alarm and send a status when the host is slow, not when the
      // simulated run asks for one, and a run would differ from the same run in-process.
      ap.note_tick_timing(stats);
      TickStart t;
      t.index = c.tick;
      t.due_us = sim_now;
      t.now_us = sim_now;
      if (observer != nullptr) observer->after_tick(ap, t);
      last_clock_wall = end;
    }
    if (limits.lockstep_idle_timeout_us != 0 &&
        clock.now_us() - last_clock_wall > limits.lockstep_idle_timeout_us) {
      out.idle_timeout = true;
      break;
    }
  }
  ap.shutdown(sim_now);
  out.stats = stats;
  return out;
}

CsvWriter::~CsvWriter() { close(); }

const char* CsvWriter::header() noexcept {
  return "t_s,tick,mode,alarms,heading_deg,yaw_rate_degps,speed_mps,x_m,y_m,dead_reckoned,"
         "xte_m,heading_error_deg,heading_to_steer_deg,rudder_cmd_deg,rudder_feedback_deg,leg,"
         "obstacles,solver_iterations,steer_status,frames,late_us,compute_us,heading_ref,"
         "variation_deg,variation_source";
}

bool CsvWriter::open(const char* path) {
  close();
  f_ = std::fopen(path, "w");
  if (f_ == nullptr) return false;
  std::setvbuf(f_, buf_, _IOFBF, sizeof buf_);
  std::fprintf(f_, "%s\n", header());
  return true;
}

void CsvWriter::close() noexcept {
  if (f_ != nullptr) {
    std::fclose(f_);
    f_ = nullptr;
  }
}

void CsvWriter::after_tick(const Autopilot& ap, const TickStart& t) noexcept {
  write_row(ap, t, true);
}

void CsvWriter::write_row(const Autopilot& ap, const TickStart& t, bool with_timing) noexcept {
  if (f_ == nullptr) return;
  const TickRecord& r = ap.last_tick();
  const auto d = [](double rad) { return control::rad_to_deg(rad); };
  std::fprintf(f_,
               "%.6f,%llu,%s,0x%04x,%.4f,%.4f,%.3f,%.3f,%.3f,%d,%.4f,%.4f,%.4f,%.4f,%.4f,%u,%u,"
               "%u,%u,%u,",
               static_cast<double>(r.now_us) * 1e-6, static_cast<unsigned long long>(t.index),
               to_string(r.mode), r.alarms, d(r.heading_rad), d(r.yaw_rate_radps), r.speed_mps,
               r.x_m, r.y_m, r.position_dead_reckoned ? 1 : 0, r.xte_m, d(r.heading_error_rad),
               d(r.heading_to_steer_rad), d(r.rudder_cmd_rad), d(r.rudder_feedback_rad), r.leg,
               r.obstacles, r.iterations, static_cast<unsigned>(r.steer_status), r.frames);
  if (with_timing) {
    std::fprintf(f_, "%llu,%llu,", static_cast<unsigned long long>(t.late_us),
                 static_cast<unsigned long long>(ap.diagnostics().worst_compute_us));
  } else {
    std::fputs("0,0,", f_);
  }
  std::fprintf(f_, "%s,%.4f,%s\n",
               r.heading_reference_unknown ? "unknown"
               : r.heading_true            ? "true"
                                           : "magnetic",
               d(r.variation_rad), to_string(r.variation_source));
}

}  // namespace usv::fw
