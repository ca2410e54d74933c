#include "usv/fw/nav_estimate.hpp"

#include <cassert>
#include <cmath>
#include <cstdio>

#include "usv/control/angles.hpp"
#include "usv/fw/steering.hpp"

namespace usv::fw {

using control::Scalar;

bool NavEstimate::configure(const MissionConfig& mission, char* why, std::size_t why_len) noexcept {
  // The controller's model.
  const VesselModel vm = vessel_model(board_, mission);
  control::HeadingFilterParams hp =
      control::default_heading_filter_params(vm.K_per_s, vm.T_s, vm.Ts_s);
  hp.heading_sigma_rad = control::deg_to_rad(static_cast<Scalar>(board_.heading_noise_deg));
  hp.rate_sigma_radps = control::deg_to_rad(static_cast<Scalar>(board_.rate_noise_degps));
  if (heading_filter_.configure(hp) != control::HeadingFilterConfigStatus::kOk) {
    std::snprintf(why, why_len, "heading filter refused K=%g T=%g Ts=%g",
                  static_cast<double>(hp.K_per_s), static_cast<double>(hp.T_s),
                  static_cast<double>(hp.Ts_s));
    return false;
  }
  control::PositionFilterParams pp = control::default_position_filter_params(vm.Ts_s);
  pp.position_sigma_m = static_cast<Scalar>(board_.position_noise_m);
  if (!position_filter_.configure(pp)) {
    std::snprintf(why, why_len, "position filter refused Ts=%g", static_cast<double>(pp.Ts_s));
    return false;
  }
  return true;
}

void NavEstimate::advance(std::uint64_t now_us, const SensorInputs& in) noexcept {
  const SensorValues& v = in.values();
  const bool heading_ok = in.fresh(SensorRole::kHeading, now_us);
  const double dt_s = have_last_tick_ && now_us > last_tick_us_
                          ? static_cast<double>(now_us - last_tick_us_) * 1e-6
                          : 0.0;
  const bool sog_ok = in.fresh(SensorRole::kCogSog, now_us);
  const double speed = sog_ok ? v.sog_mps : board_.nominal_speed_mps;
  // SOG is over the ground: carried along the COG (the crab angle of a cross current
  // included), the heading only when no usable COG is at hand.
  const double course =
      sog_ok && std::isfinite(v.cog_rad) && v.sog_mps >= 0.5 ? v.cog_rad : v.heading_rad;
  const double ve = speed * std::sin(course);
  const double vn = speed * std::cos(course);
  if (v.fix_seq != used_fix_seq_) {
    // A new fix: restart from it, carried forward from its receive time to now.
    used_fix_seq_ = v.fix_seq;
    const double age_s = in.age_s(SensorRole::kPosition, now_us);
    x_m_ = v.fix_x_m + (heading_ok ? ve * age_s : 0.0);
    y_m_ = v.fix_y_m + (heading_ok ? vn * age_s : 0.0);
  } else if (heading_ok) {
    x_m_ += ve * dt_s;
    y_m_ += vn * dt_s;
  }
  speed_mps_ = speed;
  if (sog_ok && std::isfinite(v.sog_mps)) {
    if (control_speed_running_) {
      control_speed_mps_ +=
          dt_s / (kControlSpeedFilter_s + dt_s) * (v.sog_mps - control_speed_mps_);
    } else {
      control_speed_mps_ = v.sog_mps;
    }
    control_speed_running_ = true;
  } else {
    control_speed_mps_ = speed;  // the nominal speed, or a non-finite SOG passed on
    control_speed_running_ = false;
  }
  last_tick_us_ = now_us;
  have_last_tick_ = true;
}

void NavEstimate::controller_input(std::uint64_t now_us, const SensorInputs& in,
                                   double last_cmd_rad, control::NavInput& nav) const noexcept {
  const SensorValues& v = in.values();
  const double heading_age_s = in.age_s(SensorRole::kHeading, now_us);
  const double rate_age_s = in.age_s(SensorRole::kRateOfTurn, now_us);
  const double heading = control::wrap_two_pi(v.heading_rad + v.rate_radps * heading_age_s);
  const double rate = v.rate_radps + (board_.vessel_K_per_s * last_cmd_rad - v.rate_radps) /
                                         board_.vessel_T_s * rate_age_s;
  double speed = control_speed_mps_;
  if (speed < kMinControlSpeed_mps) speed = kMinControlSpeed_mps;
  if (speed > kMaxControlSpeed_mps) speed = kMaxControlSpeed_mps;
  nav.x_m = static_cast<Scalar>(x_m_);
  nav.y_m = static_cast<Scalar>(y_m_);
  nav.heading_rad = static_cast<Scalar>(heading);
  nav.yaw_rate_radps = static_cast<Scalar>(rate);
  nav.speed_mps = static_cast<Scalar>(speed);
  nav.rudder_prev_rad = static_cast<Scalar>(last_cmd_rad);
  // A non-finite speed is passed on for the controller to refuse; any other is in range.
  assert(!(nav.speed_mps < static_cast<Scalar>(kMinControlSpeed_mps)) &&
         !(nav.speed_mps > static_cast<Scalar>(kMaxControlSpeed_mps)) &&
         "the controller is only given speeds its speed table covers");
}

void NavEstimate::filter(control::NavInput& nav) noexcept {
  // Heading and yaw rate through the Nomoto-model filter, driven by the rudder commanded
  // over the last tick. A rejected (non-finite) sample is passed on raw, so the controller
  // refuses it and holds the command, exactly as without the filter.
  const control::HeadingFilterStatus fs =
      heading_filter_.step(nav.rudder_prev_rad, nav.heading_rad, nav.yaw_rate_radps, heading_est_);
  const bool use_filter =
      heading_est_.valid && (fs == control::HeadingFilterStatus::kOk ||
                             fs == control::HeadingFilterStatus::kInitialised ||
                             fs == control::HeadingFilterStatus::kReinitialised);
  if (use_filter) {
    nav.heading_rad = heading_est_.heading_rad;
    nav.yaw_rate_radps = heading_est_.yaw_rate_radps;
  }
  // Position along the filtered heading (or the raw one when the filter is not usable).
  const control::PositionFilterStatus ps =
      position_filter_.step(nav.x_m, nav.y_m, nav.heading_rad, nav.speed_mps, position_est_);
  if (position_est_.valid && ps != control::PositionFilterStatus::kInputRejected &&
      ps != control::PositionFilterStatus::kNotConfigured) {
    nav.x_m = position_est_.x_m;
    nav.y_m = position_est_.y_m;
  }
  report_.heading_filtered = use_filter;
  report_.heading_filter_restarted = fs == control::HeadingFilterStatus::kReinitialised;
  report_.filtered_heading_rad = static_cast<double>(heading_est_.heading_rad);
  report_.filtered_yaw_rate_radps = static_cast<double>(heading_est_.yaw_rate_radps);
}

void NavEstimate::reset_filters() noexcept {
  // After a gap (STANDBY, failsafe) start again from the next sample.
  heading_filter_.reset();
  position_filter_.reset();
}

}  // namespace usv::fw
