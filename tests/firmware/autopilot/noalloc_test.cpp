// Zero heap allocations in the real run_tick over >= 1,000 ticks, covering steering in
// TRACK and HEADING_HOLD, obstacles from perception, a heading failsafe, mode changes and
// their log lines, status frames, ISO requests and untrusted traffic, and magnetic headings
// made true by the World Magnetic Model at the position fixes, and AIS reports of a vessel
// met head-on (reassembly, the target table, ranking, the COLREG decision, their log lines).
// The IDENTIFY manoeuvre's ticks are counted in identify_file_test.cpp, with the write of
// its result that follows them.
#include "ais_frames.hpp"
#include "alloc_counter.hpp"
#include "harness.hpp"

namespace usv::fw::test {
namespace {

using n2k::AutopilotCommandKind;

TEST(NoAlloc, RunTickAllocatesNothingOver1500Ticks) {
  Harness h;
  h.reserve_records(4000);
  h.run(3);
  h.command(AutopilotCommandKind::kTrack);
  std::uint64_t allocations = 0;
  std::uint64_t ticks = 0;
  for (int i = 0; i < 1500; ++i) {
    if (i % 5 == 0) {  // a perception detection ahead, refreshed at 2.5 Hz
      n2k::ObstacleDetection o;
      o.obstacle_id = 7;
      o.range_m = 25.0;
      o.bearing_rad = 0.9;
      o.radius_m = 1.5;
      hal::CanFrame f;
      ASSERT_EQ(n2k::encode(o, h.cfg, h.board->sources.perception.address[0], f),
                n2k::EncodeStatus::kOk);
      h.send_frame(f);
      n2k::IsoRequest r;
      r.requested_pgn = n2k::pgn::kIsoAddressClaim;
      ASSERT_EQ(n2k::encode(r, 60, n2k::kGlobalAddress, f), n2k::EncodeStatus::kOk);
      h.send_frame(f);
      n2k::VesselHeading bad;
      bad.heading_rad = 1.0;
      ASSERT_EQ(n2k::encode(bad, 99, f), n2k::EncodeStatus::kOk);
      h.send_frame(f);
    }
    if (i % 25 == 0) {  // AIS: a vessel closing from 300 m ahead, a report every 2 s
      AisReport a;
      a.mmsi = 257000001;
      const double course = control::wrap_two_pi(h.heading_rad + control::kPi);
      const double ahead = 300.0 - 4.0 * 0.08 * (i % 500);
      control::GeodeticPoint g;
      ASSERT_EQ(control::local_to_geodetic(h.datum, h.x_m - ahead * std::sin(course),
                                           h.y_m - ahead * std::cos(course), g),
                control::GeodesyStatus::kOk);
      a.lat_deg = control::rad_to_deg(g.lat_rad);
      a.lon_deg = control::rad_to_deg(g.lon_rad);
      a.cog_rad = course;
      a.sog_mps = 2.0;
      a.heading_rad = course;
      for (const auto& f : class_a_frames(a, h.board->sources.ais.address[0],
                                          static_cast<std::uint8_t>((i / 25) & 7))) {
        h.send_frame(f);
      }
    }
    if (i == 400) h.send_heading = false;
    if (i == 420) h.send_heading = true;
    if (i == 700) h.command(AutopilotCommandKind::kHeadingHold, 2.0);
    if (i == 1100) h.command(AutopilotCommandKind::kStandby);
    if (i == 1150) h.command(AutopilotCommandKind::kResume);
    if (i == 1200) h.magnetic_heading = true;  // the World Magnetic Model at the fixes
    h.send_sensors();
    h.integrate(0.08);
    h.clock.advance_us(80000);
    {
      usv::test::AllocScope scope;
      h.ap->run_tick(h.clock.now_us());
      allocations += scope.allocations();
    }
    ++ticks;
    h.read_peer();
  }
  EXPECT_EQ(ticks, 1500u);
  EXPECT_EQ(allocations, 0u);
  // The run did exercise the paths it claims to.
  EXPECT_GT(h.ap->diagnostics().controller_calls, 1000u);
  EXPECT_GE(h.ap->diagnostics().mode_changes, 4u);
  EXPECT_EQ(h.ap->diagnostics().heading_failsafe_entries, 1u);
  EXPECT_GT(h.ap->diagnostics().iso_requests_answered, 100u);
  EXPECT_GT(h.ap->diagnostics().frames_untrusted, 100u);
  EXPECT_GT(h.log.count(), 5u);
  EXPECT_EQ(h.ap->diagnostics().ais.position_reports, 60u);
  EXPECT_GE(h.ap->diagnostics().colreg.engagements, 1u);
  EXPECT_EQ(h.ap->last_tick().variation_source, VariationSource::kWmm);
  if (!usv::test::malloc_is_hooked()) {
    std::printf("note: sanitizer build: only operator new is counted\n");
  }
}

}  // namespace
}  // namespace usv::fw::test
