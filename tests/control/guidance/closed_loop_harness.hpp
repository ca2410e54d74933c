#pragma once
// Closed-loop harness of the control-level tests: an RK4 Nomoto plant with kinematics, a
// rate-limited rudder servo, perfect sensors and exact position, driving a
// TrackController<Np, Nc>; and the metrics the tests assert and the sweep prints.
#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

#include "usv/control/angles.hpp"
#include "usv/control/track_controller.hpp"
#include "usv/control/tuning_defaults.hpp"

namespace usv::control::test {

constexpr double kPiD = 3.14159265358979323846;
inline double deg2rad(double d) { return d * kPiD / 180.0; }

struct PlantParams {
  double K = 0.6463, T = 1.0674;  // SL-20Y (paper Table 1)
  double speed_mps = 2.0;
  double rudder_limit_rad = deg2rad(30.0);
  double rudder_rate_radps = deg2rad(40.0);  // boards/sl20y/board.toml servo slew
  double current_east_mps = 0.0, current_north_mps = 0.0;
};

struct PlantState {
  double x = 0, y = 0, psi = 0, r = 0, delta = 0;
};

// First-order Nomoto yaw, constant surge, current added to the ground velocity; the servo
// slews at its rate limit towards the command (clamped to the amplitude limit).
class NomotoPlant {
 public:
  explicit NomotoPlant(const PlantParams& p) : p_(p) {}
  PlantState& state() { return s_; }
  const PlantParams& params() const { return p_; }
  void set_speed(double w) { p_.speed_mps = w; }

  void advance(double cmd_rad, double dt, int substeps = 8) {
    const double h = dt / substeps;
    const double cmd = std::fmax(-p_.rudder_limit_rad, std::fmin(p_.rudder_limit_rad, cmd_rad));
    for (int i = 0; i < substeps; ++i) {
      const double step = p_.rudder_rate_radps * h;
      const double diff = cmd - s_.delta;
      s_.delta += std::fmax(-step, std::fmin(step, diff));
      rk4(h);
    }
  }

 private:
  void deriv(const double* z, double* dz) const {
    // z = [x, y, psi, r]
    dz[0] = p_.speed_mps * std::sin(z[2]) + p_.current_east_mps;
    dz[1] = p_.speed_mps * std::cos(z[2]) + p_.current_north_mps;
    dz[2] = z[3];
    dz[3] = (p_.K * s_.delta - z[3]) / p_.T;
  }
  void rk4(double h) {
    double z[4] = {s_.x, s_.y, s_.psi, s_.r}, k1[4], k2[4], k3[4], k4[4], t[4];
    deriv(z, k1);
    for (int i = 0; i < 4; ++i) t[i] = z[i] + 0.5 * h * k1[i];
    deriv(t, k2);
    for (int i = 0; i < 4; ++i) t[i] = z[i] + 0.5 * h * k2[i];
    deriv(t, k3);
    for (int i = 0; i < 4; ++i) t[i] = z[i] + h * k3[i];
    deriv(t, k4);
    for (int i = 0; i < 4; ++i) z[i] += h / 6.0 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
    s_.x = z[0], s_.y = z[1], s_.psi = z[2], s_.r = z[3];
  }
  PlantParams p_;
  PlantState s_{};
};

struct ObstacleSpec {
  double x, y, diameter, lambda0, eta, vx = 0, vy = 0;
};

struct Scenario {
  const char* name = "";
  double x0 = 0, y0 = 0, heading0_rad = 0;  // compass
  std::vector<Waypoint> route;              // or a heading-hold line when empty
  double line_heading_rad = 0;
  std::vector<ObstacleSpec> obstacles;
  double speed_mps = 2.0;
  double current_east_mps = 0, current_north_mps = 0;
  double max_time_s = 200;
  bool stop_on_arrival = true;
};

struct Metrics {
  bool arrived = false;
  double arrival_distance_m = 1e9;  // distance to the last waypoint when arrival latched
  double time_s = 0;
  double min_clearance_m = 1e9;  // vessel centre to obstacle edge, over all obstacles
  double max_xte_m = 0;          // over the whole run
  double rms_xte_m = 0;
  double final_abs_xte_m = 0;         // |e| at the end of the run
  double max_xte_after_settle_m = 0;  // once the last obstacle is 3 d0 behind (or after 60 % of
                                      // the run with no obstacle): the "back on the path" figure
  double saturation_pct = 0;          // ticks with |cmd| at the amplitude limit
  double reversals_per_min = 0;       // sign changes of the command increments (> 0.5 deg)
  double max_cmd_rate_radps = 0;      // max |cmd(k) - cmd(k-1)| / Ts
  double max_rudder_rate_radps = 0;   // same for the servo's actual angle
  int max_iterations = 0;
  double mean_iterations = 0;
  int fallbacks = 0;
  int uncertified = 0;
  int not_ok = 0;  // ticks with a status other than kOk
  double max_abs_drift_mps = 0;
  double final_drift_mps = 0;
  int first_sigma_sign = 0;  // sign of the first nonzero risk input (+1 = starboard)
  double max_offset_m = 0;   // max |U_sum|
};

// The plant's exact state as the controller's navigation input at `speed_mps` (the
// obstacles are left as they are).
inline void sense(const PlantState& s, double speed_mps, NavInput& in) {
  in.x_m = static_cast<Scalar>(s.x);
  in.y_m = static_cast<Scalar>(s.y);
  in.heading_rad = static_cast<Scalar>(wrap_two_pi(s.psi));
  in.yaw_rate_radps = static_cast<Scalar>(s.r);
  in.speed_mps = static_cast<Scalar>(speed_mps);
  in.rudder_prev_rad = static_cast<Scalar>(s.delta);
}

inline TrackControllerConfig default_config(double speed_mps) {
  TrackControllerConfig c;
  c.model.K = Scalar(0.6463);
  c.model.T_s = Scalar(1.0674);
  c.model.speed_mps = static_cast<Scalar>(speed_mps);
  c.model.xi_per_s = Scalar(tuning::kXi_per_s);
  c.model.risk_gain = Scalar(tuning::kRiskGain);
  c.model.Ts_s = Scalar(0.08);
  c.model.discretisation = Discretisation::kZeroOrderHold;
  c.weights = MpcWeights{Scalar(tuning::kQr), Scalar(tuning::kQpsi), Scalar(tuning::kQe),
                         Scalar(tuning::kR), Scalar(tuning::kH)};
  c.limits = MpcLimits{static_cast<Scalar>(deg2rad(30.0)), static_cast<Scalar>(deg2rad(40.0))};
  c.risk.clearance_margin_m = Scalar(3.0);
  return c;
}

template <int Np, int Nc>
Metrics run_closed_loop(const Scenario& sc, const TrackControllerConfig& cfg,
                        std::FILE* trace = nullptr) {
  auto ctl = std::make_unique<TrackController<Np, Nc>>();
  Metrics m;
  if (ctl->configure(cfg) != TrackConfigStatus::kOk) {
    m.not_ok = -1;
    return m;
  }
  if (!sc.route.empty()) {
    if (ctl->set_route(sc.route.data(), static_cast<int>(sc.route.size())) != RouteStatus::kOk) {
      m.not_ok = -2;
      return m;
    }
  } else if (ctl->set_heading_hold(static_cast<Scalar>(sc.x0), static_cast<Scalar>(sc.y0),
                                   static_cast<Scalar>(sc.line_heading_rad)) != RouteStatus::kOk) {
    m.not_ok = -2;
    return m;
  }
  PlantParams pp;
  pp.speed_mps = sc.speed_mps;
  pp.current_east_mps = sc.current_east_mps;
  pp.current_north_mps = sc.current_north_mps;
  NomotoPlant plant(pp);
  plant.state().x = sc.x0;
  plant.state().y = sc.y0;
  plant.state().psi = sc.heading0_rad;

  const double Ts = static_cast<double>(cfg.model.Ts_s);
  const int n_ticks = static_cast<int>(sc.max_time_s / Ts);
  NavInput in{};
  TrackOutput out{};
  double prev_cmd = 0, prev_delta = 0, prev_inc = 0, sum_e2 = 0, sum_it = 0;
  int n = 0, sat = 0, reversals = 0;
  double settle_along = 1e18;
  // Along-track position (on the first leg's line) beyond which the run counts as settled.
  const Waypoint a = sc.route.empty()
                         ? Waypoint{static_cast<Scalar>(sc.x0), static_cast<Scalar>(sc.y0)}
                         : sc.route.front();
  double tx = std::sin(sc.line_heading_rad), ty = std::cos(sc.line_heading_rad);
  if (sc.route.size() >= 2) {
    const double dx = static_cast<double>(sc.route[1].x_m - sc.route[0].x_m);
    const double dy = static_cast<double>(sc.route[1].y_m - sc.route[0].y_m);
    tx = dx / std::hypot(dx, dy), ty = dy / std::hypot(dx, dy);
  }
  for (const ObstacleSpec& o : sc.obstacles) {
    const double along =
        (o.x - static_cast<double>(a.x_m)) * tx + (o.y - static_cast<double>(a.y_m)) * ty;
    const double s = along + o.diameter / 2 + 3.0 * o.lambda0 * o.diameter / 2;
    settle_along = (settle_along > 1e17) ? s : std::fmax(settle_along, s);
  }
  if (sc.obstacles.empty()) settle_along = -1e18;
  bool settled_time_based = sc.obstacles.empty();
  for (int k = 0; k < n_ticks; ++k) {
    const double t = k * Ts;
    PlantState& s = plant.state();
    sense(s, sc.speed_mps, in);
    in.obstacle_count = static_cast<int>(sc.obstacles.size());
    for (std::size_t i = 0; i < sc.obstacles.size(); ++i) {
      const ObstacleSpec& o = sc.obstacles[i];
      Obstacle& ob = in.obstacles[i];
      ob.id = static_cast<std::uint32_t>(i + 1);
      ob.x_m = static_cast<Scalar>(o.x + o.vx * t);
      ob.y_m = static_cast<Scalar>(o.y + o.vy * t);
      ob.radius_m = static_cast<Scalar>(o.diameter / 2);
      ob.vx_mps = static_cast<Scalar>(o.vx);
      ob.vy_mps = static_cast<Scalar>(o.vy);
      ob.lambda0 = static_cast<Scalar>(o.lambda0);
      ob.eta = static_cast<Scalar>(o.eta);
      const double clr =
          std::hypot(s.x - (o.x + o.vx * t), s.y - (o.y + o.vy * t)) - o.diameter / 2;
      m.min_clearance_m = std::fmin(m.min_clearance_m, clr);
    }
    const TrackStatus st = ctl->step(in, out);
    if (st != TrackStatus::kOk) ++m.not_ok;
    if (out.fallback) ++m.fallbacks;
    if (!out.certified) ++m.uncertified;
    const double cmd = static_cast<double>(out.rudder_cmd_rad);
    const double e = static_cast<double>(out.xte_m);
    if (trace)
      std::fprintf(trace, "%.2f,%.3f,%.3f,%.4f,%.4f,%.4f,%.3f,%.4f,%.4f,%d\n", t, s.x, s.y, s.psi,
                   cmd, e, static_cast<double>(out.offset_m), static_cast<double>(out.risk_now),
                   static_cast<double>(out.drift_mps), out.solver_iterations);
    if (m.first_sigma_sign == 0 && std::fabs(static_cast<double>(out.risk_now)) > 0)
      m.first_sigma_sign = out.risk_now > 0 ? 1 : -1;
    m.max_offset_m = std::fmax(m.max_offset_m, std::fabs(static_cast<double>(out.offset_m)));
    m.max_xte_m = std::fmax(m.max_xte_m, std::fabs(e));
    sum_e2 += e * e;
    ++n;
    if (std::fabs(cmd) >= static_cast<double>(cfg.limits.rudder_limit_rad) - 1e-6) ++sat;
    if (k > 0) {
      const double inc = cmd - prev_cmd;
      m.max_cmd_rate_radps = std::fmax(m.max_cmd_rate_radps, std::fabs(inc) / Ts);
      if (std::fabs(inc) > deg2rad(0.5)) {
        if (prev_inc != 0 && (inc > 0) != (prev_inc > 0)) ++reversals;
        prev_inc = inc;
      }
      m.max_rudder_rate_radps =
          std::fmax(m.max_rudder_rate_radps, std::fabs(s.delta - prev_delta) / Ts);
    }
    prev_cmd = cmd;
    prev_delta = s.delta;
    m.max_iterations = std::max(m.max_iterations, out.solver_iterations);
    sum_it += out.solver_iterations;
    m.max_abs_drift_mps =
        std::fmax(m.max_abs_drift_mps, std::fabs(static_cast<double>(out.drift_mps)));
    m.final_drift_mps = static_cast<double>(out.drift_mps);
    const double along_first =
        (s.x - static_cast<double>(a.x_m)) * tx + (s.y - static_cast<double>(a.y_m)) * ty;
    const bool settled =
        settled_time_based ? (t > 0.6 * sc.max_time_s) : (along_first > settle_along);
    if (settled) m.max_xte_after_settle_m = std::fmax(m.max_xte_after_settle_m, std::fabs(e));
    m.final_abs_xte_m = std::fabs(e);
    m.time_s = t;
    if (out.arrived && !m.arrived) {
      m.arrived = true;
      const Waypoint& last = sc.route.empty() ? a : sc.route.back();
      m.arrival_distance_m =
          std::hypot(s.x - static_cast<double>(last.x_m), s.y - static_cast<double>(last.y_m));
      if (sc.stop_on_arrival) break;
    }
    plant.advance(cmd, Ts);
  }
  m.rms_xte_m = std::sqrt(sum_e2 / std::max(1, n));
  m.saturation_pct = 100.0 * sat / std::max(1, n);
  m.reversals_per_min = reversals / (std::max(1e-9, m.time_s) / 60.0);
  m.mean_iterations = sum_it / std::max(1, n);
  return m;
}

inline void print_metrics(std::FILE* f, const char* label, const Metrics& m) {
  std::fprintf(f,
               "%-34s arr=%d t=%6.1fs clr=%6.2fm maxXTE=%5.2f rms=%5.2f settleXTE=%5.2f "
               "final=%5.2f sat=%5.1f%% rev/min=%5.1f rate=%4.1fdeg/s it(max/mean)=%d/%.1f "
               "fb=%d unc=%d notok=%d drift=%.3f side=%+d\n",
               label, m.arrived ? 1 : 0, m.time_s, m.min_clearance_m, m.max_xte_m, m.rms_xte_m,
               m.max_xte_after_settle_m, m.final_abs_xte_m, m.saturation_pct, m.reversals_per_min,
               m.max_cmd_rate_radps * 180.0 / kPiD, m.max_iterations, m.mean_iterations,
               m.fallbacks, m.uncertified, m.not_ok, m.final_drift_mps, m.first_sigma_sign);
}

// ---- the scenarios (paper-notes table; paper angles converted with compass_from_paper_rad)

inline double paper_heading(double paper_deg) { return compass_from_paper_rad(deg2rad(paper_deg)); }

// A straight path at paper heading 45 deg through the origin, long enough to return.
inline std::vector<Waypoint> diagonal_route(double length_m) {
  const double c = length_m / std::sqrt(2.0);
  return {Waypoint{0, 0}, Waypoint{static_cast<Scalar>(c), static_cast<Scalar>(c)}};
}

inline Scenario scenario1(double speed) {
  Scenario s;
  s.name = "scenario1-target";
  s.x0 = 35.35, s.y0 = 35.35, s.heading0_rad = paper_heading(90);
  s.route = {Waypoint{Scalar(35.35), Scalar(35.35)}, Waypoint{Scalar(140), Scalar(140)}};
  s.speed_mps = speed;
  s.max_time_s = 1.5 * 148.5 / speed + 20;
  return s;
}

inline Scenario scenario2(double speed) {
  Scenario s;
  s.name = "scenario2-one-obstacle";
  s.x0 = 5, s.y0 = 5, s.heading0_rad = paper_heading(90);
  const double len = 45 * std::sqrt(2.0) + 60 + 12 * speed * 8;  // obstacle, d0 behind, return
  s.route = diagonal_route(len);
  s.obstacles = {ObstacleSpec{30, 30, 5, 8, 12}};
  s.speed_mps = speed;
  s.max_time_s = len / speed + 30;
  return s;
}

inline Scenario scenario3(double speed) {
  Scenario s;
  s.name = "scenario3-two-obstacles";
  s.x0 = 10, s.y0 = 10, s.heading0_rad = paper_heading(0);
  const double len = 65 * std::sqrt(2.0) + 60 + 12 * speed * 8;
  s.route = diagonal_route(len);
  s.obstacles = {ObstacleSpec{30, 30, 3, 5, 10}, ObstacleSpec{50, 50, 6, 5, 15}};
  s.speed_mps = speed;
  s.max_time_s = len / speed + 30;
  return s;
}

// A cross current on an eastbound route: the current pushes north (to port).
inline Scenario scenario_cross_current(double speed, double current_mps) {
  Scenario s;
  s.name = "cross-current";
  s.x0 = 0, s.y0 = -3, s.heading0_rad = deg2rad(90);
  const double len = 120 + 40 * speed;
  s.route = {Waypoint{0, 0}, Waypoint{static_cast<Scalar>(len), 0}};
  s.current_north_mps = current_mps;
  s.speed_mps = speed;
  s.max_time_s = len / speed;
  s.stop_on_arrival = true;
  return s;
}

// HEADING_HOLD (a virtual line) in the same current.
inline Scenario scenario_heading_hold_current(double speed, double current_mps) {
  Scenario s;
  s.name = "heading-hold-current";
  s.x0 = 0, s.y0 = 0, s.heading0_rad = deg2rad(30);
  s.line_heading_rad = deg2rad(30);
  s.current_east_mps = -current_mps * std::cos(deg2rad(30));  // perpendicular, from starboard
  s.current_north_mps = current_mps * std::sin(deg2rad(30));
  s.speed_mps = speed;
  s.max_time_s = 90;
  return s;
}

// An obstacle exactly on the path, approached exactly on the path with zero heading error:
// the potential-field deadlock (no lateral force at all) that the side rule resolves.
inline Scenario scenario_on_path(double speed) {
  Scenario s;
  s.name = "on-path-deadlock";
  s.x0 = 0, s.y0 = 0, s.heading0_rad = deg2rad(90);
  const double len = 60 + 60 + 12 * speed * 8;
  s.route = {Waypoint{0, 0}, Waypoint{static_cast<Scalar>(len), 0}};
  s.obstacles = {ObstacleSpec{60, 0, 4, 6, 12}};
  s.speed_mps = speed;
  s.max_time_s = len / speed + 30;
  return s;
}

// A vessel crossing from starboard (south) on a collision course: it reaches the path at
// x = 60 m when we do.
inline Scenario scenario_crossing(double speed) {
  Scenario s;
  s.name = "crossing-vessel";
  s.x0 = 0, s.y0 = 0, s.heading0_rad = deg2rad(90);
  const double len = 60 + 60 + 12 * speed * 8;
  s.route = {Waypoint{0, 0}, Waypoint{static_cast<Scalar>(len), 0}};
  const double t_meet = 60.0 / speed, v_obs = 0.5 * speed;
  s.obstacles = {ObstacleSpec{60, -v_obs * t_meet, 2, 6, 12, 0, v_obs}};
  s.speed_mps = speed;
  s.max_time_s = len / speed + 30;
  return s;
}

}  // namespace usv::control::test
