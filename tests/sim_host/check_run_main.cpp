// usv_sim_check_run SCENARIO.toml OUTDIR [--same-as OTHER_OUTDIR]
// The independent checks of run_checks.cpp on a finished run (used by the
// host-in-the-loop test inside the vcan guest). Exit 0 = every check passed.
#include <cstdio>
#include <cstring>
#include <string>

#include "run_checks.hpp"

int main(int argc, char** argv) {
  if (argc != 3 && !(argc == 5 && std::strcmp(argv[3], "--same-as") == 0)) {
    std::fprintf(stderr, "usage: %s SCENARIO.toml OUTDIR [--same-as OTHER_OUTDIR]\n", argv[0]);
    return 2;
  }
  usv::sim::test::CheckSummary s;
  auto fails = usv::sim::test::check_run(argv[1], argv[2], &s);
  if (argc == 5) {
    for (auto& f : usv::sim::test::compare_trajectories(std::string(argv[2]) + "/trajectory.csv",
                                                        std::string(argv[4]) + "/trajectory.csv")) {
      fails.push_back("trajectory differs from " + std::string(argv[4]) + ": " + f);
    }
  }
  for (const auto& f : fails) std::fprintf(stderr, "FAIL %s: %s\n", argv[2], f.c_str());
  std::printf("%s: %s rows=%zu min_clearance=%.2f m back_on_path_at=%.1f s goal_at=%.1f s\n",
              argv[2], fails.empty() ? "PASS" : "FAIL", s.rows, s.min_clearance_m, s.return_time_s,
              s.goal_time_s);
  return fails.empty() ? 0 : 1;
}
