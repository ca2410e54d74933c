#pragma once
// Independent checks of a finished usv-sim run: everything is recomputed from the
// output files (trajectory.csv, metrics.json, candump.log) and the scenario's own TOML,
// with code that shares nothing with sim_host's metrics (so a bug there cannot hide).
#include <string>
#include <vector>

namespace usv::sim::test {

struct CheckSummary {
  double min_clearance_m = 1e9;  // centre to edge, over the rows
  double return_time_s = -1.0;   // from when |xte| stays <= 0.5 m after the last obstacle
  double goal_time_s = -1.0;
  double max_abs_rudder_deg = 0.0;
  std::size_t rows = 0;
};

// Returns the list of failed checks (empty = pass). Thresholds (issue 5): no collision,
// min clearance >= 1.0 m with obstacles, back within 0.5 m of the path after the last
// obstacle (and at the end in every scenario), goal reached, rudder within its limit,
// the exact CSV header, metrics.json consistent with the recomputation; fault scenarios:
// heading dropout -> failsafe entered and left (TRACK again), jammed rudder -> alarm.
std::vector<std::string> check_run(const std::string& scenario_path, const std::string& out_dir,
                                   CheckSummary* summary = nullptr);

// Row-by-row equality of two trajectory files (same header, same rows). Returns failures.
std::vector<std::string> compare_trajectories(const std::string& a, const std::string& b);

}  // namespace usv::sim::test
