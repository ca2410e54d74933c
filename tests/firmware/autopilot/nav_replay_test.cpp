// Sensor plausibility through the real replay (run_replay, as `usv-autopilot --replay`),
// on the hostile-input reproductions in tests/data/reliability (README.md there): a single
// 5 km GNSS outlier and a heading that flips 180 deg every 80 ms. The reference of each run
// is the same log with the bad frames removed: a refused sample must change nothing the
// autopilot sends to the rudder, so the 127245 orders of the two runs are equal line for
// line.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "capture_logger.hpp"
#include "usv/fw/board_config.hpp"
#include "usv/fw/mission_config.hpp"
#include "usv/fw/replay.hpp"
#include "usv/fw/telemetry.hpp"

namespace usv::fw::test {
namespace {

using AllLines = Lines;

std::vector<std::string> read_lines(const std::string& path) {
  std::vector<std::string> out;
  std::ifstream in(path);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

struct ReplayRun {
  AllLines log;
  ReplayResult result;
  std::vector<std::string> orders;  // our 127245 lines of commands.log
};

// Replays `lines` (a candump -L log) with the host-sim board and the scenario as mission.
void replay(const std::vector<std::string>& lines, ReplayRun& run) {
  BoardConfig board;
  MissionConfig mission;
  ConfigError cerr;
  ASSERT_EQ(load_board(USV_SOURCE_DIR "/boards/host-sim/board.toml", board, cerr),
            ConfigStatus::kOk)
      << cerr.message;
  ASSERT_EQ(load_mission(USV_SOURCE_DIR "/sim_host/scenarios/paper-2-single-obstacle.toml", mission,
                         cerr),
            ConfigStatus::kOk)
      << cerr.message;
  char dir_template[] = "/tmp/usv-nav-replay-XXXXXX";
  ASSERT_NE(mkdtemp(dir_template), nullptr);
  const std::string dir = dir_template;
  {
    std::ofstream out(dir + "/in.log");
    for (const auto& l : lines) out << l << "\n";
  }
  std::string err;
  ASSERT_EQ(
      run_replay(board, mission, (dir + "/in.log").c_str(), dir.c_str(), run.log, run.result, err),
      0)
      << err;
  EXPECT_EQ(run.result.bad_lines, 0u);
  for (const auto& l : read_lines(dir + "/commands.log")) {
    // 127245 (0x1F10D) from our address: the rudder orders.
    if (l.find(" 09F10D") != std::string::npos) run.orders.push_back(l);
  }
  for (const char* f : {"/in.log", "/commands.log", "/ticks.csv"}) {
    std::remove((dir + f).c_str());
  }
  rmdir(dir.c_str());
}

std::vector<std::string> data_log(const char* name) {
  auto lines = read_lines(std::string(USV_RELIABILITY_DIR "/") + name);
  EXPECT_GT(lines.size(), 8000u) << name;
  return lines;
}

// The log without the lines `drop` selects.
std::vector<std::string> without(const std::vector<std::string>& lines,
                                 const std::function<bool(const std::string&)>& drop) {
  std::vector<std::string> out;
  for (const auto& l : lines) {
    if (!drop(l)) out.push_back(l);
  }
  return out;
}

// The 5 km outlier: the one 129025 at t = 10 s with the glitched latitude (README.md).
bool is_glitch(const std::string& l) {
  return l.find("(10.000000)") == 0 && l.find("09F80114#FAAB0E12") != std::string::npos;
}

TEST(NavReplay, OneGnssOutlierDoesNotEndTheMission) {
  const auto lines = data_log("gps_one_glitch_5km.log");
  ASSERT_EQ(without(lines, is_glitch).size() + 1, lines.size());
  ReplayRun glitch;
  replay(lines, glitch);
  ReplayRun clean;
  replay(without(lines, is_glitch), clean);
  // Arrival is the route's end, not the outlier: TRACK -> ARRIVED once, as without it.
  EXPECT_EQ(glitch.log.count("TRACK -> ARRIVED"), 1);
  EXPECT_EQ(clean.log.count("TRACK -> ARRIVED"), 1);
  EXPECT_EQ(glitch.log.count("t=10.0"), clean.log.count("t=10.0") + 1);  // the alarm only
  EXPECT_EQ(glitch.log.count("alarm implausible-sample RAISED"), 1);
  EXPECT_EQ(clean.log.count("implausible"), 0);
  ASSERT_GT(glitch.orders.size(), 800u);
  EXPECT_EQ(glitch.orders, clean.orders);
}

TEST(NavReplay, AfterAnOutlierStandbyAndTrackAgainAsWithout) {
  const auto lines = data_log("gps_glitch_then_standby_track.log");
  ReplayRun glitch;
  replay(lines, glitch);
  ReplayRun clean;
  replay(without(lines, is_glitch), clean);
  EXPECT_EQ(glitch.log.count("mode TRACK -> STANDBY"), 1);
  EXPECT_EQ(glitch.log.count("mode STANDBY -> TRACK"), 2);
  EXPECT_EQ(glitch.log.count("refused:no-route"), 0);
  EXPECT_EQ(glitch.log.count("TRACK -> ARRIVED"), 1);
  EXPECT_EQ(glitch.orders, clean.orders);
}

TEST(NavReplay, HeadingFlipping180DegreesIsNotFollowed) {
  const auto lines = data_log("heading_flip180.log");
  // The flipped frames: the 3rd and 4th of every 4 of the compass's 127250 (README.md).
  std::size_t k = 0;
  const auto flipped = [&k](const std::string& l) {
    if (l.find(" 09F1120A#") == std::string::npos) return false;
    return (k++ % 4) >= 2;
  };
  const auto clean_lines = without(lines, flipped);
  ASSERT_EQ(lines.size() - clean_lines.size(), 871u);
  ReplayRun flip;
  replay(lines, flip);
  ReplayRun clean;
  replay(clean_lines, clean);
  EXPECT_EQ(flip.log.count("TRACK -> ARRIVED"), 1);
  EXPECT_EQ(flip.log.count("alarm off-heading RAISED"),
            clean.log.count("alarm off-heading RAISED"));
  EXPECT_EQ(flip.log.count("alarm implausible-sample RAISED"), 1);  // raised, held
  EXPECT_EQ(flip.log.count("re-initialisation"), 0);
  ASSERT_GT(flip.orders.size(), 800u);
  EXPECT_EQ(flip.orders, clean.orders);
}

}  // namespace
}  // namespace usv::fw::test
