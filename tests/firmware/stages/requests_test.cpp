// The answers to ISO requests through the stages' own API: Publisher's 126996 Product
// Information (what it says, held back during the claim hold-off, one answer for requests
// made meanwhile, the fast-packet sequence advancing) and Network's NACK (59392: to the
// requester, from our address, held back too).
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "stage_fixtures.hpp"
#include "usv/fw/network.hpp"
#include "usv/fw/publisher.hpp"
#include "usv/hal/loopback_bus.hpp"
#include "usv/hal/manual_clock.hpp"
#include "usv/n2k/can_id.hpp"
#include "usv/n2k/fast_packet.hpp"

namespace usv::fw::test::requests_test {
namespace {

struct Rig : PublisherRig {
  std::vector<hal::CanFrame> got;
  void read() {
    hal::CanFrame f;
    while (peer.receive(f) == hal::CanStatus::kOk) got.push_back(f);
  }
};

TEST(PublisherProductInformation, WhatItSays) {
  Rig r;
  r.board.iso_name.unique_number = 1193046;
  const n2k::ProductInformation p = r.pub.product_information();
  EXPECT_STREQ(p.model_id.data(), "USV Autopilot");
  EXPECT_STREQ(p.serial_code.data(), "1193046");
  EXPECT_NE(std::string(p.software_version.data()), "");
  EXPECT_FALSE(p.product_code.has_value());
  std::array<std::uint8_t, n2k::kProductInformationLen> payload{};
  EXPECT_EQ(n2k::encode_payload(p, payload), n2k::EncodeStatus::kOk);
}

TEST(PublisherProductInformation, HeldBackThenOneAnswerThenTheNextSequence) {
  Rig r;
  (void)r.claims.start(1000000);
  r.pub.product_information_requested(1100000);  // inside the 250 ms hold-off
  r.pub.product_information_requested(1150000);
  r.read();
  EXPECT_TRUE(r.got.empty());
  EXPECT_EQ(r.diag.iso_requests_answered, 2u);
  const SteerOutput steer{};
  const TickStats timing{};
  const PublishInput in{0.0, false, steer, true, 1.0, timing};
  r.pub.publish(in, 1, 1300000);  // after the hold-off
  r.pub.publish(in, 2, 1380000);  // nothing owed any more
  r.read();
  std::vector<hal::CanFrame> product;
  for (const hal::CanFrame& f : r.got) {
    if (n2k::parse_id(f.id).pgn == n2k::pgn::kProductInformation) product.push_back(f);
  }
  ASSERT_EQ(product.size(), 20u);
  for (const hal::CanFrame& f : product) {
    EXPECT_EQ(n2k::parse_id(f.id).source, 100);
    EXPECT_EQ(f.data[0] >> 5, 0);  // first message: sequence 0
  }
  r.got.clear();
  r.pub.product_information_requested(1400000);  // the address is ours: at once
  r.read();
  ASSERT_EQ(r.got.size(), 20u);
  EXPECT_EQ(r.got[0].data[0], 0x20);  // sequence 1, frame 0
  EXPECT_EQ(r.got[0].data[1], n2k::kProductInformationLen);
}

TEST(NetworkNack, ToTheRequesterFromOurAddressHeldBackDuringTheHoldOff) {
  Rig r;
  Network network(r.board, r.diag, r.log);
  network.configure();
  BusPort port{r.node, network.claimer(), r.diag, r.alarms};  // on the network's claimer
  network.start(port, 1000000);
  r.read();
  r.got.clear();
  network.not_provided(130306, 60, port, 1100000);  // inside the hold-off
  r.read();
  EXPECT_TRUE(r.got.empty());
  EXPECT_EQ(r.diag.tx_held_back, 1u);
  network.not_provided(130306, 60, port, 1300000);
  r.read();
  ASSERT_EQ(r.got.size(), 1u);
  const n2k::CanId id = n2k::parse_id(r.got[0].id);
  EXPECT_EQ(id.pgn, n2k::pgn::kIsoAcknowledgement);
  EXPECT_EQ(id.destination, 60);
  EXPECT_EQ(id.source, network.claimer().address());
  n2k::IsoAcknowledgement a;
  n2k::DecodeDiagnostics d;
  ASSERT_EQ(n2k::decode(r.got[0], a, d), n2k::DecodeStatus::kOk);
  EXPECT_EQ(a.control, n2k::IsoControl::kNack);
  EXPECT_EQ(a.pgn, 130306u);
  EXPECT_EQ(r.diag.iso_nacks_sent, 2u);
}

}  // namespace
}  // namespace usv::fw::test::requests_test
