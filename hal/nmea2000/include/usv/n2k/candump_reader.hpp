#pragma once
// Line reader for candump -L logs over std::istream (replay, tests, tools). Uses a
// std::string line buffer, so it allocates: meant for start-up and host tools, not for a
// firmware tick. Target usv_nmea2000_io.
#include <cstddef>
#include <cstdint>
#include <istream>
#include <string>

#include "usv/n2k/candump_log.hpp"

namespace usv::n2k {

// Counters only grow.
struct CandumpReaderStats {
  std::uint64_t lines = 0;
  std::uint64_t frames = 0;
  std::uint64_t skipped = 0;   // kSkip lines (comments, blank lines)
  std::uint64_t rejected = 0;  // malformed lines, remote / FD / error frames
};

class CandumpReader {
 public:
  explicit CandumpReader(std::istream& in) : in_(in) {}

  enum class Result : std::uint8_t { kFrame, kRejected, kEnd };

  // Reads lines until a frame (kFrame, `out` filled), a line that is malformed
  // (kRejected: `last_status()` says why, `line_number()` where), or the end of input
  // (kEnd). Skip lines are consumed silently (counted). Cost: O(line length) per line,
  // may allocate when a line is longer than any before.
  [[nodiscard]] Result next(CandumpRecord& out);

  [[nodiscard]] CandumpStatus last_status() const noexcept { return last_; }
  [[nodiscard]] std::uint64_t line_number() const noexcept { return stats_.lines; }
  [[nodiscard]] const CandumpReaderStats& stats() const noexcept { return stats_; }

 private:
  std::istream& in_;
  std::string line_;
  CandumpStatus last_ = CandumpStatus::kOk;
  CandumpReaderStats stats_{};
};

}  // namespace usv::n2k
