#pragma once
// The simulator's side of the NMEA 2000 bus: its sensor frames (127250, 127251, 129025,
// 129026, 127245 feedback), obstacle detections (proprietary 65400/65401), the operator
// command that engages TRACK (65402), the lock-step clock (65404) and the ISO request that
// finds the autopilot (59904); and the decoding of what the autopilot sends (127245
// angle order, status 65403, address claim 60928). Encoding only through usv_nmea2000.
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
};

// The first address of each role and the proprietary manufacturer code from a board
// file (usv_fw_config's loader). Allocates; false with a message when the file is bad or
// the simulator was built without usv_fw_config (then the defaults above stay).
[[nodiscard]] bool load_sim_addresses(const std::string& board_path, SimAddresses& out,
                                      std::string& error);

// Builds and decodes the frames. Each encode_* returns false when the encoder refused
// the value (counted in encode_failures); O(1), no heap.
class SimFrames {
 public:
  SimFrames(const SimAddresses& a, const RouteSpec& route);

  [[nodiscard]] bool datum_ok() const noexcept { return datum_ok_; }
  [[nodiscard]] const SimAddresses& addresses() const noexcept { return a_; }

  bool heading(const Measurements& m, hal::CanFrame& f) noexcept;
  bool rate(const Measurements& m, hal::CanFrame& f) noexcept;
  bool position(const Measurements& m, hal::CanFrame& f) noexcept;
  bool cog_sog(const Measurements& m, hal::CanFrame& f) noexcept;
  bool rudder_feedback(const Measurements& m, hal::CanFrame& f) noexcept;
  bool obstacle(std::uint8_t id, double range_m, double bearing_rad, double radius_m,
                hal::CanFrame& f) noexcept;
  bool obstacle_velocity(std::uint8_t id, double ve_mps, double vn_mps, hal::CanFrame& f) noexcept;
  bool command_track(std::uint8_t sequence, hal::CanFrame& f) noexcept;
  bool clock(std::uint32_t tick, hal::CanFrame& f) noexcept;
  bool request_address_claim(hal::CanFrame& f) noexcept;

  // What a received frame was.
  struct Rx {
    enum Kind : std::uint8_t {
      kOther,
      kRudderOrder,
      kStatus,
      kAddressClaim,
      kRejected
    } kind = kOther;
    std::uint8_t source = 0;
    double rudder_order_rad = 0.0;
    std::uint8_t mode = 0;  // n2k::AutopilotMode
    std::uint16_t fault_flags = 0;
    std::uint32_t overruns = 0;
    std::uint8_t device_function = 0;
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
  std::uint8_t sid_heading_ = 0, sid_rate_ = 0, sid_cog_ = 0;
};

}  // namespace usv::sim
