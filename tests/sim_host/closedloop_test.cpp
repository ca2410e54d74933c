// Every shipped scenario (the -as-published ones aside) runs through the real usv-sim
// executable in lock-step over the in-process loopback bus with the real firmware; the
// thresholds are checked on metrics recomputed from its output files (run_checks.cpp).
// One ctest test per scenario (see CMakeLists.txt) so they run in parallel.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cstdlib>
#include <string>

#include "run_checks.hpp"

namespace {

std::string scenario_arg;  // set from argv: the scenario name
std::string board_arg;     // optional second argument: a board file (else usv-sim's default)

TEST(ClosedLoop, ScenarioMeetsThresholds) {
  ASSERT_FALSE(scenario_arg.empty()) << "pass the scenario name as the first argument";
  const std::string scenario = std::string(USV_SCENARIO_DIR) + "/" + scenario_arg + ".toml";
  // Another board gets its own output directory: <scenario>-<board file name>.
  const std::string board_tag =
      board_arg.empty() ? "" : "-" + board_arg.substr(board_arg.find_last_of('/') + 1);
  const std::string out = std::string(USV_TEST_OUT_DIR) + "/closedloop/" + scenario_arg + board_tag;
  const std::string board = board_arg.empty() ? "" : " --board '" + board_arg + "'";
  const std::string cmd = "mkdir -p '" + out + "' && '" + USV_SIM_EXE + "' run '" + scenario +
                          "' --out '" + out + "' --loopback --no-plot" + board + " > '" + out +
                          "/sim.log' 2>&1";
  const int rc = std::system(cmd.c_str());
  ASSERT_EQ(rc, 0) << "usv-sim failed; see " << out << "/sim.log";
  usv::sim::test::CheckSummary s;
  const auto failures = usv::sim::test::check_run(scenario, out, &s);
  for (const auto& f : failures) ADD_FAILURE() << scenario_arg << ": " << f;
  std::printf(
      "%s: rows=%zu min_clearance=%.2f m back_on_path_at=%.1f s goal_at=%.1f s "
      "max|rudder|=%.1f deg\n",
      scenario_arg.c_str(), s.rows, s.min_clearance_m, s.return_time_s, s.goal_time_s,
      s.max_abs_rudder_deg);
  // Determinism: a second run gives the identical trajectory.
  const std::string out2 = out + "-again";
  const std::string cmd2 = "mkdir -p '" + out2 + "' && '" + USV_SIM_EXE + "' run '" + scenario +
                           "' --out '" + out2 + "' --loopback --no-plot" + board +
                           " > /dev/null 2>&1";
  ASSERT_EQ(std::system(cmd2.c_str()), 0);
  for (const auto& f :
       usv::sim::test::compare_trajectories(out + "/trajectory.csv", out2 + "/trajectory.csv")) {
    ADD_FAILURE() << "not deterministic: " << f;
  }
}

}  // namespace

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  if (argc > 1) scenario_arg = argv[1];
  if (argc > 2) board_arg = argv[2];
  return RUN_ALL_TESTS();
}
