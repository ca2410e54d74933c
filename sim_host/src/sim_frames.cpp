#include "usv/sim/sim_frames.hpp"

#include <cmath>
#include <cstddef>
#include <iterator>
#include <type_traits>
#include <utility>

#include "usv/control/angles.hpp"
#include "usv/n2k/can_id.hpp"
#include "usv/n2k/messages.hpp"
#include "usv/n2k/proprietary.hpp"

#if defined(USV_SIM_HAVE_FW_CONFIG)
#include "usv/fw/board_config.hpp"
#endif

namespace usv::sim {

#if defined(USV_SIM_HAVE_FW_CONFIG)
namespace {
// The board's `ais` source role, when the firmware's board loader has one (the AIS
// receiving side is the firmware's; the simulator builds with or without it).
template <typename S, typename = void>
struct HasAisRole : std::false_type {};
template <typename S>
struct HasAisRole<S, std::void_t<decltype(std::declval<const S&>().ais.count)>> : std::true_type {};

template <typename S>
void read_ais_role(const S& sources, SimAddresses& out) {
  if constexpr (HasAisRole<S>::value) {
    if (sources.ais.count > 0) out.ais = sources.ais.address[0];
    if (sources.ais.name_count > 0) out.ais_name = sources.ais.name[0];
  } else {
    (void)sources;
    (void)out;
  }
}
}  // namespace
#endif

bool load_sim_addresses(const std::string& board_path, SimAddresses& out, std::string& error) {
#if defined(USV_SIM_HAVE_FW_CONFIG)
  fw::BoardConfig b;
  fw::ConfigError err;
  if (fw::load_board(board_path, b, err) != fw::ConfigStatus::kOk) {
    error = err.message;
    return false;
  }
  const auto first = [](const fw::SourceList& l, std::uint8_t def) {
    return l.count > 0 ? l.address[0] : def;
  };
  const auto first_name = [](const fw::SourceList& l) -> std::uint64_t {
    return l.name_count > 0 ? l.name[0] : 0;
  };
  out.heading_name = first_name(b.sources.heading);
  out.rate_name = first_name(b.sources.rate_of_turn);
  out.position_name = first_name(b.sources.position);
  out.cog_sog_name = first_name(b.sources.cog_sog);
  out.rudder_name = first_name(b.sources.rudder);
  out.perception_name = first_name(b.sources.perception);
  out.command_name = first_name(b.sources.command);
  out.heading = first(b.sources.heading, out.heading);
  out.rate = first(b.sources.rate_of_turn, out.rate);
  out.position = first(b.sources.position, out.position);
  out.cog_sog = first(b.sources.cog_sog, out.cog_sog);
  out.rudder = first(b.sources.rudder, out.rudder);
  out.perception = first(b.sources.perception, out.perception);
  out.command = first(b.sources.command, out.command);
  read_ais_role(b.sources, out);
  out.clock = out.command;
  out.manufacturer_code = b.proprietary_manufacturer_code;
  out.rudder_instance = b.rudder_instance;
  // One NAME is one device: a role listed by NAME only sends from the address of the
  // first role that names the same device (a satellite compass giving heading, rate and
  // position), not from its own default.
  struct Role {
    const fw::SourceList& list;
    std::uint8_t& address;
    std::uint64_t name;
  };
  Role roles[] = {{b.sources.heading, out.heading, out.heading_name},
                  {b.sources.rate_of_turn, out.rate, out.rate_name},
                  {b.sources.position, out.position, out.position_name},
                  {b.sources.cog_sog, out.cog_sog, out.cog_sog_name},
                  {b.sources.rudder, out.rudder, out.rudder_name},
                  {b.sources.perception, out.perception, out.perception_name},
                  {b.sources.command, out.command, out.command_name}};
  for (std::size_t i = 0; i < std::size(roles); ++i) {
    if (roles[i].name == 0 || roles[i].list.count > 0) continue;
    for (std::size_t j = 0; j < i; ++j) {
      if (roles[j].name == roles[i].name) {
        roles[i].address = roles[j].address;
        break;
      }
    }
  }
  out.clock = out.command;
  // One device per address: two roles there cannot claim with two NAMEs.
  const std::pair<std::uint8_t, std::uint64_t> dev[] = {
      {out.heading, out.heading_name},   {out.rate, out.rate_name},
      {out.position, out.position_name}, {out.cog_sog, out.cog_sog_name},
      {out.rudder, out.rudder_name},     {out.perception, out.perception_name},
      {out.command, out.command_name}};
  for (const auto& [sa, name] : dev) {
    for (const auto& [sb, other] : dev) {
      if (sa == sb && name != 0 && other != 0 && name != other) {
        error = board_path + ": [sources] gives two NAMEs to the device at address " +
                std::to_string(sa) + "; the simulator models one device per address";
        return false;
      }
    }
  }
  return true;
#else
  (void)out;
  error = board_path + ": usv-sim was built without usv_fw_config; default addresses used";
  return false;
#endif
}

SimFrames::SimFrames(const SimAddresses& a, const RouteSpec& route) : a_(a) {
  // make_datum fills datum_: the flag is set once every member exists.
  // NOLINTNEXTLINE(cppcoreguidelines-prefer-member-initializer)
  datum_ok_ = control::make_datum(control::deg_to_rad(route.datum_lat_deg),
                                  control::deg_to_rad(route.datum_lon_deg), 0.0,
                                  datum_) == control::GeodesyStatus::kOk;
}

namespace {
std::uint8_t next_sid(std::uint8_t& s) {
  const std::uint8_t v = s;
  s = static_cast<std::uint8_t>(s >= 252 ? 0 : s + 1);
  return v;
}
}  // namespace

#define USV_SIM_ENCODE(expr)                \
  do {                                      \
    if ((expr) != n2k::EncodeStatus::kOk) { \
      ++encode_failures;                    \
      return false;                         \
    }                                       \
    return true;                            \
  } while (false)

bool SimFrames::heading(const Measurements& m, hal::CanFrame& f) noexcept {
  n2k::VesselHeading h;
  h.sid = next_sid(sid_heading_);
  if (compass_.heading_magnetic) {
    h.heading_rad = control::wrap_two_pi(m.heading_rad - compass_.magnetic_variation_rad);
    h.reference = n2k::DirectionReference::kMagnetic;
    if (compass_.variation_in_heading) h.variation_rad = compass_.magnetic_variation_rad;
  } else {
    h.heading_rad = m.heading_rad;
    h.reference = n2k::DirectionReference::kTrue;
  }
  USV_SIM_ENCODE(n2k::encode(h, a_.heading, f));
}

bool SimFrames::variation(hal::CanFrame& f) noexcept {
  n2k::MagneticVariation v;
  v.sid = next_sid(sid_variation_);
  v.source = n2k::VariationSource::kManual;  // the scenario's value, not a model's
  v.variation_rad = compass_.magnetic_variation_rad;
  USV_SIM_ENCODE(n2k::encode(v, a_.position, f));
}

bool SimFrames::rate(const Measurements& m, hal::CanFrame& f) noexcept {
  n2k::RateOfTurn r;
  r.sid = next_sid(sid_rate_);
  r.rate_radps = m.yaw_rate_radps;
  USV_SIM_ENCODE(n2k::encode(r, a_.rate, f));
}

bool SimFrames::position(const Measurements& m, hal::CanFrame& f) noexcept {
  control::GeodeticPoint g;
  if (!datum_ok_ ||
      control::local_to_geodetic(datum_, m.x_m, m.y_m, g) != control::GeodesyStatus::kOk) {
    ++encode_failures;
    return false;
  }
  n2k::PositionRapid p;
  p.latitude_deg = control::rad_to_deg(g.lat_rad);
  p.longitude_deg = control::rad_to_deg(g.lon_rad);
  USV_SIM_ENCODE(n2k::encode(p, a_.position, f));
}

bool SimFrames::cog_sog(const Measurements& m, hal::CanFrame& f) noexcept {
  n2k::CogSogRapid c;
  c.sid = next_sid(sid_cog_);
  c.cog_reference = n2k::DirectionReference::kTrue;
  c.cog_rad = m.cog_rad;
  c.sog_mps = m.sog_mps;
  USV_SIM_ENCODE(n2k::encode(c, a_.cog_sog, f));
}

bool SimFrames::rudder_feedback(const Measurements& m, hal::CanFrame& f) noexcept {
  n2k::Rudder r;
  r.instance = a_.rudder_instance;
  r.direction_order = n2k::RudderDirectionOrder::kNoOrder;
  r.position_rad = m.rudder_rad;
  USV_SIM_ENCODE(n2k::encode(r, a_.rudder, f));
}

bool SimFrames::obstacle(std::uint8_t id, double range_m, double bearing_rad, double radius_m,
                         hal::CanFrame& f) noexcept {
  n2k::ObstacleDetection o;
  o.obstacle_id = id;
  o.range_m = range_m;
  o.bearing_rad = bearing_rad;
  o.radius_m = radius_m;
  USV_SIM_ENCODE(n2k::encode(o, n2k::ProprietaryConfig{a_.manufacturer_code}, a_.perception, f));
}

bool SimFrames::obstacle_velocity(std::uint8_t id, double ve_mps, double vn_mps,
                                  hal::CanFrame& f) noexcept {
  n2k::ObstacleVelocity v;
  v.obstacle_id = id;
  v.velocity_east_mps = ve_mps;
  v.velocity_north_mps = vn_mps;
  USV_SIM_ENCODE(n2k::encode(v, n2k::ProprietaryConfig{a_.manufacturer_code}, a_.perception, f));
}

bool SimFrames::command_track(std::uint8_t sequence, hal::CanFrame& f) noexcept {
  n2k::AutopilotCommand c;
  c.command = n2k::AutopilotCommandKind::kTrack;
  c.sequence = sequence;
  USV_SIM_ENCODE(n2k::encode(c, n2k::ProprietaryConfig{a_.manufacturer_code}, a_.command, f));
}

bool SimFrames::command_identify(std::uint8_t sequence, hal::CanFrame& f) noexcept {
  n2k::AutopilotCommand c;
  c.command = n2k::AutopilotCommandKind::kIdentify;
  c.sequence = sequence;
  USV_SIM_ENCODE(n2k::encode(c, n2k::ProprietaryConfig{a_.manufacturer_code}, a_.command, f));
}

bool SimFrames::clock(std::uint32_t tick, hal::CanFrame& f) noexcept {
  n2k::LockstepClock c;
  c.tick = tick;
  c.tick_period_us = static_cast<std::uint32_t>(fw::kTickPeriodUs);
  USV_SIM_ENCODE(n2k::encode(c, n2k::ProprietaryConfig{a_.manufacturer_code}, a_.clock, f));
}

bool SimFrames::request_address_claim(hal::CanFrame& f) noexcept {
  n2k::IsoRequest r;
  r.requested_pgn = n2k::pgn::kIsoAddressClaim;
  USV_SIM_ENCODE(n2k::encode(r, a_.command, n2k::kGlobalAddress, f));
}

std::uint64_t sim_device_name(std::uint8_t address, std::uint16_t mfr, SimDevice device) noexcept {
  // (class, function) pairs of the NMEA 2000 device function list.
  std::uint8_t device_class = 60;
  std::uint8_t function = 145;
  switch (device) {
    case SimDevice::kHeading:
      device_class = 40;
      function = 160;
      break;
    case SimDevice::kRate:
      device_class = 60;
      function = 160;
      break;
    case SimDevice::kPosition:
    case SimDevice::kCogSog:
      device_class = 60;
      function = 145;
      break;
    case SimDevice::kRudder:
      device_class = 40;
      function = 155;
      break;
    case SimDevice::kPerception:
      device_class = 60;
      function = 200;
      break;
    case SimDevice::kCommand:
      device_class = 40;
      function = 140;
      break;
  }
  n2k::AddressClaim c;
  c.unique_number = 0x5100u + address;
  c.manufacturer_code = mfr;
  c.device_function = function;
  c.device_class = device_class;
  c.industry_group = 4;
  c.arbitrary_address_capable = false;
  return n2k::name_of(c);
}

std::size_t SimFrames::device_claims(std::array<hal::CanFrame, kMaxSimDevices>& out) noexcept {
  struct Dev {
    std::uint8_t address;
    std::uint64_t name;
    SimDevice device;
  };
  const Dev dev[kMaxSimDevices] = {{a_.heading, a_.heading_name, SimDevice::kHeading},
                                   {a_.rate, a_.rate_name, SimDevice::kRate},
                                   {a_.position, a_.position_name, SimDevice::kPosition},
                                   {a_.cog_sog, a_.cog_sog_name, SimDevice::kCogSog},
                                   {a_.rudder, a_.rudder_name, SimDevice::kRudder},
                                   {a_.perception, a_.perception_name, SimDevice::kPerception},
                                   {a_.command, a_.command_name, SimDevice::kCommand}};
  std::array<std::uint8_t, kMaxSimDevices> done{};
  std::size_t n = 0;
  for (std::size_t i = 0; i < kMaxSimDevices; ++i) {
    const std::uint8_t sa = dev[i].address;
    bool seen = false;
    for (std::size_t j = 0; j < n; ++j) seen = seen || done[j] == sa;
    if (seen) continue;
    // The NAME any role at this address gives, else one made up for the first role there
    // (an AHRS sending heading and rate is a heading sensor).
    std::uint64_t name = 0;
    for (const Dev& d : dev) {
      if (d.address == sa && name == 0) name = d.name;
    }
    if (name == 0) name = sim_device_name(sa, a_.manufacturer_code, dev[i].device);
    if (n2k::encode(n2k::address_claim_of(name), sa, n2k::kGlobalAddress, out[n]) !=
        n2k::EncodeStatus::kOk) {
      ++encode_failures;
      continue;
    }
    done[n] = sa;
    ++n;
  }
  return n;
}

#undef USV_SIM_ENCODE

bool SimFrames::own_address(std::uint8_t sa) const noexcept {
  return sa == a_.heading || sa == a_.rate || sa == a_.position || sa == a_.cog_sog ||
         sa == a_.rudder || sa == a_.perception || sa == a_.command || sa == a_.clock;
}

SimFrames::Rx SimFrames::decode(const hal::CanFrame& f) noexcept {
  Rx rx;
  if (!f.extended) return rx;
  const n2k::CanId id = n2k::parse_id(f.id);
  rx.source = id.source;
  if (own_address(id.source)) return rx;
  switch (id.pgn) {
    case n2k::pgn::kRudder: {
      n2k::Rudder r;
      if (n2k::decode(f, r, decode_diag) != n2k::DecodeStatus::kOk) {
        rx.kind = Rx::kRejected;
      } else if (r.angle_order_rad) {
        rx.kind = Rx::kRudderOrder;
        rx.rudder_order_rad = *r.angle_order_rad;
      }
      return rx;
    }
    case n2k::pgn::kPropAutopilotStatus: {
      n2k::AutopilotStatus s;
      const n2k::DecodeStatus st =
          n2k::decode(f, n2k::ProprietaryConfig{a_.manufacturer_code}, s, decode_diag);
      if (st == n2k::DecodeStatus::kOk) {
        rx.kind = Rx::kStatus;
        rx.mode = static_cast<std::uint8_t>(s.mode);
        rx.fault_flags = s.fault_flags;
        rx.overruns = s.overrun_count;
      } else if (st != n2k::DecodeStatus::kNotOurs) {
        rx.kind = Rx::kRejected;
      }
      return rx;
    }
    case n2k::pgn::kPropIdentifyResult: {
      const n2k::ProprietaryConfig cfg{a_.manufacturer_code};
      const auto val = [](const std::optional<double>& v) { return v ? *v : std::nan(""); };
      n2k::DecodeStatus st = n2k::DecodeStatus::kNotOurs;
      rx.identify_page = n2k::identify_result_page(f);
      if (rx.identify_page == 0) {
        n2k::IdentifyResultPage0 p;
        st = n2k::decode(f, cfg, p, decode_diag);
        rx.identify_outcome = static_cast<std::uint8_t>(p.outcome);
        rx.id_a = val(p.K_per_s);
        rx.id_b = val(p.T_s);
        rx.id_c = val(p.rudder_offset_rad);
      } else {
        n2k::IdentifyResultPage1 p;
        st = n2k::decode(f, cfg, p, decode_diag);
        rx.identify_outcome = static_cast<std::uint8_t>(p.outcome);
        rx.id_a = val(p.speed_mps);
        rx.id_b = val(p.residual_rms_degps);
        rx.id_c = val(p.rel_std);
      }
      if (st == n2k::DecodeStatus::kOk) {
        rx.kind = Rx::kIdentifyResult;
      } else if (st != n2k::DecodeStatus::kNotOurs) {
        rx.kind = Rx::kRejected;
      }
      return rx;
    }
    case n2k::pgn::kIsoRequest: {
      n2k::IsoRequest r;
      if (n2k::decode(f, r, decode_diag) != n2k::DecodeStatus::kOk) {
        rx.kind = Rx::kRejected;
      } else if (r.requested_pgn == n2k::pgn::kIsoAddressClaim &&
                 (id.destination == n2k::kGlobalAddress || own_address(id.destination))) {
        rx.kind = Rx::kClaimRequest;
      }
      return rx;
    }
    case n2k::pgn::kIsoAddressClaim: {
      n2k::AddressClaim c;
      if (n2k::decode(f, c, decode_diag) == n2k::DecodeStatus::kOk) {
        rx.kind = Rx::kAddressClaim;
        rx.device_function = c.device_function;
      } else {
        rx.kind = Rx::kRejected;
      }
      return rx;
    }
    default:
      return rx;
  }
}

}  // namespace usv::sim
