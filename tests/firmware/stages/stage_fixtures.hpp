#pragma once
// Small fixtures for the stage tests: a board with two trusted sources per sensor role
// (addresses 10 and 11, in that order) and frames encoded from the n2k messages.
#include <gtest/gtest.h>

#include "usv/fw/address_claim.hpp"
#include "usv/fw/alarm_log.hpp"
#include "usv/fw/board_config.hpp"
#include "usv/fw/bus_port.hpp"
#include "usv/fw/diagnostics.hpp"
#include "usv/fw/modes.hpp"
#include "usv/fw/publisher.hpp"
#include "usv/fw/telemetry.hpp"
#include "usv/hal/can_frame.hpp"
#include "usv/hal/loopback_bus.hpp"
#include "usv/hal/manual_clock.hpp"
#include "usv/n2k/messages.hpp"

namespace usv::fw::test {

inline void trust_two(SourceList& l) {
  l.address[0] = 10;
  l.address_rank[0] = 0;
  l.address[1] = 11;
  l.address_rank[1] = 1;
  l.count = 2;
}

inline BoardConfig two_source_board() {
  BoardConfig b;
  trust_two(b.sources.heading);
  trust_two(b.sources.rate_of_turn);
  trust_two(b.sources.position);
  trust_two(b.sources.cog_sog);
  trust_two(b.sources.rudder);
  trust_two(b.sources.perception);
  b.rudder_instance = 0;
  b.vessel_K_per_s = 0.2;  // a small boat (no default: the board file must give them)
  b.vessel_T_s = 2.0;
  return b;
}

template <typename Msg>
hal::CanFrame frame_of(const Msg& m, std::uint8_t source) {
  hal::CanFrame f;
  EXPECT_EQ(n2k::encode(m, source, f), n2k::EncodeStatus::kOk);
  return f;
}

inline hal::CanFrame heading_frame(double rad, std::uint8_t source) {
  n2k::VesselHeading m;
  m.heading_rad = rad;
  m.reference = n2k::DirectionReference::kTrue;
  return frame_of(m, source);
}

// A magnetic heading without the variation field: it stays magnetic unless a variation is
// known from elsewhere (the board, PGN 127258 or the WMM).
inline n2k::VesselHeading magnetic(double heading_rad) {
  n2k::VesselHeading m;
  m.heading_rad = heading_rad;
  m.reference = n2k::DirectionReference::kMagnetic;
  return m;
}

inline hal::CanFrame magnetic_heading_frame(double rad, std::uint8_t source) {
  return frame_of(magnetic(rad), source);
}

inline hal::CanFrame rate_frame(double radps, std::uint8_t source) {
  n2k::RateOfTurn m;
  m.rate_radps = radps;
  return frame_of(m, source);
}

inline hal::CanFrame cog_sog_frame(double cog_rad, double sog_mps, std::uint8_t source) {
  n2k::CogSogRapid m;
  m.cog_rad = cog_rad;
  m.sog_mps = sog_mps;
  return frame_of(m, source);
}

class CountingLogger final : public Logger {
 public:
  void line(const char*) noexcept override { ++lines; }
  int lines = 0;
};

// A Publisher (with its BusPort, claimer, modes and alarms) on a loopback network, and a
// peer node that reads what it sends: the base of the publisher and request tests.
struct PublisherRig {
  BoardConfig board = two_source_board();
  hal::ManualClock clock;
  hal::LoopbackNetwork net{clock};
  hal::LoopbackBus node{net, 256};
  hal::LoopbackBus peer{net, 1024};
  AddressClaimer claims{0x1234, 100};
  ModeMachine modes;
  CountingLogger log;
  AlarmLog alarms{log, modes};
  FirmwareDiagnostics diag;
  BusPort port{node, claims, diag, alarms};
  Publisher pub{board, port, claims, modes, alarms, diag};
};

}  // namespace usv::fw::test
