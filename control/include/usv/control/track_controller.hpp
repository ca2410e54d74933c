#pragma once
// TrackController<Np, Nc>: everything the firmware runs once per control tick (0.08 s):
// guidance (Serret-Frenet projection, leg switching, arrival), the drift estimate, the
// risk sequence along the predicted motion, the constrained MPC solve and the update of the
// risk state U_sum (the lateral offset of the tracked path). Allocation-free after
// configure(); no I/O; no exceptions. docs/guidance-and-risk.md explains the formulation.
//
// Gain scheduling: the speed sits in the model's A, so the controller holds a table of
// MpcCache objects (what a solve reads), one per speed of a uniform grid over [0.3, 5] m/s
// with a spacing of at most MpcSettings::speed_step_mps (default 0.1 m/s: 48 entries), all
// built in configure(), and one MpcWorkspace (solve scratch and warm start) for whichever
// entry is in use. A tick only selects an entry (O(1), with hysteresis), never rebuilds
// one: rebuilding inside the tick once took 108 ms under QEMU at engage.
//
// Storage: NSpeeds * sizeof(MpcCache<Np, Nc>) plus one MpcWorkspace, one MpcPrediction
// (configure()'s scratch) and ~17 KB; sizes per horizon pair are printed by
// `usv-mpc --sizes`. Allocate the object once at start-up (heap or static), never on a
// stack; on a small target choose NSpeeds and speed_step_mps to fit (e.g. 0.25 m/s: 20
// entries).
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "usv/control/analysis.hpp"
#include "usv/control/angles.hpp"
#include "usv/control/current_estimator.hpp"
#include "usv/control/guidance.hpp"
#include "usv/control/model.hpp"
#include "usv/control/mpc.hpp"
#include "usv/control/obstacle.hpp"
#include "usv/control/risk.hpp"
#include "usv/control/route.hpp"
#include "usv/control/scalar.hpp"
#include "usv/control/track_io.hpp"

namespace usv::control {

template <int Np, int Nc, int NSpeeds = kDefaultSpeedEntries>
class TrackController {
  static_assert(NSpeeds >= 2, "the speed table needs both ends of the range");

 public:
  // An Mpc configured like one entry (same arithmetic) is the reference for an entry.
  using MpcType = Mpc<Np, Nc>;
  using CacheType = MpcCache<Np, Nc>;
  using WorkspaceType = MpcWorkspace<Np, Nc>;
  static constexpr int kSpeedCapacity = NSpeeds;
  // Hysteresis of the entry selection, as a fraction of the grid spacing: the entry in use
  // is kept until the speed is more than (1/2 + this) spacings away from it, so a speed
  // hovering at a midpoint does not flap; the gain's speed error stays <= 0.75 spacing.
  static constexpr double kSpeedHysteresis = 0.25;
  using VecNp = Eigen::Matrix<Scalar, Np, 1>;
  using VecNc = Eigen::Matrix<Scalar, Nc, 1>;

  // Configures every part: the speed table (one MpcCache per grid speed, see the top
  // comment), guidance, risk, current; the entry nearest config.model.speed_mps is selected.
  // Cost: speed_grid_entries(step) MpcCache::configure calls (48 by default, a few ms on the
  // host: start-up only). On failure the controller is left not configured; a model,
  // weight or limit the Mpc refuses at any grid speed gives kMpcRejected (mpc_status(),
  // rejected_speed_mps()); a negative or non-finite capture_m gives kGuidanceParams. The
  // route is kept; the controller state (U_sum, drift, side memory, warm start) resets.
  [[nodiscard]] TrackConfigStatus configure(const TrackControllerConfig& c) noexcept {
    configured_ = false;
    if (c.current_mode != CurrentCompensation::kCrabAngle &&
        c.current_mode != CurrentCompensation::kDriftInput &&
        c.current_mode != CurrentCompensation::kOff)
      return TrackConfigStatus::kBadCurrentMode;
    if (guidance_.set_params(c.guidance) != GuidanceStatus::kOk)
      return TrackConfigStatus::kGuidanceParams;
    if (!(c.capture_m >= Scalar(0)) || !std::isfinite(c.capture_m))
      return TrackConfigStatus::kGuidanceParams;
    if (risk_.configure(c.risk) != RiskStatus::kOk) return TrackConfigStatus::kRiskParams;
    if (current_.configure(c.current, c.model.Ts_s) != CurrentStatus::kOk)
      return TrackConfigStatus::kCurrentParams;
    // The given speed must be valid too (it selects the first entry), not only the grid's.
    rejected_speed_mps_ = c.model.speed_mps;
    if (validate(c.model) != ModelStatus::kOk) {
      mpc_status_ = MpcStatus::kModelInvalid;
      return TrackConfigStatus::kMpcRejected;
    }
    const int n = speed_grid_entries(c.mpc_settings.speed_step_mps);
    if (n <= 0) {
      mpc_status_ = MpcStatus::kSettingsInvalid;
      return TrackConfigStatus::kMpcRejected;
    }
    if (n > NSpeeds) {
      mpc_status_ = MpcStatus::kOk;
      return TrackConfigStatus::kSpeedTableTooSmall;
    }
    const Scalar spacing = (kMaxSpeed_mps - kMinSpeed_mps) / static_cast<Scalar>(n - 1);
    for (int i = 0; i < n; ++i) {
      ModelParams p = c.model;
      // The last entry is exactly the upper bound (no rounding past it).
      p.speed_mps = i == n - 1 ? kMaxSpeed_mps : kMinSpeed_mps + spacing * static_cast<Scalar>(i);
      mpc_status_ = table_[static_cast<std::size_t>(i)].configure(p, c.weights, c.limits, c.output,
                                                                  c.mpc_settings, build_);
      if (mpc_status_ != MpcStatus::kOk) {
        rejected_speed_mps_ = p.speed_mps;
        return TrackConfigStatus::kMpcRejected;
      }
    }
    n_speeds_ = n;
    spacing_mps_ = spacing;
    active_ = nearest_entry(c.model.speed_mps);
    config_ = c;
    configured_ = true;
    reset();
    return TrackConfigStatus::kOk;
  }

  // Follow a waypoint route from leg 0 (cost O(count)); resets the controller state. On
  // failure the previous path is kept.
  [[nodiscard]] RouteStatus set_route(const Waypoint* wps, int count) noexcept {
    const RouteStatus s = guidance_.set_route(wps, count);
    if (s == RouteStatus::kOk) reset();
    return s;
  }
  // The route taken up again on leg `first_leg` (clamped), e.g. after an avoidance leg; as
  // set_route otherwise.
  [[nodiscard]] RouteStatus set_route(const Waypoint* wps, int count, int first_leg) noexcept {
    const RouteStatus s = set_route(wps, count);
    if (s == RouteStatus::kOk) guidance_.resume_at(first_leg);
    return s;
  }
  // HEADING_HOLD: follow the endless line from (x, y) along `heading_rad` (compass), so a
  // cross current is compensated like on a route. Resets the controller state.
  [[nodiscard]] RouteStatus set_heading_hold(Scalar x_m, Scalar y_m, Scalar heading_rad) noexcept {
    const RouteStatus s = guidance_.set_line(x_m, y_m, heading_rad);
    if (s == RouteStatus::kOk) reset();
    return s;
  }
  // The HEADING_HOLD line moved to pass through (x, y) along `heading_rad`, the dynamic
  // state kept (set_heading_hold resets it): for a turn onto a new line steered by heading
  // alone, the line re-anchored at the vessel every tick until the turn ends. The drift
  // estimate skips the tick (its one-tick prediction was made on the line before the move).
  // Cost: one sin/cos pair. On failure (non-finite input) the line in use is kept.
  [[nodiscard]] RouteStatus move_line(Scalar x_m, Scalar y_m, Scalar heading_rad) noexcept {
    const RouteStatus s = guidance_.set_line(x_m, y_m, heading_rad);
    if (s == RouteStatus::kOk) current_.path_changed();
    return s;
  }
  void clear_path() noexcept { guidance_.clear(); }

  // Forgets the dynamic state: U_sum, drift estimate, side memory, warm start, previous plan,
  // and restarts the route at leg 0. The configuration and the path are kept.
  void reset() noexcept {
    guidance_.restart();
    offset_m_ = 0;
    current_.reset();
    risk_.reset();
    workspace_.reset_warm_start();
    have_plan_ = false;
    plan_.setZero();
    plan_risk_.setZero();
    last_cmd_rad_ = 0;
    push_starboard_ = push_port_ = false;
  }

  // One control tick. Cost: the speed-table selection O(1), guidance O(1), risk
  // O(Np * obstacles) (one sqrt each), one MpcCache::predict (O(16 Np)) and one
  // MpcWorkspace::solve.
  // Nothing is rebuilt in a tick. Never allocates. The command is always finite and within the
  // amplitude limit; a held command (invalid input, no path, internal error) is the previous
  // command. Returns out.status.
  [[nodiscard]] TrackStatus step(const NavInput& in, TrackOutput& out) noexcept {
    out = TrackOutput{};
    ++diag_.ticks;
    if (!configured_) {
      ++diag_.not_configured_ticks;
      out.rudder_cmd_rad = 0;
      return out.status = TrackStatus::kNotConfigured;
    }
    out.rudder_cmd_rad = last_cmd_rad_;
    if (!nav_valid(in)) {
      ++diag_.invalid_inputs;
      return out.status = TrackStatus::kInvalidInput;
    }
    GuidanceState g{};
    const GuidanceStatus gs = guidance_.update(in.x_m, in.y_m, in.heading_rad, g);
    if (gs == GuidanceStatus::kNoRoute) {
      ++diag_.no_path_ticks;
      return out.status = TrackStatus::kNoPath;
    }
    if (gs != GuidanceStatus::kOk) {
      ++diag_.invalid_inputs;
      return out.status = TrackStatus::kInvalidInput;
    }
    if (g.leg_changed) {
      ++diag_.leg_switches;
      current_.path_changed();
      // The plan was made in the old leg's frame; its rollout would place the risk wrongly.
      have_plan_ = false;
    }
    if (g.arrived && !arrived_before_) ++diag_.arrivals;
    arrived_before_ = g.arrived;

    // Gains for this speed: a table entry (never another speed silently: the entry's speed
    // is reported, clamping too).
    out.speed_clamped = select_speed(in.speed_mps, out.gain_switched);
    if (out.speed_clamped) ++diag_.speed_clamped_ticks;
    if (out.gain_switched) ++diag_.gain_switches;
    const CacheType& solver = entry();
    const Scalar w = solver.configured_speed_mps();
    out.scheduled_speed_mps = w;
    out.speed_entry = active_;

    // Drift estimate and how it reaches the model.
    const Scalar psi_bar = g.frame.heading_error_rad;
    const Scalar d_hat = current_.update(g.frame.xte_m, psi_bar, in.yaw_rate_radps, in.speed_mps);
    Scalar crab = 0, drift_in = 0;
    if (config_.current_mode == CurrentCompensation::kCrabAngle) {
      Scalar s = -d_hat / w;
      if (s > Scalar(0.9)) s = Scalar(0.9);
      if (s < Scalar(-0.9)) s = Scalar(-0.9);
      crab = std::asin(s);
    } else if (config_.current_mode == CurrentCompensation::kDriftInput) {
      drift_in = d_hat;
    }

    // While obstacles push to one side only, an offset left on the other side (the U_sum
    // integrator's memory of an earlier transient) would delay the avoidance: drop it.
    if (push_starboard_ && !push_port_ && offset_m_ < Scalar(0)) offset_m_ = 0;
    if (push_port_ && !push_starboard_ && offset_m_ > Scalar(0)) offset_m_ = 0;

    MpcInput<Np>& mi = input_;
    mi.x0 << in.yaw_rate_radps, wrap_pi(psi_bar - crab), g.frame.xte_m, offset_m_;
    mi.drift_mps = drift_in;
    mi.u_prev_rad = in.rudder_prev_rad;

    // Rollout of the previous plan shifted by one tick: the predicted motion the risk is
    // evaluated along.
    if (!have_plan_) {
      plan_.setConstant(clamp_rudder(in.rudder_prev_rad));
      plan_risk_.setZero();
    } else {
      for (int k = 0; k + 1 < Nc; ++k) plan_(k) = plan_(k + 1);
      for (int k = 0; k + 1 < Np; ++k) plan_risk_(k) = plan_risk_(k + 1);
      plan_risk_(Np - 1) = plan_risk_(Np - 2 >= 0 ? Np - 2 : 0);
    }
    RiskRollout<Np>& ro = rollout_;
    ro.leg = g.leg;
    ro.along0_m = g.frame.along_m;
    ro.speed_mps = w;
    ro.Ts_s = config_.model.Ts_s;
    ro.x0 = mi.x0;
    ro.risk_used = plan_risk_;
    ro.risk_to_offset = solver.discrete_model().D_risk(3);
    solver.predict(mi.x0, plan_, plan_risk_, drift_in, ro.x_pred);

    // The solve sees the error to the shifted path within the capture band
    // (TrackControllerConfig::capture_m): its e moved by band_shift_m, the rollout's kept
    // real (the risk's geometry). Its U_sum then drifts from the rollout's by A(3, 2) x the
    // shift a step (e enters only U_sum; nothing feeds back), and the risk's clip must hold
    // the U_sum the solve predicts: against the rollout's, a push that holds the offset was
    // cut to nothing, and the solve, predicting the offset's decay unopposed, steered after
    // it, away from the shifted path (a 29 m offset from a vessel overtaking close to
    // starboard: a full turn toward it).
    bool outside_band = false;
    Scalar band_shift_m = 0;
    if (config_.capture_m > Scalar(0)) {
      const Scalar cap = config_.capture_m;
      const Scalar to_path = mi.x0(2) - mi.x0(3);
      outside_band = to_path > cap || to_path < -cap;
      if (outside_band) band_shift_m = (to_path > cap ? cap : -cap) - to_path;
    }
    if (outside_band) {
      const Scalar per_step = solver.discrete_model().A(3, 2) * band_shift_m;
      for (int k = 0; k < Np; ++k) ro.x_pred(3, k) += Scalar(k + 1) * per_step;
    }

    RiskSummary rs{};
    const int n_obs = in.obstacle_count < 0
                          ? 0
                          : (in.obstacle_count > kMaxObstacles ? kMaxObstacles : in.obstacle_count);
    const std::uint32_t rejected_before = risk_.diagnostics().obstacles_rejected;
    const RiskStatus rks = risk_.compute(ro, in.obstacles.data(), n_obs, mi.risk, rs);
    out.obstacles_rejected =
        static_cast<int>(risk_.diagnostics().obstacles_rejected - rejected_before);
    diag_.obstacles_rejected += static_cast<std::uint32_t>(out.obstacles_rejected);
    out.obstacles_engaged = rs.obstacles_engaged;
    push_starboard_ = rs.push_starboard;
    push_port_ = rs.push_port;
    out.min_obstacle_gap_m = rs.current_gap_m;

    if (outside_band) mi.x0(2) += band_shift_m;
    MpcSolution<Nc>& sol = solution_;
    const SolveStatus sst = workspace_.solve(solver, mi, sol);
    out.solve_status = sst;
    out.solver_iterations = sol.iterations;
    out.kkt_residual = sol.kkt_residual;
    out.certified = sol.certified;
    out.fallback = sol.fallback;
    if (!sol.certified) ++diag_.uncertified_solves;
    if (sst == SolveStatus::kInvalidInput || sst == SolveStatus::kNotConfigured ||
        !std::isfinite(sol.u0_rad)) {
      ++diag_.internal_errors;
      fill_guidance(g, crab, d_hat, out);
      return out.status = TrackStatus::kInternalError;
    }
    const Scalar cmd = clamp_rudder(sol.u0_rad);

    // Advance the risk state with the model's own U_sum row (exact for the discretisation in
    // use), bounded. Outside the capture band it moves as it would with the boat on the
    // shifted path (e = U_sum): its own decay and the risk, not an integral of the bounded
    // error, which on a long approach settles the offset at -capture_m and makes the boat
    // overshoot the path by most of the band once inside it. The decay is kept, or a risk
    // push that outruns the boat would no longer be pulled back. A(3, 2) + A(3, 3) and
    // D_risk(3) are that step exactly: e and the risk enter only U_sum.
    const DiscreteModel& dm = solver.discrete_model();
    Scalar next = outside_band ? (dm.A(3, 2) + dm.A(3, 3)) * mi.x0(3) + dm.D_risk(3) * mi.risk(0)
                               : dm.A.row(3).dot(mi.x0) + dm.B(3) * cmd +
                                     dm.D_risk(3) * mi.risk(0) + dm.G_drift(3) * drift_in;
    const Scalar lim = config_.risk.max_offset_m;
    if (!std::isfinite(next)) next = 0;
    if (next > lim) next = lim;
    if (next < -lim) next = -lim;
    offset_m_ = next;

    plan_ = sol.U;
    plan_risk_ = mi.risk;
    have_plan_ = true;
    last_cmd_rad_ = cmd;

    out.rudder_cmd_rad = cmd;
    out.risk_now = mi.risk(0);
    fill_guidance(g, crab, d_hat, out);
    TrackStatus st = TrackStatus::kOk;
    if (rks == RiskStatus::kObstacleRejected) st = TrackStatus::kObstacleRejected;
    if (sst == SolveStatus::kIterationCapFallback || sol.fallback) {
      ++diag_.solver_fallbacks;
      st = TrackStatus::kSolverFallback;
    }
    return out.status = st;
  }

  [[nodiscard]] bool configured() const noexcept { return configured_; }
  [[nodiscard]] MpcStatus mpc_status() const noexcept { return mpc_status_; }
  // The cache of the speed-table entry in use.
  [[nodiscard]] const CacheType& mpc() const noexcept {
    return table_[static_cast<std::size_t>(active_)];
  }
  // The speed table: entries 0..speed_entries()-1, entry i configured for speed
  // speed_table(i).configured_speed_mps(). Grid spacing (<= speed_step_mps) in m/s.
  [[nodiscard]] int speed_entries() const noexcept { return n_speeds_; }
  [[nodiscard]] int active_speed_entry() const noexcept { return active_; }
  [[nodiscard]] Scalar speed_spacing_mps() const noexcept { return spacing_mps_; }
  [[nodiscard]] const CacheType& speed_table(int i) const noexcept {
    return table_[static_cast<std::size_t>(i < 0 ? 0 : (i >= n_speeds_ ? n_speeds_ - 1 : i))];
  }
  // The grid speed whose configuration the Mpc refused (kMpcRejected), or the given speed.
  [[nodiscard]] Scalar rejected_speed_mps() const noexcept { return rejected_speed_mps_; }
  [[nodiscard]] const Guidance& guidance() const noexcept { return guidance_; }
  [[nodiscard]] const CurrentEstimator& current_estimator() const noexcept { return current_; }
  [[nodiscard]] const RiskModel<Np>& risk_model() const noexcept { return risk_; }
  [[nodiscard]] const TrackDiagnostics& diagnostics() const noexcept { return diag_; }
  // The solver's counters over every solve of every entry.
  [[nodiscard]] const MpcDiagnostics& mpc_diagnostics() const noexcept {
    return workspace_.diagnostics();
  }
  [[nodiscard]] const TrackControllerConfig& config() const noexcept { return config_; }
  [[nodiscard]] Scalar offset_m() const noexcept { return offset_m_; }
  // The last tick's MPC input (risk sequence included) and solution, for telemetry/tests.
  [[nodiscard]] const MpcInput<Np>& last_input() const noexcept { return input_; }
  [[nodiscard]] const MpcSolution<Nc>& last_solution() const noexcept { return solution_; }
  [[nodiscard]] const RiskRollout<Np>& last_rollout() const noexcept { return rollout_; }

 private:
  const CacheType& entry() const noexcept { return table_[static_cast<std::size_t>(active_)]; }
  int nearest_entry(Scalar v) const noexcept {
    const Scalar c = v < kMinSpeed_mps ? kMinSpeed_mps : (v > kMaxSpeed_mps ? kMaxSpeed_mps : v);
    const long i = std::lround(static_cast<double>((c - kMinSpeed_mps) / spacing_mps_));
    return i < 0 ? 0 : (i >= n_speeds_ ? n_speeds_ - 1 : static_cast<int>(i));
  }
  // Selects the entry for speed v (finite, >= 0: nav_valid). Returns true when v is outside
  // the range; then the bound's entry is taken at once (gains for the nearest bound, not
  // for a speed inside). Inside, the entry in use is kept while within the hysteresis
  // band. A switch forgets the warm start: it is the previous entry's active set, so
  // starting cold is the honest choice (the cold solve is exact, only a few active-set
  // changes slower).
  bool select_speed(Scalar v, bool& switched) noexcept {
    const bool clamped = v < kMinSpeed_mps || v > kMaxSpeed_mps;
    int next = active_;
    if (clamped) {
      next = v < kMinSpeed_mps ? 0 : n_speeds_ - 1;
    } else {
      const Scalar in_use = table_[static_cast<std::size_t>(active_)].configured_speed_mps();
      const Scalar band = spacing_mps_ * static_cast<Scalar>(0.5 + kSpeedHysteresis);
      if (std::abs(v - in_use) > band) next = nearest_entry(v);
    }
    switched = next != active_;
    if (switched) {
      active_ = next;
      workspace_.reset_warm_start();
    }
    return clamped;
  }
  static bool nav_valid(const NavInput& in) noexcept {
    return std::isfinite(in.x_m) && std::isfinite(in.y_m) && std::isfinite(in.heading_rad) &&
           std::isfinite(in.yaw_rate_radps) && std::isfinite(in.speed_mps) &&
           std::isfinite(in.rudder_prev_rad) && in.speed_mps >= Scalar(0);
  }
  Scalar clamp_rudder(Scalar u) const noexcept {
    const Scalar m = config_.limits.rudder_limit_rad;
    if (!std::isfinite(u)) return 0;
    return u > m ? m : (u < -m ? -m : u);
  }
  void fill_guidance(const GuidanceState& g, Scalar crab, Scalar d_hat,
                     TrackOutput& out) const noexcept {
    out.xte_m = g.frame.xte_m;
    out.heading_error_rad = g.frame.heading_error_rad;
    out.path_angle_rad = g.frame.psi_sf_rad;
    out.psi_path_rad = wrap_two_pi(g.frame.psi_sf_rad + crab);
    out.along_m = g.frame.along_m;
    out.dist_to_leg_end_m = g.dist_to_leg_end_m;
    out.leg_index = g.leg_index;
    out.leg_changed = g.leg_changed;
    out.arrived = g.arrived;
    out.drift_mps = d_hat;
    out.offset_m = offset_m_;
  }

  bool configured_ = false;
  TrackControllerConfig config_{};
  MpcStatus mpc_status_ = MpcStatus::kNotConfigured;
  std::array<CacheType, static_cast<std::size_t>(NSpeeds)> table_{};
  WorkspaceType workspace_{};      // the solve scratch and warm start of the entry in use
  MpcPrediction<Np, Nc> build_{};  // configure()'s scratch for F, Phi (read by nothing else)
  int n_speeds_ = 1;
  int active_ = 0;
  Scalar spacing_mps_ = Scalar(1);
  Scalar rejected_speed_mps_ = Scalar(0);
  Guidance guidance_{};
  CurrentEstimator current_{};
  RiskModel<Np> risk_{};
  TrackDiagnostics diag_{};
  Scalar offset_m_ = 0;
  Scalar last_cmd_rad_ = 0;
  bool have_plan_ = false;
  bool arrived_before_ = false;
  bool push_starboard_ = false, push_port_ = false;
  VecNc plan_ = VecNc::Zero();
  VecNp plan_risk_ = VecNp::Zero();
  MpcInput<Np> input_{};
  MpcSolution<Nc> solution_{};
  RiskRollout<Np> rollout_{};
};

// Closed-loop check of the unconstrained law at every entry of the speed table (every gain
// a tick can select). Cost: one 4x4 eigenvalue problem per entry (start-up only). Returns
// the first failure with `speed_mps` the entry's speed; on success `report` and
// `speed_mps` describe the entry with the largest spectral radius.
template <int Np, int Nc, int NSpeeds>
[[nodiscard]] AnalysisStatus check_speed_table_stable(const TrackController<Np, Nc, NSpeeds>& ctl,
                                                      ClosedLoopReport& report, Scalar& speed_mps,
                                                      double max_radius = 1.0 - 1e-9) noexcept {
  speed_mps = Scalar(0);
  if (!ctl.configured()) {
    report.reason = "controller not configured";
    return AnalysisStatus::kNotConfigured;
  }
  double worst = -1.0;
  for (int i = 0; i < ctl.speed_entries(); ++i) {
    ClosedLoopReport r;
    const auto& m = ctl.speed_table(i);
    const AnalysisStatus s = check_closed_loop_stable(m, r, max_radius);
    if (s != AnalysisStatus::kOk) {
      report = r;
      speed_mps = m.configured_speed_mps();
      return s;
    }
    if (r.spectral_radius > worst) {
      worst = r.spectral_radius;
      report = r;
      speed_mps = m.configured_speed_mps();
    }
  }
  return AnalysisStatus::kOk;
}

// The compiled horizon pairs (horizons.hpp) are instantiated once, in
// control/src/track_controller_instances.cpp: the firmware's steering, usv-mpc and the
// closed-loop tests would each compile the whole controller again otherwise, the largest
// part of the build's time. Other pairs and table sizes are instantiated where used.
#define USV_CONTROL_EXTERN_TRACK_CONTROLLER(NP, NC) extern template class TrackController<NP, NC>;
USV_CONTROL_EXTERN_TRACK_CONTROLLER(10, 10)
USV_CONTROL_EXTERN_TRACK_CONTROLLER(20, 20)
USV_CONTROL_EXTERN_TRACK_CONTROLLER(60, 10)
USV_CONTROL_EXTERN_TRACK_CONTROLLER(80, 10)
#undef USV_CONTROL_EXTERN_TRACK_CONTROLLER

}  // namespace usv::control
