// The identified [vessel] table from the tick to its file (fw/identify_file.hpp): the tick
// that ends a successful IDENTIFY only hands the table over (no file appears, nothing is
// allocated in any tick of the manoeuvre, nor in the write), the loop's after-tick writes
// it once and whole
// (the file's content equal to the table formatted independently from the result), later
// ticks do not write again; a write that fails (no such directory, a directory in the way)
// is said on the log with its reason and counted, and leaves no temporary file; no path,
// a replaced and an over-long table are counted. Its own binary: the allocation counter
// replaces the global allocator.
#include "usv/fw/identify_file.hpp"

#include <gtest/gtest.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>

#include <fstream>
#include <sstream>
#include <string>

#include "alloc_counter.hpp"
#include "harness.hpp"

namespace usv::fw::test {
namespace {

using n2k::AutopilotCommandKind;

// The platform logger's identify part as StderrLogger has it: identified() hands over.
class HandingLogger final : public Logger {
 public:
  explicit HandingLogger(IdentifiedTableWriter& w) : writer_(w) {}
  void line(const char* text) noexcept override { lines.line(text); }
  void identified(const char* vessel_table) noexcept override { writer_.hand_over(vessel_table); }
  RingLogger lines;

 private:
  IdentifiedTableWriter& writer_;
};

std::string make_dir() {
  std::string t = ::testing::TempDir() + "usv_identify_file_XXXXXX";
  EXPECT_NE(mkdtemp(t.data()), nullptr);
  return t;
}

bool exists(const std::string& path) {
  struct stat st {};
  return stat(path.c_str(), &st) == 0;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(IdentifyFile, TickHandsOverAndTheLoopWritesOnceAfterIt) {
  const std::string dir = make_dir();
  const std::string path = dir + "/identified.toml";
  Harness h(false);
  h.mission->obstacle_count = 0;
  h.init();
  // The autopilot again, with the platform's way to the file.
  RingLogger writer_log;
  IdentifiedTableWriter writer(writer_log);
  writer.set_path(path.c_str());
  HandingLogger logger(writer);
  h.ap = std::make_unique<Autopilot>(*h.board, *h.mission, h.ap_bus, logger);
  char why[256] = {};
  ASSERT_EQ(h.ap->init(why, sizeof why), AutopilotStatus::kOk) << why;
  h.ap->start(h.clock.now_us());
  h.read_peer();
  h.plant_K = 0.6;
  h.plant_T = 1.2;
  h.reserve_records(4000);
  h.run(5);
  h.command(AutopilotCommandKind::kIdentify);
  std::uint64_t allocations = 0;
  int handed_at = -1;
  for (int i = 0; i < 1500; ++i) {
    h.send_sensors();
    h.integrate(0.08);
    h.clock.advance_us(80000);
    {
      usv::test::AllocScope scope;
      h.ap->run_tick(h.clock.now_us());
      allocations += scope.allocations();
    }
    if (i == 0) {
      EXPECT_EQ(h.ap->mode(), Mode::kIdentify);
    }
    if (writer.pending() && handed_at < 0) {
      handed_at = i;
      // The tick that ended the manoeuvre wrote nothing.
      EXPECT_FALSE(exists(path));
      EXPECT_FALSE(exists(path + ".tmp"));
      EXPECT_EQ(writer.written(), 0u);
    }
    {
      usv::test::AllocScope scope;
      writer.after_tick(*h.ap, TickStart{});  // the loop, after the tick: no heap either
      allocations += scope.allocations();
    }
    if (handed_at == i) {
      ASSERT_TRUE(exists(path));
      EXPECT_EQ(writer.written(), 1u);
      // Written once: the file removed, later ticks do not bring it back.
      const std::string content = slurp(path);
      char table[1024];
      (void)identified_vessel_table(h.ap->identify().result(), h.board->nominal_speed_mps, table,
                                    sizeof table);
      EXPECT_EQ(content, std::string(table));
      EXPECT_NE(content.find("[vessel]"), std::string::npos) << content;
      EXPECT_NE(content.find("\nK = "), std::string::npos) << content;
      EXPECT_EQ(content.back(), '\n');
      EXPECT_TRUE(writer_log.contains(("identify: [vessel] table written to " + path).c_str()));
      ASSERT_EQ(std::remove(path.c_str()), 0);
    }
    h.read_peer();
  }
  EXPECT_EQ(allocations, 0u);
  ASSERT_GE(handed_at, 0);
  EXPECT_EQ(h.ap->identify().result().outcome, IdentifyOutcome::kIdentified);
  EXPECT_EQ(h.ap->mode(), Mode::kHeadingHold);
  EXPECT_FALSE(exists(path));
  EXPECT_FALSE(exists(path + ".tmp"));
  EXPECT_EQ(writer.handed_over(), 1u);
  EXPECT_EQ(writer.written(), 1u);
  EXPECT_EQ(writer.write_failures(), 0u);
  rmdir(dir.c_str());
}

TEST(IdentifyFile, FailuresAreSaidAndCounted) {
  const std::string dir = make_dir();
  RingLogger log;
  IdentifiedTableWriter w(log);
  // No such directory.
  const std::string missing = dir + "/no/such/dir/identified.toml";
  w.set_path(missing.c_str());
  w.hand_over("[vessel]\nK = 0.6\n");
  w.flush();
  EXPECT_EQ(w.write_failures(), 1u);
  EXPECT_EQ(w.written(), 0u);
  EXPECT_FALSE(w.pending());  // said once, not retried every tick
  EXPECT_TRUE(log.contains(("identify: [vessel] table could NOT be written to " + missing +
                            " (open: No such file or directory); failures: 1")
                               .c_str()));
  // A directory where the file should be: the temporary file is written, the rename
  // fails, the temporary file is removed.
  const std::string in_the_way = dir + "/identified.toml";
  ASSERT_EQ(mkdir(in_the_way.c_str(), 0755), 0);
  w.set_path(in_the_way.c_str());
  w.hand_over("[vessel]\nK = 0.6\n");
  w.flush();
  EXPECT_EQ(w.write_failures(), 2u);
  EXPECT_TRUE(log.contains(("could NOT be written to " + in_the_way + " (rename: ").c_str()));
  EXPECT_FALSE(exists(in_the_way + ".tmp"));
  rmdir(in_the_way.c_str());
  // Nothing pending: nothing written, nothing said.
  const std::size_t lines = log.count();
  w.flush();
  EXPECT_EQ(log.count(), lines);
  // No path: said and counted.
  w.set_path("");
  w.hand_over("[vessel]\n");
  w.flush();
  EXPECT_EQ(w.not_written_no_path(), 1u);
  EXPECT_TRUE(log.contains("identify: no [identify] output_path"));
  // Replaced before the loop wrote it, and cut at the buffer's size.
  const std::string good = dir + "/ok.toml";
  w.set_path(good.c_str());
  w.hand_over("first\n");
  const std::string long_table(3000, 'x');
  w.hand_over(long_table.c_str());
  EXPECT_EQ(w.replaced(), 1u);
  EXPECT_EQ(w.cut(), 1u);
  w.flush();
  EXPECT_EQ(w.written(), 1u);
  EXPECT_EQ(slurp(good), long_table.substr(0, IdentifiedTableWriter::kMaxTable - 1));
  std::remove(good.c_str());
  rmdir(dir.c_str());
}

}  // namespace
}  // namespace usv::fw::test
