// Outputs on CAN (docs/can-interface.md) and network management.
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
  ASSERT_EQ(h.rudder_orders.size(), 253u - Harness::kHoldOffTicks);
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
  request(n2k::kGlobalAddress, 130306);  // wind data: not provided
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

// A fixed-address NAME with every field 0 but the unique number: lower than ours.
n2k::AddressClaim lowest_device() {
  n2k::AddressClaim low = other_device(1);
  low.manufacturer_code = 0;
  low.device_function = 0;
  low.device_class = 0;
  low.industry_group = 0;
  low.arbitrary_address_capable = false;
  return low;
}

struct Seen {
  int claims = 0, others = 0;
};
// Frames in h.everything from `source` at or after t_us: claims and everything else.
Seen seen_from(const Harness& h, std::uint8_t source, std::uint64_t from_us, std::uint64_t to_us) {
  Seen s;
  for (const auto& e : h.everything) {
    const n2k::CanId id = n2k::parse_id(e.f.id);
    if (id.source != source || e.t_us < from_us || e.t_us > to_us) continue;
    if (id.pgn == n2k::pgn::kIsoAddressClaim) {
      ++s.claims;
    } else {
      ++s.others;
    }
  }
  return s;
}

TEST(Outputs, AddressContentionLowerNameWinsWeMoveAndHoldOff) {
  Harness h;
  h.run(6);
  const std::uint8_t ours = h.ap->address();
  ASSERT_EQ(h.ap->claim_state(), ClaimState::kClaimed);
  hal::CanFrame f;
  ASSERT_EQ(n2k::encode(lowest_device(), ours, n2k::kGlobalAddress, f), n2k::EncodeStatus::kOk);
  h.send_frame(f);
  const std::uint64_t t_lost = h.clock.now_us() + 80000;  // the tick that reads it
  const std::uint64_t held_before = h.ap->diagnostics().rudder_commands_held;
  h.tick();
  EXPECT_EQ(h.ap->address(), ours + 1);
  EXPECT_EQ(h.ap->claim_state(), ClaimState::kClaiming);
  EXPECT_EQ(h.ap->diagnostics().address_changes, 1u);
  EXPECT_TRUE(h.log.contains("claiming 36"));
  // A heartbeat request during the hold-off is answered once it is over.
  const int heartbeats = h.heartbeats;
  n2k::IsoRequest hb;
  hb.requested_pgn = n2k::pgn::kHeartbeat;
  ASSERT_EQ(n2k::encode(hb, 60, n2k::kGlobalAddress, f), n2k::EncodeStatus::kOk);
  h.send_frame(f);
  h.run(2);  // +80, +160 ms
  EXPECT_EQ(h.heartbeats, heartbeats);
  h.run(6);
  EXPECT_EQ(h.heartbeats, heartbeats + 1);
  // Nothing at all from the old address after the loss; from the new one the claim, then
  // 250 ms of silence, then the normal traffic.
  EXPECT_EQ(seen_from(h, ours, t_lost, h.clock.now_us()).claims, 0);
  EXPECT_EQ(seen_from(h, ours, t_lost, h.clock.now_us()).others, 0);
  const Seen quiet = seen_from(h, ours + 1, t_lost, t_lost + 249999);
  EXPECT_EQ(quiet.claims, 1);
  EXPECT_EQ(quiet.others, 0);
  EXPECT_GT(seen_from(h, ours + 1, t_lost + 250000, h.clock.now_us()).others, 0);
  EXPECT_EQ(h.ap->diagnostics().rudder_commands_held - held_before,
            static_cast<std::uint64_t>(Harness::kHoldOffTicks + 1));
  EXPECT_EQ(n2k::parse_id(h.all_sent.back().f.id).source, ours + 1);
  EXPECT_FALSE(h.ap->alarms().active(Alarm::kAddressLost));
  // Displaced: raised, and it stays while we are not at the preferred address.
  EXPECT_TRUE(h.ap->alarms().active(Alarm::kAddressDisplaced));
  EXPECT_TRUE(h.log.contains("alarm address-displaced RAISED"));
  // The winner's address is remembered: a second device (another NAME) contests 36,
  // we skip 35 and go to 37.
  n2k::AddressClaim low2 = lowest_device();
  low2.unique_number = 2;
  ASSERT_EQ(n2k::encode(low2, ours + 1, n2k::kGlobalAddress, f), n2k::EncodeStatus::kOk);
  h.send_frame(f);
  h.tick();
  EXPECT_EQ(h.ap->address(), ours + 2);

  // A device with a higher NAME: we defend (re-claim), keep the address, keep sending.
  Harness g;
  g.run(6);
  const int claims = g.claims;
  const std::size_t orders = g.rudder_orders.size();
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
  EXPECT_EQ(g.rudder_orders.size(), orders + 1);  // no hold-off for a defence
  EXPECT_EQ(g.ap->diagnostics().address_conflicts, 1u);
  EXPECT_EQ(g.ap->diagnostics().address_defended, 1u);
}

TEST(Outputs, FixedAddressLoserCannotClaimSendsNothingElseAndAnswersFrom254) {
  Harness h(false);
  h.board->iso_name.arbitrary_address_capable = false;
  h.init();
  h.run(3);
  h.command(AutopilotCommandKind::kHeadingHold, control::deg_to_rad(100.0));
  h.run(5);
  const std::uint8_t ours = h.ap->address();
  hal::CanFrame f;
  ASSERT_EQ(n2k::encode(lowest_device(), ours, n2k::kGlobalAddress, f), n2k::EncodeStatus::kOk);
  h.send_frame(f);
  const std::uint64_t t_lost = h.clock.now_us() + 80000;
  h.tick();
  EXPECT_EQ(h.ap->claim_state(), ClaimState::kCannotClaim);
  EXPECT_EQ(h.ap->address(), kNullAddress);
  EXPECT_TRUE(h.ap->alarms().active(Alarm::kAddressLost));
  EXPECT_TRUE(h.log.contains("cannot claim (fixed address)"));
  EXPECT_EQ(h.ap->diagnostics().address_cannot_claim, 1u);
  EXPECT_TRUE(h.ap->alarms().active(Alarm::kAddressDisplaced));
  // It asks at once who is there (a request for 60928 from 254); the winner answers, so
  // the address stays taken after the answer window.
  EXPECT_EQ(seen_from(h, kNullAddress, t_lost, h.clock.now_us()).others, 1);
  h.send_frame(f);
  h.run(20);
  EXPECT_EQ(h.ap->claim_state(), ClaimState::kCannotClaim);
  // Exactly one cannot-claim and the request from 254, nothing from anywhere we could use.
  const Seen null = seen_from(h, kNullAddress, t_lost, h.clock.now_us());
  EXPECT_EQ(null.claims, 1);
  EXPECT_EQ(null.others, 1);
  const Seen old = seen_from(h, ours, t_lost, h.clock.now_us());
  EXPECT_EQ(old.claims + old.others, 0);
  EXPECT_GE(h.ap->diagnostics().rudder_commands_held, 21u);
  // The cannot-claim claim carries our NAME.
  for (const auto& e : h.everything) {
    const n2k::CanId id = n2k::parse_id(e.f.id);
    if (id.source == kNullAddress && id.pgn == n2k::pgn::kIsoAddressClaim) {
      n2k::AddressClaim c;
      n2k::DecodeDiagnostics d;
      ASSERT_EQ(n2k::decode(e.f, c, d), n2k::DecodeStatus::kOk);
      EXPECT_EQ(c.unique_number, h.board->iso_name.unique_number);
      EXPECT_FALSE(c.arbitrary_address_capable);
    }
  }
  // A global request is answered with the cannot-claim; one to the old address is not.
  n2k::IsoRequest r;
  r.requested_pgn = n2k::pgn::kIsoAddressClaim;
  ASSERT_EQ(n2k::encode(r, 60, n2k::kGlobalAddress, f), n2k::EncodeStatus::kOk);
  h.send_frame(f);
  ASSERT_EQ(n2k::encode(r, 60, ours, f), n2k::EncodeStatus::kOk);
  h.send_frame(f);
  // Answered after the pseudo-random 0-153 ms (rounded up to the tick): within 3 ticks,
  // once.
  h.run(3);
  EXPECT_EQ(seen_from(h, kNullAddress, t_lost, h.clock.now_us()).claims, 2);
  h.run(5);
  EXPECT_EQ(seen_from(h, kNullAddress, t_lost, h.clock.now_us()).claims, 2);
  // Shutdown sends nothing either (we hold no address).
  const std::size_t n = h.everything.size();
  h.ap->shutdown(h.clock.now_us());
  h.read_peer();
  EXPECT_EQ(h.everything.size(), n);
}

// The winner of our address goes silent (a forged claim, or a device switched off): after
// the answer window of the request sent at the loss, the address is claimed again, 250 ms
// later the rudder orders resume from it, and the address alarms clear. While the winner
// answers, the request is repeated every 5 s and nothing else is sent.
TEST(Outputs, CannotClaimRetriesAndResumesWhenTheWinnerIsSilent) {
  Harness h(false);
  h.board->iso_name.arbitrary_address_capable = false;
  h.init();
  h.run(3);
  h.command(AutopilotCommandKind::kHeadingHold, control::deg_to_rad(100.0));
  h.run(5);
  const std::uint8_t ours = h.ap->address();
  hal::CanFrame winner;
  ASSERT_EQ(n2k::encode(lowest_device(), ours, n2k::kGlobalAddress, winner),
            n2k::EncodeStatus::kOk);
  const auto requests_from_254 = [&](std::uint64_t from_us) {
    int n = 0;
    for (const auto& e : h.everything) {
      const n2k::CanId id = n2k::parse_id(e.f.id);
      if (id.source == kNullAddress && id.pgn == n2k::pgn::kIsoRequest && e.t_us >= from_us) ++n;
    }
    return n;
  };
  const auto last_request_us = [&]() {
    std::uint64_t t = 0;
    for (const auto& e : h.everything) {
      const n2k::CanId id = n2k::parse_id(e.f.id);
      if (id.source == kNullAddress && id.pgn == n2k::pgn::kIsoRequest) t = e.t_us;
    }
    return t;
  };
  h.send_frame(winner);
  const std::uint64_t t_lost = h.clock.now_us() + 80000;
  h.tick();
  ASSERT_EQ(h.ap->claim_state(), ClaimState::kCannotClaim);
  EXPECT_EQ(requests_from_254(t_lost), 1);
  // The winner answers every request: 5 s after each request, another; still no address.
  for (int round = 0; round < 2; ++round) {
    h.send_frame(winner);
    const std::uint64_t t_req = last_request_us();
    while (h.clock.now_us() + 80000 < t_req + kCannotClaimRetryUs) h.tick();
    EXPECT_EQ(requests_from_254(t_req + 1), 0) << round;
    h.run(2);
    EXPECT_EQ(requests_from_254(t_req + 1), 1) << round;
    EXPECT_EQ(h.ap->claim_state(), ClaimState::kCannotClaim) << round;
    EXPECT_EQ(seen_from(h, ours, t_lost, h.clock.now_us()).claims +
                  seen_from(h, ours, t_lost, h.clock.now_us()).others,
              0);
  }
  // Now it stays silent: the address is claimed again once the window is over.
  const std::uint64_t t_req = last_request_us();
  while (h.ap->claim_state() == ClaimState::kCannotClaim &&
         h.clock.now_us() < t_req + 2 * kClaimAnswerWindowUs) {
    h.tick();
  }
  ASSERT_EQ(h.ap->claim_state(), ClaimState::kClaiming);
  const std::uint64_t t_claim = h.clock.now_us();
  EXPECT_GE(t_claim, t_req + kClaimAnswerWindowUs);
  EXPECT_LT(t_claim, t_req + kClaimAnswerWindowUs + 2 * 80000);
  EXPECT_EQ(h.ap->address(), ours);
  EXPECT_EQ(h.ap->diagnostics().address_retries, 1u);
  EXPECT_TRUE(h.log.contains("free after the request for claims: claiming it"));
  const std::size_t orders = h.rudder_orders.size();
  h.run(10);
  // The claim, 250 ms of silence, then an order every tick from our address again.
  const Seen quiet = seen_from(h, ours, t_claim, t_claim + kClaimHoldOffUs - 1);
  EXPECT_EQ(quiet.claims, 1);
  EXPECT_EQ(quiet.others, 0);
  EXPECT_GE(h.rudder_orders.size() - orders, 6u);
  EXPECT_EQ(h.ap->claim_state(), ClaimState::kClaimed);
  EXPECT_FALSE(h.ap->alarms().active(Alarm::kAddressLost));
  EXPECT_FALSE(h.ap->alarms().active(Alarm::kAddressDisplaced));
  EXPECT_TRUE(h.log.contains("alarm address-displaced cleared"));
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
