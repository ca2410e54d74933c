#pragma once
// Line reader for candump -L logs, over std::istream or over text already in memory
// (replay, tests, tools). Start-up and host tools only, not a firmware tick; target
// usv_nmea2000_io. Every line is read whole, whatever its length: a line of more than
// kMaxCandumpLogLine bytes, or one holding a NUL byte, is consumed to its end and
// rejected as one bad line, so no part of it is ever parsed as a frame and the line
// numbers stay those of the file.
#include <array>
#include <cstddef>
#include <cstdint>
#include <istream>
#include <string_view>

#include "usv/n2k/candump_log.hpp"

namespace usv::n2k {

// Longest line accepted, in bytes, without its '\n'. A frame line is at most
// kMaxCandumpLine (57) characters plus trailing blanks; comments may be longer, and up
// to this they are skipped as comments.
inline constexpr std::size_t kMaxCandumpLogLine = 4096;

// Why a line was refused before it could be parsed.
enum class CandumpLineFault : std::uint8_t {
  kNone,
  kTooLong,  // more than kMaxCandumpLogLine bytes
  kNulByte,  // a NUL byte: text tools would cut the line there
};

// Counters only grow.
struct CandumpReaderStats {
  std::uint64_t lines = 0;
  std::uint64_t frames = 0;
  std::uint64_t skipped = 0;   // kSkip lines (comments, blank lines)
  std::uint64_t rejected = 0;  // malformed, too long, with a NUL; remote / FD / error frames
};

class CandumpReader {
 public:
  // Reads from `in` (which must outlive the reader).
  explicit CandumpReader(std::istream& in) : in_(&in) {}
  // Reads from `text` (which must outlive the reader); no copy.
  explicit CandumpReader(std::string_view text) : text_(text) {}

  enum class Result : std::uint8_t { kFrame, kRejected, kEnd };

  // Reads lines until a frame (kFrame, `out` filled), a line that is refused
  // (kRejected: `last_reason()` says why, `line_number()` where), or the end of input
  // (kEnd). Skip lines are consumed silently (counted). A last line without '\n' counts.
  // Cost: O(line length) per line; no heap.
  [[nodiscard]] Result next(CandumpRecord& out);

  // The parser's verdict on the last line; kBadData for a line refused before parsing
  // (see last_fault()).
  [[nodiscard]] CandumpStatus last_status() const noexcept { return last_; }
  [[nodiscard]] CandumpLineFault last_fault() const noexcept { return fault_; }
  // "line-too-long", "nul-byte", else to_string(last_status()).
  [[nodiscard]] const char* last_reason() const noexcept;
  [[nodiscard]] std::uint64_t line_number() const noexcept { return stats_.lines; }
  [[nodiscard]] const CandumpReaderStats& stats() const noexcept { return stats_; }

 private:
  // The next line without its '\n' (false at the end of input). A line too long for the
  // buffer is consumed whole and comes back truncated with kTooLong.
  bool read_line(std::string_view& line, CandumpLineFault& fault);

  std::istream* in_ = nullptr;
  std::string_view text_;
  std::size_t pos_ = 0;  // in text_
  std::array<char, kMaxCandumpLogLine> buf_{};
  CandumpStatus last_ = CandumpStatus::kOk;
  CandumpLineFault fault_ = CandumpLineFault::kNone;
  CandumpReaderStats stats_{};
};

}  // namespace usv::n2k
