#include "usv/n2k/candump_reader.hpp"

#include <streambuf>

namespace usv::n2k {

bool CandumpReader::read_line(std::string_view& line, CandumpLineFault& fault) {
  fault = CandumpLineFault::kNone;
  if (in_ == nullptr) {
    if (pos_ >= text_.size()) return false;
    const std::size_t end = text_.find('\n', pos_);
    const std::size_t stop = end == std::string_view::npos ? text_.size() : end;
    line = text_.substr(pos_, stop - pos_);
    pos_ = end == std::string_view::npos ? text_.size() : end + 1;
  } else {
    std::streambuf* sb = in_->rdbuf();
    if (sb == nullptr) return false;
    using traits = std::streambuf::traits_type;
    std::size_t n = 0;
    bool any = false;
    bool too_long = false;
    for (;;) {
      const traits::int_type c = sb->sbumpc();
      if (traits::eq_int_type(c, traits::eof())) {
        in_->setstate(std::ios::eofbit);
        if (!any) return false;
        break;
      }
      any = true;
      const char ch = traits::to_char_type(c);
      if (ch == '\n') break;
      if (n < buf_.size()) {
        buf_[n++] = ch;
      } else {
        too_long = true;  // keep consuming: the rest of the line is part of this one
      }
    }
    line = std::string_view(buf_.data(), n);
    if (too_long) {
      fault = CandumpLineFault::kTooLong;
      return true;
    }
  }
  if (line.size() > kMaxCandumpLogLine) {
    fault = CandumpLineFault::kTooLong;
  } else if (line.find('\0') != std::string_view::npos) {
    fault = CandumpLineFault::kNulByte;
  }
  return true;
}

CandumpReader::Result CandumpReader::next(CandumpRecord& out) {
  std::string_view line;
  CandumpLineFault fault = CandumpLineFault::kNone;
  while (read_line(line, fault)) {
    ++stats_.lines;
    fault_ = fault;
    if (fault != CandumpLineFault::kNone) {
      last_ = CandumpStatus::kBadData;
      ++stats_.rejected;
      return Result::kRejected;
    }
    last_ = parse_candump_line(line, out);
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

const char* CandumpReader::last_reason() const noexcept {
  switch (fault_) {
    case CandumpLineFault::kTooLong:
      return "line-too-long";
    case CandumpLineFault::kNulByte:
      return "nul-byte";
    case CandumpLineFault::kNone:
      break;
  }
  return to_string(last_);
}

}  // namespace usv::n2k
