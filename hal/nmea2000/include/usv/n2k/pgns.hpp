#pragma once
// Every PGN this project sends or accepts, in one place. The proprietary numbers are our
// choice inside the single-frame broadcast range 65280-65535 (PDU2); see
// docs/can-interface.md for their layouts and rates.
#include <cstdint>

namespace usv::n2k {

using Pgn = std::uint32_t;

namespace pgn {
// ISO 11783 network management (PDU1, addressed).
inline constexpr Pgn kIsoAcknowledgement = 59392;  // 0xE800
inline constexpr Pgn kIsoRequest = 59904;          // 0xEA00
inline constexpr Pgn kIsoAddressClaim = 60928;     // 0xEE00
// NMEA 2000 standard.
inline constexpr Pgn kHeartbeat = 126993;                 // 0x1F011
inline constexpr Pgn kSystemTime = 126992;                // 0x1F010 (read: its date)
inline constexpr Pgn kPgnList = 126464;                   // 0x1EE00, fast packet
inline constexpr Pgn kProductInformation = 126996;        // 0x1F014, fast packet
inline constexpr Pgn kConfigurationInformation = 126998;  // 0x1F016, fast packet
inline constexpr Pgn kHeadingTrackControl = 127237;       // 0x1F105, fast packet
inline constexpr Pgn kRudder = 127245;                    // 0x1F10D
inline constexpr Pgn kVesselHeading = 127250;             // 0x1F112
inline constexpr Pgn kRateOfTurn = 127251;                // 0x1F113
inline constexpr Pgn kMagneticVariation = 127258;         // 0x1F11A
inline constexpr Pgn kPositionRapid = 129025;             // 0x1F801
inline constexpr Pgn kCogSogRapid = 129026;               // 0x1F802
inline constexpr Pgn kCrossTrackError = 129283;           // 0x1F903
inline constexpr Pgn kGnssPositionData = 129029;          // 0x1F805, fast packet (read: its date)
// AIS, from the transponder (the other vessels; usv/n2k/ais.hpp decodes them).
inline constexpr Pgn kAisClassAPosition = 129038;  // 0x1F80E, fast packet
inline constexpr Pgn kAisClassBPosition = 129039;  // 0x1F80F, fast packet
inline constexpr Pgn kAisClassAStatic = 129794;    // 0x1FB02, fast packet
inline constexpr Pgn kAisClassBStaticA = 129809;   // 0x1FB11, fast packet
inline constexpr Pgn kAisClassBStaticB = 129810;   // 0x1FB12, fast packet
// Proprietary single frame (ours). Every number in 65280-65535 is shared by all vendors
// (Simrad, Raymarine, Furuno, ... each define their own meanings): the manufacturer code
// in the payload header, not the number, is what makes a frame ours.
inline constexpr Pgn kPropObstacle = 65400;          // 0xFF78 perception -> autopilot
inline constexpr Pgn kPropObstacleVelocity = 65401;  // 0xFF79 perception -> autopilot
inline constexpr Pgn kPropAutopilotCommand = 65402;  // 0xFF7A operator -> autopilot
inline constexpr Pgn kPropAutopilotStatus = 65403;   // 0xFF7B autopilot -> all
inline constexpr Pgn kPropLockstepClock = 65404;     // 0xFF7C simulator -> autopilot
inline constexpr Pgn kPropIdentifyResult = 65405;    // 0xFF7D autopilot -> all

inline constexpr Pgn kProprietarySingleFirst = 65280;
inline constexpr Pgn kProprietarySingleLast = 65535;
}  // namespace pgn

// Default priorities (0 = highest). Chosen per docs/can-interface.md.
namespace priority {
inline constexpr std::uint8_t kIsoRequest = 6;
inline constexpr std::uint8_t kIsoAddressClaim = 6;
inline constexpr std::uint8_t kIsoAcknowledgement = 6;
// 6: as every device answering it in the real-bus recordings.
inline constexpr std::uint8_t kProductInformation = 6;
inline constexpr std::uint8_t kConfigurationInformation = 6;
inline constexpr std::uint8_t kPgnList = 6;
inline constexpr std::uint8_t kHeartbeat = 7;
inline constexpr std::uint8_t kHeadingTrackControl = 2;
inline constexpr std::uint8_t kRudder = 2;
inline constexpr std::uint8_t kVesselHeading = 2;
inline constexpr std::uint8_t kRateOfTurn = 2;
// 7: the variation changes over years; canboat's database and the recorded GNSS receivers
// and displays send it at 7.
inline constexpr std::uint8_t kMagneticVariation = 7;
inline constexpr std::uint8_t kPositionRapid = 2;
inline constexpr std::uint8_t kCogSogRapid = 2;
inline constexpr std::uint8_t kCrossTrackError = 3;
inline constexpr std::uint8_t kPropObstacle = 3;
inline constexpr std::uint8_t kPropObstacleVelocity = 3;
inline constexpr std::uint8_t kPropAutopilotCommand = 2;
inline constexpr std::uint8_t kPropAutopilotStatus = 6;
inline constexpr std::uint8_t kPropLockstepClock = 1;
inline constexpr std::uint8_t kPropIdentifyResult = 6;
}  // namespace priority

// True for the PGNs this layer transports as fast packets. Cost: O(1).
[[nodiscard]] constexpr bool is_fast_packet(Pgn p) noexcept {
  return p == pgn::kHeadingTrackControl || p == pgn::kProductInformation ||
         p == pgn::kConfigurationInformation || p == pgn::kPgnList ||
         p == pgn::kAisClassAPosition || p == pgn::kAisClassBPosition ||
         p == pgn::kAisClassAStatic || p == pgn::kAisClassBStaticA || p == pgn::kAisClassBStaticB;
}

}  // namespace usv::n2k
