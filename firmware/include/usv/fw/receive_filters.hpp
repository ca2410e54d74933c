#pragma once
// The acceptance filters the Autopilot gives the bus at start-up: only the PGNs it reads
// pass, from any source (trust is checked per frame, so untrusted senders are counted).
// A PDU1 PGN's filter covers data page and PDU format, any destination (the destination is
// checked in software); a PDU2 PGN's covers data page, PDU format and PDU specific.
//
//   const ReceiveFilters f = receive_filters();
//   bus.set_filters(f.data(), f.size());
//
// Constant data and O(1) functions; no heap; nothing fails.
#include <array>
#include <cstddef>

#include "usv/hal/can_filter_set.hpp"
#include "usv/n2k/pgns.hpp"

namespace usv::fw {

// Every PGN the frame dispatch (FrameRouter) hands to a stage.
inline constexpr std::array<n2k::Pgn, 18> kReceivePgns = {n2k::pgn::kVesselHeading,
                                                          n2k::pgn::kRateOfTurn,
                                                          n2k::pgn::kPositionRapid,
                                                          n2k::pgn::kCogSogRapid,
                                                          n2k::pgn::kRudder,
                                                          n2k::pgn::kMagneticVariation,
                                                          n2k::pgn::kPropObstacle,
                                                          n2k::pgn::kPropObstacleVelocity,
                                                          n2k::pgn::kPropAutopilotCommand,
                                                          n2k::pgn::kAisClassAPosition,
                                                          n2k::pgn::kAisClassBPosition,
                                                          n2k::pgn::kAisClassAStatic,
                                                          n2k::pgn::kAisClassBStaticA,
                                                          n2k::pgn::kAisClassBStaticB,
                                                          n2k::pgn::kIsoRequest,
                                                          n2k::pgn::kIsoAddressClaim,
                                                          n2k::pgn::kSystemTime,
                                                          n2k::pgn::kGnssPositionData};

using ReceiveFilters = std::array<hal::CanFilter, kReceivePgns.size()>;
static_assert(kReceivePgns.size() <= hal::kMaxCanFilters, "every backend takes the whole list");

// The filter passing every frame of `pgn` (extended identifiers). O(1).
[[nodiscard]] hal::CanFilter acceptance_filter(n2k::Pgn pgn) noexcept;

// One filter per kReceivePgns entry, in its order. O(kReceivePgns).
[[nodiscard]] ReceiveFilters receive_filters() noexcept;

}  // namespace usv::fw
