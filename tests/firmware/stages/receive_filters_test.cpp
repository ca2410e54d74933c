// The acceptance filters through CanFilterSet::matches, the one matcher of every backend:
// each PGN the autopilot reads passes from any source (and, addressed, to any destination);
// PGNs it does not read are stopped, PDU2 ones by their PDU specific byte too.
#include "usv/fw/receive_filters.hpp"

#include <gtest/gtest.h>

#include "usv/hal/can_filter_set.hpp"
#include "usv/n2k/can_id.hpp"

namespace usv::fw::test::receive_filters_test {
namespace {

hal::CanFrame frame(n2k::Pgn pgn, std::uint8_t source, std::uint8_t destination) {
  n2k::CanId id;
  id.pgn = pgn;
  id.source = source;
  id.destination = destination;
  hal::CanFrame f;
  EXPECT_EQ(n2k::compose_id(id, f.id), n2k::IdStatus::kOk);
  f.extended = true;
  f.len = 8;
  return f;
}

hal::CanFilterSet autopilot_set() {
  const ReceiveFilters filters = receive_filters();
  hal::CanFilterSet set;
  EXPECT_EQ(set.assign(filters.data(), filters.size()), hal::CanFilterSetStatus::kOk);
  return set;
}

TEST(ReceiveFilters, EveryPgnReadPassesFromAnySourceToAnyDestination) {
  const hal::CanFilterSet set = autopilot_set();
  for (const n2k::Pgn p : kReceivePgns) {
    for (const std::uint8_t source : {std::uint8_t{0}, std::uint8_t{35}, std::uint8_t{253}}) {
      EXPECT_TRUE(set.matches(frame(p, source, 255))) << p << " from " << int{source};
      if (n2k::is_pdu1(p)) {
        EXPECT_TRUE(set.matches(frame(p, source, 100))) << p << " to 100";
      }
    }
  }
}

TEST(ReceiveFilters, PgnsNotReadAreStopped) {
  const hal::CanFilterSet set = autopilot_set();
  // Wind data, engine parameters, water depth, ISO acknowledgement, heartbeat: on every
  // bus, read by nobody in the autopilot.
  for (const n2k::Pgn p : {n2k::Pgn{130306}, n2k::Pgn{127488}, n2k::Pgn{128267},
                           n2k::pgn::kIsoAcknowledgement, n2k::pgn::kHeartbeat}) {
    EXPECT_FALSE(set.matches(frame(p, 35, 255))) << p;
  }
  // A PDU2 neighbour of two PGNs read (127250 heading, 127251 rate of turn): 127252 heave
  // differs only in the PDU specific byte, which is part of the filter.
  EXPECT_FALSE(set.matches(frame(127252, 35, 255)));
  // A standard (11-bit) frame never passes.
  hal::CanFrame std_frame = frame(n2k::pgn::kVesselHeading, 35, 255);
  std_frame.extended = false;
  std_frame.id &= 0x7FFu;
  EXPECT_FALSE(set.matches(std_frame));
}

TEST(ReceiveFilters, OneFilterPerPgnInItsOrder) {
  const ReceiveFilters filters = receive_filters();
  for (std::size_t i = 0; i < kReceivePgns.size(); ++i) {
    const hal::CanFilter f = acceptance_filter(kReceivePgns[i]);
    EXPECT_EQ(filters[i].id, f.id);
    EXPECT_EQ(filters[i].mask, f.mask);
    for (std::size_t j = 0; j < i; ++j) EXPECT_NE(kReceivePgns[i], kReceivePgns[j]);
  }
}

}  // namespace
}  // namespace usv::fw::test::receive_filters_test
