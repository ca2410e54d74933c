// Every shipped scenario runs through the real usv-sim executable in lock-step over the
// in-process loopback bus with the real firmware. The thresholds are checked on metrics
// recomputed from its output files (run_checks.cpp), the -as-published ones aside (their
// results are recorded in docs/scenarios.md, not asserted). Every run, those included, is
// compared with its golden record (golden/trajectories.txt), so a restructuring that
// changes how the boat is steered, by one rudder frame, fails here.
// One ctest test per scenario (see CMakeLists.txt) so they run in parallel.
//   usv_sim_closedloop_test SCENARIO [BOARD.toml] [--golden-only] [--no-golden]
//                           [--like|--unlike REF] [--seeds A-B]
// --seeds A-B: instead, the scenario with each seed from A to B (every random stream: the
// sensor noise, the waves) against the same thresholds, no golden record: a user's boat
// does not run the shipped seed, so a limit met only on it is not met.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "run_checks.hpp"

namespace {

std::string scenario_arg;  // set from argv: the scenario name
std::string board_arg;     // optional: a board file (else usv-sim's default)
bool golden_only = false;  // --golden-only: no thresholds (the -as-published scenarios)
std::string like_arg;      // --like REF: must steer as scenario REF does (see below)
bool unlike = false;       // --unlike REF: the same comparison must fail (a negative control)
// --no-golden: a run whose trajectory depends on the build date (the firmware's World
// Magnetic Model at that date, when the bus gives none) is checked for determinism by a
// second run instead of against a record.
bool no_golden = false;
int seed_first = 0, seed_last = -1;  // --seeds A-B (none: last < first)

std::string run_scenario(const std::string& out, const std::string& name = scenario_arg,
                         int seed = -1) {
  const std::string scenario = std::string(USV_SCENARIO_DIR) + "/" + name + ".toml";
  const std::string board = board_arg.empty() ? "" : " --board '" + board_arg + "'";
  const std::string seed_opt = seed < 0 ? "" : " --seed " + std::to_string(seed);
  return "mkdir -p '" + out + "' && '" + USV_SIM_EXE + "' run '" + scenario + "' --out '" + out +
         "' --loopback --no-plot" + board + seed_opt + " > '" + out + "/sim.log' 2>&1";
}

// Every seed of --seeds meets the scenario's thresholds (run_checks.cpp, the rudder-wear
// limits of a noisy run included); check_run prints each seed's reversal rate and xte.
TEST(ClosedLoop, EverySeedMeetsThresholds) {
  if (seed_last < seed_first) GTEST_SKIP() << "no --seeds given";
  const std::string scenario = std::string(USV_SCENARIO_DIR) + "/" + scenario_arg + ".toml";
  for (int seed = seed_first; seed <= seed_last; ++seed) {
    const std::string out =
        std::string(USV_TEST_OUT_DIR) + "/seeds/" + scenario_arg + "/seed-" + std::to_string(seed);
    ASSERT_EQ(std::system(run_scenario(out, scenario_arg, seed).c_str()), 0)
        << "usv-sim failed with --seed " << seed << "; see " << out << "/sim.log";
    std::printf("seed %d:\n", seed);
    for (const auto& f : usv::sim::test::check_run(scenario, out))
      ADD_FAILURE() << scenario_arg << " --seed " << seed << ": " << f;
  }
}

TEST(ClosedLoop, ScenarioMeetsThresholds) {
  if (seed_last >= seed_first) GTEST_SKIP() << "--seeds: EverySeedMeetsThresholds instead";
  ASSERT_FALSE(scenario_arg.empty()) << "pass the scenario name as the first argument";
  const std::string scenario = std::string(USV_SCENARIO_DIR) + "/" + scenario_arg + ".toml";
  // Another board gets its own output directory and golden key: <scenario>@<board file name>.
  const std::string board_name =
      board_arg.empty() ? "" : board_arg.substr(board_arg.find_last_of('/') + 1);
  const std::string board_tag = board_arg.empty() ? "" : "-" + board_name;
  const std::string out = std::string(USV_TEST_OUT_DIR) + "/closedloop/" + scenario_arg + board_tag;
  // usv-sim exits 1 when the hull touched an obstacle and 5 when the run ended short of
  // the goal: finished runs, which the as-published scenarios may be (the paper's
  // settings collide or miss the target). Every other scenario must exit 0.
  const int rc = std::system(run_scenario(out).c_str());
  const bool finished_short = WIFEXITED(rc) && (WEXITSTATUS(rc) == 1 || WEXITSTATUS(rc) == 5);
  ASSERT_TRUE(rc == 0 || (golden_only && finished_short))
      << "usv-sim failed (status " << rc << "); see " << out << "/sim.log";
  if (!golden_only) {
    usv::sim::test::CheckSummary s;
    const auto failures = usv::sim::test::check_run(scenario, out, &s);
    for (const auto& f : failures) ADD_FAILURE() << scenario_arg << ": " << f;
    std::printf(
        "%s: rows=%zu min_clearance=%.2f m back_on_path_at=%.1f s goal_at=%.1f s "
        "max|rudder|=%.1f deg\n",
        scenario_arg.c_str(), s.rows, s.min_clearance_m, s.return_time_s, s.goal_time_s,
        s.max_abs_rudder_deg);
  }
  if (!like_arg.empty()) {
    // The same scene with another compass (magnetic, with the variation known) must give
    // the same boat path: a variation applied with the wrong sign or not at all puts the
    // heading 15-30 deg off, metres of cross-track and seconds of arrival. What may differ
    // is the wire's rounding (heading and variation each at 1e-4 rad, summed), far below
    // these bounds: arrival within 2 ticks, same-tick positions within 0.1 m, cross-track
    // RMS within 0.02 m.
    const std::string ref_out = out + "-like-" + like_arg;
    ASSERT_EQ(std::system(run_scenario(ref_out, like_arg).c_str()), 0)
        << "reference usv-sim run failed; see " << ref_out << "/sim.log";
    usv::sim::test::CheckSummary ref;
    const std::string ref_scenario = std::string(USV_SCENARIO_DIR) + "/" + like_arg + ".toml";
    for (const auto& f : usv::sim::test::check_run(ref_scenario, ref_out, &ref)) {
      ADD_FAILURE() << like_arg << ": " << f;
    }
    usv::sim::test::CheckSummary s;
    (void)usv::sim::test::check_run(scenario, out, &s);
    EXPECT_GT(s.goal_time_s, 0.0);
    EXPECT_GT(ref.goal_time_s, 0.0);
    if (!unlike) {
      EXPECT_LE(std::fabs(s.goal_time_s - ref.goal_time_s), 0.16 + 1e-9)
          << "arrival " << s.goal_time_s << " s against " << ref.goal_time_s << " s";
    }
    double dpos = 0, rms = 0, rms_ref = 0;
    const auto diffs =
        usv::sim::test::compare_alike(out + "/trajectory.csv", ref_out + "/trajectory.csv",
                                      {0.02, 0.1, 2}, &dpos, &rms, &rms_ref);
    if (unlike) {
      // The control: with the variation not known (the WMM's value at the datum instead of
      // the scene's 15 deg) the same bounds must catch the difference.
      EXPECT_FALSE(diffs.empty()) << "steered like " << like_arg << " without the variation";
    } else {
      for (const auto& f : diffs)
        ADD_FAILURE() << scenario_arg << " against " << like_arg << ": " << f;
    }
    std::printf(
        "like %s: arrival %.2f s / %.2f s, xte RMS %.4f m / %.4f m, max same-tick "
        "distance %.4f m, trajectory %s\n",
        like_arg.c_str(), s.goal_time_s, ref.goal_time_s, rms, rms_ref, dpos,
        usv::sim::test::compare_trajectories(out + "/trajectory.csv", ref_out + "/trajectory.csv")
                .empty()
            ? "identical"
            : "not identical");
  }
  usv::sim::test::GoldenRun run;
  run.key = scenario_arg + (board_arg.empty() ? "" : "@" + board_name);
  run.trajectory_hash = usv::sim::test::file_fnv1a64(out + "/trajectory.csv");
  run.candump_hash = usv::sim::test::file_fnv1a64(out + "/candump.log");
  if (USV_GOLDEN_APPLIES && !no_golden) {
    std::printf("golden-line: %s\n", usv::sim::test::golden_line(run).c_str());
    // The golden record also proves determinism: a run that differed from one run to the
    // next could not keep matching a record made by another.
    for (const auto& f : usv::sim::test::compare_golden(USV_GOLDEN_FILE, run)) ADD_FAILURE() << f;
    return;
  }
  // The record is of x86_64 without FMA contraction; elsewhere (another rounding of the
  // same code), and for a run that depends on the build date, at least a second run must
  // give the identical trajectory.
  const std::string out2 = out + "-again";
  ASSERT_EQ(std::system(run_scenario(out2).c_str()), 0);
  for (const auto& f :
       usv::sim::test::compare_trajectories(out + "/trajectory.csv", out2 + "/trajectory.csv")) {
    ADD_FAILURE() << "not deterministic: " << f;
  }
}

}  // namespace

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--golden-only") == 0) {
      golden_only = true;
    } else if (std::strcmp(argv[i], "--no-golden") == 0) {
      no_golden = true;
    } else if ((std::strcmp(argv[i], "--like") == 0 || std::strcmp(argv[i], "--unlike") == 0) &&
               i + 1 < argc) {
      unlike = std::strcmp(argv[i], "--unlike") == 0;
      like_arg = argv[++i];
    } else if (std::strcmp(argv[i], "--seeds") == 0 && i + 1 < argc) {
      if (std::sscanf(argv[++i], "%d-%d", &seed_first, &seed_last) != 2 || seed_first < 0 ||
          seed_last < seed_first) {
        std::fprintf(stderr, "--seeds wants A-B with 0 <= A <= B, got %s\n", argv[i]);
        return 2;
      }
    } else if (scenario_arg.empty()) {
      scenario_arg = argv[i];
    } else {
      board_arg = argv[i];
    }
  }
  return RUN_ALL_TESTS();
}
