// Fuzz target: the candump -L line parser (hal/nmea2000/src/candump_log.cpp) and the
// line reader over std::istream (candump_reader.cpp), on arbitrary text.
//
// Promises checked besides memory safety and undefined behaviour:
// - a line that parses formats back and parses again to the same record (timestamp,
//   interface, identifier, kind, length, data);
// - the reader ends, counts every line once (frames + skipped + rejected = lines), never
//   counts more lines than the input has line ends (+1), and every frame it returns
//   survives the same round trip.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <sstream>
#include <string>
#include <string_view>

#include "fuzz_check.hpp"
#include "usv/n2k/candump_log.hpp"
#include "usv/n2k/candump_reader.hpp"

namespace {
using namespace usv::n2k;

void round_trip(const CandumpRecord& r) {
  USV_FUZZ_REQUIRE(r.interface_len <= kMaxInterfaceName);
  USV_FUZZ_REQUIRE(r.interface[r.interface_len] == '\0');
  USV_FUZZ_REQUIRE(usv::hal::frame_is_valid(r.frame));
  USV_FUZZ_REQUIRE(r.frame.timestamp_us == r.timestamp_us);
  char buf[kMaxCandumpLine + 1];
  std::size_t n = 0;
  USV_FUZZ_REQUIRE(format_candump_line(r.frame, r.interface_name(), r.timestamp_us, buf, sizeof buf,
                                       n) == CandumpStatus::kOk);
  USV_FUZZ_REQUIRE(n <= kMaxCandumpLine && buf[n] == '\0');
  CandumpRecord again;
  USV_FUZZ_REQUIRE(parse_candump_line(std::string_view(buf, n), again) == CandumpStatus::kOk);
  USV_FUZZ_REQUIRE(again.timestamp_us == r.timestamp_us);
  USV_FUZZ_REQUIRE(again.interface_name() == r.interface_name());
  USV_FUZZ_REQUIRE(again.frame.id == r.frame.id && again.frame.extended == r.frame.extended &&
                   again.frame.len == r.frame.len);
  USV_FUZZ_REQUIRE(std::memcmp(again.frame.data.data(), r.frame.data.data(), r.frame.len) == 0);
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);

  // The whole input as one line.
  CandumpRecord r;
  if (parse_candump_line(text, r) == CandumpStatus::kOk) round_trip(r);

  // The whole input as a log.
  std::istringstream in{std::string(text)};
  CandumpReader reader(in);
  const std::size_t line_ends =
      static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n'));
  for (;;) {
    const CandumpReader::Result res = reader.next(r);
    const CandumpReaderStats& st = reader.stats();
    USV_FUZZ_REQUIRE(st.frames + st.skipped + st.rejected == st.lines);
    USV_FUZZ_REQUIRE(st.lines <= line_ends + 1);
    if (res == CandumpReader::Result::kEnd) break;
    if (res == CandumpReader::Result::kFrame) {
      round_trip(r);
    } else {
      USV_FUZZ_REQUIRE(reader.last_status() != CandumpStatus::kOk &&
                       reader.last_status() != CandumpStatus::kSkip);
    }
  }
  return 0;
}
