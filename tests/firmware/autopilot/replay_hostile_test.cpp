// Replay of hostile logs: lines of any length read whole, NUL bytes, time that jumps
// forward or back, silences and frames spoofed from our own address. The logs in
// tests/data/reliability/ reproduced each defect before its fix (see its README.md).
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "harness.hpp"
#include "usv/fw/replay.hpp"
#include "usv/n2k/candump_log.hpp"
#include "usv/n2k/candump_reader.hpp"
#include "usv/n2k/proprietary.hpp"

namespace usv::fw::test {
namespace {

constexpr const char* kScenario = USV_SOURCE_DIR "/sim_host/scenarios/paper-2-single-obstacle.toml";

std::string data(const char* name) { return std::string(USV_RELIABILITY_DIR "/") + name; }
std::string source_data(const char* name) {
  return std::string(USV_SOURCE_DIR "/tests/data/reliability/") + name;
}

struct TickRow {
  double t_s = 0;
  std::uint64_t tick = 0;
  std::string mode;
};

class ReplayHostile : public ::testing::Test {
 protected:
  void SetUp() override {
    ConfigError e;
    ASSERT_EQ(load_board(USV_SOURCE_DIR "/boards/host-sim/board.toml", board, e), ConfigStatus::kOk)
        << e.message;
    ASSERT_EQ(load_mission(kScenario, mission, e), ConfigStatus::kOk) << e.message;
    char tmpl[] = "/tmp/usv-replay-hostile-XXXXXX";
    ASSERT_NE(mkdtemp(tmpl), nullptr);
    dir = tmpl;
  }
  void TearDown() override {
    for (const char* f : {"/in.log", "/commands.log", "/ticks.csv"}) {
      std::remove((dir + f).c_str());
    }
    rmdir(dir.c_str());
  }
  int replay(const std::string& log) {
    err.clear();
    return run_replay(board, mission, log.c_str(), dir.c_str(), logger, rr, err);
  }
  std::string write_log(const std::string& text) {
    std::string p = dir + "/in.log";
    std::ofstream(p, std::ios::binary) << text;
    return p;
  }
  std::vector<TickRow> rows() const {
    std::vector<TickRow> out;
    std::ifstream in(dir + "/ticks.csv");
    std::string l;
    std::getline(in, l);  // header
    while (std::getline(in, l)) {
      std::istringstream s(l);
      TickRow r;
      std::string f;
      std::getline(s, f, ',');
      r.t_s = std::stod(f);
      std::getline(s, f, ',');
      r.tick = std::stoull(f);
      std::getline(s, r.mode, ',');
      out.push_back(r);
    }
    return out;
  }
  static std::size_t count_mode(const std::vector<TickRow>& rs, const char* mode) {
    std::size_t n = 0;
    for (const auto& r : rs) n += r.mode == mode ? 1u : 0u;
    return n;
  }

  BoardConfig board;
  MissionConfig mission;
  std::string dir;
  RingLogger logger;
  ReplayResult rr;
  std::string err;
};

// One candump line for a frame from `source` of `pgn` at t_us.
std::string line(std::uint64_t t_us, std::uint32_t pgn, std::uint8_t source, const char* hex) {
  char id[16];
  std::snprintf(id, sizeof id, "%08X", (6u << 26) | (pgn << 8) | source);
  char ts[32];
  std::snprintf(ts, sizeof ts, "(%llu.%06llu)", static_cast<unsigned long long>(t_us / 1000000),
                static_cast<unsigned long long>(t_us % 1000000));
  return std::string(ts) + " can0 " + id + "#" + hex + "\n";
}

// A heading frame from the trusted compass (address 10) every 80 ms from 0 to end_us.
std::string headings(std::uint64_t from_us, std::uint64_t end_us) {
  std::string s;
  for (std::uint64_t t = from_us; t <= end_us; t += 80000) {
    s += line(t, 127250, 10, "00AE1EFF7FFF7FFD");
  }
  return s;
}

TEST_F(ReplayHostile, HiddenFrameInCommentIsNotExecuted) {
  // The comment line's tail is, on its own, a valid TRACK command from the trusted
  // command source: the replay must skip the whole line.
  std::ifstream in(data("hidden_frame_in_comment.log"));
  ASSERT_TRUE(in) << "decompressed reproduction missing";
  std::string l;
  std::string comment;
  while (std::getline(in, l)) {
    if (l.size() > 512 && l[0] == '#') comment = l;
  }
  ASSERT_GT(comment.size(), 512u);
  const std::size_t tail = comment.find('(');
  ASSERT_NE(tail, std::string::npos);
  n2k::CandumpRecord rec;
  ASSERT_EQ(n2k::parse_candump_line(comment.substr(tail), rec), n2k::CandumpStatus::kOk);

  ASSERT_EQ(replay(data("noengage.log")), 0) << err;
  const auto base = rows();
  ASSERT_EQ(replay(data("hidden_frame_in_comment.log")), 0) << err;
  const auto hidden = rows();
  EXPECT_EQ(count_mode(hidden, "TRACK"), 0u);
  EXPECT_EQ(count_mode(base, "TRACK"), 0u);
  EXPECT_EQ(hidden.size(), base.size());
  EXPECT_EQ(rr.bad_lines, 0u);
  EXPECT_GE(rr.skipped_lines, 1u);  // the comment, skipped whole
  // The same tail on a frame line of its own does engage: the check can fail.
  std::ifstream base_in(data("noengage.log"));
  std::stringstream text;
  text << base_in.rdbuf();
  std::string with_frame = text.str();
  with_frame.insert(with_frame.find("(0.400000)"), comment.substr(tail) + "\n");
  ASSERT_EQ(replay(write_log(with_frame)), 0) << err;
  EXPECT_GT(count_mode(rows(), "TRACK"), 100u);
}

TEST_F(ReplayHostile, LineNumbersAreExactAfterALongLine) {
  // Line 1 a frame, line 2 a 2,000-character comment, line 3 a bad frame.
  ASSERT_EQ(replay(source_data("longline_lineno.log")), 0) << err;
  EXPECT_EQ(rr.lines, 3u);
  EXPECT_EQ(rr.bad_lines, 1u);
  EXPECT_EQ(rr.skipped_lines, 1u);
  const std::string want = source_data("longline_lineno.log") + ":3: bad-data line ignored";
  EXPECT_TRUE(logger.contains(want.c_str()));
}

TEST_F(ReplayHostile, LineLongerThanTheLimitIsOneBadLine) {
  // A frame line padded past the limit with blanks (which a short line may carry).
  const std::string good = line(0, 127250, 10, "00AE1EFF7FFF7FFD");
  std::string padded = line(40000, 127250, 10, "00AE1EFF7FFF7FFD");
  padded.insert(padded.size() - 1, std::string(n2k::kMaxCandumpLogLine, ' '));
  std::string text = good + padded + good;
  // A frame after 5,000 bytes of the same line: never parsed.
  text += std::string(5000, '#') + line(80000, 127250, 10, "00AE1EFF7FFF7FFD");
  text += line(120000, 127250, 10, "00AE1EFF7FFF7FFD");
  ASSERT_EQ(replay(write_log(text)), 0) << err;
  EXPECT_EQ(rr.lines, 5u);
  EXPECT_EQ(rr.frames, 3u);
  EXPECT_EQ(rr.bad_lines, 2u);
  EXPECT_TRUE(logger.contains(":2: line-too-long line ignored"));
  EXPECT_TRUE(logger.contains(":4: line-too-long line ignored"));
}

TEST_F(ReplayHostile, NulByteMakesABadLine) {
  // Line 2 is "(1.000000) can0 09F1120A#00" then two NUL bytes.
  ASSERT_EQ(replay(source_data("nul_in_line.log")), 0) << err;
  EXPECT_EQ(rr.frames, 1u);
  EXPECT_EQ(rr.bad_lines, 1u);
  EXPECT_TRUE(logger.contains("nul_in_line.log:2: nul-byte line ignored"));
}

TEST_F(ReplayHostile, EpochGapIsAFutureTimestamp) {
  // A 60 s run without our own frames, then one frame at 1.7e9 s.
  ASSERT_EQ(replay(data("epoch_gap.log")), 0) << err;
  EXPECT_EQ(rr.future_timestamps, 1u);
  EXPECT_EQ(rr.bad_lines, 1u);
  EXPECT_FALSE(rr.ticks_from_log);
  const auto r = rows();
  ASSERT_FALSE(r.empty());
  EXPECT_LT(r.back().t_s, 100.0);
  EXPECT_EQ(r.size(), rr.ticks);
  EXPECT_LT(rr.ticks, 1000u);
}

TEST_F(ReplayHostile, FutureTimestampDoesNotHoldTheClock) {
  // One frame stamped 1e12 s in the middle of a 70 s run.
  ASSERT_EQ(replay(data("future_timestamp.log")), 0) << err;
  EXPECT_EQ(rr.future_timestamps, 1u);
  EXPECT_EQ(rr.bad_lines, 1u);
  const auto r = rows();
  ASSERT_GT(r.size(), 800u);
  for (std::size_t i = 1; i < r.size(); ++i) {
    ASSERT_GT(r[i].t_s, r[i - 1].t_s) << "row " << i;
    ASSERT_GT(r[i].tick, r[i - 1].tick) << "row " << i;
  }
  // Without the stray frame the run is the same.
  std::ifstream in(data("future_timestamp.log"));
  std::string clean;
  for (std::string l; std::getline(in, l);) {
    if (l.rfind("(1000000000000.", 0) != 0) clean += l + "\n";
  }
  const auto& with_stray = r;
  ASSERT_EQ(replay(write_log(clean)), 0) << err;
  EXPECT_EQ(rr.bad_lines, 0u);
  const auto without = rows();
  ASSERT_EQ(without.size(), with_stray.size());
  for (std::size_t i = 0; i < without.size(); ++i) {
    EXPECT_EQ(without[i].mode, with_stray[i].mode) << "row " << i;
  }
}

TEST_F(ReplayHostile, StampNearTheEndOfTimeIsAFutureTimestamp) {
  // As the first frame, the largest stamp candump can write: the grid one period later
  // would wrap around 64 bits.
  std::string text = "(18446744073709.551615) can0 09F1120A#00AE1EFF7FFF7FFD\n";
  text += headings(0, 400000);
  ASSERT_EQ(replay(write_log(text)), 0) << err;
  EXPECT_EQ(rr.future_timestamps, 1u);
  EXPECT_EQ(rr.frames, 6u);
  EXPECT_EQ(rr.ticks, 6u);  // 0.08 .. 0.48 s
}

TEST_F(ReplayHostile, BackwardStepIsABadLine) {
  std::string text = headings(0, 400000);
  text += line(100000, 127250, 10, "00AE1EFF7FFF7FFD");  // back by 0.3 s
  text += headings(480000, 800000);
  ASSERT_EQ(replay(write_log(text)), 0) << err;
  EXPECT_EQ(rr.backward_timestamps, 1u);
  EXPECT_EQ(rr.bad_lines, 1u);
  EXPECT_TRUE(logger.contains(":7: backward-timestamp line ignored"));
  EXPECT_EQ(rr.ticks, 11u);  // 0.08 .. 0.88 s
}

TEST_F(ReplayHostile, LongSilenceIsSkippedNotTickedThrough) {
  // 2 s of frames, 1,000 s of silence, 2 s of frames: the silence is ticked through for
  // kReplaySilenceSkipUs, then skipped.
  std::string text = headings(0, 2000000) + headings(1002000000, 1004000000);
  ASSERT_EQ(replay(write_log(text)), 0) << err;
  EXPECT_EQ(rr.gaps, 1u);
  EXPECT_EQ(rr.bad_lines, 0u);
  const std::uint64_t total = 1004000000 / kTickPeriodUs + 1;  // every slot to the end
  EXPECT_EQ(rr.ticks + rr.skipped_ticks, total);
  const std::uint64_t ticked_silence = kReplaySilenceSkipUs / kTickPeriodUs;
  EXPECT_LT(rr.ticks, 2 * 25 + ticked_silence + 10);
  EXPECT_GT(rr.ticks, 2 * 25 + ticked_silence - 10);
  EXPECT_TRUE(logger.contains("ticks skipped"));
  // Every tick is on the 80 ms grid from the first frame, and runs once.
  const auto r = rows();
  ASSERT_EQ(r.size(), rr.ticks);
  for (std::size_t i = 0; i < r.size(); ++i) {
    const double slots = r[i].t_s / 0.08;
    EXPECT_NEAR(slots, std::round(slots), 1e-6) << "row " << i;
    EXPECT_EQ(static_cast<std::uint64_t>(std::llround(slots)), r[i].tick + 1) << "row " << i;
    if (i > 0) {
      EXPECT_GT(r[i].tick, r[i - 1].tick);
    }
  }
}

TEST_F(ReplayHostile, SpoofedOwnFramesCannotDriveTheClock) {
  // A log without our own frames: 4 s on the grid from the first frame.
  const std::uint8_t own = board.preferred_address;
  std::string text = headings(0, 4000000);
  ASSERT_EQ(replay(write_log(text)), 0) << err;
  const std::uint64_t grid_ticks = rr.ticks;
  ASSERT_EQ(grid_ticks, 51u);
  // The same with 127245 frames from our address at times a tick could not have sent
  // them: two in one slot, three in the second half of their slot.
  std::string spoofed;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) {
    spoofed += l + "\n";
    if (l.rfind("(1.040000)", 0) == 0) {
      spoofed += line(1050000, 127245, own, "00F8FF7F0000FFFF");
      spoofed += line(1060000, 127245, own, "00F8FF7F0000FFFF");
    }
    if (l.rfind("(2.000000)", 0) == 0 || l.rfind("(2.080000)", 0) == 0 ||
        l.rfind("(3.040000)", 0) == 0) {
      spoofed += line(std::stoull(l.substr(1, 1)) * 1000000 + std::stoull(l.substr(3, 6)) + 60000,
                      127245, own, "00F8FF7F0000FFFF");
    }
  }
  ASSERT_EQ(replay(write_log(spoofed)), 0) << err;
  EXPECT_EQ(rr.own_frames_off_grid, 4u);
  EXPECT_EQ(rr.ticks, grid_ticks);  // the grid is kept to its end
  const auto r = rows();
  ASSERT_EQ(r.size(), rr.ticks);
  // Each tick once per 80 ms slot of the grid set by the first own frame (1.05 s), in
  // its first half.
  for (std::size_t i = 1; i < r.size(); ++i) {
    EXPECT_EQ(r[i].tick, r[i - 1].tick + 1) << "row " << i;
    const std::int64_t t_us = std::llround(r[i].t_s * 1e6);
    const std::int64_t phase_us = (t_us - 1050000 + 100 * 80000) % 80000;
    EXPECT_LT(phase_us, 40000) << "row " << i << " t=" << r[i].t_s;
  }
}

TEST_F(ReplayHostile, NotARegularFileIsRefused) {
  EXPECT_EQ(replay("/dev/zero"), 1);
  EXPECT_NE(err.find("/dev/zero: is a character device"), std::string::npos) << err;
  EXPECT_EQ(replay(dir), 1);
  EXPECT_NE(err.find(": is a directory"), std::string::npos) << err;
  const std::string fifo = dir + "/in.log";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_EQ(replay(fifo), 1);  // returns at once: never opened for reading
  EXPECT_NE(err.find(": is a FIFO"), std::string::npos) << err;
}

}  // namespace
}  // namespace usv::fw::test
