// Outputs on CAN (issue 4 item 5) and network management.
#include <cmath>

#include "harness.hpp"

namespace usv::fw::test {
namespace {

using n2k::AutopilotCommandKind;

TEST(Outputs, RudderOrderEveryTickOnTheGridWithinLimits) {
  Harness h;
  h.run(3);
  h.command(AutopilotCommandKind::kTrack);
  h.run(250);
  ASSERT_EQ(h.rudder_orders.size(), 253u);
  const double lim = h.board->rudder_limit_rad + 0.5e-4;
  for (std::size_t i = 0; i < h.rudder_orders.size(); ++i) {
    EXPECT_LE(std::fabs(h.rudder_orders[i].rad), lim);
    if (i > 0) {
      EXPECT_EQ(h.rudder_orders[i].t_us - h.rudder_orders[i - 1].t_us, 80000u);
      EXPECT_LE(std::fabs(h.rudder_orders[i].rad - h.rudder_orders[i - 1].rad),
                h.board->rudder_rate_limit_radps * 0.08 + 1e-4);
    }
  }
  // The order on the wire is the command the loop computed (1e-4 rad resolution).
  EXPECT_NEAR(h.rudder_orders.back().rad, h.ap->last_rudder_command_rad(), 0.51e-4);
}

TEST(Outputs, HeadingTrackControlXteAndStatusOnTheirSchedule) {
  Harness h;
  h.run(3);
  h.command(AutopilotCommandKind::kTrack);
  const std::size_t ht0 = h.heading_track.size(), st0 = h.statuses.size(), x0 = h.xtes.size();
  h.run(120);  // 9.6 s
  // 127237 and status every 3rd tick (240 ms) plus one on each mode/alarm change.
  EXPECT_GE(h.heading_track.size() - ht0, 40u);
  EXPECT_LE(h.heading_track.size() - ht0, 46u);
  EXPECT_EQ(h.statuses.size() - st0, h.heading_track.size() - ht0);
  // 129283 every 12th tick in TRACK.
  EXPECT_GE(h.xtes.size() - x0, 9u);
  EXPECT_LE(h.xtes.size() - x0, 11u);
  const n2k::HeadingTrackControl& last = h.heading_track.back();
  ASSERT_TRUE(last.steering_mode.has_value());
  EXPECT_EQ(*last.steering_mode, n2k::SteeringMode::kTrackControl);
  ASSERT_TRUE(last.rudder_limit_rad.has_value());
  EXPECT_NEAR(*last.rudder_limit_rad, h.board->rudder_limit_rad, 1e-4);
  ASSERT_TRUE(last.heading_to_steer_rad.has_value());
  EXPECT_NEAR(control::rad_to_deg(*last.heading_to_steer_rad), 45.0, 5.0);
  ASSERT_TRUE(h.xtes.back().xte_m.has_value());
  EXPECT_EQ(h.statuses.back().mode, n2k::AutopilotMode::kTrack);
  // Heading loss shows in the status fault flags.
  h.send_heading = false;
  h.run(10);
  EXPECT_NE(h.statuses.back().fault_flags & n2k::fault::kHeadingStale, 0);
  EXPECT_EQ(status_fault_flags(alarm_bit(Alarm::kRudderJam)), n2k::fault::kRudderJam);
}

TEST(Outputs, AnswersIsoRequestForAddressClaim) {
  Harness h;
  h.run(2);
  const int before = h.claims;
  const auto request = [&](std::uint8_t dst, n2k::Pgn pgn) {
    n2k::IsoRequest r;
    r.requested_pgn = pgn;
    hal::CanFrame f;
    ASSERT_EQ(n2k::encode(r, 60, dst, f), n2k::EncodeStatus::kOk);
    h.send_frame(f);
    h.tick();
  };
  request(n2k::kGlobalAddress, n2k::pgn::kIsoAddressClaim);
  EXPECT_EQ(h.claims, before + 1);
  request(h.ap->address(), n2k::pgn::kIsoAddressClaim);
  EXPECT_EQ(h.claims, before + 2);
  request(static_cast<std::uint8_t>(h.ap->address() + 7), n2k::pgn::kIsoAddressClaim);
  EXPECT_EQ(h.claims, before + 2);       // addressed to someone else
  request(n2k::kGlobalAddress, 126996);  // product information: not supported
  EXPECT_EQ(h.ap->diagnostics().iso_requests_unsupported, 1u);
  EXPECT_EQ(h.ap->diagnostics().iso_requests_answered, 2u);
  // The claim carries our NAME.
  n2k::AddressClaim c;
  n2k::DecodeDiagnostics d;
  bool found = false;
  for (const auto& s : h.all_sent) {
    if (n2k::parse_id(s.f.id).pgn == n2k::pgn::kIsoAddressClaim) {
      ASSERT_EQ(n2k::decode(s.f, c, d), n2k::DecodeStatus::kOk);
      found = true;
    }
  }
  ASSERT_TRUE(found);
  EXPECT_EQ(c.unique_number, h.board->iso_name.unique_number);
  EXPECT_EQ(c.device_function, 150);
  EXPECT_EQ(c.device_class, 40);
}

n2k::AddressClaim other_device(std::uint32_t unique) {
  n2k::AddressClaim c;
  c.unique_number = unique;
  c.manufacturer_code = 100;
  c.device_function = 130;
  c.device_class = 25;
  c.industry_group = 4;
  c.arbitrary_address_capable = true;
  return c;
}

TEST(Outputs, AddressContention) {
  // A device with a lower NAME claims our address: we move to the next one.
  Harness h;
  h.run(2);
  const std::uint8_t ours = h.ap->address();
  n2k::AddressClaim low = other_device(1);
  low.manufacturer_code = 0;
  low.device_function = 0;
  low.device_class = 0;
  low.industry_group = 0;
  low.arbitrary_address_capable = false;
  hal::CanFrame f;
  ASSERT_EQ(n2k::encode(low, ours, n2k::kGlobalAddress, f), n2k::EncodeStatus::kOk);
  h.send_frame(f);
  h.tick();
  EXPECT_EQ(h.ap->address(), ours + 1);
  EXPECT_EQ(h.ap->diagnostics().address_changes, 1u);
  EXPECT_TRUE(h.log.contains("claiming 36"));
  h.run(2);
  EXPECT_EQ(n2k::parse_id(h.all_sent.back().f.id).source, ours + 1);  // sends from the new one

  // A device with a higher NAME: we defend (re-claim) and keep the address.
  Harness g;
  g.run(2);
  const int claims = g.claims;
  n2k::AddressClaim high = other_device(0x1FFFFF);
  high.manufacturer_code = 2047;
  high.industry_group = 7;
  high.device_class = 127;
  high.device_function = 255;
  ASSERT_EQ(n2k::encode(high, g.ap->address(), n2k::kGlobalAddress, f), n2k::EncodeStatus::kOk);
  g.send_frame(f);
  g.tick();
  EXPECT_EQ(g.ap->address(), ours);
  EXPECT_EQ(g.claims, claims + 1);
  EXPECT_EQ(g.ap->diagnostics().address_conflicts, 1u);
}

TEST(Outputs, ShutdownCentresRudderAndSendsLastStatus) {
  Harness h;
  h.run(3);
  h.command(AutopilotCommandKind::kHeadingHold, control::deg_to_rad(120.0));
  h.run(10);
  ASSERT_NE(h.rudder_orders.back().rad, 0.0);
  const std::size_t st = h.statuses.size();
  h.ap->shutdown(h.clock.now_us());
  h.read_peer();
  EXPECT_EQ(h.rudder_orders.back().rad, 0.0);
  EXPECT_EQ(h.statuses.size(), st + 1);
  EXPECT_EQ(h.statuses.back().mode, n2k::AutopilotMode::kStandby);
}

}  // namespace
}  // namespace usv::fw::test
