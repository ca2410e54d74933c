#include "usv/fw/autopilot.hpp"

#include <cassert>
#include <cmath>
#include <cstdio>

#include "usv/control/angles.hpp"
#include "usv/n2k/can_id.hpp"
#include "usv/n2k/pgns.hpp"

namespace usv::fw {
namespace {

// An IDENTIFY command refused, counted by its reason. O(1).
void count_identify_refusal(ModeReason reason, FirmwareDiagnostics& d) noexcept {
  switch (reason) {
    case ModeReason::kRefusedNoHeading:
      ++d.identify_refused_no_heading;
      break;
    case ModeReason::kRefusedNoRudderFeedback:
      ++d.identify_refused_no_rudder_feedback;
      break;
    case ModeReason::kRefusedTooSlow:
      ++d.identify_refused_too_slow;
      break;
    case ModeReason::kRefusedNotOpenWater:
      ++d.identify_refused_not_open_water;
      break;
    case ModeReason::kRefusedAlarm:
      ++d.identify_refused_alarm;
      break;
    default:
      ++d.identify_refused_other;
      break;
  }
}

// The manoeuvre's counters into the firmware's, as the traffic stage's are. O(1).
void copy_identify_counters(const IdentifyDiagnostics& m, FirmwareDiagnostics& d) noexcept {
  const auto ended = [&m](IdentifyOutcome o) { return m.ended[static_cast<std::size_t>(o)]; };
  d.identify_started = m.started;
  d.identify_identified = ended(IdentifyOutcome::kIdentified);
  d.identify_aborted_alarm = ended(IdentifyOutcome::kAlarm);
  d.identify_aborted_sensor_lost = ended(IdentifyOutcome::kSensorLost);
  d.identify_aborted_obstacle = ended(IdentifyOutcome::kObstacle);
  d.identify_aborted_too_slow = ended(IdentifyOutcome::kTooSlow);
  d.identify_aborted_duration = ended(IdentifyOutcome::kDurationExceeded);
  d.identify_aborted_poor_fit = ended(IdentifyOutcome::kPoorFit);
  d.identify_cancelled = ended(IdentifyOutcome::kCancelled);
  d.identify_chain_breaks = m.chain_breaks;
}

void set_why(char* why, std::size_t len, const char* text) {
  if (why != nullptr && len > 0) std::snprintf(why, len, "%s", text);
}

double deg(double rad) { return rad * 180.0 / control::kPi; }

// The board's [colreg] with the mission's keys in place of its own.
control::ColregParams colreg_params(const BoardConfig& board, const MissionConfig& mission) {
  return with_keys(board.colreg, mission.colreg);
}

// The target table's safety domain keeps the COLREG clearance between hulls.
AisTargetConfig ais_config(const BoardConfig& board, const MissionConfig& mission) {
  AisTargetConfig c;
  c.domain.min_clearance_m = colreg_params(board, mission).min_cpa_m;
  c.own_mmsi = board.own_mmsi;
  return c;
}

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
      traffic_(ais_config(board, mission), colreg_params(board, mission)),
      guard_(board),
      publisher_(board, port_, network_.claimer(), modes_, alarms_, diag_),
      router_(board, network_, port_, alarms_, inputs_, obstacles_, publisher_, diag_, logger),
      supervisor_(board, alarms_, diag_, logger),
      identify_(board) {
  router_.set_traffic(&traffic_);
}

Autopilot::~Autopilot() = default;

AutopilotStatus Autopilot::init(char* why, std::size_t why_len) {
  // The mission's [colreg] keys were each checked in their range; with the board's in place
  // of the others they must still fit together (the alteration limits).
  const control::ColregParams colreg = colreg_params(board_, mission_);
  if (control::validate(colreg) != control::ColregParamStatus::kOk) {
    if (why != nullptr && why_len > 0) {
      std::snprintf(why, why_len,
                    "colreg: the mission's [colreg] with the board's (min_alteration_deg %.1f, "
                    "max_alteration_deg %.1f): %s",
                    deg(static_cast<double>(colreg.min_alteration_rad)),
                    deg(static_cast<double>(colreg.max_alteration_rad)),
                    control::to_string(control::validate(colreg)));
    }
    return AutopilotStatus::kControllerRejected;
  }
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
  // Kernel-side filters: only the PGNs the autopilot reads pass (any source; trust is
  // checked per frame so untrusted senders are counted). Mask covers DP+PF(+PS for PDU2).
  static constexpr n2k::Pgn kRx[] = {n2k::pgn::kVesselHeading,
                                     n2k::pgn::kRateOfTurn,
                                     n2k::pgn::kPositionRapid,
                                     n2k::pgn::kCogSogRapid,
                                     n2k::pgn::kRudder,
                                     n2k::pgn::kMagneticVariation,
                                     n2k::pgn::kPropObstacle,
                                     n2k::pgn::kPropObstacleVelocity,
                                     n2k::pgn::kPropAutopilotCommand,
                                     n2k::pgn::kAisClassAPosition,
                                     n2k::pgn::kAisClassBPosition,
                                     n2k::pgn::kAisClassAStatic,
                                     n2k::pgn::kAisClassBStaticA,
                                     n2k::pgn::kAisClassBStaticB,
                                     n2k::pgn::kIsoRequest,
                                     n2k::pgn::kIsoAddressClaim,
                                     n2k::pgn::kSystemTime,
                                     n2k::pgn::kGnssPositionData};
  hal::CanFilter filters[sizeof kRx / sizeof kRx[0]];
  std::size_t nf = 0;
  for (const n2k::Pgn p : kRx) {
    hal::CanFilter& f = filters[nf++];
    f.extended = true;
    if (n2k::is_pdu1(p)) {
      f.id = (p & 0x3FF00u) << 8;
      f.mask = 0x3FF0000u;  // DP + PF; any destination (checked in software)
    } else {
      f.id = (p & 0x3FFFFu) << 8;
      f.mask = 0x3FFFF00u;
    }
  }
  if (port_.set_filters(filters, nf) != hal::CanStatus::kOk) {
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
  if (ch.changed() && ch.from == Mode::kIdentify && identify_.running()) {
    identify_.cancel(now_us);  // another command ended the manoeuvre
    report_identify(now_us);
  }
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
    const SensorValues& v = inputs_.values();
    cond.rudder_feedback_ok = inputs_.fresh(SensorRole::kRudder, now_us);
    cond.speed_ok =
        inputs_.fresh(SensorRole::kCogSog, now_us) && v.sog_mps >= board_.identify_min_speed_mps;
    cond.open_water = identify_clearance_m(now_us) >= 0.0;
    cond.no_alarm = alarms_.bits() == 0;
    heading_rad = v.heading_rad;  // the manoeuvre returns to the present heading
  }
  const ModeChange ch = modes_.command(c.command, heading_rad, cond);
  if (ch.changed() && ch.to == Mode::kIdentify) identify_.start(now_us, heading_rad);
  if (ch.refused()) {
    ++diag_.commands_refused;
    if (c.command == ModeCommand::kIdentify) count_identify_refusal(ch.reason, diag_);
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

void Autopilot::track_traffic(std::uint64_t now_us) noexcept {
  const SensorValues& v = inputs_.values();
  OwnShip own;
  own.valid = inputs_.datum_ok() && inputs_.freshness(SensorRole::kPosition).ever();
  own.x_m = estimate_.x_m();
  own.y_m = estimate_.y_m();
  // Over ground: the GNSS course and speed while fresh, else the heading at the estimate's
  // speed (a current makes the two differ; CPA wants the ground track).
  const bool cog_ok = inputs_.fresh(SensorRole::kCogSog, now_us) && std::isfinite(v.cog_rad);
  const double course = cog_ok ? v.cog_rad : v.heading_rad;
  const double speed = cog_ok ? v.sog_mps : estimate_.speed_mps();
  own.vx_mps = speed * std::sin(course);
  own.vy_mps = speed * std::cos(course);
  const double heading =
      inputs_.fresh(SensorRole::kHeading, now_us) && v.heading_true ? v.heading_rad : course;
  traffic_.tick(now_us, own, heading, log_);
  diag_.ais = traffic_.table().diagnostics();
  diag_.colreg = traffic_.colreg_diagnostics();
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
        static_cast<std::uint32_t>(obstacles_.fill(now_us, start_us_, nav_, &traffic_));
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
  (void)obstacles_.fill(now_us, start_us_, nav_, &traffic_);
  double margin = 1.0e300;
  const double x = estimate_.x_m();
  const double y = estimate_.y_m();
  for (int i = 0; i < nav_.obstacle_count; ++i) {
    const control::Obstacle& o = nav_.obstacles[static_cast<std::size_t>(i)];
    const double a = static_cast<double>(o.radius_m);
    const double edge =
        std::hypot(static_cast<double>(o.x_m) - x, static_cast<double>(o.y_m) - y) - a;
    const double safety =
        std::fmax(static_cast<double>(o.lambda0) * a, board_.identify_clearance_m);
    margin = std::fmin(margin, edge - safety);
  }
  return margin;
}

double Autopilot::steer_identify(std::uint64_t now_us) noexcept {
  IdentifyInput in;
  const SensorValues& v = inputs_.values();
  in.heading_rad = v.heading_rad;
  in.rate_radps = v.rate_radps;
  in.rudder_fb_rad = v.rudder_fb_rad;
  in.speed_mps = v.sog_mps;
  in.heading_fresh = inputs_.fresh(SensorRole::kHeading, now_us);
  in.rate_fresh = inputs_.fresh(SensorRole::kRateOfTurn, now_us);
  in.rudder_fresh = inputs_.fresh(SensorRole::kRudder, now_us);
  in.speed_fresh = inputs_.fresh(SensorRole::kCogSog, now_us);
  in.alarm_bits = alarms_.bits();
  in.clearance_m = identify_clearance_m(now_us);
  const IdentifyStep st = identify_.step(now_us, in);
  if (!st.ended) return st.rudder_order_rad;
  report_identify(now_us);
  const ModeChange ch = modes_.identify_ended(identify_.start_heading_rad());
  report_mode(ch, to_string(identify_.result().outcome), now_us);
  return guard_.last_rad();  // this tick; HEADING_HOLD steers from the next
}

void Autopilot::report_identify(std::uint64_t now_us) noexcept {
  const IdentifyResult& r = identify_.result();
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
  track_traffic(now_us);               // AIS targets ranked, encounters decided
  obstacles_.expire(now_us);
  steer(now_us);  // NavEstimate -> Steering -> CommandGuard
  copy_identify_counters(identify_.diagnostics(), diag_);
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
