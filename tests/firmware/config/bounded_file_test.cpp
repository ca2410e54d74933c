// Every input file is read bounded: regular files only, a size limit per kind, and a
// message that names the file and what is wrong with it.
#include "usv/fw/bounded_file.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <string>

#include "usv/fw/board_config.hpp"
#include "usv/fw/config_error.hpp"
#include "usv/fw/mission_config.hpp"

namespace usv::fw {
namespace {

class BoundedFile : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/usv-bounded-XXXXXX";
    ASSERT_NE(mkdtemp(tmpl), nullptr);
    dir = tmpl;
  }
  void TearDown() override {
    std::remove((dir + "/f").c_str());
    rmdir(dir.c_str());
  }
  std::string dir;
};

TEST_F(BoundedFile, ReadsARegularFileWhole) {
  const std::string text = std::string("a\0b\n", 4) + std::string(100000, 'x');
  std::ofstream(dir + "/f", std::ios::binary) << text;
  std::string out;
  std::string err;
  ASSERT_EQ(read_bounded_file(dir + "/f", InputKind::kBoard, out, err), FileReadStatus::kOk) << err;
  EXPECT_EQ(out, text);
}

TEST_F(BoundedFile, DeviceDirectoryAndFifoAreRefusedWithoutReading) {
  std::string out;
  std::string err;
  EXPECT_EQ(read_bounded_file("/dev/zero", InputKind::kBoard, out, err),
            FileReadStatus::kNotRegular);
  EXPECT_EQ(err, "/dev/zero: is a character device (a board file must be a regular file)");
  EXPECT_EQ(read_bounded_file(dir, InputKind::kMission, out, err), FileReadStatus::kNotRegular);
  EXPECT_EQ(err, dir + ": is a directory (a mission file must be a regular file)");
  ASSERT_EQ(mkfifo((dir + "/f").c_str(), 0600), 0);
  // Would block for ever in open() without a writer if it were opened.
  EXPECT_EQ(read_bounded_file(dir + "/f", InputKind::kScenario, out, err),
            FileReadStatus::kNotRegular);
  EXPECT_EQ(err, dir + "/f: is a FIFO (a scenario file must be a regular file)");
}

TEST_F(BoundedFile, OverTheLimitIsRefusedWithTheLimit) {
  {
    std::ofstream f(dir + "/f", std::ios::binary);
    f << std::string(kMaxBoardFileBytes, '#');
  }
  std::string out;
  std::string err;
  EXPECT_EQ(read_bounded_file(dir + "/f", InputKind::kBoard, out, err), FileReadStatus::kOk);
  EXPECT_EQ(out.size(), kMaxBoardFileBytes);
  {
    std::ofstream f(dir + "/f", std::ios::binary | std::ios::app);
    f << '#';
  }
  EXPECT_EQ(read_bounded_file(dir + "/f", InputKind::kBoard, out, err), FileReadStatus::kTooLarge);
  EXPECT_TRUE(out.empty());
  EXPECT_EQ(err, dir + "/f: larger than the 1048576-byte limit for a board file");
}

TEST_F(BoundedFile, MissingFileNamesTheReason) {
  std::string out;
  std::string err;
  EXPECT_EQ(read_bounded_file(dir + "/none", InputKind::kReplayLog, out, err),
            FileReadStatus::kCannotOpen);
  EXPECT_EQ(err, dir + "/none: cannot open: No such file or directory");
}

TEST_F(BoundedFile, LoadersUseIt) {
  BoardConfig b;
  MissionConfig m;
  ConfigError e;
  EXPECT_EQ(load_board("/dev/zero", b, e), ConfigStatus::kFileNotFound);
  EXPECT_EQ(e.message, "/dev/zero: is a character device (a board file must be a regular file)");
  // A directory is not an empty board file ("missing required table [board]").
  EXPECT_EQ(load_board(dir, b, e), ConfigStatus::kFileNotFound);
  EXPECT_EQ(e.message, dir + ": is a directory (a board file must be a regular file)");
  EXPECT_EQ(load_mission(dir, m, e), ConfigStatus::kFileNotFound);
  EXPECT_EQ(e.message, dir + ": is a directory (a mission file must be a regular file)");
}

}  // namespace
}  // namespace usv::fw
