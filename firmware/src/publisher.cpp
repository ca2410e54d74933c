#include "usv/fw/publisher.hpp"

#include <array>
#include <cassert>
#include <cmath>
#include <cstdio>

#include "usv/control/angles.hpp"
#include "usv/fw/bus_codec.hpp"
#include "usv/fw/rudder_order.hpp"
#include "usv/n2k/fast_packet.hpp"
#include "usv/n2k/messages.hpp"

#ifndef USV_VERSION
#define USV_VERSION "0.0.0"
#endif

namespace usv::fw {

void Publisher::publish(const PublishInput& in, std::uint64_t tick, std::uint64_t now_us) noexcept {
  rudder(in.rudder_cmd_rad, now_us);
  if (tick % kStatusPeriodTicks == 0 || alarms_.status_due()) {
    heading_track(in, now_us);
    status(in, now_us);
    alarms_.status_sent();
  }
  if (tick % kXtePeriodTicks == 0) xte(in, now_us);
  if (claims_.may_transmit(now_us) &&
      (heartbeat_due_ || now_us - last_heartbeat_us_ >= kHeartbeatPeriodUs)) {
    heartbeat_due_ = false;
    heartbeat(now_us);
  }
  if (information_owed_ != 0 && claims_.may_transmit(now_us)) {
    const unsigned owed = information_owed_;
    information_owed_ = 0;
    for (unsigned bit = 0; bit < 3; ++bit) {
      if ((owed & (1u << bit)) != 0) send_information(bit, now_us);
    }
  }
}

void Publisher::rudder(double cmd_rad, std::uint64_t now_us) noexcept {
  assert(std::isfinite(cmd_rad) && "only a guarded order reaches the rudder");
  n2k::Rudder r;
  r.instance = board_.rudder_instance;
  // On the 1e-4 rad grid within the limit; "no order" when it goes out as 0.
  const RudderWireOrder w = rudder_wire_order(cmd_rad, board_.rudder_limit_rad);
  r.direction_order = w.direction;
  r.angle_order_rad = w.angle_rad;
  if (!claims_.may_transmit(now_us)) ++diag_.rudder_commands_held;
  hal::CanFrame f;
  if (n2k::encode(r, claims_.address(), f) != n2k::EncodeStatus::kOk) {
    ++diag_.encode_failed;
    return;
  }
  port_.send(f, now_us);
}

void Publisher::status(const PublishInput& in, std::uint64_t now_us) noexcept {
  StatusMsg m;
  m.mode = modes_.mode();
  m.fault_flags = alarms_.bits();
  m.overruns = in.timing.overruns;
  m.worst_compute_us = in.timing.max_compute_us;
  hal::CanFrame f;
  if (encode_status(m, board_.proprietary_manufacturer_code, claims_.address(), f) !=
      n2k::EncodeStatus::kOk) {
    ++diag_.encode_failed;
    return;
  }
  port_.send(f, now_us);
}

void Publisher::identify_result(const IdentifyResult& r, std::uint64_t now_us) noexcept {
  n2k::ProprietaryConfig cfg;
  cfg.manufacturer_code = board_.proprietary_manufacturer_code;
  n2k::IdentifyResultPage0 p0;
  n2k::IdentifyResultPage1 p1;
  p0.outcome = p1.outcome = r.outcome;
  const control::NomotoFit& f = r.fit;
  // The fields the wire can carry; a fit beyond a field's range is sent as n/a (the log
  // line has it).
  const auto within = [](double v, double lo, double hi) -> std::optional<double> {
    if (std::isfinite(v) && v >= lo && v <= hi) return v;
    return std::nullopt;
  };
  if (r.fitted) {
    p0.K_per_s = within(f.K_per_s, 0.0, 6.5532);
    p0.T_s = within(f.T_s, 0.0, 65.532);
    p0.rudder_offset_rad = within(f.rudder_offset_rad, -0.124, 0.124);
    p1.residual_rms_degps = within(f.residual_rms_degps, 0.0, 65.532);
    p1.rel_std = within(f.rel_std, 0.0, 1.26);
  }
  if (r.speed_mps > 0.0) p1.speed_mps = within(r.speed_mps, 0.0, 655.32);
  hal::CanFrame f0;
  hal::CanFrame f1;
  if (n2k::encode(p0, cfg, claims_.address(), f0) != n2k::EncodeStatus::kOk ||
      n2k::encode(p1, cfg, claims_.address(), f1) != n2k::EncodeStatus::kOk) {
    ++diag_.encode_failed;
    return;
  }
  port_.send(f0, now_us);
  port_.send(f1, now_us);
}

void Publisher::heading_track(const PublishInput& in, std::uint64_t now_us) noexcept {
  HeadingTrackMsg m;
  m.mode = modes_.mode();
  const bool ran = in.controller_ran;
  const control::TrackOutput& t = in.steer.track;
  m.rudder_limit_exceeded = std::fabs(in.rudder_cmd_rad) >= board_.rudder_limit_rad - 1e-9;
  m.off_heading = alarms_.active(Alarm::kOffHeading);
  m.off_track = alarms_.active(Alarm::kOffTrack);
  // The order as 127245 sends it (on its grid, within the limit).
  m.commanded_rudder_rad = rudder_wire_order(in.rudder_cmd_rad, board_.rudder_limit_rad).angle_rad;
  m.heading_to_steer_rad =
      ran ? control::wrap_two_pi(static_cast<double>(t.psi_path_rad)) : std::nan("");
  m.track_rad = ran ? control::wrap_two_pi(static_cast<double>(t.path_angle_rad)) : std::nan("");
  m.rudder_limit_rad = board_.rudder_limit_rad;
  m.off_heading_limit_rad = board_.off_heading_alarm_rad;
  m.off_track_limit_m = board_.off_track_alarm_m;
  m.vessel_heading_rad = in.heading_ever ? in.heading_rad : std::nan("");
  m.headings_true = in.heading_true;
  m.headings_reference_unknown = in.heading_reference_unknown;
  hal::CanFrame frames[4];
  std::size_t n = 0;
  if (encode_heading_track(m, claims_.address(), fast_packet_seq_, frames, 4, n) !=
      n2k::EncodeStatus::kOk) {
    ++diag_.encode_failed;
    return;
  }
  fast_packet_seq_ = static_cast<std::uint8_t>((fast_packet_seq_ + 1) & 7u);
  for (std::size_t i = 0; i < n; ++i) port_.send(frames[i], now_us);
}

void Publisher::xte(const PublishInput& in, std::uint64_t now_us) noexcept {
  if (modes_.mode() != Mode::kTrack || !in.controller_ran) return;
  n2k::CrossTrackError x;
  x.sid = xte_sid_;
  xte_sid_ = static_cast<std::uint8_t>(xte_sid_ >= 252 ? 0 : xte_sid_ + 1);
  x.mode = n2k::XteMode::kAutonomous;
  x.navigation_terminated = false;
  x.xte_m = static_cast<double>(in.steer.track.xte_m);
  hal::CanFrame f;
  if (n2k::encode(x, claims_.address(), f) != n2k::EncodeStatus::kOk) {
    ++diag_.encode_failed;
    return;
  }
  port_.send(f, now_us);
}

void Publisher::heartbeat_requested(std::uint64_t now_us) noexcept {
  ++diag_.iso_requests_answered;
  if (claims_.may_transmit(now_us)) {
    heartbeat(now_us);
  } else {
    heartbeat_due_ = true;  // answered when the claim hold-off is over
  }
}

void Publisher::heartbeat(std::uint64_t now_us) noexcept {
  n2k::Heartbeat h;
  h.interval_ms = static_cast<std::uint16_t>(kHeartbeatPeriodUs / 1000u);
  h.sequence_counter = heartbeat_seq_;
  heartbeat_seq_ = static_cast<std::uint8_t>(heartbeat_seq_ >= 252 ? 0 : heartbeat_seq_ + 1);
  switch (port_.state()) {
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
  if (n2k::encode(h, claims_.address(), f) != n2k::EncodeStatus::kOk) {
    ++diag_.encode_failed;
    return;
  }
  last_heartbeat_us_ = now_us;
  port_.send(f, now_us);
}

namespace {
// Bits of information_owed_, in the order they are sent.
unsigned information_bit(n2k::Pgn p) noexcept {
  switch (p) {
    case n2k::pgn::kProductInformation:
      return 0;
    case n2k::pgn::kConfigurationInformation:
      return 1;
    case n2k::pgn::kPgnList:
      return 2;
    default:
      return 3;
  }
}
}  // namespace

bool Publisher::information_requested(n2k::Pgn requested, std::uint64_t now_us) noexcept {
  const unsigned bit = information_bit(requested);
  if (bit > 2) return false;
  ++diag_.iso_requests_answered;
  if (claims_.may_transmit(now_us)) {
    send_information(bit, now_us);
  } else {
    information_owed_ |= 1u << bit;  // answered when the claim hold-off is over
  }
  return true;
}

void Publisher::send_information(unsigned bit, std::uint64_t now_us) noexcept {
  if (bit == 0) send_product_information(now_us);
  if (bit == 1) send_configuration_information(now_us);
  if (bit == 2) send_pgn_lists(now_us);
}

void Publisher::send_fast_packet(n2k::Pgn pgn, std::uint8_t prio, std::uint8_t& seq,
                                 const std::uint8_t* payload, std::size_t len,
                                 std::uint64_t now_us) noexcept {
  hal::CanFrame frames[n2k::kFastPacketMaxFrames];
  std::size_t n = 0;
  if (n2k::split_fast_packet(pgn, prio, claims_.address(), n2k::kGlobalAddress, seq, payload, len,
                             frames, std::size(frames), n) != n2k::EncodeStatus::kOk) {
    ++diag_.encode_failed;
    return;
  }
  seq = static_cast<std::uint8_t>((seq + 1) & 7u);
  for (std::size_t i = 0; i < n; ++i) port_.send(frames[i], now_us);
}

void Publisher::send_configuration_information(std::uint64_t now_us) noexcept {
  n2k::ConfigurationInformation c;
  c.manufacturer_information = "Open-source USV autopilot";
  std::array<std::uint8_t, n2k::kFastPacketMaxPayload> payload{};
  std::size_t len = 0;
  if (n2k::encode_payload(c, payload.data(), payload.size(), len) != n2k::EncodeStatus::kOk) {
    ++diag_.encode_failed;
    return;
  }
  send_fast_packet(n2k::pgn::kConfigurationInformation, n2k::priority::kConfigurationInformation,
                   config_info_seq_, payload.data(), len, now_us);
}

void Publisher::send_pgn_lists(std::uint64_t now_us) noexcept {
  std::array<std::uint8_t, n2k::kFastPacketMaxPayload> payload{};
  std::size_t len = 0;
  if (n2k::encode_pgn_list(n2k::PgnListFunction::kTransmit, kTransmitPgns, std::size(kTransmitPgns),
                           payload.data(), payload.size(), len) != n2k::EncodeStatus::kOk) {
    ++diag_.encode_failed;
    return;
  }
  send_fast_packet(n2k::pgn::kPgnList, n2k::priority::kPgnList, pgn_list_seq_, payload.data(), len,
                   now_us);
  if (n2k::encode_pgn_list(n2k::PgnListFunction::kReceive, kReceivePgns, std::size(kReceivePgns),
                           payload.data(), payload.size(), len) != n2k::EncodeStatus::kOk) {
    ++diag_.encode_failed;
    return;
  }
  send_fast_packet(n2k::pgn::kPgnList, n2k::priority::kPgnList, pgn_list_seq_, payload.data(), len,
                   now_us);
}

n2k::ProductInformation Publisher::product_information() const noexcept {
  n2k::ProductInformation p;
  // Version 2.100 of the standard, the one most devices in the real-bus recordings state.
  p.nmea2000_version = 2.1;
  // Product codes are assigned by NMEA to certified products: this one has none.
  p.product_code = std::nullopt;
  n2k::set_product_string(p.model_id, "USV Autopilot");
  n2k::set_product_string(p.software_version, USV_VERSION);
  // The serial code tells two units apart as the NAME's unique number does.
  std::array<char, 12> serial{};
  (void)std::snprintf(serial.data(), serial.size(), "%lu",
                      static_cast<unsigned long>(board_.iso_name.unique_number));
  n2k::set_product_string(p.serial_code, serial.data());
  // Level B: a subset of NMEA 2000 (no group function, no transport protocol).
  p.certification_level = 1;
  // Powered from the vessel's supply, not from the NMEA 2000 bus.
  p.load_equivalency = 0;
  return p;
}

void Publisher::send_product_information(std::uint64_t now_us) noexcept {
  std::array<std::uint8_t, n2k::kProductInformationLen> payload{};
  if (n2k::encode_payload(product_information(), payload) != n2k::EncodeStatus::kOk) {
    ++diag_.encode_failed;
    return;
  }
  send_fast_packet(n2k::pgn::kProductInformation, n2k::priority::kProductInformation,
                   product_info_seq_, payload.data(), payload.size(), now_us);
}

}  // namespace usv::fw
