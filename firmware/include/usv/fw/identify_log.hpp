#pragma once
// Offline identification of the first-order Nomoto model (control/identify.hpp) from a
// candump -L recording: rate of turn (127251, or differences of 127250 heading when a log
// has no 127251), rudder position feedback (127245), speed (129026 SOG, else 128259 speed
// through water). The signals are resampled onto a fixed period by linear interpolation
// (no sample across a gap longer than max_gap_s), cut into segments of steady speed, and
// the longest segment is fitted. A host tool for `usv-autopilot --identify LOG`: it reads
// a whole file into memory (allocates), never runs in the tick.
#include <cstdint>
#include <cstdio>
#include <istream>
#include <string>

#include "usv/control/identify.hpp"

namespace usv::fw {

struct IdentifyLogSettings {
  double period_s = 0.1;            // resampling period (also the fit's h)
  double max_gap_s = 1.0;           // a signal older than this on both sides is a hole
  double min_speed_mps = 0.5;       // below it the hull does not steer like a Nomoto model
  double speed_band_mps = 0.3;      // a segment's speed stays within +- this of its start
  bool require_speed = true;        // false: fit a log without speed (speed reported as 0)
  control::IdentifySettings fit{};  // fit.period_s is overwritten with period_s
};

enum class IdentifyLogStatus : std::uint8_t {
  kOk,
  kNoRate,      // neither 127251 nor 127250 in the log
  kNoRudder,    // no 127245 with a rudder position
  kNoSpeed,     // no 129026 SOG and no 128259 (and require_speed)
  kTooSlow,     // no sample above min_speed_mps with all signals present
  kFitRefused,  // the fit's status says why (not excited, unstable, poor, ...)
};

struct IdentifyLogResult {
  IdentifyLogStatus status = IdentifyLogStatus::kNoRate;
  control::NomotoFit fit{};      // of the segment fitted (or the longest one)
  double speed_mps = 0.0;        // mean speed over that segment (0 without speed)
  double segment_start_s = 0.0;  // from the first frame of the log
  double segment_end_s = 0.0;
  int segments = 0;                // segments of steady speed found
  bool rate_from_heading = false;  // no 127251: rate from heading differences
  std::uint64_t lines = 0, frames = 0, bad_lines = 0, decode_errors = 0;
  std::string message;  // one line, the result or the reason
};

// Cost: O(lines) to read, O(duration / period_s) to resample and fit; memory O(frames).
// Never throws for bad input: malformed lines and frames are counted and skipped.
[[nodiscard]] IdentifyLogResult identify_from_candump(std::istream& in,
                                                      const IdentifyLogSettings& s);

// The result as a board file `[vessel]` table (K, T at the measured speed, speed_mps =
// that speed), with the offset, residual and confidence as comments. Only for kOk.
[[nodiscard]] std::string vessel_table(const IdentifyLogResult& r);

// `usv-autopilot --identify LOG`: identifies from the file at `path` with the default
// settings; on success writes the `[vessel]` table to `out` and returns 0; on a refusal
// writes `usv-autopilot: identify: <reason>` to `err` and returns 1; an unreadable file:
// the message and 2. Cost: that of identify_from_candump().
[[nodiscard]] int identify_main(const char* path, std::FILE* out, std::FILE* err);

}  // namespace usv::fw
