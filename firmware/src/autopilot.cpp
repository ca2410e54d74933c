#include "usv/fw/autopilot.hpp"

#include <cassert>
#include <cmath>
#include <cstdio>
#include <limits>

#include "usv/control/angles.hpp"

namespace usv::fw {
namespace {

void set_why(char* why, std::size_t len, const char* text) {
  if (why != nullptr && len > 0) std::snprintf(why, len, "%s", text);
}

double deg(double rad) { return rad * 180.0 / control::kPi; }

}  // namespace

Autopilot::Autopilot(const BoardConfig& board, const MissionConfig& mission, hal::CanBus& bus,
                     Logger& logger) noexcept
    : board_(board),
      mission_(mission),
      log_(logger),
      alarms_(logger, modes_),
      network_(board, diag_, logger),
      port_(bus, network_.claimer(), diag_, alarms_),
      inputs_(board, network_.claimer()),
      estimate_(board),
      obstacles_(board, mission),
      traffic_(board, mission, diag_, logger, alarms_),
      guard_(board),
      publisher_(board, port_, network_.claimer(), modes_, alarms_, diag_),
      router_(board, network_, port_, alarms_, inputs_, obstacles_, publisher_, diag_, logger),
      supervisor_(board, alarms_, diag_, logger),
      identify_(board, publisher_, diag_, logger) {
  router_.set_traffic(&traffic_.traffic());
}

Autopilot::~Autopilot() = default;

AutopilotStatus Autopilot::init(char* why, std::size_t why_len) {
  if (!traffic_.check(why, why_len)) return AutopilotStatus::kControllerRejected;
  char reason[1024] = {};
  SteeringInitStatus s = make_steering(board_, mission_, steering_, reason, sizeof reason);
  if (s == SteeringInitStatus::kOk && !estimate_.configure(mission_, reason, sizeof reason)) {
    steering_.reset();
    s = SteeringInitStatus::kModelRejected;
  }
  if (s != SteeringInitStatus::kOk) {
    if (why != nullptr && why_len > 0) {
      std::snprintf(why, why_len, "controller: %s: %s", to_string(s), reason);
    }
    return s == SteeringInitStatus::kUnstable ? AutopilotStatus::kUnstable
                                              : AutopilotStatus::kControllerRejected;
  }
  if (mission_.datum_given) {
    control::GeodeticDatum datum{};
    if (control::make_datum(control::deg_to_rad(mission_.datum_lat_deg),
                            control::deg_to_rad(mission_.datum_lon_deg), 0.0,
                            datum) == control::GeodesyStatus::kOk) {
      inputs_.set_datum(datum);
      traffic_.set_datum(datum);
    }
  }
  const ReceiveFilters filters = receive_filters();
  if (port_.set_filters(filters.data(), filters.size()) != hal::CanStatus::kOk) {
    set_why(why, why_len, "bus refused the acceptance filters");
    return AutopilotStatus::kFilterRejected;
  }
  // The date the World Magnetic Model is evaluated at, for magnetic headings: the
  // firmware's build date until a trusted source sends the bus's date (126992 / 129029,
  // SensorInputs::take_date). It is within the models' range for years after a build,
  // and the declination drifts by ~0.1 deg a year: an old build errs by that much per year.
  double year = std::nan("");
  const bool year_ok = decimal_year_from_build_date(__DATE__, year);
  inputs_.set_decimal_year(year);
  log_event(log_, 0,
            "magnetic variation: frame, else 127258 from sources.variation, else "
            "compass.magnetic_variation_deg%s, else "
            "World Magnetic Model at the position fix for %s %.2f (build date, until a trusted "
            "126992 or 129029 gives the date)",
            board_.has_magnetic_variation() ? " (set)" : " (unset)",
            year_ok ? "date" : "no date:", year_ok ? year : 0.0);
  network_.configure();
  initialised_ = true;
  log_event(log_, 0, "init controller Np=%d Nc=%d board=%s mission=%s datum=%s", steering_->np(),
            steering_->nc(), board_.name.c_str(), mission_.name.c_str(),
            inputs_.datum_ok() ? "yes" : "none (129025 ignored, TRACK unavailable)");
  return AutopilotStatus::kOk;
}

void Autopilot::start(std::uint64_t now_us) noexcept {
  assert(initialised_ && "init() succeeded before start()");
  started_ = true;
  start_us_ = now_us;
  network_.start(port_, now_us);
  publisher_.heartbeat_due();  // after the claim hold-off
  log_event(log_, now_us, "start address=%u mode=%s", address(), to_string(modes_.mode()));
}

void Autopilot::restart_controller() noexcept {
  if (steering_) steering_->reset();
  estimate_.reset_filters();
}

void Autopilot::report_mode(const ModeChange& ch, const char* cause,
                            std::uint64_t now_us) noexcept {
  if (ch.changed() && ch.from == Mode::kIdentify) identify_.left(now_us);
  if (ch.changed()) {
    ++diag_.mode_changes;
    alarms_.request_status();
    restart_controller();
    log_event(log_, now_us, "mode %s -> %s (%s%s%s) held=%.1fdeg", to_string(ch.from),
              to_string(ch.to), to_string(ch.reason), cause[0] ? ", " : "", cause,
              deg(modes_.held_heading_rad()));
  } else if (ch.refused()) {
    log_event(log_, now_us, "mode %s kept (%s%s%s)", to_string(ch.from), to_string(ch.reason),
              cause[0] ? ", " : "", cause);
  }
}

EngageConditions Autopilot::conditions(std::uint64_t now_us) const noexcept {
  EngageConditions c;
  c.heading_ok =
      inputs_.fresh(SensorRole::kHeading, now_us) && inputs_.fresh(SensorRole::kRateOfTurn, now_us);
  c.position_ok = inputs_.datum_ok() && inputs_.fresh(SensorRole::kPosition, now_us);
  c.route_ok = mission_.waypoint_count >= 2 && modes_.mode() != Mode::kArrived;
  c.heading_true = inputs_.values().heading_true;
  return c;
}

void Autopilot::handle_command(const CommandMsg& c, std::uint64_t now_us) noexcept {
  if (have_command_seq_ && c.sequence == last_command_seq_) {
    ++diag_.commands_repeated;  // a repeated frame of the same command: act once
    return;
  }
  have_command_seq_ = true;
  last_command_seq_ = c.sequence;
  // Freshness at the command's own time (frames still to be settled at the tick do not
  // count yet).
  EngageConditions cond = conditions(now_us);
  double heading_rad = c.heading_rad;
  if (c.command == ModeCommand::kIdentify) {
    // The manoeuvre returns to the present heading.
    heading_rad =
        identify_.conditions(now_us, inputs_, identify_clearance_m(now_us), alarms_.bits(), cond);
  }
  const ModeChange ch = modes_.command(c.command, heading_rad, cond);
  if (c.command == ModeCommand::kIdentify) identify_.commanded(ch, now_us, heading_rad);
  if (ch.refused()) {
    ++diag_.commands_refused;
  } else {
    ++diag_.commands_accepted;
  }
  char cause[48];
  std::snprintf(cause, sizeof cause, "cmd %s seq=%u", to_string(c.command), c.sequence);
  report_mode(ch, cause, now_us);
}

void Autopilot::operator_command(ModeCommand command, std::uint64_t now_us) noexcept {
  CommandMsg c;
  c.command = command;
  c.heading_rad =
      inputs_.freshness(SensorRole::kHeading).ever() ? inputs_.values().heading_rad : std::nan("");
  // Never the sequence of the last command, which would be taken as its repetition.
  c.sequence = have_command_seq_ ? static_cast<std::uint8_t>(last_command_seq_ + 1u) : 0u;
  handle_command(c, now_us);
}

void Autopilot::handle_frame(const hal::CanFrame& f, std::uint64_t now_us) noexcept {
  ++rec_.frames;
  CommandMsg c;
  if (router_.route(f, now_us, estimate_.x_m(), estimate_.y_m(), c)) handle_command(c, now_us);
}

std::size_t Autopilot::drain(std::uint64_t now_us) noexcept {
  hal::CanFrame f;
  std::size_t taken = 0;
  for (; taken < kMaxFramesPerTick; ++taken) {
    const hal::CanStatus s = port_.receive(f);
    if (s == hal::CanStatus::kWouldBlock) break;
    port_.result(s, now_us);
    if (s != hal::CanStatus::kOk) break;
    handle_frame(f, now_us);
  }
  return taken;
}

void Autopilot::receive_frames(std::uint64_t now_us) noexcept { (void)drain(now_us); }

void Autopilot::supervise_sensors(std::uint64_t now_us) noexcept {
  const Mode mode = modes_.mode();
  const bool steering = mode == Mode::kHeadingHold || mode == Mode::kTrack ||
                        mode == Mode::kIdentify ||
                        (mode == Mode::kArrived && modes_.arrived_holds_heading());
  supervisor_.sensors(now_us, inputs_, steering, mode == Mode::kTrack);
}

void Autopilot::supervise_position(std::uint64_t now_us) noexcept {
  if (supervisor_.dead_reckoning_expired(now_us, inputs_, modes_.mode() == Mode::kTrack)) {
    // HEADING_HOLD on the course being steered when the fix was lost.
    const ModeChange ch =
        modes_.position_fallback(static_cast<double>(steer_->track.path_angle_rad));
    supervisor_.fallen_back(now_us);
    report_mode(ch, "dead-reckoning limit", now_us);
  }
  supervisor_.position_alarms(now_us, inputs_);
}

void Autopilot::steer(std::uint64_t now_us) noexcept {
  const Mode mode = modes_.mode();
  const bool holds =
      mode == Mode::kHeadingHold || (mode == Mode::kArrived && modes_.arrived_holds_heading());
  const bool tracking = mode == Mode::kTrack;
  const bool failsafe = supervisor_.failsafe();
  double cmd = 0.0;
  rec_.controller_ran = false;
  bool solver_fallback = false;
  bool control_fault = false;
  if (mode == Mode::kIdentify) {
    cmd = steer_identify(now_us);
    steering_active_ = false;
  } else if (!(holds || tracking)) {
    cmd = 0.0;  // STANDBY, ARRIVED with standby: centred
    steering_active_ = false;
  } else if (failsafe) {
    cmd = guard_.hold_or_centre();
    steering_active_ = false;
  } else {
    assert(steering_ && "init() built the controller before a mode that steers");
    if (!steering_active_) restart_controller();
    steering_active_ = true;
    estimate_.controller_input(now_us, inputs_, guard_.last_rad(), nav_);
    rec_.obstacles =
        static_cast<std::uint32_t>(obstacles_.fill(now_us, start_us_, nav_, &traffic_.traffic()));
    ++diag_.controller_calls;
    // TRACK giving way to another vessel: the avoidance leg along the COLREG course (the MPC's
    // 4.8 s horizon and 30 m offset cap cannot make a rule 8 alteration); the route again
    // once every encounter that asked for one is released.
    double avoid_course = 0;
    const bool avoiding = tracking && traffic_.avoidance_course(avoid_course);
    const bool path_ok = avoiding ? steering_->avoid(estimate_.x_m(), estimate_.y_m(), avoid_course)
                         : tracking ? steering_->rejoin(estimate_.x_m(), estimate_.y_m())
                                    : steering_->hold_heading(estimate_.x_m(), estimate_.y_m(),
                                                              modes_.held_heading_rad());
    rec_.avoiding = avoiding;
    if (path_ok) {
      estimate_.filter(nav_);
      steer_ = &steering_->step(nav_);
    } else {
      no_output_ = SteerOutput{};
      no_output_.status = SteerStatus::kInvalidInput;
      steer_ = &no_output_;
    }
    rec_.controller_ran = true;
    if (steer_->track.gain_switched) ++diag_.gain_switches;
    switch (steer_->status) {
      case SteerStatus::kOk:
        cmd = guard_.certified(static_cast<double>(steer_->track.rudder_cmd_rad));
        break;
      case SteerStatus::kFallback:
        // Uncertified: not sent (the guard holds, then ramps to centre).
        ++diag_.solver_fallbacks;
        solver_fallback = true;
        cmd = guard_.fallback();
        break;
      case SteerStatus::kInvalidInput:
      case SteerStatus::kNotReady:
        ++diag_.controller_rejects;
        control_fault = true;
        cmd = guard_.hold_or_centre();
        break;
    }
    if (tracking && steer_->arrived) {
      const ModeChange ch = modes_.arrived(board_.arrival_action == ArrivalAction::kHoldHeading
                                               ? ArrivalBehaviour::kHoldHeading
                                               : ArrivalBehaviour::kStandby,
                                           static_cast<double>(steer_->track.path_angle_rad));
      report_mode(ch, "last waypoint", now_us);
    }
  }
  alarms_.set(Alarm::kSolverFallback, solver_fallback, now_us);
  if (!control_fault && std::isfinite(cmd)) alarms_.set(Alarm::kControlFault, false, now_us);
  if (control_fault) alarms_.set(Alarm::kControlFault, true, now_us);
  bool blocked = false;
  const double safe = guard_.sanitise(cmd, diag_, blocked);
  if (blocked) alarms_.set(Alarm::kControlFault, true, now_us);
  rec_.rudder_cmd_rad = safe;
  rec_.steer_status = steer_->status;
  rec_.iterations =
      rec_.controller_ran ? static_cast<std::uint32_t>(steer_->track.solver_iterations) : 0;
}

double Autopilot::identify_clearance_m(std::uint64_t now_us) noexcept {
  (void)obstacles_.fill(now_us, start_us_, nav_, &traffic_.traffic());
  return identify_.clearance_m(nav_, estimate_.x_m(), estimate_.y_m());
}

double Autopilot::steer_identify(std::uint64_t now_us) noexcept {
  const IdentifyStep st =
      identify_.step(now_us, inputs_, alarms_.bits(), identify_clearance_m(now_us));
  if (!st.ended) return st.rudder_order_rad;
  const IdentifyManoeuvre& m = identify_.manoeuvre();
  const ModeChange ch = modes_.identify_ended(m.start_heading_rad());
  report_mode(ch, to_string(m.result().outcome), now_us);
  return guard_.last_rad();  // this tick; HEADING_HOLD steers from the next
}

void Autopilot::supervise_output(std::uint64_t now_us) noexcept {
  supervisor_.outputs(now_us, inputs_,
                      TickOutcome{guard_.last_rad(), rec_.controller_ran,
                                  modes_.mode() == Mode::kTrack, steer_->track, timing_});
}

PublishInput Autopilot::publish_input() const noexcept {
  return PublishInput{guard_.last_rad(),
                      rec_.controller_ran,
                      *steer_,
                      inputs_.freshness(SensorRole::kHeading).ever(),
                      inputs_.values().heading_rad,
                      timing_,
                      inputs_.values().heading_true,
                      inputs_.values().heading_reference_unknown};
}

void Autopilot::publish(std::uint64_t now_us) noexcept {
  network_.publish(port_, alarms_, now_us);
  publisher_.publish(publish_input(), tick_count_, now_us);
}

void Autopilot::record() noexcept {
  rec_.mode = modes_.mode();
  rec_.alarms = alarms_.bits();
  rec_.heading_rad = inputs_.values().heading_rad;
  rec_.heading_true = inputs_.values().heading_true;
  rec_.heading_reference_unknown = inputs_.values().heading_reference_unknown;
  rec_.variation_rad = inputs_.values().variation_rad;
  rec_.variation_source = inputs_.values().variation_source;
  rec_.yaw_rate_radps = inputs_.values().rate_radps;
  rec_.x_m = estimate_.x_m();
  rec_.y_m = estimate_.y_m();
  rec_.speed_mps = estimate_.speed_mps();
  rec_.position_dead_reckoned = supervisor_.dead_reckoning();
  rec_.xte_m = static_cast<double>(steer_->track.xte_m);
  rec_.heading_error_rad = static_cast<double>(steer_->track.heading_error_rad);
  rec_.heading_to_steer_rad = static_cast<double>(steer_->track.psi_path_rad);
  rec_.rudder_feedback_rad = inputs_.values().rudder_fb_rad;
  rec_.leg = steer_->leg();
}

void Autopilot::run_tick(std::uint64_t now_us) noexcept {
  assert(started_ && "start() before the first tick");
  rec_ = TickRecord{};
  rec_.now_us = now_us;
  // BusPort -> SensorInputs, Network, ObstacleTracks (bounded: the rest waits in the queue)
  if (drain(now_us) == kMaxFramesPerTick) ++diag_.frames_deferred_ticks;
  port_.recover_if_idle(now_us);       // an interface back up with nothing to read
  inputs_.settle(now_us);              // frames without a receive time: fresh from now
  supervise_sensors(now_us);           // heading / rate / speed / rudder-feedback alarms
  estimate_.advance(now_us, inputs_);  // position (fix or dead reckoning), speed
  supervise_position(now_us);          // dead-reckoning limit: TRACK -> HEADING_HOLD
  // The course steered once no encounter asks for an alteration (after one, the rejoin leg):
  // an alteration is released only while that course is no risk. None outside TRACK.
  const double resume_course_rad =
      modes_.mode() == Mode::kTrack && steering_
          ? steering_->rejoin_course_rad(estimate_.x_m(), estimate_.y_m())
          : std::numeric_limits<double>::quiet_NaN();
  traffic_.tick(now_us, inputs_, estimate_, resume_course_rad);  // encounters decided
  obstacles_.expire(now_us);
  steer(now_us);             // NavEstimate -> Steering -> CommandGuard
  supervise_output(now_us);  // jam, off-track, off-heading, overrun
  publish(now_us);           // Network, Publisher
  alarms_.flush(now_us);     // log summaries of rate-limited lines
  router_.flush(now_us);
  record();
  ++tick_count_;
}

void Autopilot::shutdown(std::uint64_t now_us) noexcept {
  const ModeChange ch = modes_.command(ModeCommand::kStandby, 0.0, EngageConditions{});
  report_mode(ch, "shutdown", now_us);
  guard_.centre();
  rec_.controller_ran = false;
  const PublishInput in = publish_input();
  publisher_.rudder(0.0, now_us);
  publisher_.heading_track(in, now_us);
  publisher_.status(in, now_us);
  log_event(log_, now_us, "shutdown: rudder centred, ticks=%llu overruns=%llu",
            static_cast<unsigned long long>(tick_count_),
            static_cast<unsigned long long>(timing_.overruns));
}

void Autopilot::note_tick_timing(const TickStats& stats) noexcept {
  timing_ = stats;
  diag_.skipped_ticks = stats.skipped_ticks;
  diag_.worst_compute_us = stats.max_compute_us;
}

}  // namespace usv::fw
