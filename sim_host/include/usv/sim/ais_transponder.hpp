#pragma once
// The simulator's AIS transponder: one NMEA 2000 device (class 60 Navigation, function
// 195 Automatic Identification System, as canboat's device list names it) that passes on
// to the bus what it "hears" from the scenario's [[traffic]] vessels, as a real
// transponder re-encodes the VHF messages it receives:
//   class A: 129038 position (ITU-R M.1371 message 1) at the rate for its speed and
//            status (ais_position_interval_s), 129794 static and voyage data every 6 min;
//   class B: 129039 position (message 18) every 30 s above 2 kn, 3 min below, and 129809
//            + 129810 static data (message 24 A and B) every 6 min;
// static data once at the start as well. All fast packets. The firmware never sends AIS,
// so the encoders live here; layouts as canboat's database gives them (and as
// usv/n2k/ais.hpp decodes them).
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "usv/control/geodesy.hpp"
#include "usv/hal/can_frame.hpp"
#include "usv/n2k/fast_packet.hpp"
#include "usv/sim/scenario.hpp"
#include "usv/sim/traffic.hpp"

namespace usv::sim {

// Payload sizes (the newest layouts, with the trailing sequence-ID byte).
inline constexpr std::size_t kAisClassAPositionLen = 28;
inline constexpr std::size_t kAisClassBPositionLen = 27;
inline constexpr std::size_t kAisClassAStaticLen = 76;
inline constexpr std::size_t kAisClassBStaticALen = 27;
inline constexpr std::size_t kAisClassBStaticBLen = 35;

// One position report's content. Angles compass, true.
struct AisPositionFix {
  std::uint32_t mmsi = 0;
  double latitude_deg = 0.0;
  double longitude_deg = 0.0;
  double cog_rad = 0.0;
  double sog_mps = 0.0;
  double heading_rad = 0.0;
  std::uint8_t utc_second = 60;  // 0..59, 60 = not available
  TrafficNavStatus nav_status = TrafficNavStatus::kUnderWay;
};

// Payload encoders: write the payload into `out` and return its length, or 0 when a value
// does not fit its field (MMSI above nine digits, position beyond +-90/+-180, a name over
// 20 characters, a dimension beyond 6553 m). O(payload), no heap.
[[nodiscard]] std::size_t encode_class_a_position(const AisPositionFix& p,
                                                  std::array<std::uint8_t, 32>& out) noexcept;
[[nodiscard]] std::size_t encode_class_b_position(const AisPositionFix& p,
                                                  std::array<std::uint8_t, 32>& out) noexcept;
[[nodiscard]] std::size_t encode_class_a_static(const TrafficSpec& v,
                                                std::array<std::uint8_t, 80>& out) noexcept;
[[nodiscard]] std::size_t encode_class_b_static_a(const TrafficSpec& v,
                                                  std::array<std::uint8_t, 32>& out) noexcept;
[[nodiscard]] std::size_t encode_class_b_static_b(const TrafficSpec& v,
                                                  std::array<std::uint8_t, 40>& out) noexcept;

// Up to this many frames per call of AisTransponder::due (one message, the largest being
// 129794's 76 bytes in 11 frames).
inline constexpr std::size_t kAisMaxFramesPerStep = 12;

class AisTransponder {
 public:
  // `address`: the transponder's source address; `mfr`: the manufacturer code of its NAME.
  // Keeps a copy of the vessels with ais = true. Allocates (start-up only).
  AisTransponder(const std::vector<TrafficSpec>& traffic, const RouteSpec& route,
                 std::uint8_t address, std::uint16_t mfr);

  [[nodiscard]] bool active() const noexcept { return !vessels_.empty(); }
  [[nodiscard]] std::uint8_t address() const noexcept { return address_; }
  // The transponder's NAME: unique number 0x5100 + address, class 60, function 195.
  [[nodiscard]] std::uint64_t name() const noexcept;
  // Its address claim (60928). False when the encoder refused (counted).
  bool claim(hal::CanFrame& f) noexcept;

  // The frames of at most one message due at t_us (the earliest-due first; the rest wait
  // for the next call, as a VHF link takes one message per slot) into out[0..n); returns
  // n (0: nothing due). Call it at every integration step. O(vessels), no heap.
  std::size_t due(std::uint64_t t_us,
                  std::array<hal::CanFrame, kAisMaxFramesPerStep>& out) noexcept;

  std::uint64_t encode_failures = 0;
  std::uint64_t messages_sent = 0;

 private:
  enum class Kind : std::uint8_t { kPosition, kStatic, kStaticB };
  struct Vessel {
    TrafficSpec spec;
    std::uint64_t next_position_us = 0;
    std::uint64_t next_static_us = 0;
    std::uint64_t next_static_b_us = ~std::uint64_t{0};  // class B: part B follows part A
  };
  std::size_t send(Vessel& v, Kind k, std::uint64_t t_us, std::uint64_t due_us,
                   std::array<hal::CanFrame, kAisMaxFramesPerStep>& out) noexcept;

  std::vector<Vessel> vessels_;
  control::GeodeticDatum datum_{};
  bool datum_ok_ = false;
  std::uint8_t address_;
  std::uint16_t mfr_;
  n2k::FastPacketSequence seq_a_pos_, seq_b_pos_, seq_a_static_, seq_b_static_a_, seq_b_static_b_;
};

}  // namespace usv::sim
