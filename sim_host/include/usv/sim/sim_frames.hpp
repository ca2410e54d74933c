#pragma once
// The simulator's side of the NMEA 2000 bus: its sensor frames (127250, 127251, 129025,
// 129026, 127245 feedback), obstacle detections (proprietary 65400/65401), the operator
// command that engages TRACK (65402), the lock-step clock (65404), the ISO request that
// finds the autopilot (59904) and each simulated device's address claim (60928, at start
// and in answer to a request, as real devices do); and the decoding of what the autopilot sends
// (127245 angle order, status 65403, address claim 60928). Encoding only through usv_nmea2000.
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

#include "usv/control/geodesy.hpp"
#include "usv/hal/can_frame.hpp"
#include "usv/n2k/status.hpp"
#include "usv/sim/world.hpp"

namespace usv::sim {

// Who the simulated devices are. Must match the board file's [sources] (the firmware
// ignores frames from any other address); load_sim_addresses() reads them from it.
struct SimAddresses {
  std::uint8_t heading = 10;
  std::uint8_t rate = 10;
  std::uint8_t position = 20;
  std::uint8_t cog_sog = 20;
  std::uint8_t rudder = 30;
  std::uint8_t perception = 40;
  std::uint8_t command = 50;
  std::uint8_t clock = 50;  // the clock frame is not trust-checked; sent by the "station"
  std::uint16_t manufacturer_code = 2046;
  std::uint8_t rudder_instance = 0;
  // The NAME each device claims its address with: the board's NAME for the role when its
  // [sources] list gives one (so trust by NAME works against the simulator), else 0 = one
  // made up from the address (sim_device_name).
  std::uint64_t heading_name = 0, rate_name = 0, position_name = 0, cog_sog_name = 0,
                rudder_name = 0, perception_name = 0, command_name = 0;
  // The AIS transponder (sim_host's AisTransponder), on the bus only when the scenario has
  // [[traffic]] with AIS: the board's first `ais` source when its [sources] has that role.
  std::uint8_t ais = 60;
  std::uint64_t ais_name = 0;
};

// What a simulated device is, for the device class and function of its NAME.
enum class SimDevice : std::uint8_t {
  kHeading,     // class 40 Steering and Control surfaces, function 160 Heading Sensors
  kRate,        // class 60 Navigation, function 160 Turn Rate Indicator
  kPosition,    // class 60 Navigation, function 145 Ownship Position (GNSS)
  kCogSog,      // the same GNSS receiver's function
  kRudder,      // class 40, function 155 Rudder
  kPerception,  // class 60, function 200 Radar (the nearest listed target sensor)
  kCommand,     // class 40, function 140 Mode Controller (the station's mode commands)
};

// The made-up NAME of the simulated `device` at `address`: manufacturer `mfr`, unique
// number 0x5100 + address, the class and function above (as the NMEA 2000 device list
// names them; a chartplotter or canboat shows the compass as "Heading Sensors"), marine,
// fixed address (not arbitrary-address capable). O(1), cannot fail.
[[nodiscard]] std::uint64_t sim_device_name(std::uint8_t address, std::uint16_t mfr,
                                            SimDevice device) noexcept;

// Up to one claim per distinct device address of SimAddresses.
inline constexpr std::size_t kMaxSimDevices = 7;

// The first address of each role, the first NAME of each role and the proprietary
// manufacturer code from a board file (usv_fw_config's loader); a role listed by NAME
// only keeps the default address above. Allocates; false with a message when the file is
// bad, when two roles at one address name different NAMEs (one device per address here),
// or when the simulator was built without usv_fw_config (then the defaults above stay).
[[nodiscard]] bool load_sim_addresses(const std::string& board_path, SimAddresses& out,
                                      std::string& error);

// Builds and decodes the frames. Each encode_* returns false when the encoder refused
// the value (counted in encode_failures); O(1), no heap.
class SimFrames {
 public:
  SimFrames(const SimAddresses& a, const RouteSpec& route);

  [[nodiscard]] bool datum_ok() const noexcept { return datum_ok_; }
  [[nodiscard]] const SimAddresses& addresses() const noexcept { return a_; }

  // The compass's reference and the local variation (EnvironmentSpec's compass keys):
  // a magnetic compass sends true - variation, with the variation field or without.
  void set_compass(const EnvironmentSpec& e) noexcept { compass_ = e; }
  bool heading(const Measurements& m, hal::CanFrame& f) noexcept;
  // 127258 Magnetic Variation from the GNSS's address (position), as GNSS receivers send it.
  bool variation(hal::CanFrame& f) noexcept;
  bool rate(const Measurements& m, hal::CanFrame& f) noexcept;
  bool position(const Measurements& m, hal::CanFrame& f) noexcept;
  bool cog_sog(const Measurements& m, hal::CanFrame& f) noexcept;
  bool rudder_feedback(const Measurements& m, hal::CanFrame& f) noexcept;
  bool obstacle(std::uint8_t id, double range_m, double bearing_rad, double radius_m,
                hal::CanFrame& f) noexcept;
  bool obstacle_velocity(std::uint8_t id, double ve_mps, double vn_mps, hal::CanFrame& f) noexcept;
  bool command_track(std::uint8_t sequence, hal::CanFrame& f) noexcept;
  bool command_identify(std::uint8_t sequence, hal::CanFrame& f) noexcept;
  bool clock(std::uint32_t tick, hal::CanFrame& f) noexcept;
  bool request_address_claim(hal::CanFrame& f) noexcept;
  // The address claims of the simulated devices, one per distinct address, into out[0..n);
  // returns n. O(devices), no heap.
  std::size_t device_claims(std::array<hal::CanFrame, kMaxSimDevices>& out) noexcept;

  // What a received frame was.
  struct Rx {
    enum Kind : std::uint8_t {
      kOther,
      kRudderOrder,
      kStatus,
      kAddressClaim,
      kClaimRequest,    // a request for 60928, global or to one of our devices: answer it
      kIdentifyResult,  // 65405, page 0 or 1 (identify_page), fields below
      kRejected
    } kind = kOther;
    std::uint8_t source = 0;
    double rudder_order_rad = 0.0;
    std::uint8_t mode = 0;  // n2k::AutopilotMode
    std::uint16_t fault_flags = 0;
    std::uint32_t overruns = 0;
    std::uint8_t device_function = 0;
    // 65405: page 0 fills K, T, offset; page 1 speed, residual (NaN: n/a).
    int identify_page = -1;
    std::uint8_t identify_outcome = 0;  // n2k::IdentifyOutcome
    double id_a = 0.0, id_b = 0.0, id_c = 0.0;
  };
  // Decodes frames from the autopilot; frames from the simulator's own addresses (a
  // loopback echo) are kOther. O(1).
  [[nodiscard]] Rx decode(const hal::CanFrame& f) noexcept;

  std::uint64_t encode_failures = 0;
  n2k::DecodeDiagnostics decode_diag{};

 private:
  [[nodiscard]] bool own_address(std::uint8_t sa) const noexcept;
  SimAddresses a_;
  control::GeodeticDatum datum_{};
  bool datum_ok_ = false;
  EnvironmentSpec compass_{};
  std::uint8_t sid_heading_ = 0, sid_rate_ = 0, sid_cog_ = 0, sid_variation_ = 0;
};

}  // namespace usv::sim
