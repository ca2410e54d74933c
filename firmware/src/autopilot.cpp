#include "usv/fw/autopilot.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>

#include "usv/control/angles.hpp"
#include "usv/n2k/can_id.hpp"
#include "usv/n2k/messages.hpp"
#include "usv/n2k/pgns.hpp"

namespace usv::fw {
namespace {

constexpr double kPi = control::kPi;
constexpr std::uint64_t kStatusPeriodTicks = 3;  // 127237 + status: every 240 ms
constexpr std::uint64_t kXtePeriodTicks = 12;    // 129283: every 0.96 s
constexpr std::uint64_t kHeartbeatPeriodUs = 60000000;
constexpr std::uint32_t kMaxFallbackHoldTicks = 5;  // then ramp to centre
constexpr double kMinControlSpeed_mps = 0.3;        // the MPC's speed range
constexpr double kMaxControlSpeed_mps = 5.0;

static_assert(kMaxClaimable == kMaxClaimableAddress, "one claimable range");

enum PendingBit : std::uint32_t {
  kPendHeading = 1u << 0,
  kPendRate = 1u << 1,
  kPendPosition = 1u << 2,
  kPendSpeed = 1u << 3,
  kPendRudder = 1u << 4,
};

void set_why(char* why, std::size_t len, const char* text) {
  if (why != nullptr && len > 0) std::snprintf(why, len, "%s", text);
}

double deg(double rad) { return rad * 180.0 / kPi; }

}  // namespace

Autopilot::Autopilot(const BoardConfig& board, const MissionConfig& mission, hal::CanBus& bus,
                     Logger& logger, TimestampPolicy policy) noexcept
    : board_(board),
      mission_(mission),
      bus_(bus),
      log_(logger),
      policy_(policy),
      claimer_(0, board.preferred_address),
      jam_(board.rudder_jam_error_rad, board.rudder_jam_time_us),
      off_track_(board.off_track_alarm_m),
      off_heading_(board.off_heading_alarm_rad) {}

Autopilot::~Autopilot() = default;

AutopilotStatus Autopilot::init(char* why, std::size_t why_len) {
  char reason[200] = {};
  const SteeringInitStatus s = make_steering(board_, mission_, steering_, reason, sizeof reason);
  if (s != SteeringInitStatus::kOk) {
    if (why != nullptr && why_len > 0) {
      std::snprintf(why, why_len, "controller: %s: %s", to_string(s), reason);
    }
    return s == SteeringInitStatus::kUnstable ? AutopilotStatus::kUnstable
                                              : AutopilotStatus::kControllerRejected;
  }
  if (mission_.datum_given) {
    datum_ok_ = control::make_datum(control::deg_to_rad(mission_.datum_lat_deg),
                                    control::deg_to_rad(mission_.datum_lon_deg), 0.0,
                                    datum_) == control::GeodesyStatus::kOk;
  }
  // Kernel-side filters: only the PGNs the autopilot reads pass (any source; trust is
  // checked per frame so untrusted senders are counted). Mask covers DP+PF(+PS for PDU2).
  static constexpr n2k::Pgn kRx[] = {n2k::pgn::kVesselHeading,
                                     n2k::pgn::kRateOfTurn,
                                     n2k::pgn::kPositionRapid,
                                     n2k::pgn::kCogSogRapid,
                                     n2k::pgn::kRudder,
                                     n2k::pgn::kPropObstacle,
                                     n2k::pgn::kPropObstacleVelocity,
                                     n2k::pgn::kPropAutopilotCommand,
                                     n2k::pgn::kPropLockstepClock,
                                     n2k::pgn::kIsoRequest,
                                     n2k::pgn::kIsoAddressClaim};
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
  if (bus_.set_filters(filters, nf) != hal::CanStatus::kOk) {
    set_why(why, why_len, "bus refused the acceptance filters");
    return AutopilotStatus::kFilterRejected;
  }
  n2k::AddressClaim& c = claim_msg_;
  c.unique_number = board_.iso_name.unique_number;
  c.manufacturer_code = board_.iso_name.manufacturer_code;
  c.device_instance_lower = board_.iso_name.device_instance_lower;
  c.device_instance_upper = board_.iso_name.device_instance_upper;
  c.device_function = board_.iso_name.device_function;
  c.device_class = board_.iso_name.device_class;
  c.system_instance = board_.iso_name.system_instance;
  c.industry_group = board_.iso_name.industry_group;
  c.arbitrary_address_capable = board_.iso_name.arbitrary_address_capable;
  claimer_ = AddressClaimer(n2k::name_of(c), board_.preferred_address);
  initialised_ = true;
  log_event(log_, 0, "init controller Np=%d Nc=%d board=%s mission=%s datum=%s", steering_->np(),
            steering_->nc(), board_.name.c_str(), mission_.name.c_str(),
            datum_ok_ ? "yes" : "none (129025 ignored, TRACK unavailable)");
  return AutopilotStatus::kOk;
}

void Autopilot::start(std::uint64_t now_us) noexcept {
  started_ = true;
  start_us_ = now_us;
  last_tick_us_ = now_us;
  // Every device answers a global request for 60928 with its claim: that fills the table
  // of who holds which address, which a move after a contention and the sources trusted
  // by NAME need (devices already on the bus do not claim again by themselves).
  send_claim_request(now_us);
  send_claim(claimer_.start(now_us), now_us);
  heartbeat_due_ = true;  // after the claim hold-off
  log_event(log_, now_us, "start address=%u mode=%s", claimer_.address(), to_string(modes_.mode()));
}

std::uint64_t Autopilot::stamp(const hal::CanFrame& f, std::uint64_t now_us) const noexcept {
  if (policy_ == TimestampPolicy::kTickTime || f.timestamp_us == 0) return now_us;
  return f.timestamp_us;
}

void Autopilot::set_alarm(Alarm a, bool on, std::uint64_t now_us) noexcept {
  if (!alarms_.set(a, on)) return;
  status_due_ = true;
  log_event(log_, now_us, "alarm %s %s mode=%s", to_string(a), on ? "RAISED" : "cleared",
            to_string(modes_.mode()));
}

void Autopilot::report_mode(const ModeChange& ch, const char* cause,
                            std::uint64_t now_us) noexcept {
  if (ch.changed()) {
    ++diag_.mode_changes;
    status_due_ = true;
    if (steering_) steering_->reset();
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
  c.heading_ok = heading_.fresh(now_us, board_.heading_timeout_us) &&
                 rate_.fresh(now_us, board_.rate_timeout_us);
  c.position_ok = datum_ok_ && position_.fresh(now_us, board_.position_timeout_us);
  c.route_ok = mission_.waypoint_count >= 2 && modes_.mode() != Mode::kArrived;
  return c;
}

void Autopilot::handle_command(const CommandMsg& c, std::uint64_t now_us) noexcept {
  if (have_command_seq_ && c.sequence == last_command_seq_) {
    ++diag_.commands_repeated;  // a repeated frame of the same command: act once
    return;
  }
  have_command_seq_ = true;
  last_command_seq_ = c.sequence;
  // Freshness at the command's own time (pending tick-time stamps are not applied yet).
  const ModeChange ch = modes_.command(c.command, c.heading_rad, conditions(now_us));
  if (ch.refused()) {
    ++diag_.commands_refused;
  } else {
    ++diag_.commands_accepted;
  }
  char cause[48];
  std::snprintf(cause, sizeof cause, "cmd %s seq=%u", to_string(c.command), c.sequence);
  report_mode(ch, cause, now_us);
}

namespace {

// The first role of `s` that lists this address / this NAME, or nullptr. O(roles).
const char* role_of_address(const TrustedSources& s, std::uint8_t sa) noexcept {
  for (const auto& [role, list] : trusted_roles(s)) {
    if (list->contains(sa)) return role;
  }
  return nullptr;
}

const char* role_of_name(const TrustedSources& s, std::uint64_t name) noexcept {
  for (const auto& [role, list] : trusted_roles(s)) {
    if (list->has_name(name)) return role;
  }
  return nullptr;
}

}  // namespace

int Autopilot::trust_rank(const SourceList& list, std::uint8_t sa) const noexcept {
  int rank = -1;
  for (std::uint8_t i = 0; i < list.count; ++i) {
    if (list.address[i] == sa) rank = list.address_rank[i];
  }
  std::uint64_t name = 0;
  if (list.name_count != 0 && claimer_.name_at(sa, name)) {
    for (std::uint8_t i = 0; i < list.name_count; ++i) {
      if (list.name[i] == name && (rank < 0 || list.name_rank[i] < rank)) rank = list.name_rank[i];
    }
  }
  return rank;
}

void Autopilot::note_trusted_claim(std::uint8_t sa, std::uint64_t their, bool had_owner,
                                   std::uint64_t previous, bool had_address,
                                   std::uint8_t previous_address, std::uint64_t now_us) noexcept {
  const auto name = static_cast<unsigned long long>(their);
  if (had_owner && previous != their) {
    if (const char* role = role_of_name(board_.sources, previous); role != nullptr) {
      ++diag_.trusted_name_moves;
      log_event(log_, now_us, "trusted NAME %016llx (%s) lost address %u to NAME %016llx",
                static_cast<unsigned long long>(previous), role, sa, name);
    }
  }
  if (const char* role = role_of_name(board_.sources, their); role != nullptr) {
    if (sa > kMaxClaimableAddress) {
      ++diag_.trusted_name_moves;
      log_event(log_, now_us, "trusted NAME %016llx (%s) cannot claim: its frames are not used",
                name, role);
    } else if (!had_address) {
      log_event(log_, now_us, "trusted NAME %016llx (%s) at address %u", name, role, sa);
    } else if (previous_address != sa) {
      ++diag_.trusted_name_moves;
      log_event(log_, now_us, "trusted NAME %016llx (%s) moved from address %u to %u", name, role,
                previous_address, sa);
    }
  }
  if (sa > kMaxClaimableAddress) return;
  if (const char* role = role_of_address(board_.sources, sa); role != nullptr) {
    if (had_owner && previous != their) {
      // Trusted by address: whoever holds it now is believed. Say so loudly.
      ++diag_.trusted_address_owner_changes;
      log_event(log_, now_us,
                "WARNING trusted address %u (%s) now claimed by NAME %016llx, was %016llx: "
                "its frames are trusted (list the NAME in [sources] to follow the device)",
                sa, role, name, static_cast<unsigned long long>(previous));
    } else if (!had_owner) {
      log_event(log_, now_us, "trusted address %u (%s) held by NAME %016llx", sa, role, name);
    }
  }
}

void Autopilot::send_claim_request(std::uint64_t now_us) noexcept {
  n2k::IsoRequest r;
  r.requested_pgn = n2k::pgn::kIsoAddressClaim;
  hal::CanFrame f;
  if (n2k::encode(r, kNullAddress, n2k::kGlobalAddress, f) != n2k::EncodeStatus::kOk) {
    ++diag_.encode_failed;
    return;
  }
  ++diag_.iso_requests_sent;
  transmit(f, now_us);
}

void Autopilot::handle_address_claim(const hal::CanFrame& f, std::uint64_t now_us) noexcept {
  n2k::AddressClaim other;
  if (n2k::decode(f, other, diag_.decode) != n2k::DecodeStatus::kOk) {
    ++diag_.frames_rejected;
    return;
  }
  const std::uint8_t old = claimer_.address();
  const std::uint64_t their = n2k::name_of(other);
  const std::uint8_t sa = n2k::parse_id(f.id).source;
  // Who held this address, and where this NAME was, before the claim is taken in.
  std::uint64_t previous = 0;
  const bool had_owner = claimer_.name_at(sa, previous);
  bool had_address = false;
  std::uint8_t previous_address = 0;
  for (unsigned a = 0; a <= kMaxClaimableAddress && !had_address; ++a) {
    std::uint64_t n = 0;
    if (claimer_.name_at(static_cast<std::uint8_t>(a), n) && n == their) {
      had_address = true;
      previous_address = static_cast<std::uint8_t>(a);
    }
  }
  const ClaimTx tx = claimer_.on_claim(sa, their, now_us);
  if (their != claimer_.name()) {
    note_trusted_claim(sa, their, had_owner, previous, had_address, previous_address, now_us);
  }
  const auto name = static_cast<unsigned long long>(their);
  switch (tx.event) {
    case ClaimEvent::kDefended:
      ++diag_.address_conflicts;
      ++diag_.address_defended;
      log_event(log_, now_us, "address %u contested by NAME %016llx: defended", old, name);
      break;
    case ClaimEvent::kMoved:
      ++diag_.address_conflicts;
      ++diag_.address_changes;
      log_event(log_, now_us, "address %u lost to NAME %016llx: claiming %u", old, name, tx.source);
      break;
    case ClaimEvent::kCannotClaim:
      ++diag_.address_conflicts;
      ++diag_.address_cannot_claim;
      log_event(log_, now_us, "address %u lost to NAME %016llx: cannot claim (%s), not sending",
                old, name,
                name_arbitrary_capable(claimer_.name()) ? "no free address" : "fixed address");
      set_alarm(Alarm::kAddressLost, true, now_us);
      break;
    default:
      break;
  }
  send_claim(tx, now_us);
}

template <typename Msg, typename Apply>
void Autopilot::take_sensor(const hal::CanFrame& f, const SensorRole& role, std::uint8_t source,
                            std::uint64_t rx_us, std::uint32_t pending_bit, Freshness& fresh,
                            Apply&& apply) noexcept {
  const int rank = trust_rank(role.trusted, source);
  if (rank < 0) {
    ++diag_.frames_untrusted;
    return;
  }
  const auto r = static_cast<std::size_t>(rank);
  if (!role.priority.admit(r, rx_us, role.timeout_us)) {
    ++diag_.frames_standby_source;  // an earlier source of the role is delivering
    return;
  }
  Msg m;
  if (n2k::decode(f, m, diag_.decode) != n2k::DecodeStatus::kOk) {
    ++diag_.frames_rejected;
    return;
  }
  switch (apply(static_cast<const Msg&>(m))) {
    case SensorTake::kRejected:
      ++diag_.frames_rejected;
      return;
    case SensorTake::kIgnored:
      return;
    case SensorTake::kFresh:
      break;
  }
  const int was = role.priority.active();
  if (role.priority.used(r, rx_us)) {
    ++diag_.source_switches;
    if (rank > was) {
      log_event(log_, rx_us,
                "%s: failover to source %d of sources.%s (address %u): source %d silent", role.name,
                rank + 1, role.name, source, was + 1);
    } else {
      log_event(log_, rx_us, "%s: back to source %d of sources.%s (address %u), from source %d",
                role.name, rank + 1, role.name, source, was + 1);
    }
  }
  // Lock-step: the simulator's frames belong to the tick that takes them, not to the
  // host's receive clock.
  if (policy_ == TimestampPolicy::kTickTime) {
    pending_fresh_ |= pending_bit;
  } else {
    fresh.accept(rx_us);
  }
}

bool Autopilot::handle_frame(const hal::CanFrame& f, std::uint64_t now_us,
                             ClockMsg* clock) noexcept {
  ++diag_.frames_received;
  ++rec_.frames;
  if (!f.extended) {
    ++diag_.frames_not_extended;
    return false;
  }
  const n2k::CanId id = n2k::parse_id(f.id);
  const std::uint8_t sa = id.source;
  const std::uint64_t t = stamp(f, now_us);
  const BoardConfig& b = board_;
  const auto untrusted = [this]() { ++diag_.frames_untrusted; };
  const auto reject = [this]() { ++diag_.frames_rejected; };
  if (id.pgn == n2k::pgn::kIsoAddressClaim) {
    handle_address_claim(f, now_us);
    return false;
  }
  if (sa == claimer_.address()) {
    ++diag_.frames_own_address;  // our own frames (TX echo, a replayed log)
    return false;
  }
  switch (id.pgn) {
    case n2k::pgn::kVesselHeading:
      take_sensor<n2k::VesselHeading>(
          f, {b.sources.heading, heading_src_, b.heading_timeout_us, "heading"}, sa, t,
          kPendHeading, heading_, [this](const n2k::VesselHeading& m) {
            if (!m.heading_rad) return SensorTake::kRejected;
            heading_rad_ = *m.heading_rad;
            return SensorTake::kFresh;
          });
      return false;
    case n2k::pgn::kRateOfTurn:
      take_sensor<n2k::RateOfTurn>(
          f, {b.sources.rate_of_turn, rate_src_, b.rate_timeout_us, "rate_of_turn"}, sa, t,
          kPendRate, rate_, [this](const n2k::RateOfTurn& m) {
            if (!m.rate_radps) return SensorTake::kRejected;
            rate_radps_ = *m.rate_radps;
            return SensorTake::kFresh;
          });
      return false;
    case n2k::pgn::kPositionRapid:
      take_sensor<n2k::PositionRapid>(
          f, {b.sources.position, position_src_, b.position_timeout_us, "position"}, sa, t,
          kPendPosition, position_, [this](const n2k::PositionRapid& m) {
            if (!m.latitude_deg || !m.longitude_deg) return SensorTake::kRejected;
            control::LocalPoint p;
            if (!datum_ok_ ||
                control::geodetic_to_local(datum_, control::deg_to_rad(*m.latitude_deg),
                                           control::deg_to_rad(*m.longitude_deg),
                                           p) != control::GeodesyStatus::kOk) {
              return SensorTake::kRejected;
            }
            fix_x_m_ = p.east_m;
            fix_y_m_ = p.north_m;
            ++fix_seq_;
            return SensorTake::kFresh;
          });
      return false;
    case n2k::pgn::kCogSogRapid:
      take_sensor<n2k::CogSogRapid>(f,
                                    {b.sources.cog_sog, speed_src_, b.speed_timeout_us, "cog_sog"},
                                    sa, t, kPendSpeed, speed_, [this](const n2k::CogSogRapid& m) {
                                      if (!m.sog_mps) return SensorTake::kRejected;
                                      sog_mps_ = *m.sog_mps;
                                      cog_rad_ = m.cog_rad ? *m.cog_rad : std::nan("");
                                      return SensorTake::kFresh;
                                    });
      return false;
    case n2k::pgn::kRudder:
      take_sensor<n2k::Rudder>(
          f, {b.sources.rudder, rudder_src_, b.rudder_feedback_timeout_us, "rudder"}, sa, t,
          kPendRudder, rudder_fb_, [this](const n2k::Rudder& m) {
            if (!m.position_rad) return SensorTake::kRejected;
            if (m.instance && *m.instance != board_.rudder_instance) {
              return SensorTake::kIgnored;
            }
            rudder_fb_rad_ = *m.position_rad;
            return SensorTake::kFresh;
          });
      return false;
    case n2k::pgn::kIsoRequest: {
      n2k::IsoRequest r;
      if (n2k::decode(f, r, diag_.decode) != n2k::DecodeStatus::kOk) return reject(), false;
      if (r.requested_pgn == n2k::pgn::kIsoAddressClaim) {
        // Answered in every state (from 254 in "cannot claim").
        const ClaimTx tx = claimer_.on_request(id.destination, now_us);
        if (tx.event == ClaimEvent::kRequestAnswered) ++diag_.iso_requests_answered;
        send_claim(tx, now_us);
        return false;
      }
      if (id.destination != claimer_.address() && id.destination != n2k::kGlobalAddress) {
        return false;
      }
      if (r.requested_pgn == n2k::pgn::kHeartbeat) {
        ++diag_.iso_requests_answered;
        if (claimer_.may_transmit(now_us)) {
          send_heartbeat(now_us);
        } else {
          heartbeat_due_ = true;  // answered when the claim hold-off is over
        }
      } else {
        ++diag_.iso_requests_unsupported;
      }
      return false;
    }
    case n2k::pgn::kPropAutopilotCommand: {
      CommandMsg c;
      const n2k::DecodeStatus s =
          decode_command(f, b.proprietary_manufacturer_code, c, diag_.decode);
      if (s == n2k::DecodeStatus::kNotOurs) return ++diag_.frames_not_ours, false;
      if (!trusts(b.sources.command, sa)) {
        ++diag_.commands_unauthorised;
        log_event(log_, now_us, "command from untrusted address %u ignored", sa);
        return false;
      }
      if (s != n2k::DecodeStatus::kOk) return reject(), false;
      handle_command(c, now_us);
      return false;
    }
    case n2k::pgn::kPropObstacle: {
      ObstacleMsg o;
      const n2k::DecodeStatus s =
          decode_obstacle(f, b.proprietary_manufacturer_code, o, diag_.decode);
      if (s == n2k::DecodeStatus::kNotOurs) return ++diag_.frames_not_ours, false;
      if (!trusts(b.sources.perception, sa)) return untrusted(), false;
      if (s != n2k::DecodeStatus::kOk) return reject(), false;
      // Placed in the local frame from our own position estimate at reception.
      ObstacleTrack* slot = nullptr;
      for (auto& tr : obstacles_) {
        if (tr.used && tr.id == o.id) slot = &tr;
      }
      for (auto& tr : obstacles_) {
        if (slot == nullptr && !tr.used) slot = &tr;
      }
      if (slot == nullptr) return ++diag_.obstacles_dropped_full, false;
      if (!slot->used || slot->id != o.id) {
        *slot = ObstacleTrack{};
        slot->id = o.id;
      }
      slot->used = true;
      slot->rx_us = t;
      slot->x_m = est_x_m_ + o.range_m * std::sin(o.bearing_rad);
      slot->y_m = est_y_m_ + o.range_m * std::cos(o.bearing_rad);
      slot->radius_m = o.radius_m;
      return false;
    }
    case n2k::pgn::kPropObstacleVelocity: {
      ObstacleVelocityMsg v;
      const n2k::DecodeStatus s =
          decode_obstacle_velocity(f, b.proprietary_manufacturer_code, v, diag_.decode);
      if (s == n2k::DecodeStatus::kNotOurs) return ++diag_.frames_not_ours, false;
      if (!trusts(b.sources.perception, sa)) return untrusted(), false;
      if (s != n2k::DecodeStatus::kOk) return reject(), false;
      for (auto& tr : obstacles_) {
        if (tr.used && tr.id == v.id) {
          tr.vx_mps = v.vx_mps;
          tr.vy_mps = v.vy_mps;
          tr.have_velocity = true;
        }
      }
      return false;
    }
    case n2k::pgn::kPropLockstepClock: {
      ClockMsg c;
      const n2k::DecodeStatus s = decode_clock(f, b.proprietary_manufacturer_code, c, diag_.decode);
      if (s == n2k::DecodeStatus::kNotOurs) return ++diag_.frames_not_ours, false;
      if (s != n2k::DecodeStatus::kOk) return reject(), false;
      ++diag_.lockstep_clock_frames;
      if (clock != nullptr) {
        *clock = c;
        return true;
      }
      return false;
    }
    default:
      ++diag_.frames_unhandled_pgn;
      return false;
  }
}

bool Autopilot::poll_for_clock(std::uint64_t now_us, ClockMsg& clock) noexcept {
  hal::CanFrame f;
  for (std::size_t i = 0; i < kMaxFramesPerTick; ++i) {
    const hal::CanStatus s = bus_.receive(f);
    if (s != hal::CanStatus::kOk) {
      if (s != hal::CanStatus::kWouldBlock) bus_result(s, now_us);
      return false;
    }
    if (handle_frame(f, now_us, &clock)) return true;
  }
  return false;
}

void Autopilot::update_freshness(std::uint64_t now_us) noexcept {
  if (pending_fresh_ != 0) {
    if (pending_fresh_ & kPendHeading) heading_.accept(now_us);
    if (pending_fresh_ & kPendRate) rate_.accept(now_us);
    if (pending_fresh_ & kPendPosition) position_.accept(now_us);
    if (pending_fresh_ & kPendSpeed) speed_.accept(now_us);
    if (pending_fresh_ & kPendRudder) rudder_fb_.accept(now_us);
    pending_fresh_ = 0;
  }
  const BoardConfig& b = board_;
  const bool steering = modes_.mode() == Mode::kHeadingHold || modes_.mode() == Mode::kTrack ||
                        (modes_.mode() == Mode::kArrived && modes_.arrived_holds_heading());
  const bool heading_ok = heading_.fresh(now_us, b.heading_timeout_us);
  const bool rate_ok = rate_.fresh(now_us, b.rate_timeout_us);
  const bool was_failsafe = alarms_.active(Alarm::kHeadingLost) || alarms_.active(Alarm::kRateLost);
  // Heading/rate alarms matter while steering; in STANDBY they are reported only once a
  // sensor that was seen goes quiet (an unplugged compass is worth knowing about).
  set_alarm(Alarm::kHeadingLost, !heading_ok && (steering || heading_.ever()), now_us);
  set_alarm(Alarm::kRateLost, !rate_ok && (steering || rate_.ever()), now_us);
  const bool failsafe = alarms_.active(Alarm::kHeadingLost) || alarms_.active(Alarm::kRateLost);
  if (failsafe && !was_failsafe && steering) ++diag_.heading_failsafe_entries;
  set_alarm(Alarm::kSpeedLost, !speed_.fresh(now_us, b.speed_timeout_us) && steering, now_us);
  set_alarm(Alarm::kRudderFeedbackLost,
            rudder_fb_.ever() && !rudder_fb_.fresh(now_us, b.rudder_feedback_timeout_us), now_us);

  // Position estimate: the newest fix, carried forward on heading and speed (from the fix's
  // receive time to now, then tick by tick). Without a fresh fix in TRACK this is dead
  // reckoning, allowed for a bounded time before falling back to HEADING_HOLD.
  const double dt_s = have_last_tick_ && now_us > last_tick_us_
                          ? static_cast<double>(now_us - last_tick_us_) * 1e-6
                          : 0.0;
  const bool sog_ok = speed_.fresh(now_us, b.speed_timeout_us);
  const double speed = sog_ok ? sog_mps_ : b.nominal_speed_mps;
  // SOG is over the ground: carried along the COG (the crab angle of a cross current
  // included), the heading only when no usable COG is at hand.
  const double course =
      sog_ok && std::isfinite(cog_rad_) && sog_mps_ >= 0.5 ? cog_rad_ : heading_rad_;
  const double ve = speed * std::sin(course);
  const double vn = speed * std::cos(course);
  if (fix_seq_ != used_fix_seq_) {
    used_fix_seq_ = fix_seq_;
    const double age_s = now_us > position_.last_us()
                             ? static_cast<double>(now_us - position_.last_us()) * 1e-6
                             : 0.0;
    est_x_m_ = fix_x_m_ + (heading_ok ? ve * age_s : 0.0);
    est_y_m_ = fix_y_m_ + (heading_ok ? vn * age_s : 0.0);
  } else if (heading_ok) {
    est_x_m_ += ve * dt_s;
    est_y_m_ += vn * dt_s;
  }
  const bool fix_ok = datum_ok_ && position_.fresh(now_us, b.position_timeout_us);
  const bool dr = !fix_ok && modes_.mode() == Mode::kTrack;
  if (dr && !dead_reckoning_) {
    dr_since_us_ = now_us;
    ++diag_.position_dead_reckoning_entries;
  } else if (!dr && dead_reckoning_ && fix_ok) {
    log_event(log_, now_us, "position fix back after %.1f s dead reckoning",
              static_cast<double>(now_us - dr_since_us_) * 1e-6);
  }
  dead_reckoning_ = dr;
  if (dead_reckoning_ && now_us - dr_since_us_ > b.dead_reckoning_limit_us) {
    const ModeChange ch = modes_.position_fallback(steer_out_.track_course_rad);
    ++diag_.position_fallbacks;
    set_alarm(Alarm::kPositionFallback, true, now_us);
    report_mode(ch, "dead-reckoning limit", now_us);
    dead_reckoning_ = false;
  }
  set_alarm(Alarm::kPositionLost, dead_reckoning_, now_us);
  if (alarms_.active(Alarm::kPositionFallback) && fix_ok) {
    set_alarm(Alarm::kPositionFallback, false, now_us);
  }
  // Obstacles not refreshed in time are dropped (perception owns their lifetime).
  for (auto& tr : obstacles_) {
    if (tr.used && now_us > tr.rx_us && now_us - tr.rx_us > b.obstacle_timeout_us) {
      tr.used = false;
    }
  }
  rec_.speed_mps = speed;
}

double Autopilot::sanitise(double cmd_rad) noexcept {
  const BoardConfig& b = board_;
  if (!std::isfinite(cmd_rad)) {
    ++diag_.nonfinite_blocked;
    set_alarm(Alarm::kControlFault, true, rec_.now_us);
    cmd_rad = last_cmd_rad_;
  }
  double c = cmd_rad;
  const double lim = b.rudder_limit_rad;
  if (c > lim) c = lim;
  if (c < -lim) c = -lim;
  if (b.rudder_rate_limit_radps > 0.0) {
    const double step = b.rudder_rate_limit_radps * static_cast<double>(b.tick_period_us) * 1e-6;
    if (c > last_cmd_rad_ + step) c = last_cmd_rad_ + step;
    if (c < last_cmd_rad_ - step) c = last_cmd_rad_ - step;
  }
  if (std::fabs(c) < b.rudder_deadband_rad) c = 0.0;
  if (c != cmd_rad) ++diag_.command_clamped;
  return c;
}

void Autopilot::steer(std::uint64_t now_us) noexcept {
  const BoardConfig& b = board_;
  const Mode mode = modes_.mode();
  const bool holds =
      mode == Mode::kHeadingHold || (mode == Mode::kArrived && modes_.arrived_holds_heading());
  const bool tracking = mode == Mode::kTrack;
  const bool failsafe = alarms_.active(Alarm::kHeadingLost) || alarms_.active(Alarm::kRateLost);
  double cmd = 0.0;
  rec_.controller_ran = false;
  bool solver_fallback = false;
  bool control_fault = false;
  if (!(holds || tracking)) {
    cmd = 0.0;  // STANDBY, ARRIVED with standby: centred
    steering_active_ = false;
  } else if (failsafe) {
    cmd = b.heading_loss_action == HeadingLossAction::kHold ? last_cmd_rad_ : 0.0;
    steering_active_ = false;
  } else {
    if (!steering_active_ && steering_) steering_->reset();
    steering_active_ = true;
    SteerInput& in = steer_in_;
    in.x_m = est_x_m_;
    in.y_m = est_y_m_;
    // Heading and yaw rate carried forward from their receive time to now, as the position
    // is (sampled at 10 Hz against the 12.5 Hz tick they are 0-100 ms old): the heading on
    // the yaw rate, the yaw rate on the Nomoto model with the last command.
    const double heading_age_s =
        now_us > heading_.last_us() ? static_cast<double>(now_us - heading_.last_us()) * 1e-6 : 0.0;
    const double rate_age_s =
        now_us > rate_.last_us() ? static_cast<double>(now_us - rate_.last_us()) * 1e-6 : 0.0;
    in.heading_rad = control::wrap_two_pi(heading_rad_ + rate_radps_ * heading_age_s);
    in.yaw_rate_radps =
        rate_radps_ + (b.vessel_K_per_s * last_cmd_rad_ - rate_radps_) / b.vessel_T_s * rate_age_s;
    double v = rec_.speed_mps;
    if (v < kMinControlSpeed_mps) v = kMinControlSpeed_mps;
    if (v > kMaxControlSpeed_mps) v = kMaxControlSpeed_mps;
    in.speed_mps = v;
    in.rudder_prev_rad = last_cmd_rad_;
    std::size_t n = 0;
    for (std::size_t i = 0; i < mission_.obstacle_count && n < kMaxSteerObstacles; ++i) {
      const MissionObstacle& o = mission_.obstacles[i];
      SteerObstacle& so = in.obstacles[n++];
      const double age_s =
          now_us > start_us_ ? static_cast<double>(now_us - start_us_) * 1e-6 : 0.0;
      so.x_m = o.x_m + o.vx_mps * age_s;
      so.y_m = o.y_m + o.vy_mps * age_s;
      so.radius_m = 0.5 * o.diameter_m;
      so.vx_mps = o.vx_mps;
      so.vy_mps = o.vy_mps;
      so.lambda0 = o.safety_factor;
      so.eta = o.eta;
      so.id = static_cast<std::uint16_t>(i);
    }
    for (const auto& tr : obstacles_) {
      if (!tr.used || n >= kMaxSteerObstacles) continue;
      SteerObstacle& so = in.obstacles[n++];
      const double age_s = now_us > tr.rx_us ? static_cast<double>(now_us - tr.rx_us) * 1e-6 : 0.0;
      so.x_m = tr.x_m + tr.vx_mps * age_s;
      so.y_m = tr.y_m + tr.vy_mps * age_s;
      so.radius_m = tr.radius_m;
      so.vx_mps = tr.vx_mps;
      so.vy_mps = tr.vy_mps;
      so.lambda0 = board_.perception_safety_factor;
      so.eta = board_.perception_eta;
      so.id = static_cast<std::uint16_t>(256u + tr.id);
    }
    in.obstacle_count = n;
    rec_.obstacles = static_cast<std::uint32_t>(n);
    ++diag_.controller_calls;
    if (tracking) {
      steering_->step_track(in, steer_out_);
    } else {
      steering_->step_heading_hold(in, modes_.held_heading_rad(), steer_out_);
    }
    rec_.controller_ran = true;
    if (steer_out_.gain_switched) ++diag_.gain_switches;
    switch (steer_out_.status) {
      case SteerStatus::kOk:
        cmd = steer_out_.rudder_rad;
        if (std::isfinite(cmd)) {
          last_certified_cmd_rad_ = cmd;
          fallback_run_ = 0;
        }
        break;
      case SteerStatus::kFallback:
        // Uncertified: not sent. Hold the last certified command (feasible for both
        // limits) for a few ticks, then ramp to centre at the rate limit.
        ++diag_.solver_fallbacks;
        solver_fallback = true;
        ++fallback_run_;
        cmd = fallback_run_ <= kMaxFallbackHoldTicks ? last_certified_cmd_rad_ : 0.0;
        break;
      case SteerStatus::kInvalidInput:
      case SteerStatus::kNotReady:
        ++diag_.controller_rejects;
        control_fault = true;
        cmd = b.heading_loss_action == HeadingLossAction::kHold ? last_cmd_rad_ : 0.0;
        break;
    }
    if (tracking && steer_out_.arrived) {
      const ModeChange ch = modes_.arrived(b.arrival_action == ArrivalAction::kHoldHeading
                                               ? ArrivalBehaviour::kHoldHeading
                                               : ArrivalBehaviour::kStandby,
                                           steer_out_.track_course_rad);
      report_mode(ch, "last waypoint", now_us);
    }
  }
  set_alarm(Alarm::kSolverFallback, solver_fallback, now_us);
  if (!control_fault && std::isfinite(cmd)) set_alarm(Alarm::kControlFault, false, now_us);
  if (control_fault) set_alarm(Alarm::kControlFault, true, now_us);
  const double safe = sanitise(cmd);
  last_cmd_rad_ = safe;
  rec_.rudder_cmd_rad = safe;
  rec_.steer_status = steer_out_.status;
  rec_.iterations = rec_.controller_ran ? steer_out_.iterations : 0;
}

void Autopilot::update_alarms(std::uint64_t now_us) noexcept {
  const BoardConfig& b = board_;
  const Mode mode = modes_.mode();
  const bool jam = jam_.update(now_us, last_cmd_rad_, rudder_fb_rad_,
                               rudder_fb_.fresh(now_us, b.rudder_feedback_timeout_us));
  if (jam && !alarms_.active(Alarm::kRudderJam)) ++diag_.jam_alarms;
  set_alarm(Alarm::kRudderJam, jam, now_us);
  bool off_track = false;
  bool off_heading = false;
  if (rec_.controller_ran) {
    if (mode == Mode::kTrack) {
      off_track = off_track_.update(steer_out_.xte_m);
    } else {
      off_track_.reset();
    }
    const double he = control::wrap_pi(heading_rad_ - steer_out_.heading_to_steer_rad);
    off_heading = off_heading_.update(he);
  } else {
    off_track_.reset();
    off_heading_.reset();
  }
  if (off_track && !alarms_.active(Alarm::kOffTrack)) ++diag_.off_track_alarms;
  if (off_heading && !alarms_.active(Alarm::kOffHeading)) ++diag_.off_heading_alarms;
  set_alarm(Alarm::kOffTrack, off_track, now_us);
  set_alarm(Alarm::kOffHeading, off_heading, now_us);
  // Overrun alarm latched for 5 s after the last overrun, so one late tick is visible.
  if (timing_.overruns > diag_.overruns) last_overrun_us_ = now_us;
  diag_.overruns = timing_.overruns;
  set_alarm(Alarm::kOverrun, diag_.overruns > 0 && now_us - last_overrun_us_ < 5000000u, now_us);
}

void Autopilot::bus_result(hal::CanStatus s, std::uint64_t now_us) noexcept {
  const bool fault =
      s == hal::CanStatus::kDown || s == hal::CanStatus::kBusOff || s == hal::CanStatus::kIoError;
  if (fault && !bus_fault_) {
    bus_fault_ = true;
    ++diag_.bus_fault_entries;
    set_alarm(Alarm::kBusFault, true, now_us);
  } else if (s == hal::CanStatus::kOk && bus_fault_) {
    bus_fault_ = false;
    ++diag_.bus_recoveries;
    set_alarm(Alarm::kBusFault, false, now_us);
    claim_pending_ = true;  // others may have missed us: claim again
  }
}

void Autopilot::send(const hal::CanFrame& f, std::uint64_t now_us) noexcept {
  if (!claimer_.may_transmit(now_us)) {
    ++diag_.tx_held_back;  // ISO 11783-5: only the claim until the address is ours
    return;
  }
  transmit(f, now_us);
}

void Autopilot::transmit(const hal::CanFrame& f, std::uint64_t now_us) noexcept {
  const hal::CanStatus s = bus_.send(f);
  if (s == hal::CanStatus::kOk) {
    ++diag_.tx_frames;
  } else {
    ++diag_.tx_failed;
  }
  if (s != hal::CanStatus::kWouldBlock) bus_result(s, now_us);
}

void Autopilot::send_claim(const ClaimTx& tx, std::uint64_t now_us) noexcept {
  if (!tx.send) return;
  hal::CanFrame f;
  if (n2k::encode(claim_msg_, tx.source, n2k::kGlobalAddress, f) != n2k::EncodeStatus::kOk) {
    ++diag_.encode_failed;
    return;
  }
  ++diag_.address_claims_sent;
  transmit(f, now_us);
}

void Autopilot::send_rudder(double cmd_rad, std::uint64_t now_us) noexcept {
  n2k::Rudder r;
  r.instance = board_.rudder_instance;
  r.direction_order = cmd_rad > 0.0   ? n2k::RudderDirectionOrder::kToStarboard
                      : cmd_rad < 0.0 ? n2k::RudderDirectionOrder::kToPort
                                      : n2k::RudderDirectionOrder::kNoOrder;
  r.angle_order_rad = cmd_rad;
  if (!claimer_.may_transmit(now_us)) ++diag_.rudder_commands_held;
  hal::CanFrame f;
  if (n2k::encode(r, claimer_.address(), f) != n2k::EncodeStatus::kOk) {
    ++diag_.encode_failed;
    return;
  }
  send(f, now_us);
}

void Autopilot::send_status(std::uint64_t now_us) noexcept {
  StatusMsg m;
  m.mode = modes_.mode();
  m.fault_flags = alarms_.bits();
  m.overruns = timing_.overruns;
  m.worst_compute_us = timing_.max_compute_us;
  hal::CanFrame f;
  if (encode_status(m, board_.proprietary_manufacturer_code, claimer_.address(), f) !=
      n2k::EncodeStatus::kOk) {
    ++diag_.encode_failed;
    return;
  }
  send(f, now_us);
}

void Autopilot::send_heading_track(std::uint64_t now_us) noexcept {
  HeadingTrackMsg m;
  m.mode = modes_.mode();
  const bool ran = rec_.controller_ran;
  m.rudder_limit_exceeded = std::fabs(last_cmd_rad_) >= board_.rudder_limit_rad - 1e-9;
  m.off_heading = alarms_.active(Alarm::kOffHeading);
  m.off_track = alarms_.active(Alarm::kOffTrack);
  m.commanded_rudder_rad = last_cmd_rad_;
  m.heading_to_steer_rad =
      ran ? control::wrap_two_pi(steer_out_.heading_to_steer_rad) : std::nan("");
  m.track_rad = ran ? control::wrap_two_pi(steer_out_.track_course_rad) : std::nan("");
  m.rudder_limit_rad = board_.rudder_limit_rad;
  m.off_heading_limit_rad = board_.off_heading_alarm_rad;
  m.off_track_limit_m = board_.off_track_alarm_m;
  m.vessel_heading_rad = heading_.ever() ? heading_rad_ : std::nan("");
  hal::CanFrame frames[4];
  std::size_t n = 0;
  if (encode_heading_track(m, claimer_.address(), fast_packet_seq_, frames, 4, n) !=
      n2k::EncodeStatus::kOk) {
    ++diag_.encode_failed;
    return;
  }
  fast_packet_seq_ = static_cast<std::uint8_t>((fast_packet_seq_ + 1) & 7u);
  for (std::size_t i = 0; i < n; ++i) send(frames[i], now_us);
}

void Autopilot::send_xte(std::uint64_t now_us) noexcept {
  if (modes_.mode() != Mode::kTrack || !rec_.controller_ran) return;
  n2k::CrossTrackError x;
  x.sid = xte_sid_;
  xte_sid_ = static_cast<std::uint8_t>(xte_sid_ >= 252 ? 0 : xte_sid_ + 1);
  x.mode = n2k::XteMode::kAutonomous;
  x.navigation_terminated = false;
  x.xte_m = steer_out_.xte_m;
  hal::CanFrame f;
  if (n2k::encode(x, claimer_.address(), f) != n2k::EncodeStatus::kOk) {
    ++diag_.encode_failed;
    return;
  }
  send(f, now_us);
}

void Autopilot::send_heartbeat(std::uint64_t now_us) noexcept {
  n2k::Heartbeat h;
  h.interval_ms = static_cast<std::uint16_t>(kHeartbeatPeriodUs / 1000u);
  h.sequence_counter = heartbeat_seq_;
  heartbeat_seq_ = static_cast<std::uint8_t>(heartbeat_seq_ >= 252 ? 0 : heartbeat_seq_ + 1);
  switch (bus_.state()) {
    case hal::CanBusState::kErrorActive:
      h.can1_state = n2k::CanControllerState::kErrorActive;
      break;
    case hal::CanBusState::kErrorPassive:
      h.can1_state = n2k::CanControllerState::kErrorPassive;
      break;
    case hal::CanBusState::kBusOff:
    case hal::CanBusState::kDown:
      h.can1_state = n2k::CanControllerState::kBusOff;
      break;
  }
  const std::uint32_t serious = alarm_bit(Alarm::kHeadingLost) | alarm_bit(Alarm::kRateLost) |
                                alarm_bit(Alarm::kRudderJam) | alarm_bit(Alarm::kControlFault);
  h.equipment_status = (alarms_.bits() & serious) != 0 ? n2k::EquipmentStatus::kFault
                                                       : n2k::EquipmentStatus::kOperational;
  hal::CanFrame f;
  if (n2k::encode(h, claimer_.address(), f) != n2k::EncodeStatus::kOk) {
    ++diag_.encode_failed;
    return;
  }
  last_heartbeat_us_ = now_us;
  send(f, now_us);
}

void Autopilot::publish(std::uint64_t now_us) noexcept {
  if (claim_pending_) {
    // Back from a bus fault: claims made meanwhile (a trusted device that moved, another
    // that took its address) were missed, so ask for everyone's again, then claim.
    claim_pending_ = false;
    send_claim_request(now_us);
    send_claim(claimer_.reclaim(now_us), now_us);
  }
  claimer_.update(now_us);
  const ClaimTx deferred = claimer_.due(now_us);  // a cannot-claim answer, after its delay
  if (deferred.send) ++diag_.iso_requests_answered;
  send_claim(deferred, now_us);
  send_rudder(last_cmd_rad_, now_us);
  if (tick_count_ % kStatusPeriodTicks == 0 || status_due_) {
    send_heading_track(now_us);
    send_status(now_us);
    status_due_ = false;
  }
  if (tick_count_ % kXtePeriodTicks == 0) send_xte(now_us);
  if (claimer_.may_transmit(now_us) &&
      (heartbeat_due_ || now_us - last_heartbeat_us_ >= kHeartbeatPeriodUs)) {
    heartbeat_due_ = false;
    send_heartbeat(now_us);
  }
}

void Autopilot::run_tick(std::uint64_t now_us) noexcept {
  rec_ = TickRecord{};
  rec_.now_us = now_us;
  // 1. Drain (bounded).
  hal::CanFrame f;
  std::size_t taken = 0;
  for (; taken < kMaxFramesPerTick; ++taken) {
    const hal::CanStatus s = bus_.receive(f);
    if (s == hal::CanStatus::kWouldBlock) break;
    if (s != hal::CanStatus::kOk) {
      bus_result(s, now_us);
      break;
    }
    bus_result(s, now_us);
    (void)handle_frame(f, now_us, nullptr);
  }
  if (taken == kMaxFramesPerTick) ++diag_.frames_deferred_ticks;
  // An interface that comes back idle: the state says so even with nothing to read.
  if (bus_fault_ && bus_.state() == hal::CanBusState::kErrorActive) {
    bus_result(hal::CanStatus::kOk, now_us);
  }
  // 2-3. Freshness, dead reckoning, failsafes.
  update_freshness(now_us);
  // 4-5. Mode logic + controller + last-line checks.
  steer(now_us);
  // 6. Alarms that need the command.
  update_alarms(now_us);
  // 7. Outputs.
  publish(now_us);
  rec_.mode = modes_.mode();
  rec_.alarms = alarms_.bits();
  rec_.heading_rad = heading_rad_;
  rec_.yaw_rate_radps = rate_radps_;
  rec_.x_m = est_x_m_;
  rec_.y_m = est_y_m_;
  rec_.position_dead_reckoned = dead_reckoning_;
  rec_.xte_m = steer_out_.xte_m;
  rec_.heading_error_rad = steer_out_.heading_error_rad;
  rec_.heading_to_steer_rad = steer_out_.heading_to_steer_rad;
  rec_.rudder_feedback_rad = rudder_fb_rad_;
  rec_.leg = steer_out_.leg;
  last_tick_us_ = now_us;
  have_last_tick_ = true;
  ++tick_count_;
}

void Autopilot::shutdown(std::uint64_t now_us) noexcept {
  const ModeChange ch = modes_.command(ModeCommand::kStandby, 0.0, EngageConditions{});
  report_mode(ch, "shutdown", now_us);
  last_cmd_rad_ = 0.0;
  rec_.controller_ran = false;
  send_rudder(0.0, now_us);
  send_heading_track(now_us);
  send_status(now_us);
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
