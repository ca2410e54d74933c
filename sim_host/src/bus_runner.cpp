#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <memory>

#include "usv/control/angles.hpp"
#include "usv/control/tuning_defaults.hpp"
#include "usv/n2k/messages.hpp"
#include "usv/n2k/proprietary.hpp"
#include "usv/sim/ais_transponder.hpp"
#include "usv/sim/path.hpp"
#include "usv/sim/runner.hpp"

namespace usv::sim {

const char* to_string(RunStatus s) noexcept {
  switch (s) {
    case RunStatus::kOk:
      return "ok";
    case RunStatus::kCollision:
      return "collision";
    case RunStatus::kNoFirmware:
      return "no-firmware";
    case RunStatus::kBusError:
      return "bus-error";
    case RunStatus::kOutputError:
      return "output-error";
  }
  return "?";
}

namespace {

constexpr std::uint64_t kTickUs = control::tuning::kTickPeriod_us;
constexpr std::uint64_t kIsoClaimHoldOffUs = 250000;  // ISO 11783-5 claim hold-off
// Sensor rates (docs/scenarios.md): what a small boat's AHRS, GNSS and rudder sensor send.
// Heading, rate and position are aligned with the 80 ms tick: the lock-step firmware stamps
// frames with the tick's time (simulated time is not the kernel's), so a sample that is
// older than its stamp would be an unmodelled delay of 0-100 ms that beats against the tick
// and shakes the rudder. On the boat the firmware carries each sample forward by its real
// age from the receive timestamp instead (firmware/src/autopilot.cpp).
constexpr std::uint64_t kHeadingPeriodUs = 40000;   // 127250 + 127251, 25 Hz
constexpr std::uint64_t kPositionPeriodUs = 80000;  // 129025, 12.5 Hz
constexpr std::uint64_t kCogSogPeriodUs = 250000;   // 129026, 4 Hz
constexpr std::uint64_t kRudderPeriodUs = 100000;   // 127245 feedback, 10 Hz
// 127258 from the GNSS, 1 Hz: a multiple of the heading period, so no new measuring instant.
constexpr std::uint64_t kVariationPeriodUs = 1000000;
constexpr std::uint64_t kObstaclePeriodUs = 200000;  // 65400 (+65401), 5 Hz

const char* mode_name(std::uint8_t m) {
  switch (m) {
    case 0:
      return "STANDBY";
    case 1:
      return "HEADING_HOLD";
    case 2:
      return "TRACK";
    case 3:
      return "ARRIVED";
    case 4:
      return "IDENTIFY";
  }
  return "UNKNOWN";
}

struct FileCloser {
  void operator()(std::FILE* f) const {
    if (f != nullptr) std::fclose(f);
  }
};

class Session {
 public:
  Session(const Scenario& sc, const SimAddresses& a, hal::CanBus& bus, hal::MonotonicClock& wall,
          hal::ManualClock* stamp, FirmwarePeer* peer, const RunOptions& opt)
      : sc_(sc),
        bus_(bus),
        wall_(wall),
        stamp_(stamp),
        peer_(peer),
        opt_(opt),
        world_(sc, opt.step_us),
        frames_(a, sc.route),
        ais_(sc.traffic, sc.route, a.ais, a.manufacturer_code),
        ais_name_(a.ais_name) {
    frames_.set_compass(sc.environment);
  }

  RunResult run();

 private:
  void send(const hal::CanFrame& f);
  void log(const hal::CanFrame& f);
  // Reads frames; with want_order, until the autopilot's 127245 order arrives or the
  // timeout passes. Returns true when the order arrived.
  bool drain(bool want_order, std::uint32_t timeout_ms);
  bool wait_for_claim(std::uint32_t timeout_ms);
  void send_device_claims();
  void publish_due();
  // [identify]: IDENTIFY from start_s until the status says so, TRACK once it has ended.
  bool identify_command(hal::CanFrame& f) {
    if (identified_) return !engaged_ && frames_.command_track(command_seq_, f);
    if (identifying_ || world_.now_s() < sc_.identify.start_s) return false;
    return frames_.command_identify(command_seq_, f);
  }
  void record_row();

  const Scenario& sc_;
  hal::CanBus& bus_;
  hal::MonotonicClock& wall_;
  hal::ManualClock* stamp_;
  FirmwarePeer* peer_;
  const RunOptions& opt_;
  World world_;
  SimFrames frames_;
  AisTransponder ais_;  // silent without [[traffic]] that has AIS
  std::uint64_t ais_name_;
  std::unique_ptr<std::FILE, FileCloser> dump_;
  std::vector<TrajectoryRow> rows_;
  FirmwareFigures fig_;
  double order_rad_ = 0.0;
  bool have_status_ = false;
  std::uint8_t mode_ = 0;
  bool engaged_ = false;
  bool identifying_ = false;  // [identify]: the status said IDENTIFY
  bool identified_ = false;   // ... and then another mode: TRACK is sent from then on
  std::uint16_t flags_ = 0;
  std::uint8_t command_seq_ = 0;
  std::uint64_t send_failures_ = 0;
  bool claimed_ = false;
};

void Session::log(const hal::CanFrame& f) {
  if (dump_) {
    const std::string l = candump_line(f, world_.now_us(), opt_.iface);
    std::fprintf(dump_.get(), "%s\n", l.c_str());
  }
}

void Session::send(const hal::CanFrame& f) {
  if (stamp_ != nullptr) (void)stamp_->set_us(world_.now_us());
  for (int attempt = 0; attempt < 200; ++attempt) {
    const hal::CanStatus s = bus_.send(f);
    if (s == hal::CanStatus::kOk) {
      log(f);
      return;
    }
    if (s != hal::CanStatus::kWouldBlock || (peer_ != nullptr && peer_->in_process())) break;
    // A full socket buffer on a real interface drains within microseconds; the content and
    // order of the frames stay the same, so waiting keeps the run deterministic.
    wall_.sleep_until_us(wall_.now_us() + 1000);
  }
  ++send_failures_;
}

bool Session::drain(bool want_order, std::uint32_t timeout_ms) {
  const std::uint64_t deadline = wall_.now_us() + std::uint64_t{timeout_ms} * 1000u;
  for (;;) {
    hal::CanFrame f;
    while (bus_.receive(f) == hal::CanStatus::kOk) {
      log(f);
      const SimFrames::Rx rx = frames_.decode(f);
      switch (rx.kind) {
        case SimFrames::Rx::kRudderOrder:
          order_rad_ = rx.rudder_order_rad;
          if (want_order) return true;
          break;
        case SimFrames::Rx::kStatus: {
          const std::uint16_t rising = static_cast<std::uint16_t>(rx.fault_flags & ~flags_);
          if (rising & (n2k::fault::kHeadingStale | n2k::fault::kRateStale)) {
            fig_.failsafe_entries = fig_.failsafe_entries.value_or(0) + 1;
          }
          if (rising != 0) ++fig_.alarms_seen;
          fig_.fault_flags_ever =
              static_cast<std::uint16_t>(fig_.fault_flags_ever | rx.fault_flags);
          flags_ = rx.fault_flags;
          fig_.tick_overruns = rx.overruns;
          mode_ = rx.mode;
          have_status_ = true;
          if (mode_ == 2 || mode_ == 3) engaged_ = true;
          if (mode_ == 4) identifying_ = true;
          if (identifying_ && mode_ != 4) identified_ = true;  // the manoeuvre has ended
          break;
        }
        case SimFrames::Rx::kIdentifyResult: {
          if (!fig_.identified) fig_.identified.emplace();
          IdentifiedFigures& id = *fig_.identified;
          id.outcome = rx.identify_outcome;
          if (rx.identify_page == 0) {
            id.page0 = true;
            id.K_per_s = rx.id_a;
            id.T_s = rx.id_b;
            id.rudder_offset_rad = rx.id_c;
          } else {
            id.page1 = true;
            id.speed_mps = rx.id_a;
            id.fit_rms_degps = rx.id_b;
          }
          break;
        }
        case SimFrames::Rx::kAddressClaim:
          if (rx.device_function == 150) claimed_ = true;
          break;
        case SimFrames::Rx::kClaimRequest:
          send_device_claims();
          break;
        case SimFrames::Rx::kRejected:
          ++fig_.frames_rejected;
          break;
        case SimFrames::Rx::kOther:
          break;
      }
    }
    if (!want_order) return false;
    if (peer_ != nullptr && peer_->in_process()) return false;  // nothing more can come
    const std::uint64_t now = wall_.now_us();
    if (now >= deadline) return false;
    const std::uint64_t left = deadline - now;
    (void)bus_.wait_readable(static_cast<std::uint32_t>(left < 100000u ? left : 100000u));
  }
}

void Session::send_device_claims() {
  std::array<hal::CanFrame, kMaxSimDevices> claims{};
  const std::size_t n = frames_.device_claims(claims);
  for (std::size_t i = 0; i < n; ++i) send(claims[i]);
  hal::CanFrame f;
  if (ais_.active()) {
    if (ais_name_ != 0) {
      if (n2k::encode(n2k::address_claim_of(ais_name_), ais_.address(), n2k::kGlobalAddress, f) ==
          n2k::EncodeStatus::kOk) {
        send(f);
      }
    } else if (ais_.claim(f)) {
      send(f);
    }
  }
}

bool Session::wait_for_claim(std::uint32_t timeout_ms) {
  const std::uint64_t deadline = wall_.now_us() + std::uint64_t{timeout_ms} * 1000u;
  while (!claimed_) {
    (void)drain(false, 0);
    if (claimed_ || (peer_ != nullptr && peer_->in_process())) break;
    if (wall_.now_us() >= deadline) break;
    (void)bus_.wait_readable(100000u);
  }
  return claimed_;
}

void Session::publish_due() {
  const std::uint64_t t = world_.now_us();
  hal::CanFrame f;
  if (ais_.active()) {
    std::array<hal::CanFrame, kAisMaxFramesPerStep> ais{};
    const std::size_t n = ais_.due(t, ais);
    for (std::size_t i = 0; i < n; ++i) send(ais[i]);
  }
  // Measure once per instant and in a fixed order, so noise draws are reproducible.
  if (t % kHeadingPeriodUs != 0 && t % kPositionPeriodUs != 0 && t % kCogSogPeriodUs != 0 &&
      t % kRudderPeriodUs != 0 && t % kObstaclePeriodUs != 0) {
    return;
  }
  const Measurements m = world_.measure();
  // Before the heading of the same instant, so the first magnetic heading already has it.
  if (t % kVariationPeriodUs == 0 && sc_.environment.variation_from_gnss && m.position_ok &&
      frames_.variation(f)) {
    send(f);
  }
  if (t % kHeadingPeriodUs == 0) {
    if (m.heading_ok && frames_.heading(m, f)) send(f);
    if (m.rate_ok && frames_.rate(m, f)) send(f);
  }
  if (t % kPositionPeriodUs == 0 && m.position_ok && frames_.position(m, f)) send(f);
  if (t % kCogSogPeriodUs == 0 && m.cogsog_ok && frames_.cog_sog(m, f)) send(f);
  if (t % kRudderPeriodUs == 0 && m.rudder_ok && frames_.rudder_feedback(m, f)) send(f);
  if (t % kObstaclePeriodUs == 0 && m.obstacles_ok) {
    const PlantState& x = world_.state();
    for (std::size_t i = 0; i < sc_.obstacles.size(); ++i) {
      double ox = 0.0, oy = 0.0;
      world_.obstacle_position(i, ox, oy);
      const double dx = ox - x[kX];
      const double dy = oy - x[kY];
      const double range = std::hypot(dx, dy);
      if (range > sc_.environment.obstacle_range_m) continue;
      const double bearing = control::wrap_two_pi(std::atan2(dx, dy));
      const auto id = static_cast<std::uint8_t>(i);
      if (frames_.obstacle(id, range, bearing, 0.5 * sc_.obstacles[i].diameter_m, f)) send(f);
      const ObstacleSpec& o = sc_.obstacles[i];
      if ((o.vx_mps != 0.0 || o.vy_mps != 0.0) &&
          frames_.obstacle_velocity(id, o.vx_mps, o.vy_mps, f)) {
        send(f);
      }
    }
  }
}

void Session::record_row() {
  const PlantState& x = world_.state();
  TrajectoryRow r;
  r.t_s = world_.now_s();
  r.x_m = x[kX];
  r.y_m = x[kY];
  const double psi = world_.heading_rad();
  r.heading_deg = control::rad_to_deg(psi);
  r.yaw_rate_dps = control::rad_to_deg(x[kR]);
  const PathError pe = path_error(sc_.route.waypoints, x[kX], x[kY]);
  r.xte_m = pe.xte_m;
  r.heading_error_deg = control::rad_to_deg(control::wrap_pi(psi - pe.course_rad));
  r.rudder_cmd_deg = control::rad_to_deg(order_rad_);
  r.rudder_deg = control::rad_to_deg(world_.rudder_rad());
  r.mode = have_status_ ? mode_name(mode_) : "none";
  rows_.push_back(std::move(r));
}

RunResult Session::run() {
  RunResult res;
  if (!opt_.out_dir.empty()) {
    dump_.reset(std::fopen((opt_.out_dir + "/candump.log").c_str(), "w"));
    if (!dump_) {
      res.status = RunStatus::kOutputError;
      res.message = opt_.out_dir + "/candump.log: cannot write";
      return res;
    }
  }
  if (!frames_.datum_ok()) {
    res.status = RunStatus::kBusError;
    res.message = "route datum unusable for 129025";
    return res;
  }
  // The devices claim their addresses as they power up (an autopilot already running
  // learns their NAMEs from these; one that starts later asks, and is answered in drain).
  send_device_claims();
  if (!wait_for_claim(opt_.startup_timeout_ms) && (peer_ == nullptr || !peer_->in_process())) {
    std::fprintf(stderr, "usv-sim: no address claim from the autopilot within %u ms; going on\n",
                 opt_.startup_timeout_ms);
  }
  const std::uint64_t end_us = static_cast<std::uint64_t>(std::llround(sc_.duration_s * 1e6));
  const std::uint64_t steps_per_tick = kTickUs / opt_.step_us;
  const Waypoint& goal = sc_.route.waypoints.back();
  std::uint64_t goal_at_us = 0;
  bool at_goal = false;
  std::uint32_t consecutive_timeouts = 0;
  const std::uint64_t wall_start = wall_.now_us();
  publish_due();  // t = 0
  for (std::uint32_t tick = 0;; ++tick) {
    hal::CanFrame f;
    if (!sc_.identify.enabled) {
      if (!engaged_ && frames_.command_track(command_seq_, f)) {
        send(f);
        command_seq_ = static_cast<std::uint8_t>(command_seq_ >= 252 ? 0 : command_seq_ + 1);
      }
    } else if (identify_command(f)) {
      send(f);
      command_seq_ = static_cast<std::uint8_t>(command_seq_ >= 252 ? 0 : command_seq_ + 1);
    }
    if (frames_.clock(tick, f)) send(f);
    if (peer_ != nullptr) (void)peer_->pump(world_.now_us());
    // ISO 11783-5: after its address claim a device sends nothing else for 250 ms, so the
    // ticks inside that window bring no rudder order. Wait a little for one anyway (an
    // external autopilot then has the tick's frames before the next clock frame) and do
    // not count its absence.
    const bool claim_hold_off = world_.now_us() < kIsoClaimHoldOffUs;
    const std::uint32_t timeout = claim_hold_off ? std::min(opt_.tick_timeout_ms, 300u)
                                  : tick == 0    ? opt_.startup_timeout_ms
                                                 : opt_.tick_timeout_ms;
    if (drain(true, timeout) || claim_hold_off) {
      consecutive_timeouts = 0;
    } else {
      ++fig_.lockstep_timeouts;
      if (++consecutive_timeouts >= opt_.max_consecutive_timeouts) {
        res.status = RunStatus::kNoFirmware;
        res.message = "the autopilot did not answer " + std::to_string(consecutive_timeouts) +
                      " clock frames in a row (tick " + std::to_string(tick) + ")";
        break;
      }
    }
    world_.set_rudder_order(order_rad_);
    record_row();
    const PlantState& x = world_.state();
    if (!at_goal &&
        std::hypot(x[kX] - goal.x_m, x[kY] - goal.y_m) <= sc_.route.acceptance_radius_m) {
      at_goal = true;
      goal_at_us = world_.now_us();
    }
    // One whole line every 5 simulated seconds: it survives a serial console (vcan-run's
    // QEMU guest), where a carriage-return progress bar would not.
    if (opt_.progress && world_.now_us() % 5000000u == 0) {
      std::fprintf(stderr,
                   "usv-sim: t=%5.1f/%.0f s  x=%7.2f y=%7.2f  xte=%6.2f m  rudder=%6.1f deg  %s\n",
                   world_.now_s(), sc_.duration_s, x[kX], x[kY], rows_.back().xte_m,
                   rows_.back().rudder_deg, rows_.back().mode.c_str());
    }
    if (world_.now_us() >= end_us) break;
    if (at_goal && world_.now_us() >= goal_at_us + static_cast<std::uint64_t>(std::llround(
                                                       opt_.stop_after_goal_s * 1e6))) {
      break;
    }
    for (std::uint64_t s = 0; s < steps_per_tick; ++s) {
      world_.step();
      publish_due();
    }
    if (opt_.realtime) wall_.sleep_until_us(wall_start + (tick + 1u) * kTickUs);
  }
  if (send_failures_ > 0 && res.status == RunStatus::kOk) {
    std::fprintf(stderr, "usv-sim: %llu frames could not be sent\n",
                 static_cast<unsigned long long>(send_failures_));
  }
  fig_.frames_rejected += frames_.decode_diag.rejected();
  if (peer_ != nullptr) peer_->collect(fig_);
  res.metrics =
      compute_metrics(sc_, rows_, world_.min_clearance_m(), fig_, world_.traffic_min_clearance_m());
  res.rows = std::move(rows_);
  if (res.status == RunStatus::kOk && res.metrics.collided) {
    res.status = RunStatus::kCollision;
    if (res.metrics.traffic_collided) {
      const std::size_t i = res.metrics.traffic_collision;
      res.message = "collision with traffic[" + std::to_string(i) + "] (MMSI " +
                    std::to_string(sc_.traffic[i].mmsi) + "): minimum clearance to its hull " +
                    std::to_string(res.metrics.traffic[i].min_clearance_m) + " m";
    } else {
      res.message =
          "collision: minimum clearance " + std::to_string(res.metrics.min_clearance_m) + " m";
    }
  }
  if (!opt_.out_dir.empty()) {
    dump_.reset();
    if (!write_trajectory_csv(opt_.out_dir + "/trajectory.csv", res.rows) ||
        !write_metrics_json(opt_.out_dir + "/metrics.json", sc_, res.metrics, opt_.bus_mode)) {
      res.status = RunStatus::kOutputError;
      res.message = opt_.out_dir + ": cannot write the outputs";
    }
  }
  return res;
}

}  // namespace

RunResult run_lockstep(const Scenario& sc, const SimAddresses& addresses, hal::CanBus& bus,
                       hal::MonotonicClock& wall, hal::ManualClock* stamp, FirmwarePeer* peer,
                       const RunOptions& opt) {
  Session s(sc, addresses, bus, wall, stamp, peer, opt);
  return s.run();
}

}  // namespace usv::sim
