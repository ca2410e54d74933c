#include "usv/fw/frame_router.hpp"

#include "usv/n2k/can_id.hpp"
#include "usv/n2k/pgns.hpp"

namespace usv::fw {
namespace {

constexpr const char* kUntrustedCommand = "command from untrusted address";

}  // namespace

void FrameRouter::flush(std::uint64_t now_us) noexcept {
  untrusted_lines_.flush(kUntrustedCommand, log_, now_us);
}

bool FrameRouter::perception_frame_ok(n2k::DecodeStatus s, std::uint8_t sa) noexcept {
  if (s == n2k::DecodeStatus::kNotOurs) {
    ++diag_.frames_not_ours;
    return false;
  }
  if (!trusts(board_.sources.perception, sa, network_.claimer())) {
    ++diag_.frames_untrusted;
    return false;
  }
  if (s != n2k::DecodeStatus::kOk) {
    ++diag_.frames_rejected;
    return false;
  }
  return true;
}

void FrameRouter::iso_request(const hal::CanFrame& f, std::uint8_t destination,
                              std::uint64_t now_us) noexcept {
  n2k::IsoRequest r;
  if (n2k::decode(f, r, diag_.decode) != n2k::DecodeStatus::kOk) {
    ++diag_.frames_rejected;
    return;
  }
  if (r.requested_pgn == n2k::pgn::kIsoAddressClaim) {
    network_.on_claim_request(destination, port_, now_us);
    return;
  }
  if (destination != network_.claimer().address() && destination != n2k::kGlobalAddress) return;
  if (r.requested_pgn == n2k::pgn::kHeartbeat) {
    publisher_.heartbeat_requested(now_us);
  } else if (publisher_.information_requested(r.requested_pgn, now_us)) {
    // 126996, 126998, 126464: sent by the publisher
  } else {
    ++diag_.iso_requests_unsupported;
    if (destination != n2k::kGlobalAddress) {
      network_.not_provided(r.requested_pgn, n2k::parse_id(f.id).source, port_, now_us);
    }
  }
}

bool FrameRouter::route(const hal::CanFrame& f, std::uint64_t now_us, double x_m, double y_m,
                        CommandMsg& cmd) noexcept {
  ++diag_.frames_received;
  if (!f.extended) {
    ++diag_.frames_not_extended;
    return false;
  }
  const n2k::CanId id = n2k::parse_id(f.id);
  const std::uint8_t sa = id.source;
  const bool has_receive_time = f.timestamp_us != 0;
  const std::uint64_t t = has_receive_time ? f.timestamp_us : now_us;
  const std::uint16_t mfr = board_.proprietary_manufacturer_code;
  if (id.pgn == n2k::pgn::kIsoAddressClaim) {
    network_.on_claim(f, port_, alarms_, now_us);
    return false;
  }
  if (sa == network_.claimer().address()) {
    ++diag_.frames_own_address;  // our own frames (TX echo, a replayed log)
    return false;
  }
  SensorRole role{};
  if (SensorInputs::role_of(id.pgn, role)) {
    inputs_.take(role, f, sa, t, has_receive_time, diag_, log_);
    return false;
  }
  switch (id.pgn) {
    case n2k::pgn::kIsoRequest:
      iso_request(f, id.destination, now_us);
      return false;
    case n2k::pgn::kPropAutopilotCommand: {
      const n2k::DecodeStatus s = decode_command(f, mfr, cmd, diag_.decode);
      if (s == n2k::DecodeStatus::kNotOurs) {
        ++diag_.frames_not_ours;
        return false;
      }
      if (!trusts(board_.sources.command, sa, network_.claimer())) {
        ++diag_.commands_unauthorised;
        if (untrusted_lines_.admit(kUntrustedCommand, log_, now_us)) {
          log_event(log_, now_us, "command from untrusted address %u ignored", sa);
        }
        return false;
      }
      if (s != n2k::DecodeStatus::kOk) {
        ++diag_.frames_rejected;
        return false;
      }
      return true;
    }
    case n2k::pgn::kPropObstacle: {
      n2k::ObstacleDetection o;
      const n2k::DecodeStatus s = decode_obstacle(f, mfr, o, diag_.decode);
      if (!perception_frame_ok(s, sa)) return false;
      // Placed in the local frame from our own position estimate at reception.
      obstacles_.detected(o, x_m, y_m, t, diag_);
      return false;
    }
    case n2k::pgn::kPropObstacleVelocity: {
      n2k::ObstacleVelocity v;
      const n2k::DecodeStatus s = decode_obstacle_velocity(f, mfr, v, diag_.decode);
      if (!perception_frame_ok(s, sa)) return false;
      obstacles_.velocity(v);
      return false;
    }
    case n2k::pgn::kAisClassAPosition:
    case n2k::pgn::kAisClassBPosition:
    case n2k::pgn::kAisClassAStatic:
    case n2k::pgn::kAisClassBStaticA:
    case n2k::pgn::kAisClassBStaticB:
      if (traffic_ == nullptr) {
        ++diag_.frames_unhandled_pgn;
      } else if (!trusts(board_.sources.ais, sa, network_.claimer())) {
        ++diag_.frames_untrusted;  // per frame, as every untrusted sensor frame
      } else {
        traffic_->frame(f, t, diag_);
      }
      return false;
    default:
      ++diag_.frames_unhandled_pgn;
      return false;
  }
}

}  // namespace usv::fw
