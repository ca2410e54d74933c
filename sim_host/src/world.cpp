#include "usv/sim/world.hpp"

#include <cmath>
#include <limits>

#include "usv/control/angles.hpp"
#include "usv/sim/path.hpp"
#include "usv/sim/traffic.hpp"

namespace usv::sim {

namespace {
RudderParams rudder_params(const VesselSpec& v) {
  RudderParams p;
  p.limit_rad = v.rudder_limit_rad;
  p.rate_radps = v.rudder_rate_radps;
  p.deadband_rad = v.rudder_deadband_rad;
  return p;
}
}  // namespace

World::World(const Scenario& scenario, std::uint64_t step_us)
    : sc_(scenario),
      plant_(make_plant_params(scenario.vessel.model, scenario.vessel.K_per_s, scenario.vessel.T_s,
                               scenario.vessel.speed_mps, scenario.vessel.length_m)),
      servo_(rudder_params(scenario.vessel)),
      step_us_(step_us),
      // Independent streams: enabling one noise source never changes another's samples.
      rng_wave_(scenario.seed, 1),
      rng_heading_(scenario.seed, 2),
      rng_rate_(scenario.seed, 3),
      rng_position_(scenario.seed, 4),
      rng_velocity_(scenario.seed, 5),
      min_clearance_m_(std::numeric_limits<double>::infinity()),
      traffic_min_clearance_m_(scenario.traffic.size(), std::numeric_limits<double>::infinity()) {
  plant_.rudder_offset_rad = sc_.vessel.rudder_offset_rad;
  x_ = initial_state(plant_, sc_.start.x_m, sc_.start.y_m, sc_.start.heading_rad,
                     sc_.start.yaw_rate_radps);
  const EnvironmentSpec& e = sc_.environment;
  current_e_mps_ = e.current_mps * std::sin(e.current_to_rad);
  current_n_mps_ = e.current_mps * std::cos(e.current_to_rad);
  // Ornstein-Uhlenbeck moment w (rad/s, K-delta units) filtered by the yaw dynamics 1/(Ts+1):
  // var(r) = var(w) tau / (tau + T), so sigma_w = sigma_r sqrt((tau + T) / tau) makes the
  // rudder-fixed RMS yaw rate equal the scenario's wave_yaw_rate_dps (first-order model).
  const double tau = e.wave_correlation_s;
  wave_sigma_ = e.wave_yaw_rate_radps * std::sqrt((tau + sc_.vessel.T_s) / tau);
  const double dt_s = static_cast<double>(step_us_) * 1e-6;
  wave_a_ = std::exp(-dt_s / tau);
  if (wave_sigma_ > 0.0) wave_ = wave_sigma_ * rng_wave_.normal();
  latency_steps_ = static_cast<std::size_t>(std::llround(e.sensor_latency_s / dt_s));
  history_.push_back(Sample{x_, 0.0});
  update_clearance();
}

bool World::fault_active_at(FaultKind k, std::uint64_t t_us) const noexcept {
  const double t = static_cast<double>(t_us) * 1e-6;
  for (const FaultSpec& f : sc_.faults) {
    if (f.kind == k && t >= f.start_s - 1e-9 && t < f.end_s - 1e-9) return true;
  }
  return false;
}

bool World::fault_active(FaultKind k) const noexcept { return fault_active_at(k, now_us_); }

double World::heading_rad() const noexcept { return control::wrap_two_pi(x_[kPsi]); }

void World::obstacle_position(std::size_t i, double& x_m, double& y_m) const noexcept {
  const ObstacleSpec& o = sc_.obstacles[i];
  x_m = o.x_m + o.vx_mps * now_s();
  y_m = o.y_m + o.vy_mps * now_s();
}

void World::update_clearance() noexcept {
  for (const ObstacleSpec& o : sc_.obstacles) {
    const double c = obstacle_clearance_m(o, now_s(), x_[kX], x_[kY]);
    if (c < min_clearance_m_) min_clearance_m_ = c;
  }
  for (std::size_t i = 0; i < sc_.traffic.size(); ++i) {
    const TrafficSpec& v = sc_.traffic[i];
    const double c = traffic_clearance_m(v, traffic_state(v, now_s()), x_[kX], x_[kY]);
    if (c < traffic_min_clearance_m_[i]) traffic_min_clearance_m_[i] = c;
  }
}

void World::step() {
  const double dt_s = static_cast<double>(step_us_) * 1e-6;
  servo_.set_jammed(fault_active(FaultKind::kRudderJam));
  servo_.step(order_rad_, dt_s);
  PlantInput u;
  u.rudder_rad = servo_.angle_rad();
  u.rudder_rate_radps = servo_.rate_radps();
  u.current_east_mps = current_e_mps_;
  u.current_north_mps = current_n_mps_;
  u.yaw_disturbance_radps = wave_;
  x_ = plant_step(plant_, x_, u, dt_s);
  if (wave_sigma_ > 0.0) {
    wave_ = wave_a_ * wave_ + wave_sigma_ * std::sqrt(1.0 - wave_a_ * wave_a_) * rng_wave_.normal();
  }
  now_us_ += step_us_;
  history_.push_back(Sample{x_, servo_.angle_rad()});
  while (history_.size() > latency_steps_ + 1) history_.pop_front();
  update_clearance();
}

const World::Sample& World::delayed() const noexcept { return history_.front(); }

Measurements World::measure() {
  const EnvironmentSpec& e = sc_.environment;
  const Sample& s = delayed();
  Measurements m;
  // Noise is drawn whether or not the sensor is enabled, so a fault window never shifts
  // the noise sequence of the rest of the run.
  const double hn = rng_heading_.normal() * e.heading_noise_rad;
  const double rn = rng_rate_.normal() * e.rate_noise_radps;
  const double pe = rng_position_.normal() * e.position_noise_m;
  const double pn = rng_position_.normal() * e.position_noise_m;
  const double ve = rng_velocity_.normal() * e.velocity_noise_mps;
  const double vn = rng_velocity_.normal() * e.velocity_noise_mps;
  m.heading_rad = control::wrap_two_pi(s.x[kPsi] + hn);
  m.yaw_rate_radps = s.x[kR] + rn;
  m.x_m = s.x[kX] + pe;
  m.y_m = s.x[kY] + pn;
  PlantInput u;
  u.current_east_mps = current_e_mps_;
  u.current_north_mps = current_n_mps_;
  const PlantState d = plant_derivative(plant_, s.x, u);
  // Without the noise the velocity is the plant's as it is (adding a zero would turn a -0
  // east component into +0 and move COG from 2 pi to 0 heading north).
  const bool vnoise = e.velocity_noise_mps > 0.0;
  const double v_east = vnoise ? d[kX] + ve : d[kX];
  const double v_north = vnoise ? d[kY] + vn : d[kY];
  m.sog_mps = std::hypot(v_east, v_north);
  m.cog_rad = control::wrap_two_pi(std::atan2(v_east, v_north));
  m.rudder_rad = servo_.angle_rad();

  const bool hf = fault_active(FaultKind::kHeadingFreeze);
  if (hf && !heading_frozen_) frozen_.heading_rad = m.heading_rad;
  heading_frozen_ = hf;
  if (hf) m.heading_rad = frozen_.heading_rad;
  const bool rf = fault_active(FaultKind::kRateFreeze);
  if (rf && !rate_frozen_) frozen_.yaw_rate_radps = m.yaw_rate_radps;
  rate_frozen_ = rf;
  if (rf) m.yaw_rate_radps = frozen_.yaw_rate_radps;
  const bool pf = fault_active(FaultKind::kPositionFreeze);
  if (pf && !position_frozen_) {
    frozen_.x_m = m.x_m;
    frozen_.y_m = m.y_m;
  }
  position_frozen_ = pf;
  if (pf) {
    m.x_m = frozen_.x_m;
    m.y_m = frozen_.y_m;
  }
  m.heading_ok = !fault_active(FaultKind::kHeadingStop);
  m.rate_ok = !fault_active(FaultKind::kRateStop);
  m.position_ok = !fault_active(FaultKind::kPositionStop);
  m.cogsog_ok = !fault_active(FaultKind::kCogSogStop);
  m.rudder_ok = !fault_active(FaultKind::kRudderFeedbackStop);
  m.obstacles_ok = !fault_active(FaultKind::kObstacleSensorStop);
  return m;
}

}  // namespace usv::sim
