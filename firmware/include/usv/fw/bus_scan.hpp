#pragma once
// usv-autopilot --scan: who is on the bus. Sends the global request for the address claims
// (PGN 59904 for 60928) from the null address, as a device that holds no address may, and
// lists every claim that comes back: address, ISO NAME and its fields, and which role of
// the board file trusts it (by address or by NAME). It claims no address and sends nothing
// else, so it is harmless on a live bus; its purpose is filling in [sources].
// While it listens it also reads the AIS frames (from any sender: the scan is for finding
// them) and our own position (the first 129025 seen, any sender, is the datum; 129026 the
// velocity), and lists the vessels it tracked, ranked as the autopilot ranks them, with
// range, bearing, CPA, TCPA and the COLREG encounter (fw/traffic.hpp).
#include <array>
#include <cstddef>
#include <cstdint>

#include "usv/control/geodesy.hpp"
#include "usv/fw/ais_targets.hpp"
#include "usv/fw/board_config.hpp"
#include "usv/fw/diagnostics.hpp"
#include "usv/fw/telemetry.hpp"
#include "usv/fw/traffic.hpp"
#include "usv/hal/can_bus.hpp"
#include "usv/hal/clock.hpp"

namespace usv::fw {

// One device: the NAME and the address it claimed last (254: it cannot claim).
struct ScannedDevice {
  std::uint64_t name = 0;
  std::uint8_t address = 0;
};

// The claims seen, one entry per NAME (a NAME seen again keeps its newest address).
// Fixed storage, no heap.
class BusScan {
 public:
  static constexpr std::size_t kMaxDevices = 253;  // addresses 0..251 and 254

  // One received frame at now_us (0: the frame's own time). A 60928 is recorded (true); an
  // AIS frame goes to the traffic stage, a 129025 / 129026 sets our own position / velocity;
  // any other frame is ignored (all false); a 60928 that does not decode is counted in
  // rejected(). O(devices) (an AIS frame: O(AIS targets)).
  bool feed(const hal::CanFrame& f, std::uint64_t now_us = 0) noexcept;
  // End of the listening: the AIS targets ranked at now_us against our position. O(targets).
  void finish(std::uint64_t now_us) noexcept;

  [[nodiscard]] std::size_t count() const noexcept { return n_; }
  // Sorted by address after sort(); in order of first sight before. i < count().
  [[nodiscard]] const ScannedDevice& device(std::size_t i) const noexcept { return dev_[i]; }
  // By address (254 last). O(count^2), at most 253 entries; no heap.
  void sort() noexcept;
  [[nodiscard]] std::uint64_t rejected() const noexcept { return rejected_; }
  [[nodiscard]] std::uint64_t frames() const noexcept { return frames_; }
  // AIS: the frames seen, the stage that read them, our own position (valid once a
  // 129025 was seen) and the address it came from.
  [[nodiscard]] std::uint64_t ais_frames() const noexcept { return ais_frames_; }
  [[nodiscard]] const Traffic& traffic() const noexcept { return traffic_; }
  [[nodiscard]] const OwnShip& own() const noexcept { return own_; }
  [[nodiscard]] std::uint8_t own_fix_source() const noexcept { return fix_source_; }

 private:
  std::array<ScannedDevice, kMaxDevices> dev_{};
  std::size_t n_ = 0;
  std::uint64_t rejected_ = 0;
  std::uint64_t frames_ = 0;
  Traffic traffic_;
  FirmwareDiagnostics traffic_diag_{};
  std::uint64_t ais_frames_ = 0;
  control::GeodeticDatum datum_{};
  OwnShip own_{};
  std::uint8_t fix_source_ = 0;
  double own_cog_rad_ = 0, own_sog_mps_ = 0;
};

// Sends the request and listens for listen_us (measured on `clock`) on `bus`, feeding
// `out`. Returns the status of the request's send (kOk when it went out); frames are read
// until the time is up, whatever the send did. O(frames x devices), no heap.
[[nodiscard]] hal::CanStatus run_scan(hal::CanBus& bus, hal::MonotonicClock& clock,
                                      std::uint64_t listen_us, BusScan& out) noexcept;

// Writes the report through `log`: a header, one line per device (address, NAME, its
// fields, the roles of `board` that trust it and how), then one line per trusted address
// or NAME that no claim matched, a summary line, then the AIS summary and one line per
// ranked target (when AIS frames were seen). Call sort() first for address order.
// Returns the number of trusted entries nobody answered for. Cannot fail.
std::size_t report_scan(const BusScan& scan, const BoardConfig& board, Logger& log) noexcept;

}  // namespace usv::fw
