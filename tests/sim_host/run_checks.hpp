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

// Returns the list of failed checks (empty = pass). Thresholds: no collision,
// min clearance >= 1.0 m with obstacles, back within 0.5 m of the path after the last
// obstacle (and at the end in every scenario), goal reached, rudder within its limit,
// the exact CSV header, metrics.json consistent with the recomputation; fault scenarios:
// heading dropout -> failsafe entered and left (TRACK again), jammed rudder -> alarm;
// sensor noise: at most 30 rudder reversals a minute and (outside identification) RMS xte
// over the second half at most 0.3 m; identification: the identified model against the
// plant, and settled after the manoeuvre (second half: no saturated stretch over 2 s, RMS
// xte at most 0.5 m).
std::vector<std::string> check_run(const std::string& scenario_path, const std::string& out_dir,
                                   CheckSummary* summary = nullptr);

// Row-by-row equality of two trajectory files (same header, same rows). Returns failures.
std::vector<std::string> compare_trajectories(const std::string& a, const std::string& b);

// Two runs of one scene that should steer alike (a magnetic compass with a known variation
// against a true one): the RMS of each run's cross-track error (xte_m column) within
// rms_xte_m of each other, the positions of rows of the same tick within position_m, both
// files of equal length within rows_diff rows. The measured differences go to *max_dpos_m,
// *rms_a_m and *rms_b_m when given. Returns failures.
struct Likeness {
  double rms_xte_m = 0.0;
  double position_m = 0.0;
  std::size_t rows_diff = 0;
};
std::vector<std::string> compare_alike(const std::string& a, const std::string& b,
                                       const Likeness& tol, double* max_dpos_m = nullptr,
                                       double* rms_a_m = nullptr, double* rms_b_m = nullptr);

// FNV-1a (64 bit) of a file's bytes, as 16 lower-case hex digits; "" when it cannot be read.
// Not a cryptographic hash: it only has to tell two runs' output files apart.
std::string file_fnv1a64(const std::string& path);

// The golden record of a run: its key (scenario name, plus "@board" for another board
// file) and the hashes of trajectory.csv and candump.log. The bus log holds every frame
// both sides sent, quantised as on the wire, so two runs with the same hashes steered the
// same boat the same way; the trajectory adds the plant's state at print precision.
struct GoldenRun {
  std::string key;
  std::string trajectory_hash;
  std::string candump_hash;
};

// The line of a golden file for `run` ("key trajectory_hash candump_hash").
std::string golden_line(const GoldenRun& run);

// Compares a run's hashes with the entry of the same key in the golden file (lines as
// golden_line writes them; '#' starts a comment). Returns failures: no entry, a hash that
// differs (with the line to record if the change of behaviour is intended).
std::vector<std::string> compare_golden(const std::string& golden_path, const GoldenRun& run);

}  // namespace usv::sim::test
