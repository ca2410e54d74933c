// usv-autopilot --replay LOG --engage heading-hold|track [--at S] on a foreign recording:
// the recorded B&G boat (tests/data/real-n2k, can0-1: a Precision-9 compass at 23 with its
// rate of turn, a Zeus S9 iGPS at 21), which never carried this autopilot. Engaged at 5 s,
// every rudder order it would have sent is finite and within the board's limit, ticks.csv
// shows HEADING_HOLD from then on; TRACK, refused there (the shipped mission's route is
// on the other side of the world), is asked again once a second and never taken.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "harness.hpp"
#include "usv/fw/replay.hpp"
#include "usv/n2k/candump_log.hpp"

namespace usv::fw::test {
namespace {

void trust(SourceList& l, std::uint8_t address) {
  l = SourceList{};
  l.address[0] = address;
  l.address_rank[0] = 0;
  l.count = 1;
}

struct EngageRun {
  BoardConfig board;
  MissionConfig mission;
  std::string dir;
  ReplayResult rr;
  std::string err;
  RingLogger logger;
  EngageRun() {
    load_configs(board, mission);
    trust(board.sources.heading, 23);
    trust(board.sources.rate_of_turn, 23);
    trust(board.sources.position, 21);
    trust(board.sources.cog_sog, 21);
    char t[] = "/tmp/usv-replay-engage-XXXXXX";
    EXPECT_NE(mkdtemp(t), nullptr);
    dir = t;
  }
  ~EngageRun() {
    std::remove((dir + "/commands.log").c_str());
    std::remove((dir + "/ticks.csv").c_str());
    ::rmdir(dir.c_str());
  }
  int replay(const ReplayEngage& e) {
    return run_replay(board, mission, USV_REAL_N2K_DIR "/canboat-can0-1.candump.log", dir.c_str(),
                      logger, rr, err, e);
  }
};

TEST(ReplayEngage, HeadingHoldOnAForeignRecordingGivesFiniteInLimitOrders) {
  EngageRun r;
  ReplayEngage e;
  e.engage = true;
  e.command = ModeCommand::kHeadingHold;
  e.at_s = 5.0;
  ASSERT_EQ(r.replay(e), 0) << r.err;
  ASSERT_FALSE(std::isnan(r.rr.engaged_at_s));
  EXPECT_GE(r.rr.engaged_at_s, 5.0);
  EXPECT_LT(r.rr.engaged_at_s, 5.1);  // the first tick at or after 5 s
  EXPECT_EQ(r.rr.engage_refusals, 0u);
  // Every 127245 the autopilot would have sent.
  std::ifstream cmd(r.dir + "/commands.log");
  std::size_t orders = 0, off_centre = 0;
  for (std::string line; std::getline(cmd, line);) {
    n2k::CandumpRecord rec;
    ASSERT_EQ(n2k::parse_candump_line(line, rec), n2k::CandumpStatus::kOk) << line;
    if (n2k::parse_id(rec.frame.id).pgn != n2k::pgn::kRudder) continue;
    n2k::Rudder m;
    n2k::DecodeDiagnostics d;
    ASSERT_EQ(n2k::decode(rec.frame, m, d), n2k::DecodeStatus::kOk) << line;
    ASSERT_TRUE(m.angle_order_rad.has_value()) << line;
    ASSERT_TRUE(std::isfinite(*m.angle_order_rad)) << line;
    EXPECT_LE(std::fabs(*m.angle_order_rad), r.board.rudder_limit_rad) << line;
    ++orders;
    off_centre += *m.angle_order_rad != 0.0 ? 1u : 0u;
  }
  EXPECT_GT(orders, 600u);    // a minute at 12.5 Hz, after the claim hold-off
  EXPECT_GT(off_centre, 0u);  // it steered: the hold corrects the moored boat's swing
  // ticks.csv: STANDBY before 5 s, HEADING_HOLD from the engage on.
  std::ifstream csv(r.dir + "/ticks.csv");
  std::string line;
  ASSERT_TRUE(std::getline(csv, line));
  std::size_t before = 0, held = 0, other = 0;
  double t0 = -1.0;
  while (std::getline(csv, line)) {
    std::istringstream s(line);
    std::string t_s, tick, mode;
    std::getline(s, t_s, ',');
    std::getline(s, tick, ',');
    std::getline(s, mode, ',');
    const double t = std::stod(t_s);
    if (t0 < 0) t0 = t;
    if (t - t0 < r.rr.engaged_at_s - 0.2) {
      before += mode == "STANDBY" ? 1u : 0u;
    } else if (t - t0 > r.rr.engaged_at_s + 0.2) {
      (mode == "HEADING_HOLD" ? held : other) += 1;
    }
  }
  EXPECT_GT(before, 50u);
  EXPECT_GT(held, 600u);
  EXPECT_EQ(other, 0u);
}

TEST(ReplayEngage, RefusedTrackIsAskedAgainOnceASecondAndNeverTaken) {
  EngageRun r;
  ReplayEngage e;
  e.engage = true;
  e.command = ModeCommand::kTrack;
  e.at_s = 2.0;
  ASSERT_EQ(r.replay(e), 0) << r.err;
  EXPECT_TRUE(std::isnan(r.rr.engaged_at_s));
  // About one a second from 2 s to the end of the 60 s log.
  EXPECT_GE(r.rr.engage_refusals, 55u);
  EXPECT_LE(r.rr.engage_refusals, 60u);
  std::ifstream cmd(r.dir + "/commands.log");
  std::size_t orders = 0;
  for (std::string line; std::getline(cmd, line);) {
    n2k::CandumpRecord rec;
    ASSERT_EQ(n2k::parse_candump_line(line, rec), n2k::CandumpStatus::kOk);
    if (n2k::parse_id(rec.frame.id).pgn != n2k::pgn::kRudder) continue;
    n2k::Rudder m;
    n2k::DecodeDiagnostics d;
    ASSERT_EQ(n2k::decode(rec.frame, m, d), n2k::DecodeStatus::kOk);
    ++orders;
    EXPECT_EQ(m.angle_order_rad.value_or(0.0), 0.0);  // STANDBY: centred
  }
  EXPECT_GT(orders, 600u);
}

}  // namespace
}  // namespace usv::fw::test
