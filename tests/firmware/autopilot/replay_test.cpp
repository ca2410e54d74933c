// Replay: a run recorded as a candump -L log (by a listening node on the loopback network,
// as candump would) re-run offline reproduces the commands the live loop sent.
#include "usv/fw/replay.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "harness.hpp"
#include "usv/n2k/candump_log.hpp"

namespace usv::fw::test {
namespace {

using n2k::AutopilotCommandKind;

struct Recorder {
  explicit Recorder(Harness& h) : bus(h.net, 8192) {}
  void drain() {
    hal::CanFrame f;
    while (bus.receive(f) == hal::CanStatus::kOk) {
      char line[128];
      std::size_t n = 0;
      ASSERT_EQ(n2k::format_candump_line(f, "vcan0", f.timestamp_us, line, sizeof line, n),
                n2k::CandumpStatus::kOk);
      lines.emplace_back(line, n);
    }
  }
  hal::LoopbackBus bus;
  std::vector<std::string> lines;
};

std::vector<std::string> data_of_rudder_frames(const std::vector<std::string>& lines,
                                               std::uint8_t source) {
  std::vector<std::string> out;
  for (const auto& l : lines) {
    n2k::CandumpRecord r;
    if (n2k::parse_candump_line(l, r) != n2k::CandumpStatus::kOk) continue;
    const n2k::CanId id = n2k::parse_id(r.frame.id);
    if (id.pgn != n2k::pgn::kRudder || id.source != source) continue;
    out.push_back(l);  // timestamp, id and bytes must all match
  }
  return out;
}

TEST(Replay, RecordedLogReproducesTheCommands) {
  Harness h(false);
  Recorder rec(h);  // attached before the autopilot starts: sees the address claim too
  h.init();
  rec.drain();
  h.x_m = -4.0;
  h.y_m = 4.0;
  h.run(3);
  h.command(AutopilotCommandKind::kTrack);
  for (int i = 0; i < 250; ++i) {
    if (i == 120) h.send_heading = false;  // a failsafe episode in the log
    if (i == 135) h.send_heading = true;
    h.tick();
    rec.drain();
  }
  ASSERT_GT(rec.lines.size(), 1000u);
  char dir_template[] = "/tmp/usv-replay-XXXXXX";
  ASSERT_NE(mkdtemp(dir_template), nullptr);
  const std::string dir = dir_template;
  {
    std::ofstream log(dir + "/trial.log");
    log << "# a comment line, skipped as canplayer does\n";
    for (const auto& l : rec.lines) log << l << "\n";
  }
  ReplayResult rr;
  std::string err;
  RingLogger logger;
  ASSERT_EQ(
      run_replay(*h.board, *h.mission, (dir + "/trial.log").c_str(), dir.c_str(), logger, rr, err),
      0)
      << err;
  EXPECT_TRUE(rr.ticks_from_log);
  // Ticks at the logged 127245 frames, on their 80 ms grid: the claim hold-off's ticks
  // sent none and are replayed at their grid times, as the live run ran them.
  const std::size_t sent_ticks = 253u - Harness::kHoldOffTicks;
  EXPECT_EQ(rr.ticks, 253u);
  EXPECT_EQ(rr.skipped_lines, 1u);
  EXPECT_EQ(rr.bad_lines, 0u);
  std::vector<std::string> replayed;
  {
    std::ifstream in(dir + "/commands.log");
    for (std::string l; std::getline(in, l);) replayed.push_back(l);
  }
  const auto live = data_of_rudder_frames(rec.lines, h.ap->address());
  const auto again = data_of_rudder_frames(replayed, h.ap->address());
  ASSERT_EQ(live.size(), sent_ticks);
  ASSERT_EQ(again.size(), live.size());
  std::size_t nonzero = 0;
  for (std::size_t i = 0; i < live.size(); ++i) {
    EXPECT_EQ(again[i], live[i]) << "tick " << i;
    if (live[i].find("#00F8FF7F") == std::string::npos) ++nonzero;
  }
  EXPECT_GT(nonzero, 100u);  // the comparison is over real steering, not centred rudders
  // The per-tick CSV has a header and one row per tick.
  std::ifstream csv(dir + "/ticks.csv");
  std::size_t rows = 0;
  std::size_t header_columns = 0;
  const auto columns = [](const std::string& l) {
    return static_cast<std::size_t>(std::count(l.begin(), l.end(), ',')) + 1;
  };
  for (std::string l; std::getline(csv, l);) {
    if (rows == 0) {
      header_columns = columns(l);
      // The heading's reference and the variation in use, last.
      EXPECT_NE(l.find(",heading_ref,variation_deg,variation_source"), std::string::npos) << l;
    } else {
      EXPECT_EQ(columns(l), header_columns) << l;
      // The harness's compass sends true headings: no variation involved.
      EXPECT_NE(l.find(",true,0.0000,none"), std::string::npos) << l;
    }
    ++rows;
  }
  EXPECT_EQ(rows, 253u + 1);  // every tick of the live run, with the hold-off
  // A changed configuration gives different commands (the comparison can fail).
  h.board->rudder_limit_rad = control::deg_to_rad(10.0);
  ASSERT_EQ(
      run_replay(*h.board, *h.mission, (dir + "/trial.log").c_str(), dir.c_str(), logger, rr, err),
      0);
  std::vector<std::string> limited;
  {
    std::ifstream in(dir + "/commands.log");
    for (std::string l; std::getline(in, l);) limited.push_back(l);
  }
  EXPECT_NE(data_of_rudder_frames(limited, h.ap->address()), live);
  for (const char* f : {"/trial.log", "/commands.log", "/ticks.csv"}) {
    std::remove((dir + f).c_str());
  }
  rmdir(dir.c_str());
}

// --out DIR is made when it does not exist (with its parents, as mkdir -p), and a path
// part that is a file is a clear error, before anything is replayed.
TEST(Replay, OutputDirectoryIsMadeWhenMissing) {
  Harness h(false);
  Recorder rec(h);
  h.init();
  rec.drain();
  for (int i = 0; i < 20; ++i) {
    h.tick();
    rec.drain();
  }
  char dir_template[] = "/tmp/usv-replay-out-XXXXXX";
  ASSERT_NE(mkdtemp(dir_template), nullptr);
  const std::string dir = dir_template;
  {
    std::ofstream log(dir + "/trial.log");
    for (const auto& l : rec.lines) log << l << "\n";
  }
  const std::string log_path = dir + "/trial.log";
  ReplayResult rr;
  std::string err;
  RingLogger logger;
  const std::string out = dir + "/new/out";
  ASSERT_EQ(run_replay(*h.board, *h.mission, log_path.c_str(), out.c_str(), logger, rr, err), 0)
      << err;
  EXPECT_TRUE(std::ifstream(out + "/commands.log").good());
  EXPECT_TRUE(std::ifstream(out + "/ticks.csv").good());
  const std::string under_a_file = log_path + "/out";
  EXPECT_EQ(
      run_replay(*h.board, *h.mission, log_path.c_str(), under_a_file.c_str(), logger, rr, err), 1);
  EXPECT_NE(err.find(log_path + ": not a directory"), std::string::npos) << err;
  std::remove((out + "/commands.log").c_str());
  std::remove((out + "/ticks.csv").c_str());
  ::rmdir(out.c_str());
  ::rmdir((dir + "/new").c_str());
  std::remove(log_path.c_str());
  ::rmdir(dir.c_str());
}

TEST(Replay, MissingLogIsAClearError) {
  Harness h;
  ReplayResult rr;
  std::string err;
  RingLogger logger;
  EXPECT_EQ(run_replay(*h.board, *h.mission, "/nonexistent/x.log", "/tmp", logger, rr, err), 1);
  EXPECT_NE(err.find("/nonexistent/x.log: cannot open"), std::string::npos) << err;
}

}  // namespace
}  // namespace usv::fw::test
