// 129283 Cross Track Error as a chartplotter reads it: the frames the autopilot sent in the
// cross-current scenario, decoded once by canboat's analyzer (the decoder Signal K's
// n2k-signalk takes its fields from, unchanged in sign: docs/can-interface.md), in
// tests/data/canboat-xte. The project's codec must read each as canboat does and encode it
// back to the same bytes, and canboat's sign must be the side of the track the simulated
// boat really was on: + = east of the northbound track = right of it (steer left), as
// Signal K's crossTrackError is defined.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include "test_util.hpp"
#include "usv/n2k/messages.hpp"
#include "usv/n2k/pgns.hpp"

namespace usv::n2k {
namespace {

TEST(XteAsCanboatReadsIt, EveryFrameOfTheCrossCurrentRun) {
  std::ifstream in(USV_CANBOAT_XTE_FILE);
  ASSERT_TRUE(in.good()) << USV_CANBOAT_XTE_FILE;
  std::size_t frames = 0, right = 0, left = 0;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream s(line);
    double t_s = 0, canboat_xte_m = 0, plant_x_m = 0;
    std::string text, mode, terminated;
    ASSERT_TRUE(s >> t_s >> text >> canboat_xte_m >> mode >> terminated >> plant_x_m) << line;
    SCOPED_TRACE(line);
    ++frames;
    const hal::CanFrame f = test::frame_from(text);
    CrossTrackError m;
    DecodeDiagnostics d;
    ASSERT_EQ(decode(f, m, d), DecodeStatus::kOk);
    ASSERT_TRUE(m.xte_m.has_value());
    EXPECT_NEAR(*m.xte_m, canboat_xte_m, 0.005);  // canboat prints the 0.01 m steps
    EXPECT_EQ(mode, "Autonomous");
    EXPECT_EQ(m.mode, XteMode::kAutonomous);
    EXPECT_EQ(terminated, "No");  // n2k-signalk maps XTE only when "No"
    EXPECT_EQ(m.navigation_terminated, false);
    hal::CanFrame back;
    ASSERT_EQ(encode(m, 35, back), EncodeStatus::kOk);
    EXPECT_EQ(back.id, f.id);
    EXPECT_EQ(test::bytes_of(back), test::bytes_of(f));
    // The sign against the truth: where the boat is clearly off the track (beyond what
    // the estimate's lag and the 0.01 m steps blur), canboat's XTE has the side's sign.
    if (std::fabs(plant_x_m) > 0.1) {
      EXPECT_EQ(canboat_xte_m > 0.0, plant_x_m > 0.0) << "at " << t_s << " s";
      EXPECT_NEAR(canboat_xte_m, plant_x_m, 0.1);
      (plant_x_m > 0.0 ? right : left) += 1;
    }
  }
  EXPECT_EQ(frames, 78u);
  // Both sides occur, so a sign flipped in the encoder or in the fixture cannot pass.
  EXPECT_GT(right, 5u);  // 9 frames
  EXPECT_GT(left, 5u);   // 20 frames (the overshoot)
}

}  // namespace
}  // namespace usv::n2k
