// The control core behind the firmware's Steering interface: TrackController<Np, Nc> for
// the mission's horizons, configured and stability-checked once at start-up. The filters
// in front of it are the navigation estimate's (nav_estimate.cpp).
#include "usv/fw/steering.hpp"

#include <cassert>
#include <cmath>
#include <cstdio>
#include <limits>
#include <new>

#include "usv/control/analysis.hpp"
#include "usv/control/horizons.hpp"
#include "usv/control/rudder_hold.hpp"
#include "usv/control/track_controller.hpp"
#include "usv/control/tuning_defaults.hpp"

namespace usv::fw {
namespace {

using control::Scalar;

// With the position filter the cross-track error is smooth, but the drift estimate is an
// integral of its one-tick prediction errors, and with the default 3 s time constant its
// jitter still moves the crab angle: 10 s took sensor-noise from 190 to 158 reversals/min
// (usv-sim, seed 1, before the final filter tuning); a steady current is still removed
// (cross-current: RMS xte 0.21 m instead of 0.16 m).
constexpr double kDriftTimeConstantS = 10.0;

// A turn onto a held-heading, avoidance or rejoin line ends (the line is fixed where the vessel is)
// when the heading is this close to the line's course, or past it.
constexpr double kTurnDone_rad = 5.0 * control::kPi / 180.0;
// Closer than this to the rejoin point, its line is not aimed again after the turn.
constexpr double kReaimMin_m = 10.0;

template <int Np, int Nc>
class TrackSteering final : public Steering {
 public:
  SteeringInitStatus configure(const BoardConfig& board, const MissionConfig& mission, char* why,
                               std::size_t why_len) {
    const ControllerConfig& cc = mission.controller;
    control::TrackControllerConfig c;
    const VesselModel vm = vessel_model(board, mission);
    c.model.K = vm.K_per_s;
    c.model.T_s = vm.T_s;
    double v0 = board.nominal_speed_mps;
    if (v0 < control::kMinSpeed_mps) v0 = control::kMinSpeed_mps;
    if (v0 > control::kMaxSpeed_mps) v0 = control::kMaxSpeed_mps;
    c.model.speed_mps = static_cast<Scalar>(v0);
    c.model.xi_per_s = static_cast<Scalar>(cc.xi_per_s);
    c.model.risk_gain = static_cast<Scalar>(cc.risk_gain);
    c.model.Ts_s = vm.Ts_s;
    c.model.discretisation = cc.discretisation == Discretisation::kEuler
                                 ? control::Discretisation::kEuler
                                 : control::Discretisation::kZeroOrderHold;
    c.weights.q_r = static_cast<Scalar>(cc.q_r);
    c.weights.q_psi = static_cast<Scalar>(cc.q_psi);
    c.weights.q_e = static_cast<Scalar>(cc.q_e);
    c.weights.R = static_cast<Scalar>(cc.R);
    c.weights.H = static_cast<Scalar>(cc.H);
    c.limits.rudder_limit_rad = static_cast<Scalar>(board.rudder_limit_rad);
    c.limits.rudder_rate_limit_radps = static_cast<Scalar>(board.rudder_rate_limit_radps);
    c.guidance.acceptance_radius_m = static_cast<Scalar>(mission.acceptance_radius_m);
    c.guidance.arrival_radius_m = static_cast<Scalar>(mission.acceptance_radius_m);
    c.current.time_constant_s = static_cast<Scalar>(kDriftTimeConstantS);
    // Far off the path the approach is the one from the capture band's edge: the MPC's answer
    // to a larger error is a steeper intercept at full rudder that a hull slower than the
    // model (a boat before its identified model is pasted in) overshoots into a hunt.
    c.capture_m = static_cast<Scalar>(control::tuning::kCapture_m);
    const control::TrackConfigStatus s = ctrl_.configure(c);
    if (s != control::TrackConfigStatus::kOk) {
      if (s == control::TrackConfigStatus::kMpcRejected)
        std::snprintf(why, why_len, "TrackController refused the configuration (%s at %.2f m/s)",
                      control::to_string(ctrl_.mpc_status()),
                      static_cast<double>(ctrl_.rejected_speed_mps()));
      else if (s == control::TrackConfigStatus::kSpeedTableTooSmall)
        std::snprintf(why, why_len,
                      "speed step %.3f m/s needs %d gain-table entries, at most %d compiled",
                      static_cast<double>(c.mpc_settings.speed_step_mps),
                      control::speed_grid_entries(c.mpc_settings.speed_step_mps),
                      control::TrackController<Np, Nc>::kSpeedCapacity);
      else
        std::snprintf(why, why_len,
                      "TrackController refused the configuration (guidance/risk/current "
                      "parameters)");
      return SteeringInitStatus::kModelRejected;
    }
    std::array<control::Waypoint, kMaxWaypoints> wps{};
    const std::size_t n = mission.waypoint_count;
    for (std::size_t i = 0; i < n && i < wps.size(); ++i) {
      wps[i].x_m = static_cast<Scalar>(mission.waypoints[i].x_m);
      wps[i].y_m = static_cast<Scalar>(mission.waypoints[i].y_m);
    }
    route_ = wps;
    route_count_ = static_cast<int>(n);
    const control::RouteStatus rs = ctrl_.set_route(route_.data(), route_count_);
    if (rs != control::RouteStatus::kOk) {
      std::snprintf(why, why_len, "route rejected: %s", control::to_string(rs));
      return SteeringInitStatus::kRouteRejected;
    }
    path_ = Path::kRoute;
    // Closed-loop check of the unconstrained receding-horizon law at every entry of the
    // speed table, i.e. every gain a tick can select (the paper's stability proof assumes a
    // terminal constraint its QP lacks, so stability is checked instead).
    control::ClosedLoopReport rep;
    Scalar at_speed = 0;
    const control::AnalysisStatus as = control::check_speed_table_stable(ctrl_, rep, at_speed);
    if (as != control::AnalysisStatus::kOk) {
      std::snprintf(why, why_len,
                    "closed loop not stable at %.2f m/s (gain-table entry): %s (spectral "
                    "radius %.6f)",
                    static_cast<double>(at_speed), rep.reason, rep.spectral_radius);
      return SteeringInitStatus::kUnstable;
    }
    spectral_radius_ = rep.spectral_radius;
    control::TurnBackHoldParams hp;
    hp.Ts_s = vm.Ts_s;
    if (hold_.configure(hp) != control::TurnBackHoldStatus::kOk) {
      std::snprintf(why, why_len, "turn-back hold refused its parameters (Ts %.3f s)",
                    static_cast<double>(hp.Ts_s));
      return SteeringInitStatus::kModelRejected;
    }
    return SteeringInitStatus::kOk;
  }

  bool follow_route() noexcept override {
    if (path_ != Path::kRoute) {
      // Back from an avoidance leg: on the leg it was left on (from the start of the route it
      // would turn back to the first waypoint).
      const control::RouteStatus s = path_ == Path::kAvoid
                                         ? ctrl_.set_route(route_.data(), route_count_, resume_leg_)
                                         : ctrl_.set_route(route_.data(), route_count_);
      if (s != control::RouteStatus::kOk) return false;
      path_ = Path::kRoute;
    }
    return true;
  }

  bool avoid(double x_m, double y_m, double course_rad) noexcept override {
    if (path_ == Path::kAvoid && course_rad == line_heading_rad_) return true;
    // The leg to take up again: the one in use; a rejoin keeps its own; a route not yet
    // followed (TRACK just engaged) starts at its first.
    if (path_ == Path::kRoute) resume_leg_ = out_.track.leg_index;
    if (path_ == Path::kNone || path_ == Path::kLine) resume_leg_ = 0;
    if (ctrl_.set_heading_hold(static_cast<Scalar>(x_m), static_cast<Scalar>(y_m),
                               static_cast<Scalar>(course_rad)) != control::RouteStatus::kOk) {
      return false;
    }
    path_ = Path::kAvoid;
    line_heading_rad_ = course_rad;
    begin_turn();
    return true;
  }

  bool hold_heading(double x_m, double y_m, double heading_rad) noexcept override {
    if (path_ != Path::kLine || heading_rad != line_heading_rad_) {
      if (ctrl_.set_heading_hold(static_cast<Scalar>(x_m), static_cast<Scalar>(y_m),
                                 static_cast<Scalar>(heading_rad)) != control::RouteStatus::kOk) {
        return false;
      }
      path_ = Path::kLine;
      line_heading_rad_ = heading_rad;
      begin_turn();
    }
    return true;
  }

  bool rejoin(double x_m, double y_m) noexcept override {
    if (path_ != Path::kAvoid && path_ != Path::kRejoin) return follow_route();
    const RejoinPlan r = plan_rejoin(x_m, y_m);
    if (r.captured) {
      path_ = Path::kAvoid;  // so that follow_route resumes on leg L
      return follow_route();
    }
    if (path_ == Path::kRejoin) return true;  // the line chosen when the rejoin began
    rejoin_to_x_m_ = r.to_x_m;
    rejoin_to_y_m_ = r.to_y_m;
    if (ctrl_.set_heading_hold(static_cast<Scalar>(x_m), static_cast<Scalar>(y_m),
                               static_cast<Scalar>(control::wrap_two_pi(r.course_rad))) !=
        control::RouteStatus::kOk) {
      return false;
    }
    path_ = Path::kRejoin;
    line_heading_rad_ = r.course_rad;
    begin_turn();
    return true;
  }

  double rejoin_course_rad(double x_m, double y_m) const noexcept override {
    if (path_ == Path::kRoute) return leg_course_rad(out_.track.leg_index);
    if (path_ != Path::kAvoid && path_ != Path::kRejoin) {
      return std::numeric_limits<double>::quiet_NaN();
    }
    // rejoin()'s own decisions, in its order.
    const RejoinPlan r = plan_rejoin(x_m, y_m);
    if (r.captured) return r.leg_course_rad;
    if (path_ == Path::kRejoin) return control::wrap_two_pi(line_heading_rad_);
    return control::wrap_two_pi(r.course_rad);
  }

  const SteerOutput& step(const control::NavInput& nav) noexcept override {
    assert(path_ != Path::kNone && "a path is chosen before every step");
    steer_turn(nav);
    if (std::isfinite(nav.speed_mps)) last_speed_mps_ = static_cast<double>(nav.speed_mps);
    const control::TrackStatus st = ctrl_.step(nav, out_.track);
    out_.arrived = out_.track.arrived && path_ == Path::kRoute;
    shape_order(st);
    switch (st) {
      case control::TrackStatus::kOk:
      case control::TrackStatus::kObstacleRejected:
        out_.status = out_.track.certified ? SteerStatus::kOk : SteerStatus::kFallback;
        break;
      case control::TrackStatus::kSolverFallback:
        out_.status = SteerStatus::kFallback;
        break;
      case control::TrackStatus::kNotConfigured:
        out_.status = SteerStatus::kNotReady;
        break;
      case control::TrackStatus::kInvalidInput:
      case control::TrackStatus::kNoPath:
      case control::TrackStatus::kInternalError:
        out_.status = SteerStatus::kInvalidInput;
        break;
    }
    return out_;
  }

  void reset() noexcept override {
    ctrl_.reset();
    hold_.reset();
    // A held heading is re-anchored at the vessel's position on the next HEADING_HOLD tick
    // (an avoidance leg on the next tick that still avoids).
    if (path_ == Path::kLine) path_ = Path::kNone;
    if (path_ == Path::kRejoin) path_ = Path::kAvoid;  // a new rejoin line from where it is
    turning_ = false;
  }
  [[nodiscard]] int np() const noexcept override { return Np; }
  [[nodiscard]] int nc() const noexcept override { return Nc; }

 private:
  // The solved order through the turn-back hold (rudder_hold.hpp): sensor noise reaches
  // the order through the MPC's gains on the filtered state, the hold keeps it from
  // reversing the rudder. A held order (invalid input, internal error) or an uncertified
  // one (not sent) is not a new order and does not pass through it.
  void shape_order(control::TrackStatus st) noexcept {
    if (st == control::TrackStatus::kOk || st == control::TrackStatus::kObstacleRejected)
      out_.track.rudder_cmd_rad = hold_.step(out_.track.rudder_cmd_rad);
  }

  enum class Path : std::uint8_t { kNone, kRoute, kLine, kAvoid, kRejoin };

  // The rejoin from (x_m, y_m) to the leg left (from waypoint L to L + 1): captured when the
  // route is within the capture distance (then the route is taken up again), else the point
  // kRejoinAheadFactor x |xte| ahead on the leg and the course to it. rejoin() and
  // rejoin_course_rad() both decide by it, so the course judged is the one steered.
  struct RejoinPlan {
    bool captured = false;
    double to_x_m = 0, to_y_m = 0;
    double course_rad = 0;      // to (to_x_m, to_y_m), atan2 range
    double leg_course_rad = 0;  // the leg's, [0, 2 pi)
  };
  [[nodiscard]] int clamped_leg(int leg) const noexcept {
    const int last = route_count_ - 2;
    return leg < 0 ? 0 : (leg > last ? last : leg);
  }
  [[nodiscard]] double leg_course_rad(int leg) const noexcept {
    const auto li = static_cast<std::size_t>(clamped_leg(leg));
    const double dx = static_cast<double>(route_[li + 1].x_m - route_[li].x_m);
    const double dy = static_cast<double>(route_[li + 1].y_m - route_[li].y_m);
    return control::wrap_two_pi(std::atan2(dx, dy));
  }
  [[nodiscard]] RejoinPlan plan_rejoin(double x_m, double y_m) const noexcept {
    const auto li = static_cast<std::size_t>(clamped_leg(resume_leg_));
    const double ax = static_cast<double>(route_[li].x_m), ay = static_cast<double>(route_[li].y_m);
    const double bx = static_cast<double>(route_[li + 1].x_m);
    const double by = static_cast<double>(route_[li + 1].y_m);
    const double len = std::hypot(bx - ax, by - ay);
    const double tx = (bx - ax) / len, ty = (by - ay) / len;
    const double along = (x_m - ax) * tx + (y_m - ay) * ty;
    const double xte = (x_m - ax) * ty - (y_m - ay) * tx;
    const double closing_mps =
        last_speed_mps_ / std::sqrt(1.0 + kRejoinAheadFactor * kRejoinAheadFactor);
    const double capture_m = std::fmax(kRejoinCaptureMin_m, closing_mps * kRejoinCaptureLead_s);
    RejoinPlan r;
    r.leg_course_rad = control::wrap_two_pi(std::atan2(tx, ty));
    if (std::fabs(xte) <= capture_m) {
      r.captured = true;
      return r;
    }
    double to = along + kRejoinAheadFactor * std::fabs(xte);
    if (to > len) to = len;
    if (to < 0) to = 0;
    r.to_x_m = ax + to * tx;
    r.to_y_m = ay + to * ty;
    r.course_rad = std::atan2(r.to_x_m - x_m, r.to_y_m - y_m);
    return r;
  }

  // A new held-heading, avoidance or rejoin line is anchored where the vessel is when the
  // turn onto it begins. Kept there, the turn's advance and transfer leave the vessel metres off
  // the line on the side it came from, and the controller's answer to that cross-track error is an
  // intercept beyond the new course: 35 to 40 deg past it after a 60 deg turn at 1 m/s
  // (usv-sim, colreg-head-on-1mps), a turn to port toward a vessel passed port to port; 50 deg
  // past a new held heading 55 deg away at 2 m/s (Autopilot.HeadingHoldTurnDoesNotOvershoot-
  // TheCommandedHeading). So the line follows the vessel until the turn ends and is taken
  // from there.
  void begin_turn() noexcept {
    turning_ = true;
    turn_sign_ = 0;
  }
  void steer_turn(const control::NavInput& nav) noexcept {
    if (!turning_ || path_ == Path::kRoute || path_ == Path::kNone) {
      turning_ = false;
      return;
    }
    // A tick without a usable heading or position neither ends the turn nor moves the line
    // (step() reports the input).
    if (!std::isfinite(nav.heading_rad) || !std::isfinite(nav.x_m) || !std::isfinite(nav.y_m)) {
      return;
    }
    const double err = control::wrap_pi(static_cast<double>(nav.heading_rad) - line_heading_rad_);
    const int sign = err > 0 ? 1 : (err < 0 ? -1 : 0);
    if (turn_sign_ == 0) turn_sign_ = sign;
    if (std::fabs(err) <= kTurnDone_rad || sign != turn_sign_) {
      turning_ = false;
      // The turn carried the vessel off the line to the rejoin point: aimed at it again from
      // here (a few degrees), or the route's end, when it is the rejoin point, is missed.
      if (path_ == Path::kRejoin) {
        const double dx = rejoin_to_x_m_ - static_cast<double>(nav.x_m);
        const double dy = rejoin_to_y_m_ - static_cast<double>(nav.y_m);
        if (std::hypot(dx, dy) > kReaimMin_m) {
          const double course = control::wrap_two_pi(std::atan2(dx, dy));
          if (ctrl_.move_line(nav.x_m, nav.y_m, static_cast<Scalar>(course)) ==
              control::RouteStatus::kOk) {
            line_heading_rad_ = course;
          }
        }
      }
      return;
    }
    // Finite input (checked above): the move cannot fail.
    (void)ctrl_.move_line(nav.x_m, nav.y_m, static_cast<Scalar>(line_heading_rad_));
  }

  control::TrackController<Np, Nc> ctrl_{};
  control::TurnBackHold hold_{};
  SteerOutput out_{};
  std::array<control::Waypoint, kMaxWaypoints> route_{};
  int route_count_ = 0;
  Path path_ = Path::kNone;
  double line_heading_rad_ = 0;
  int resume_leg_ = 0;                            // the route's leg when an avoidance leg began
  double rejoin_to_x_m_ = 0, rejoin_to_y_m_ = 0;  // the route point the rejoin leg aims at
  double last_speed_mps_ = 0;                     // of the last step: the rejoin's capture distance
  bool turning_ = false;                          // turning onto a new line: it follows the vessel
  int turn_sign_ = 0;  // the sign of the heading error when the turn began
  double spectral_radius_ = 0;
};

template <int Np, int Nc>
SteeringInitStatus build(const BoardConfig& b, const MissionConfig& m,
                         std::unique_ptr<Steering>& out, char* why, std::size_t why_len) {
  auto s = std::make_unique<TrackSteering<Np, Nc>>();
  const SteeringInitStatus st = s->configure(b, m, why, why_len);
  if (st == SteeringInitStatus::kOk) out = std::move(s);
  return st;
}

}  // namespace

const char* to_string(SteeringInitStatus s) noexcept {
  switch (s) {
    case SteeringInitStatus::kOk:
      return "ok";
    case SteeringInitStatus::kHorizonNotCompiled:
      return "horizon pair not compiled";
    case SteeringInitStatus::kModelRejected:
      return "model/weights/limits rejected";
    case SteeringInitStatus::kRouteRejected:
      return "route rejected";
    case SteeringInitStatus::kUnstable:
      return "unstable closed loop";
    case SteeringInitStatus::kObstacleRejected:
      return "obstacle rejected";
  }
  return "?";
}

SteeringInitStatus make_steering(const BoardConfig& board, const MissionConfig& mission,
                                 std::unique_ptr<Steering>& out, char* why, std::size_t why_len) {
  if (why != nullptr && why_len > 0) why[0] = '\0';
  const int np = mission.controller.Np;
  const int nc = mission.controller.Nc;
  if (np == 10 && nc == 10) return build<10, 10>(board, mission, out, why, why_len);
  if (np == 20 && nc == 20) return build<20, 20>(board, mission, out, why, why_len);
  if (np == 60 && nc == 10) return build<60, 10>(board, mission, out, why, why_len);
  if (np == 80 && nc == 10) return build<80, 10>(board, mission, out, why, why_len);
  std::snprintf(why, why_len, "Np=%d Nc=%d is not a compiled pair (10/10, 20/20, 60/10, 80/10)", np,
                nc);
  return SteeringInitStatus::kHorizonNotCompiled;
}

}  // namespace usv::fw
