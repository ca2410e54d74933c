// Modes, trust and the closed loop through the real Autopilot over a loopback bus.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "harness.hpp"

namespace usv::fw::test {
namespace {

using n2k::AutopilotCommandKind;

TEST(Autopilot, StartsInStandbyClaimsAddressAndCentresRudder) {
  Harness h;
  EXPECT_EQ(h.claims, 1);
  EXPECT_EQ(h.heartbeats, 0);  // nothing but the claim during the hold-off
  const std::uint64_t claim_us = h.clock.now_us();
  h.run(20);
  EXPECT_EQ(h.heartbeats, 1);
  EXPECT_EQ(h.ap->mode(), Mode::kStandby);
  ASSERT_EQ(h.rudder_orders.size(), 20u - Harness::kHoldOffTicks);
  EXPECT_GE(h.rudder_orders.front().t_us, claim_us + 250000);
  EXPECT_EQ(h.ap->diagnostics().rudder_commands_held, 3u);
  for (const auto& o : h.rudder_orders) EXPECT_EQ(o.rad, 0.0);
  EXPECT_EQ(h.ap->diagnostics().controller_calls, 0u);
}

TEST(Autopilot, TrackEngagesFollowsRouteAndPassesObstacle) {
  Harness h;
  h.x_m = -6.0;  // about 8.5 m to port of the 045 route through the origin
  h.y_m = 6.0;
  h.run(5);
  h.command(AutopilotCommandKind::kTrack);
  h.run(1);
  ASSERT_EQ(h.ap->mode(), Mode::kTrack);
  EXPECT_TRUE(h.log.contains("mode STANDBY -> TRACK"));
  const double ox = h.mission->obstacles[0].x_m, oy = h.mission->obstacles[0].y_m;
  const double a = 0.5 * h.mission->obstacles[0].diameter_m;
  double min_gap = 1e9;
  for (int i = 0; i < 500; ++i) {  // 40 s at 2 m/s: past the obstacle at 42 m
    h.tick();
    min_gap = std::min(min_gap, std::hypot(h.x_m - ox, h.y_m - oy) - a);
  }
  EXPECT_EQ(h.ap->mode(), Mode::kTrack);
  EXPECT_GT(min_gap, 1.0) << "vessel centre came within 1 m of the obstacle edge";
  // Progress along the route and back near the path once past the obstacle.
  const double along = (h.x_m + h.y_m) / std::sqrt(2.0);
  const double xte = (h.x_m - h.y_m) / std::sqrt(2.0);  // + = starboard of a 045 track
  EXPECT_GT(along, 60.0);
  EXPECT_LT(std::fabs(xte), 3.0);
  // The autopilot's own cross-track figure agrees with the geometry (same sign convention).
  EXPECT_NEAR(h.ap->last_tick().xte_m, xte, 0.5);
  EXPECT_GT(h.ap->diagnostics().controller_calls, 400u);
  EXPECT_EQ(h.ap->diagnostics().solver_fallbacks, 0u);
}

TEST(Autopilot, HeadingHoldTurnsToAndHoldsTheCommandedHeading) {
  Harness h;
  h.run(3);
  h.command(AutopilotCommandKind::kHeadingHold, control::deg_to_rad(100.0));
  h.run(1);
  ASSERT_EQ(h.ap->mode(), Mode::kHeadingHold);
  h.run(300);  // 24 s
  EXPECT_NEAR(control::rad_to_deg(control::wrap_pi(h.heading_rad - control::deg_to_rad(100.0))),
              0.0, 3.0);
  // Standby: rudder back to centre (through the rate limit) and no more controller calls.
  h.command(AutopilotCommandKind::kStandby);
  h.run(15);
  EXPECT_EQ(h.ap->mode(), Mode::kStandby);
  const auto calls = h.ap->diagnostics().controller_calls;
  h.run(5);
  EXPECT_EQ(h.ap->diagnostics().controller_calls, calls);
  EXPECT_EQ(h.rudder_orders.back().rad, 0.0);
  // Resume: back to HEADING_HOLD on the same heading.
  h.command(AutopilotCommandKind::kResume);
  h.run(1);
  EXPECT_EQ(h.ap->mode(), Mode::kHeadingHold);
}

// A new held heading is a turn onto a new line: steered by heading until it ends, the line
// then fixed where the vessel is, so the heading does not swing past the new course to
// come back to a line it was carried off by the turn. 45 to 100 deg at 2 m/s.
TEST(Autopilot, HeadingHoldTurnDoesNotOvershootTheCommandedHeading) {
  Harness h;
  h.run(3);
  h.command(AutopilotCommandKind::kHeadingHold, control::deg_to_rad(100.0));
  double max_deg = 0;
  for (int k = 0; k < 300; ++k) {
    h.run(1);
    max_deg = std::max(max_deg, control::rad_to_deg(h.heading_rad));
  }
  std::printf("heading hold 45 -> 100 deg: at most %.1f deg\n", max_deg);
  EXPECT_LT(max_deg, 104.0);
  EXPECT_NEAR(control::rad_to_deg(control::wrap_pi(h.heading_rad - control::deg_to_rad(100.0))),
              0.0, 1.0);
}

TEST(Autopilot, UntrustedSensorFramesAreIgnoredAndCounted) {
  Harness h;
  h.run(5);
  const double true_heading = h.heading_rad;
  for (int i = 0; i < 10; ++i) {
    n2k::VesselHeading fake;
    fake.heading_rad = control::wrap_two_pi(true_heading + 2.0);
    hal::CanFrame f;
    ASSERT_EQ(n2k::encode(fake, 99, f), n2k::EncodeStatus::kOk);
    h.send_frame(f);
    n2k::RateOfTurn r;
    r.rate_radps = 1.0;
    ASSERT_EQ(n2k::encode(r, 98, f), n2k::EncodeStatus::kOk);
    h.send_frame(f);
    h.tick();
  }
  EXPECT_EQ(h.ap->diagnostics().frames_untrusted, 20u);
  EXPECT_NEAR(h.ap->last_tick().heading_rad, h.heading_rad, 1e-3);
  EXPECT_NEAR(h.ap->last_tick().yaw_rate_radps, h.r_radps, 1e-6);
}

// Start-up: a global request for 60928 from the null address, then our claim, so every
// device already on the bus tells which address it holds (ISO 11783-5).
TEST(Autopilot, StartAsksEveryDeviceForItsClaimFromTheNullAddress) {
  Harness h;
  ASSERT_GE(h.everything.size(), 2u);
  const hal::CanFrame& req = h.everything[0].f;
  const n2k::CanId id = n2k::parse_id(req.id);
  EXPECT_EQ(id.pgn, n2k::pgn::kIsoRequest);
  EXPECT_EQ(id.source, n2k::kNullAddress);
  EXPECT_EQ(id.destination, n2k::kGlobalAddress);
  ASSERT_EQ(req.len, 3);  // the requested PGN, little-endian: 60928 = 0x00EE00
  EXPECT_EQ(req.data[0], 0x00);
  EXPECT_EQ(req.data[1], 0xEE);
  EXPECT_EQ(req.data[2], 0x00);
  EXPECT_EQ(n2k::parse_id(h.everything[1].f.id).pgn, n2k::pgn::kIsoAddressClaim);
  EXPECT_EQ(n2k::parse_id(h.everything[1].f.id).source, h.ap->address());
  EXPECT_EQ(h.ap->diagnostics().iso_requests_sent, 1u);
}

// The compass trusted by its NAME only: its frames count from the address its NAME
// claimed, not before, not from the address it lost, not after it could not claim. The
// AHRS's rate of turn, trusted by address 10, stays trusted when another NAME takes 10,
// with a warning.
TEST(Autopilot, SensorTrustedByNameFollowsItsAddressClaims) {
  n2k::AddressClaim compass;
  compass.unique_number = 12345;
  compass.manufacturer_code = 1857;
  compass.device_function = 140;
  compass.device_class = 60;
  compass.arbitrary_address_capable = true;
  n2k::AddressClaim intruder = compass;
  intruder.unique_number = 100;  // lower NAME: wins address 10
  const std::uint64_t compass_name = n2k::name_of(compass);
  ASSERT_LT(n2k::name_of(intruder), compass_name);

  Harness h(false);
  SourceList& heading = h.board->sources.heading;
  heading = SourceList{};
  heading.name[0] = compass_name;
  heading.name_count = 1;
  h.init();
  h.send_heading = false;
  const auto claim_from = [&](std::uint8_t sa, const n2k::AddressClaim& c) {
    hal::CanFrame f;
    ASSERT_EQ(n2k::encode(c, sa, n2k::kGlobalAddress, f), n2k::EncodeStatus::kOk);
    h.send_frame(f);
  };
  // One heading frame from `sa` and a tick; returns how many of it were untrusted.
  const auto heading_from = [&](std::uint8_t sa) {
    const std::uint64_t before = h.ap->diagnostics().frames_untrusted;
    n2k::VesselHeading m;
    m.heading_rad = h.heading_rad;
    m.reference = n2k::DirectionReference::kTrue;
    hal::CanFrame f;
    EXPECT_EQ(n2k::encode(m, sa, f), n2k::EncodeStatus::kOk);
    h.send_frame(f);
    h.tick();
    return h.ap->diagnostics().frames_untrusted - before;
  };

  EXPECT_EQ(heading_from(10), 1u);  // no claim seen: nobody holds the NAME
  claim_from(10, compass);
  EXPECT_EQ(heading_from(10), 0u);
  EXPECT_TRUE(h.log.contains("(heading) at address 10"));
  EXPECT_TRUE(h.log.contains("trusted address 10 (rate_of_turn) held by NAME"));
  EXPECT_EQ(heading_from(11), 1u);

  // The intruder takes 10; the compass moves to 11.
  claim_from(10, intruder);
  EXPECT_EQ(heading_from(10), 1u);
  EXPECT_EQ(h.ap->diagnostics().trusted_address_owner_changes, 1u);
  EXPECT_TRUE(h.log.contains("WARNING trusted address 10 (rate_of_turn) now claimed by NAME"));
  EXPECT_EQ(h.ap->diagnostics().trusted_name_moves, 1u);
  EXPECT_TRUE(h.log.contains("(heading) lost address 10 to NAME"));
  claim_from(11, compass);
  EXPECT_EQ(heading_from(11), 0u);
  EXPECT_EQ(heading_from(10), 1u);
  EXPECT_TRUE(h.log.contains("(heading) at address 11"));
  // A move straight from one address to another (no one displaced it) is counted too.
  claim_from(12, compass);
  EXPECT_EQ(heading_from(12), 0u);
  EXPECT_EQ(heading_from(11), 1u);
  EXPECT_EQ(h.ap->diagnostics().trusted_name_moves, 2u);
  EXPECT_TRUE(h.log.contains("(heading) moved from address 11 to 12"));

  // The compass cannot claim: it holds no address, nothing of it is trusted.
  claim_from(n2k::kNullAddress, compass);
  EXPECT_EQ(heading_from(12), 1u);
  EXPECT_EQ(h.ap->diagnostics().trusted_name_moves, 3u);
  EXPECT_TRUE(h.log.contains("(heading) cannot claim"));
  EXPECT_EQ(h.ap->diagnostics().frames_rejected, 0u);
}

// Two compasses, [10, 11]: while 10 delivers, 11's frames are not used (their headings are
// 0.15 rad off, so mixing would show); 10 silent for half the heading timeout -> 11 is
// used, before the heading goes stale; 10 back -> 10 again at once. Logged and counted.
TEST(Autopilot, SecondSourceIsUsedOnlyWhileTheFirstIsSilent) {
  Harness h(false);
  SourceList& heading = h.board->sources.heading;
  heading.address[1] = 11;
  heading.address_rank[1] = 1;
  heading.count = 2;
  h.init();
  h.send_heading = false;  // both compasses are played here, the first one's frame first
  // 0.15 rad (8.6 deg) apart: within the heading plausibility gate, so each switch is
  // taken at once (a larger offset is a re-initialisation, plausibility_test.cpp).
  const auto compass = [&](std::uint8_t sa, double offset_rad) {
    n2k::VesselHeading m;
    m.heading_rad = control::wrap_two_pi(h.heading_rad + offset_rad);
    m.reference = n2k::DirectionReference::kTrue;
    hal::CanFrame f;
    ASSERT_EQ(n2k::encode(m, sa, f), n2k::EncodeStatus::kOk);
    h.send_frame(f);
  };
  const auto used_offset = [&]() {
    return control::wrap_pi(h.ap->last_tick().heading_rad - h.heading_rad);
  };
  for (int i = 0; i < 3; ++i) {
    compass(10, 0.0);
    h.tick();
  }
  for (int i = 0; i < 10; ++i) {
    compass(10, 0.0);
    compass(11, 0.15);  // arrives last: mixing would leave its value
    h.tick();
    EXPECT_NEAR(used_offset(), 0.0, 1e-3);
  }
  EXPECT_EQ(h.ap->diagnostics().frames_standby_source, 10u);
  EXPECT_EQ(h.ap->diagnostics().source_switches, 0u);

  // The first compass stops.
  int ticks_to_failover = 0;
  for (int i = 0; i < 20 && h.ap->diagnostics().source_switches == 0; ++i) {
    compass(11, 0.15);
    h.tick();
    ++ticks_to_failover;
    EXPECT_FALSE(h.ap->alarms().active(Alarm::kHeadingLost));
  }
  // Half the 0.5 s timeout is 3.1 ticks of silence: the fourth tick's frame is used.
  EXPECT_EQ(ticks_to_failover, 4);
  EXPECT_NEAR(used_offset(), 0.15, 1e-3);
  EXPECT_TRUE(h.log.contains("heading: failover to source 2 of sources.heading (address 11)"));
  for (int i = 0; i < 10; ++i) {
    compass(11, 0.15);
    h.tick();
    EXPECT_NEAR(used_offset(), 0.15, 1e-3);
    EXPECT_FALSE(h.ap->alarms().active(Alarm::kHeadingLost));
  }
  EXPECT_EQ(h.ap->diagnostics().source_switches, 1u);

  // The first compass is back: used with its first frame.
  compass(10, 0.0);
  compass(11, 0.15);
  h.tick();
  EXPECT_NEAR(used_offset(), 0.0, 1e-3);
  EXPECT_EQ(h.ap->diagnostics().source_switches, 2u);
  EXPECT_TRUE(h.log.contains("heading: back to source 1 of sources.heading (address 10)"));
  EXPECT_EQ(h.ap->diagnostics().frames_untrusted, 0u);
}

TEST(Autopilot, CommandFromUnauthorisedAddressIsIgnored) {
  Harness h;
  h.run(3);
  h.command(AutopilotCommandKind::kTrack, std::nullopt, 77);
  h.command(AutopilotCommandKind::kHeadingHold, 1.0, 78);
  h.run(3);
  EXPECT_EQ(h.ap->mode(), Mode::kStandby);
  EXPECT_EQ(h.ap->diagnostics().commands_unauthorised, 2u);
  EXPECT_EQ(h.ap->diagnostics().commands_accepted, 0u);
  EXPECT_TRUE(h.log.contains("command from untrusted address 77 ignored"));
  // The trusted station still works.
  h.command(AutopilotCommandKind::kTrack);
  h.run(1);
  EXPECT_EQ(h.ap->mode(), Mode::kTrack);
}

// A flood of untrusted commands (20 a tick for 70 s, 17,500 frames): every one counted,
// the log gets the first 5 lines and one summary for the minute, exact.
TEST(Autopilot, UntrustedCommandFloodIsRateLimitedInTheLog) {
  Harness h;
  h.run(3);
  const std::size_t lines0 = h.log.count();
  const int ticks = 875;  // 70 s
  n2k::AutopilotCommand c;
  c.command = AutopilotCommandKind::kTrack;
  for (int k = 0; k < ticks; ++k) {
    for (int i = 0; i < 20; ++i) {
      c.sequence = static_cast<std::uint8_t>((k * 20 + i) % 250);
      hal::CanFrame f;
      ASSERT_EQ(n2k::encode(c, h.cfg, 77, f), n2k::EncodeStatus::kOk);
      h.send_frame(f);
    }
    h.tick();
  }
  EXPECT_EQ(h.ap->diagnostics().commands_unauthorised, 20u * ticks);
  EXPECT_EQ(h.ap->mode(), Mode::kStandby);
  // 5 lines, then the summary once the minute from the first one is over, then 5 more.
  EXPECT_TRUE(h.log.contains("command from untrusted address 77 ignored"));
  char summary[96];
  std::snprintf(summary, sizeof summary, "command from untrusted address: %d more line(s)",
                20 * 750 - 5);  // the first minute: 750 ticks of 20 frames
  EXPECT_TRUE(h.log.contains(summary)) << summary;
  EXPECT_LE(h.log.count() - lines0, 2u * 5u + 1u);
}

TEST(Autopilot, EngageRefusedWithoutSensorsAndReported) {
  Harness h;
  h.send_heading = false;
  h.run(10);
  h.command(AutopilotCommandKind::kTrack);
  h.run(1);
  EXPECT_EQ(h.ap->mode(), Mode::kStandby);
  EXPECT_EQ(h.ap->diagnostics().commands_refused, 1u);
  EXPECT_TRUE(h.log.contains("refused:no-heading"));
  h.send_heading = true;
  h.send_position = false;
  h.run(40);  // position older than its 2 s timeout
  h.command(AutopilotCommandKind::kTrack);
  h.run(1);
  EXPECT_EQ(h.ap->mode(), Mode::kStandby);
  EXPECT_TRUE(h.log.contains("refused:no-position"));
}

TEST(Autopilot, RepeatedCommandSequenceActsOnce) {
  Harness h;
  h.run(3);
  n2k::AutopilotCommand c;
  c.command = AutopilotCommandKind::kHeadingHold;
  c.sequence = 200;
  c.heading_rad = 1.0;
  hal::CanFrame f;
  ASSERT_EQ(n2k::encode(c, h.cfg, h.board->sources.command.address[0], f), n2k::EncodeStatus::kOk);
  h.send_frame(f);
  h.send_frame(f);
  h.send_frame(f);
  h.run(1);
  EXPECT_EQ(h.ap->diagnostics().commands_accepted, 1u);
  EXPECT_EQ(h.ap->diagnostics().commands_repeated, 2u);
}

TEST(Autopilot, ArrivalHoldsHeadingAsConfigured) {
  Harness h;
  // Start near the end of the route, on it.
  h.x_m = 120.0;
  h.y_m = 120.0;
  h.run(3);
  h.command(AutopilotCommandKind::kTrack);
  h.run(1);
  ASSERT_EQ(h.ap->mode(), Mode::kTrack);
  for (int i = 0; i < 300 && h.ap->mode() == Mode::kTrack; ++i) h.tick();
  EXPECT_EQ(h.ap->mode(), Mode::kArrived);
  EXPECT_TRUE(h.log.contains("TRACK -> ARRIVED"));
  h.run(100);
  // hold_heading: still steering the last leg's course (045).
  EXPECT_NEAR(control::rad_to_deg(control::wrap_pi(h.heading_rad - control::deg_to_rad(45.0))), 0.0,
              5.0);
  EXPECT_GT(h.ap->last_tick().controller_ran, 0);
}

// The one sensor path (trust, decode, store, fresh by policy), PGN by PGN: a frame from an
// untrusted address is counted and not used, one without the needed field is rejected, a
// valid one is stored; a rudder frame of another instance is neither.
struct SensorCase {
  const char* what;
  // Builds the frame: value given (or n/a), from source sa.
  void (*make)(std::optional<double> value, std::uint8_t sa, hal::CanFrame& f);
  std::uint8_t (*trusted)(const BoardConfig& b);
  double value;
  double (*seen)(const TickRecord& r);  // where the stored value shows
};

const SensorCase kSensorCases[] = {
    {"heading",
     [](std::optional<double> v, std::uint8_t sa, hal::CanFrame& f) {
       n2k::VesselHeading m;
       m.heading_rad = v;
       m.reference = n2k::DirectionReference::kTrue;
       ASSERT_EQ(n2k::encode(m, sa, f), n2k::EncodeStatus::kOk);
     },
     [](const BoardConfig& b) { return b.sources.heading.address[0]; }, 1.25,
     [](const TickRecord& r) { return r.heading_rad; }},
    {"rate of turn",
     [](std::optional<double> v, std::uint8_t sa, hal::CanFrame& f) {
       n2k::RateOfTurn m;
       m.rate_radps = v;
       ASSERT_EQ(n2k::encode(m, sa, f), n2k::EncodeStatus::kOk);
     },
     [](const BoardConfig& b) { return b.sources.rate_of_turn.address[0]; }, 0.0625,
     [](const TickRecord& r) { return r.yaw_rate_radps; }},
    {"cog/sog",
     [](std::optional<double> v, std::uint8_t sa, hal::CanFrame& f) {
       n2k::CogSogRapid m;
       m.cog_rad = 0.5;
       m.sog_mps = v;
       ASSERT_EQ(n2k::encode(m, sa, f), n2k::EncodeStatus::kOk);
     },
     [](const BoardConfig& b) { return b.sources.cog_sog.address[0]; }, 3.25,
     [](const TickRecord& r) { return r.speed_mps; }},
    {"rudder feedback",
     [](std::optional<double> v, std::uint8_t sa, hal::CanFrame& f) {
       n2k::Rudder m;
       m.instance = 0;
       m.direction_order = n2k::RudderDirectionOrder::kNoOrder;
       m.position_rad = v;
       ASSERT_EQ(n2k::encode(m, sa, f), n2k::EncodeStatus::kOk);
     },
     [](const BoardConfig& b) { return b.sources.rudder.address[0]; }, -0.125,
     [](const TickRecord& r) { return r.rudder_feedback_rad; }},
};

TEST(Autopilot, SensorFramesUntrustedRejectedOrStored) {
  for (const SensorCase& c : kSensorCases) {
    SCOPED_TRACE(c.what);
    Harness h;
    h.send_heading = h.send_rate = h.send_position = h.send_speed = h.send_rudder = false;
    h.run(1);
    const double before = c.seen(h.ap->last_tick());
    const std::uint8_t ok = c.trusted(*h.board);
    hal::CanFrame f;
    const auto d0 = h.ap->diagnostics();
    c.make(c.value, 99, f);  // untrusted
    h.send_frame(f);
    h.tick();
    EXPECT_EQ(h.ap->diagnostics().frames_untrusted, d0.frames_untrusted + 1);
    EXPECT_EQ(c.seen(h.ap->last_tick()), before);
    c.make(std::nullopt, ok, f);  // the field not available
    h.send_frame(f);
    h.tick();
    EXPECT_EQ(h.ap->diagnostics().frames_rejected, d0.frames_rejected + 1);
    EXPECT_EQ(c.seen(h.ap->last_tick()), before);
    c.make(c.value, ok, f);
    h.send_frame(f);
    h.tick();
    EXPECT_EQ(h.ap->diagnostics().frames_untrusted, d0.frames_untrusted + 1);
    EXPECT_EQ(h.ap->diagnostics().frames_rejected, d0.frames_rejected + 1);
    EXPECT_NEAR(c.seen(h.ap->last_tick()), c.value, 1e-4);
  }
  // Another rudder instance: not counted, not stored, not fresh.
  Harness h;
  h.send_rudder = false;
  h.run(1);
  n2k::Rudder m;
  m.instance = static_cast<std::uint8_t>(h.board->rudder_instance + 1);
  m.position_rad = 0.2;
  hal::CanFrame f;
  ASSERT_EQ(n2k::encode(m, h.board->sources.rudder.address[0], f), n2k::EncodeStatus::kOk);
  const auto d0 = h.ap->diagnostics();
  h.send_frame(f);
  h.tick();
  EXPECT_EQ(h.ap->diagnostics().frames_rejected, d0.frames_rejected);
  EXPECT_EQ(h.ap->last_tick().rudder_feedback_rad, 0.0);
}

TEST(Autopilot, FreshnessByReceiveTimeOrTickTime) {
  // A heading and rate frame received 1 s before the tick that takes it (timeout 0.5 s):
  // stale by its receive time; through a LockstepBus (no receive times: the simulator's
  // frames belong to the tick that takes them) fresh from that tick.
  for (const bool lockstep : {false, true}) {
    Harness h(false);
    h.init(lockstep);
    h.send_heading = h.send_rate = h.send_position = h.send_speed = h.send_rudder = false;
    h.run(1);
    hal::CanFrame f;
    n2k::VesselHeading hd;
    hd.heading_rad = 1.0;
    hd.reference = n2k::DirectionReference::kTrue;
    ASSERT_EQ(n2k::encode(hd, h.board->sources.heading.address[0], f), n2k::EncodeStatus::kOk);
    h.send_frame(f);
    n2k::RateOfTurn rt;
    rt.rate_radps = 0.0;
    ASSERT_EQ(n2k::encode(rt, h.board->sources.rate_of_turn.address[0], f), n2k::EncodeStatus::kOk);
    h.send_frame(f);
    h.clock.advance_us(1000000);
    h.tick();
    EXPECT_EQ(h.ap->alarms().active(Alarm::kHeadingLost), !lockstep);
    EXPECT_EQ(h.ap->alarms().active(Alarm::kRateLost), !lockstep);
  }
}

// Runs TRACK for 20 s with a detected obstacle (perception frames, 2 m radius) on the
// route 20 m ahead; returns the smallest distance to its edge and the rudder orders.
struct DetectedRun {
  double min_gap_m = 1e9;
  std::vector<double> orders;
};
DetectedRun run_past_detected_obstacle(double safety_factor, double eta) {
  DetectedRun out;
  Harness h(false);
  h.board->perception_safety_factor = safety_factor;
  h.board->perception_eta = eta;
  h.init();
  h.run(3);
  h.command(AutopilotCommandKind::kTrack);
  const double ox = 14.0, oy = 14.0, a = 2.0;  // on the 045 route through the origin
  for (int i = 0; i < 250; ++i) {
    n2k::ObstacleDetection o;
    o.obstacle_id = 3;
    o.range_m = std::hypot(ox - h.x_m, oy - h.y_m);
    o.bearing_rad = control::wrap_two_pi(std::atan2(ox - h.x_m, oy - h.y_m));
    o.radius_m = a;
    hal::CanFrame f;
    EXPECT_EQ(n2k::encode(o, h.cfg, h.board->sources.perception.address[0], f),
              n2k::EncodeStatus::kOk);
    h.send_frame(f);
    h.tick();
    out.min_gap_m = std::min(out.min_gap_m, std::hypot(h.x_m - ox, h.y_m - oy) - a);
  }
  for (const auto& r : h.rudder_orders) out.orders.push_back(r.rad);
  return out;
}

TEST(Autopilot, DetectedObstacleRiskParametersComeFromTheBoard) {
  const DetectedRun defaults = run_past_detected_obstacle(5.0, 10.0);  // the documented default
  const DetectedRun no_repulsion = run_past_detected_obstacle(5.0, 0.0);
  const DetectedRun narrow = run_past_detected_obstacle(1.0, 10.0);
  // With the default parameters the boat keeps clear; without repulsion it runs (nearly)
  // over the obstacle; a smaller influence zone changes the commands too.
  EXPECT_GT(defaults.min_gap_m, 1.0);
  EXPECT_LT(no_repulsion.min_gap_m, 0.5);
  EXPECT_NE(narrow.orders, defaults.orders);
  EXPECT_NE(no_repulsion.orders, defaults.orders);
}

TEST(Autopilot, MagneticHeadingWithoutVariationHoldsButRefusesTrack) {
  Harness h;
  h.magnetic_heading = true;
  h.send_position = false;  // no fix: no World Magnetic Model; no board key, no frame field
  h.run(3);
  EXPECT_FALSE(h.ap->last_tick().heading_true);
  EXPECT_NE(h.ap->last_tick().alarms & alarm_bit(Alarm::kNoTrueHeading), 0u);
  EXPECT_TRUE(h.log.contains("heading: magnetic, no variation known"));
  h.command(n2k::AutopilotCommandKind::kTrack);
  h.run(1);
  EXPECT_EQ(h.ap->mode(), Mode::kStandby);
  EXPECT_TRUE(h.log.contains("refused:magnetic-heading-no-variation"));
  h.command(n2k::AutopilotCommandKind::kHeadingHold, 1.0);
  h.run(2);
  EXPECT_EQ(h.ap->mode(), Mode::kHeadingHold);
  // 127237 says its headings are magnetic.
  ASSERT_FALSE(h.heading_track.empty());
  ASSERT_TRUE(h.heading_track.back().heading_reference);
  EXPECT_EQ(*h.heading_track.back().heading_reference, n2k::DirectionReference::kMagnetic);
  // A fix arrives: the model makes the heading true, the alarm clears, TRACK is accepted.
  h.send_position = true;
  h.run(3);
  EXPECT_TRUE(h.ap->last_tick().heading_true);
  EXPECT_EQ(h.ap->last_tick().variation_source, VariationSource::kWmm);
  EXPECT_EQ(h.ap->last_tick().alarms & alarm_bit(Alarm::kNoTrueHeading), 0u);
  h.command(n2k::AutopilotCommandKind::kTrack);
  h.run(2);
  EXPECT_EQ(h.ap->mode(), Mode::kTrack);
  ASSERT_TRUE(h.heading_track.back().heading_reference);
  EXPECT_EQ(*h.heading_track.back().heading_reference, n2k::DirectionReference::kTrue);
}

}  // namespace
}  // namespace usv::fw::test
