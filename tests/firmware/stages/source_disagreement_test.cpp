// The source-disagreement alarm: two trusted heading sources, both fresh, further apart
// than [alarms] heading_disagreement_deg (default 10 deg). The first listed source keeps
// steering; the alarm clears when they agree again or one goes quiet. Then the recorded
// B&G boat (can0-1): a Precision-9 at 23 (229 deg) and a ZG100 at 128 (79 deg), 150 deg
// apart for the whole minute (tests/data/real-n2k/README.md).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <string>

#include "stage_fixtures.hpp"
#include "usv/control/angles.hpp"
#include "usv/fw/sensor_inputs.hpp"
#include "usv/fw/supervisor.hpp"
#include "usv/n2k/can_id.hpp"
#include "usv/n2k/candump_log.hpp"

namespace usv::fw::test::source_disagreement_test {
namespace {

using control::deg_to_rad;

struct Rig {
  BoardConfig board = two_source_board();
  AddressClaimer claims{0x1234, 100};
  SensorInputs in{board, claims};
  ModeMachine modes;
  CountingLogger log;
  AlarmLog alarms{log, modes};
  FirmwareDiagnostics diag;
  Supervisor sup{board, alarms, diag, log};
  void both(double first_rad, double second_rad, std::uint64_t t) {
    in.take(SensorRole::kHeading, heading_frame(first_rad, 10), 10, t, true, diag, log);
    in.take(SensorRole::kHeading, heading_frame(second_rad, 11), 11, t + 1000, true, diag, log);
    sup.sensors(t + 1000, in, true);
  }
};

TEST(SourceDisagreement, BeyondTheLimitRaisesTheAlarmWhileTheFirstSourceSteers) {
  Rig r;
  EXPECT_NEAR(r.board.heading_disagreement_rad, deg_to_rad(10.0), 1e-15);
  std::uint64_t t = 1000000;
  r.both(1.0, 1.0 + deg_to_rad(5.0), t);  // within the limit
  EXPECT_FALSE(r.alarms.active(Alarm::kSourceDisagreement));
  EXPECT_NEAR(r.in.heading_disagreement_rad(t + 1000), deg_to_rad(5.0), 2e-4);
  t += 80000;
  r.both(1.0, 1.0 + deg_to_rad(15.0), t);
  EXPECT_TRUE(r.alarms.active(Alarm::kSourceDisagreement));
  EXPECT_EQ(r.diag.source_disagreements, 1u);
  EXPECT_NEAR(r.in.values().heading_rad, 1.0, 1e-4);  // the first listed steers
  EXPECT_EQ(r.diag.frames_standby_source, 2u);        // the second is decoded, not used
  // Across north: 359 against 4 deg is 5 deg apart.
  t += 80000;
  r.both(deg_to_rad(359.0), deg_to_rad(4.0), t);
  EXPECT_FALSE(r.alarms.active(Alarm::kSourceDisagreement));
  EXPECT_NEAR(r.in.heading_disagreement_rad(t + 1000), deg_to_rad(5.0), 2e-4);
  // Apart again, then the second goes quiet: the alarm clears once it is stale.
  t += 80000;
  r.both(1.0, 1.0 + deg_to_rad(20.0), t);
  EXPECT_TRUE(r.alarms.active(Alarm::kSourceDisagreement));
  EXPECT_EQ(r.diag.source_disagreements, 2u);
  const std::uint64_t quiet = t + 1000 + r.board.heading_timeout_us + 1;
  r.in.take(SensorRole::kHeading, heading_frame(1.0, 10), 10, quiet, true, r.diag, r.log);
  r.sup.sensors(quiet, r.in, true);
  EXPECT_FALSE(r.alarms.active(Alarm::kSourceDisagreement));
  EXPECT_EQ(r.in.heading_disagreement_rad(quiet), 0.0);
}

TEST(SourceDisagreement, TheLimitIsTheBoardKey) {
  Rig r;
  r.board.heading_disagreement_rad = deg_to_rad(20.0);
  r.both(1.0, 1.0 + deg_to_rad(15.0), 1000000);
  EXPECT_FALSE(r.alarms.active(Alarm::kSourceDisagreement));
  r.both(1.0, 1.0 + deg_to_rad(25.0), 1080000);
  EXPECT_TRUE(r.alarms.active(Alarm::kSourceDisagreement));
  EXPECT_STREQ(to_string(Alarm::kSourceDisagreement), "source-disagreement");
}

#ifdef USV_REAL_N2K_DIR
TEST(SourceDisagreement, RealBusTwoCompassesThatDisagree) {
  std::ifstream file(USV_REAL_N2K_DIR "/canboat-can0-1.candump.log");
  ASSERT_TRUE(file.good());
  BoardConfig board;
  board.sources.heading.address[0] = 23;  // Precision-9, listed first
  board.sources.heading.address_rank[0] = 0;
  board.sources.heading.address[1] = 128;  // ZG100
  board.sources.heading.address_rank[1] = 1;
  board.sources.heading.count = 2;
  board.magnetic_variation_deg = 2.37;  // what the bus's chartplotters sent
  board.vessel_K_per_s = 0.2;
  board.vessel_T_s = 2.0;
  AddressClaimer claims{0x1234, 100};
  SensorInputs in{board, claims};
  ModeMachine modes;
  CountingLogger log;
  AlarmLog alarms{log, modes};
  FirmwareDiagnostics diag;
  Supervisor sup{board, alarms, diag, log};
  std::size_t from_23 = 0, from_128 = 0, alarmed = 0, checked = 0, both_fresh = 0;
  std::uint64_t last_23 = 0, last_128 = 0, newest = 0;
  std::size_t line_no = 0;
  for (std::string line; std::getline(file, line);) {
    ++line_no;
    n2k::CandumpRecord r;
    if (n2k::parse_candump_line(line, r) != n2k::CandumpStatus::kOk) continue;
    const n2k::CanId id = n2k::parse_id(r.frame.id);
    if (id.pgn != n2k::pgn::kVesselHeading) continue;
    in.take(SensorRole::kHeading, r.frame, id.source, r.timestamp_us, true, diag, log);
    from_23 += id.source == 23 ? 1u : 0u;
    from_128 += id.source == 128 ? 1u : 0u;
    if (id.source == 23) last_23 = std::max(last_23, r.timestamp_us);
    if (id.source == 128) last_128 = std::max(last_128, r.timestamp_us);
    if (from_128 == 0 || from_23 == 0) continue;  // both seen from here on
    sup.sensors(r.timestamp_us, in, false);
    // The Precision-9 steers throughout: 229 deg magnetic (228.9..229.6 as canboat rounds
    // it) + 2.37, never the ZG100's 79 deg.
    const double deg = control::rad_to_deg(in.values().heading_rad);
    EXPECT_NEAR(deg, 229.2 + 2.37, 0.6);
    // The alarm against freshness counted here, from line 1,405 on (the first 1,404 lines
    // carry overlapping and bogus timestamps, PROVENANCE.md) and once the stamps are past
    // those of the overlapping lines.
    const bool in_order = r.timestamp_us >= newest;
    newest = std::max(newest, r.timestamp_us);
    if (line_no <= 1404 || !in_order) continue;
    ++checked;
    // Both within [timeouts] heading_s of their last frame, counted here on the log's
    // stamps: the ZG100 has gaps of 1.0 and 1.3 s, during which it is stale and the alarm
    // rightly off.
    const std::uint64_t t = r.timestamp_us;
    const bool both =
        t - last_23 <= board.heading_timeout_us && t - last_128 <= board.heading_timeout_us;
    both_fresh += both ? 1u : 0u;
    alarmed += alarms.active(Alarm::kSourceDisagreement) ? 1u : 0u;
    EXPECT_EQ(alarms.active(Alarm::kSourceDisagreement), both) << "line " << line_no;
  }
  EXPECT_EQ(from_23, 1192u);
  EXPECT_EQ(from_128, 596u);
  EXPECT_GT(checked, 1600u);
  // 150 deg apart at every frame both are fresh at, nearly all of them.
  EXPECT_EQ(alarmed, both_fresh);
  EXPECT_GT(both_fresh, checked - 20);
  EXPECT_GE(diag.source_disagreements, 1u);
  // Every ZG100 heading decoded for the check and not used. All but one were standby; that
  // one was admitted on a failover (where the log's bogus timestamps leave the Precision-9
  // silent) and refused by the heading's plausibility gate, a 150 deg step: the heading
  // above never left the Precision-9's.
  EXPECT_EQ(diag.frames_standby_source, 595u);
  EXPECT_GE(diag.headings_implausible, 1u);
}
#endif

}  // namespace
}  // namespace usv::fw::test::source_disagreement_test
