#include "usv/fw/identify_mode.hpp"

#include <cmath>
#include <cstddef>

#include "usv/control/angles.hpp"
#include "usv/fw/alarms.hpp"

namespace usv::fw {

double IdentifyMode::clearance_m(const control::NavInput& nav, double x_m,
                                 double y_m) const noexcept {
  double margin = 1.0e300;
  for (int i = 0; i < nav.obstacle_count; ++i) {
    const control::Obstacle& o = nav.obstacles[static_cast<std::size_t>(i)];
    const double a = static_cast<double>(o.radius_m);
    const double edge =
        std::hypot(static_cast<double>(o.x_m) - x_m, static_cast<double>(o.y_m) - y_m) - a;
    const double safety =
        std::fmax(static_cast<double>(o.lambda0) * a, board_.identify_clearance_m);
    margin = std::fmin(margin, edge - safety);
  }
  return margin;
}

double IdentifyMode::conditions(std::uint64_t now_us, const SensorInputs& in, double clearance_m,
                                std::uint32_t alarm_bits, EngageConditions& cond) const noexcept {
  const SensorValues& v = in.values();
  cond.rudder_feedback_ok = in.fresh(SensorRole::kRudder, now_us);
  cond.speed_ok =
      in.fresh(SensorRole::kCogSog, now_us) && v.sog_mps >= board_.identify_min_speed_mps;
  cond.open_water = clearance_m >= 0.0;
  cond.no_alarm = alarm_bits == 0;
  return v.heading_rad;
}

void IdentifyMode::commanded(const ModeChange& ch, std::uint64_t now_us,
                             double heading_rad) noexcept {
  if (ch.changed() && ch.to == Mode::kIdentify) manoeuvre_.start(now_us, heading_rad);
  if (ch.refused()) count_refusal(ch.reason);
  copy_counters();
}

void IdentifyMode::left(std::uint64_t now_us) noexcept {
  if (!manoeuvre_.running()) return;
  manoeuvre_.cancel(now_us);
  report(now_us);
  copy_counters();
}

IdentifyStep IdentifyMode::step(std::uint64_t now_us, const SensorInputs& in,
                                std::uint32_t alarm_bits, double clearance_m) noexcept {
  IdentifyInput x;
  const SensorValues& v = in.values();
  x.heading_rad = v.heading_rad;
  x.rate_radps = v.rate_radps;
  x.rudder_fb_rad = v.rudder_fb_rad;
  x.speed_mps = v.sog_mps;
  x.heading_fresh = in.fresh(SensorRole::kHeading, now_us);
  x.rate_fresh = in.fresh(SensorRole::kRateOfTurn, now_us);
  x.rudder_fresh = in.fresh(SensorRole::kRudder, now_us);
  x.speed_fresh = in.fresh(SensorRole::kCogSog, now_us);
  x.alarm_bits = alarm_bits;
  x.clearance_m = clearance_m;
  const IdentifyStep st = manoeuvre_.step(now_us, x);
  if (st.ended) report(now_us);
  copy_counters();
  return st;
}

void IdentifyMode::report(std::uint64_t now_us) noexcept {
  const IdentifyResult& r = manoeuvre_.result();
  const control::NomotoFit& f = r.fit;
  constexpr double kDeg = 180.0 / control::kPi;
  if (r.outcome == IdentifyOutcome::kIdentified) {
    log_event(log_, now_us,
              "identify: K=%.4f/s T=%.3fs offset=%+.2fdeg speed=%.2fm/s residual=%.3fdeg/s "
              "rel_std=%.3f (%d reversals, %.1f s)",
              f.K_per_s, f.T_s, f.rudder_offset_rad * kDeg, r.speed_mps, f.residual_rms_degps,
              f.rel_std, r.reversals, r.duration_s);
    char table[1024];
    (void)identified_vessel_table(r, board_.nominal_speed_mps, table, sizeof table);
    log_.identified(table);
  } else if (r.outcome == IdentifyOutcome::kAlarm) {
    log_event(log_, now_us, "identify aborted: alarm %s (%d reversals, %.1f s)",
              r.alarm >= 0 ? to_string(static_cast<Alarm>(r.alarm)) : "?", r.reversals,
              r.duration_s);
  } else if (r.outcome == IdentifyOutcome::kPoorFit && r.fitted) {
    log_event(log_, now_us,
              "identify aborted: poor-fit: %s (K=%.4f/s T=%.3fs residual=%.3fdeg/s rel_std=%.3f "
              "never used)",
              r.detail, f.K_per_s, f.T_s, f.residual_rms_degps, f.rel_std);
  } else {
    log_event(log_, now_us, "identify aborted: %s (%d reversals, %.1f s)", to_string(r.outcome),
              r.reversals, r.duration_s);
  }
  publisher_.identify_result(r, now_us);
}

void IdentifyMode::count_refusal(ModeReason reason) noexcept {
  switch (reason) {
    case ModeReason::kRefusedNoHeading:
      ++diag_.identify_refused_no_heading;
      break;
    case ModeReason::kRefusedNoRudderFeedback:
      ++diag_.identify_refused_no_rudder_feedback;
      break;
    case ModeReason::kRefusedTooSlow:
      ++diag_.identify_refused_too_slow;
      break;
    case ModeReason::kRefusedNotOpenWater:
      ++diag_.identify_refused_not_open_water;
      break;
    case ModeReason::kRefusedAlarm:
      ++diag_.identify_refused_alarm;
      break;
    default:
      ++diag_.identify_refused_other;
      break;
  }
}

void IdentifyMode::copy_counters() noexcept {
  const IdentifyDiagnostics& m = manoeuvre_.diagnostics();
  const auto ended = [&m](IdentifyOutcome o) { return m.ended[static_cast<std::size_t>(o)]; };
  diag_.identify_started = m.started;
  diag_.identify_identified = ended(IdentifyOutcome::kIdentified);
  diag_.identify_aborted_alarm = ended(IdentifyOutcome::kAlarm);
  diag_.identify_aborted_sensor_lost = ended(IdentifyOutcome::kSensorLost);
  diag_.identify_aborted_obstacle = ended(IdentifyOutcome::kObstacle);
  diag_.identify_aborted_too_slow = ended(IdentifyOutcome::kTooSlow);
  diag_.identify_aborted_duration = ended(IdentifyOutcome::kDurationExceeded);
  diag_.identify_aborted_poor_fit = ended(IdentifyOutcome::kPoorFit);
  diag_.identify_cancelled = ended(IdentifyOutcome::kCancelled);
  diag_.identify_chain_breaks = m.chain_breaks;
}

}  // namespace usv::fw
