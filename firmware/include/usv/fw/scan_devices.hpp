#pragma once
// What usv-autopilot --scan collects (bus_scan.hpp): BusScan, fed every frame heard, keeps
// every claim (address, ISO NAME), every 126996 Product Information / 126998 Configuration
// Information heard on the bus (from any sender, answers to others' requests included), one
// DeviceInfo per source address with where the scan's requests to it stand (ScanSession
// moves those states), and the AIS frames (from any sender: the scan is for finding them)
// in a traffic stage of its own, with our own position (the first 129025 seen, any sender,
// is the datum; 129026 the velocity), so the vessels it tracked are ranked as the autopilot
// ranks them (fw/traffic.hpp).
//
//   auto scan = std::make_unique<BusScan>();       // ~110 kB: not on a small stack
//   for (each frame f) scan->feed(f, now_us);
//   scan->finish(now_us);                          // the AIS targets ranked
//   scan->sort();                                  // devices by address, for the report
//
// Fixed storage, no heap, no I/O; nothing fails (bad frames are counted in rejected()).
#include <array>
#include <cstddef>
#include <cstdint>

#include "usv/control/geodesy.hpp"
#include "usv/fw/address_claim.hpp"
#include "usv/fw/ais_targets.hpp"
#include "usv/fw/board_config.hpp"
#include "usv/fw/diagnostics.hpp"
#include "usv/fw/traffic.hpp"
#include "usv/hal/can_frame.hpp"
#include "usv/n2k/fast_packet.hpp"
#include "usv/n2k/messages.hpp"

namespace usv::fw {

// One device: the NAME and the address it claimed last (254: it cannot claim).
struct ScannedDevice {
  std::uint64_t name = 0;
  std::uint8_t address = 0;
};

// Where a request for one PGN to one device stands.
enum class QueryState : std::uint8_t {
  kNotAsked,     // not (yet) requested: no address of ours, or the scan ended first
  kAsked,        // requested, waiting for the answer
  kAnswered,     // the message was received (asked or not: heard answering another)
  kNotProvided,  // the device answered the request with an ISO NACK
  kNoAnswer,     // requested kQueryAttempts times, nothing came back
  kSkipped,      // 126998 not asked: the device did not answer for 126996 either
};

[[nodiscard]] const char* to_string(QueryState s) noexcept;

// 126998 Configuration Information: three strings (canboat's STRING_LAU), as decoded.
inline constexpr std::size_t kConfigTextMax = 72;
struct ConfigurationText {
  std::array<char, kConfigTextMax + 1> installation_1{};
  std::array<char, kConfigTextMax + 1> installation_2{};
  std::array<char, kConfigTextMax + 1> manufacturer{};
};

// A reassembled 126998 payload into `out`, as canboat reads it: each field a length byte
// (the text plus 2), an encoding byte (0 UTF-16LE, 1 ASCII; 0xFF an unset field) and the
// text; a NUL ends the text, trailing 0xFF, NUL, '@' and white space are dropped, UTF-16
// characters outside ASCII become '?', text beyond kConfigTextMax is cut, and a field
// longer than what is left of the payload ends with it (as in canboat). Returns false (out
// unspecified) for a length byte below 2, a field with fewer than 2 bytes left for its
// length and encoding, or an unknown encoding. Cost: O(len).
[[nodiscard]] bool decode_configuration(const std::uint8_t* data, std::size_t len,
                                        ConfigurationText& out) noexcept;

// What the scan learnt about the device at one source address.
struct DeviceInfo {
  std::uint64_t name = 0;  // the NAME last claimed there (0: no claim seen)
  QueryState product_state = QueryState::kNotAsked;
  QueryState config_state = QueryState::kNotAsked;
  std::uint8_t product_requests = 0;  // requests sent for 126996
  std::uint8_t config_requests = 0;   // for 126998
  std::uint64_t asked_us = 0;         // the last request's time
  n2k::ProductInformation product{};  // valid when product_state == kAnswered
  ConfigurationText config{};         // valid when config_state == kAnswered
};

// The claims, product and configuration information seen. Fixed storage, no heap (about
// 110 kB: make it on the heap or as a static).
class BusScan {
 public:
  static constexpr std::size_t kMaxDevices = 253;  // addresses 0..251 and 254

  // One received frame at now_us (0: the frame's own time). A 60928 is recorded (true); a
  // claim by another NAME than the one last at that address clears what was learnt about
  // the address. A 126996 / 126998 goes to the fast-packet assembler and, complete,
  // is stored for its sender (answered); an AIS frame goes to the traffic stage, a
  // 129025 / 129026 sets our own position / velocity; any other frame is ignored (all
  // false). A 60928, 126996 or 126998 that does not decode is counted in rejected().
  // O(devices) (an AIS frame: O(AIS targets)).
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
  // What was learnt about source address `address` (0..253).
  [[nodiscard]] const DeviceInfo& info(std::uint8_t address) const noexcept {
    return info_[address < info_.size() ? address : info_.size() - 1];
  }
  [[nodiscard]] DeviceInfo& info(std::uint8_t address) noexcept {
    return info_[address < info_.size() ? address : info_.size() - 1];
  }
  // 126996 / 126998 messages completed, and the frames the reassembly dropped.
  [[nodiscard]] std::uint64_t info_messages() const noexcept { return info_messages_; }
  [[nodiscard]] const n2k::FastPacketDiagnostics& info_reassembly() const noexcept {
    return assembler_.diagnostics();
  }
  // AIS: the frames seen, the stage that read them, our own position (valid once a
  // 129025 was seen) and the address it came from.
  [[nodiscard]] std::uint64_t ais_frames() const noexcept { return ais_frames_; }
  [[nodiscard]] const Traffic& traffic() const noexcept { return traffic_; }
  [[nodiscard]] const OwnShip& own() const noexcept { return own_; }
  [[nodiscard]] std::uint8_t own_fix_source() const noexcept { return fix_source_; }
  // The time finish() was called at (0: not yet).
  [[nodiscard]] std::uint64_t end_us() const noexcept { return end_us_; }

 private:
  void record_claim(std::uint8_t source, std::uint64_t name) noexcept;
  void record_info(const n2k::FastPacketMessage& m) noexcept;

  std::array<ScannedDevice, kMaxDevices> dev_{};
  std::size_t n_ = 0;
  std::uint64_t rejected_ = 0;
  std::uint64_t frames_ = 0;
  std::array<DeviceInfo, 254> info_{};  // by source address 0..253
  n2k::FastPacketAssembler assembler_{n2k::FastPacketAssembler::kMaxSlots};
  std::uint64_t info_messages_ = 0;
  Traffic traffic_;
  FirmwareDiagnostics traffic_diag_{};
  std::uint64_t ais_frames_ = 0;
  control::GeodeticDatum datum_{};
  OwnShip own_{};
  std::uint8_t fix_source_ = 0;
  double own_cog_rad_ = 0, own_sog_mps_ = 0;
  std::uint64_t end_us_ = 0;
};

// How long a request for 126996 / 126998 is waited for, and how often it is sent. ISO
// 11783-3 gives a responder 200 ms (its Tr); 1.25 s is what a requester waits (its T3).
inline constexpr std::uint64_t kQueryTimeoutUs = 1250000;
inline constexpr std::uint8_t kQueryAttempts = 2;

}  // namespace usv::fw
