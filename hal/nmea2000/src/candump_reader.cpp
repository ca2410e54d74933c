#include "usv/n2k/candump_reader.hpp"

namespace usv::n2k {

CandumpReader::Result CandumpReader::next(CandumpRecord& out) {
  while (std::getline(in_, line_)) {
    ++stats_.lines;
    last_ = parse_candump_line(line_, out);
    if (last_ == CandumpStatus::kOk) {
      ++stats_.frames;
      return Result::kFrame;
    }
    if (last_ == CandumpStatus::kSkip) {
      ++stats_.skipped;
      continue;
    }
    ++stats_.rejected;
    return Result::kRejected;
  }
  return Result::kEnd;
}

}  // namespace usv::n2k
