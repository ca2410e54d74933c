// SensorInputs through its own API: trust by address and by NAME, failover between a
// role's sources, the two freshness rules, the rudder instance.
#include "usv/fw/sensor_inputs.hpp"

#include <gtest/gtest.h>

#include "stage_fixtures.hpp"
#include "usv/control/angles.hpp"

namespace usv::fw::test::sensor_inputs_test {
namespace {

struct Inputs {
  BoardConfig board = two_source_board();
  AddressClaimer claims{0x1234, 100};
  SensorInputs in{board, claims};
  FirmwareDiagnostics diag;
  CountingLogger log;
  void take(SensorRole r, const hal::CanFrame& f, std::uint8_t sa, std::uint64_t t,
            bool fresh_at_rx = true) {
    in.take(r, f, sa, t, fresh_at_rx, diag, log);
  }
};

TEST(SensorInputs, RoleOfEachSensorPgn) {
  SensorRole r{};
  ASSERT_TRUE(SensorInputs::role_of(127250, r));
  EXPECT_EQ(r, SensorRole::kHeading);
  ASSERT_TRUE(SensorInputs::role_of(127251, r));
  EXPECT_EQ(r, SensorRole::kRateOfTurn);
  ASSERT_TRUE(SensorInputs::role_of(129025, r));
  EXPECT_EQ(r, SensorRole::kPosition);
  ASSERT_TRUE(SensorInputs::role_of(129026, r));
  EXPECT_EQ(r, SensorRole::kCogSog);
  ASSERT_TRUE(SensorInputs::role_of(127245, r));
  EXPECT_EQ(r, SensorRole::kRudder);
  EXPECT_FALSE(SensorInputs::role_of(129283, r));
  EXPECT_FALSE(SensorInputs::role_of(60928, r));
}

TEST(SensorInputs, TrustedAddressStoresAndFreshens) {
  Inputs t;
  t.take(SensorRole::kHeading, heading_frame(1.0, 10), 10, 1000000);
  EXPECT_NEAR(t.in.values().heading_rad, 1.0, 1e-4);
  EXPECT_TRUE(t.in.fresh(SensorRole::kHeading, 1000000 + t.board.heading_timeout_us));
  EXPECT_FALSE(t.in.fresh(SensorRole::kHeading, 1000001 + t.board.heading_timeout_us));
  EXPECT_FALSE(t.in.fresh(SensorRole::kRateOfTurn, 1000000));
  EXPECT_EQ(t.diag.frames_untrusted, 0u);
}

TEST(SensorInputs, UntrustedSenderChangesNothing) {
  Inputs t;
  t.take(SensorRole::kHeading, heading_frame(1.0, 12), 12, 1000000);
  EXPECT_EQ(t.diag.frames_untrusted, 1u);
  EXPECT_EQ(t.in.values().heading_rad, 0.0);
  EXPECT_FALSE(t.in.freshness(SensorRole::kHeading).ever());
}

TEST(SensorInputs, TrustByNameFollowsTheClaims) {
  Inputs t;
  t.board.sources.heading = SourceList{};
  t.board.sources.heading.name[0] = 0xC0788C00FFC01234ull;
  t.board.sources.heading.name_rank[0] = 0;
  t.board.sources.heading.name_count = 1;
  t.take(SensorRole::kHeading, heading_frame(1.0, 20), 20, 1000000);
  EXPECT_EQ(t.diag.frames_untrusted, 1u);  // nobody claimed 20 yet
  (void)t.claims.on_claim(20, 0xC0788C00FFC01234ull, 1000000);
  EXPECT_EQ(trust_rank(t.board.sources.heading, 20, t.claims), 0);
  t.take(SensorRole::kHeading, heading_frame(1.0, 20), 20, 1080000);
  EXPECT_EQ(t.diag.frames_untrusted, 1u);
  EXPECT_TRUE(t.in.fresh(SensorRole::kHeading, 1080000));
}

TEST(SensorInputs, SecondSourceOnlyWhileTheFirstIsSilent) {
  Inputs t;
  // The two compasses agree within the heading gate (plausibility.hpp): a switch between
  // sources that disagree more is a re-initialisation, tested there.
  std::uint64_t now = 1000000;
  for (int i = 0; i < 5; ++i, now += 100000) {
    t.take(SensorRole::kHeading, heading_frame(1.0, 10), 10, now);
    t.take(SensorRole::kHeading, heading_frame(1.1, 11), 11, now + 1000);
  }
  EXPECT_EQ(t.diag.frames_standby_source, 5u);
  EXPECT_NEAR(t.in.values().heading_rad, 1.0, 1e-4);
  // The first goes quiet: its window is twice its 100 ms interval, kept within
  // [timeout / 2, timeout] = [250, 500] ms, so 11 is used once 10 is 250 ms silent.
  const std::uint64_t last10 = now - 100000;
  t.take(SensorRole::kHeading, heading_frame(1.1, 11), 11, last10 + 200000);
  EXPECT_NEAR(t.in.values().heading_rad, 1.0, 1e-4);
  t.take(SensorRole::kHeading, heading_frame(1.1, 11), 11, last10 + 260000);
  EXPECT_NEAR(t.in.values().heading_rad, 1.1, 1e-4);
  EXPECT_EQ(t.diag.source_switches, 1u);
  // Back to the first as soon as it delivers again.
  t.take(SensorRole::kHeading, heading_frame(1.0, 10), 10, last10 + 300000);
  EXPECT_NEAR(t.in.values().heading_rad, 1.0, 1e-4);
  EXPECT_EQ(t.diag.source_switches, 2u);
  EXPECT_EQ(t.log.lines, 2);  // one line per switch
}

TEST(SensorInputs, WithoutReceiveTimeFreshFromTheNextTick) {
  Inputs t;
  t.take(SensorRole::kRateOfTurn, rate_frame(0.1, 10), 10, 1000000, false);
  EXPECT_NEAR(t.in.values().rate_radps, 0.1, 1e-6);
  EXPECT_FALSE(t.in.freshness(SensorRole::kRateOfTurn).ever());
  t.in.settle(3000000);  // long after the frame: fresh from the tick that takes it
  EXPECT_TRUE(t.in.fresh(SensorRole::kRateOfTurn, 3000000));
  EXPECT_EQ(t.in.age_s(SensorRole::kRateOfTurn, 3000000), 0.0);
  EXPECT_EQ(t.in.freshness(SensorRole::kRateOfTurn).last_us(), 3000000u);
  t.in.settle(4000000);  // nothing new since: not refreshed again
  EXPECT_EQ(t.in.freshness(SensorRole::kRateOfTurn).last_us(), 3000000u);
}

TEST(SensorInputs, PositionNeedsTheDatum) {
  Inputs t;
  n2k::PositionRapid p;
  p.latitude_deg = 54.0;
  p.longitude_deg = 10.0;
  t.take(SensorRole::kPosition, frame_of(p, 10), 10, 1000000);
  EXPECT_EQ(t.diag.frames_rejected, 1u);
  EXPECT_EQ(t.in.values().fix_seq, 0u);
  control::GeodeticDatum d{};
  ASSERT_EQ(control::make_datum(control::deg_to_rad(54.0), control::deg_to_rad(10.0), 0.0, d),
            control::GeodesyStatus::kOk);
  t.in.set_datum(d);
  // 0.001 deg of latitude north of the datum: about 111.3 m (a sphere's 111.2 km / deg,
  // within the ellipsoid's 0.5 %).
  p.latitude_deg = 54.001;
  t.take(SensorRole::kPosition, frame_of(p, 10), 10, 1100000);
  EXPECT_EQ(t.in.values().fix_seq, 1u);
  EXPECT_NEAR(t.in.values().fix_x_m, 0.0, 1e-3);
  EXPECT_NEAR(t.in.values().fix_y_m, 111.3, 0.6);
}

// A fix beyond the local frame's 50 km (a wrong datum, a GNSS far away) is not silently
// dropped: counted apart from undecodable frames and logged, at a bounded rate.
TEST(SensorInputs, FixBeyondTheLocalFrameIsCountedAndLogged) {
  Inputs t;
  control::GeodeticDatum d{};
  ASSERT_EQ(control::make_datum(control::deg_to_rad(54.0), control::deg_to_rad(10.0), 0.0, d),
            control::GeodesyStatus::kOk);
  t.in.set_datum(d);
  n2k::PositionRapid p;
  p.latitude_deg = 54.6;  // about 67 km north
  p.longitude_deg = 10.0;
  for (std::uint64_t k = 0; k < 100; ++k) {
    t.take(SensorRole::kPosition, frame_of(p, 10), 10, 1000000 + k * 100000);
  }
  EXPECT_EQ(t.diag.fixes_out_of_frame, 100u);
  EXPECT_EQ(t.diag.frames_rejected, 0u);
  EXPECT_EQ(t.in.values().fix_seq, 0u);
  EXPECT_EQ(t.log.lines, static_cast<int>(kLogBurstLines));  // 10 s of them: one burst
  p.latitude_deg = 54.001;                                   // inside: taken
  t.take(SensorRole::kPosition, frame_of(p, 10), 10, 12000000);
  EXPECT_EQ(t.in.values().fix_seq, 1u);
  EXPECT_EQ(t.diag.fixes_out_of_frame, 100u);
}

TEST(SensorInputs, OtherRudderInstanceIgnored) {
  Inputs t;
  n2k::Rudder r;
  r.instance = 1;
  r.position_rad = 0.2;
  t.take(SensorRole::kRudder, frame_of(r, 10), 10, 1000000);
  EXPECT_EQ(t.diag.frames_rejected, 0u);
  EXPECT_FALSE(t.in.freshness(SensorRole::kRudder).ever());
  r.instance = 0;
  t.take(SensorRole::kRudder, frame_of(r, 10), 10, 1000000);
  EXPECT_NEAR(t.in.values().rudder_fb_rad, 0.2, 1e-4);
  EXPECT_TRUE(t.in.fresh(SensorRole::kRudder, 1000000));
}

TEST(SensorInputs, MissingFieldRejected) {
  Inputs t;
  n2k::CogSogRapid m;  // no SOG
  m.cog_rad = 1.0;
  t.take(SensorRole::kCogSog, frame_of(m, 10), 10, 1000000);
  EXPECT_EQ(t.diag.frames_rejected, 1u);
  EXPECT_FALSE(t.in.freshness(SensorRole::kCogSog).ever());
}

}  // namespace
}  // namespace usv::fw::test::sensor_inputs_test
