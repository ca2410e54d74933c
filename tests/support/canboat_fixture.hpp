// The canboat fixtures of tests/data/real-n2k (canboat-decoded.txt, canboat-ais-decoded.txt,
// canboat-product-decoded.txt, made by tools/canboat_json_to_fixture.py): an independent
// decoder's reading of the real recordings, one message a line,
//   <recording> <candump line> <pgn> <source> Key=value ...
// with '-' for a field canboat shows as not available and strings percent-encoded. Read
// here once for every test that compares with them; the reader shares nothing with the
// project's own decoders.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace usv::test {

struct CanboatMessage {
  std::string recording;
  std::uint64_t line = 0;  // candump line of the frame (of a fast packet: of its last frame)
  std::uint32_t pgn = 0;
  unsigned source = 0;
  std::map<std::string, std::string> fields;  // as canboat printed them; "-" = not available

  // The field is in the line and not "-".
  [[nodiscard]] bool given(const std::string& key) const;
  // The field's text, percent-decoded; empty when not available. A key the line does not
  // have throws std::out_of_range (a test error: the fixture's columns are fixed).
  [[nodiscard]] std::string text(const std::string& key) const;
};

// Every message of a fixture file, in file order; empty when the file cannot be read (the
// callers assert a non-empty fixture, so a missing decompressed file fails loudly).
[[nodiscard]] std::vector<CanboatMessage> read_canboat_fixture(const std::string& path);

// The messages keyed by (recording, candump line).
using CanboatByLine = std::map<std::pair<std::string, std::uint64_t>, CanboatMessage>;
[[nodiscard]] CanboatByLine canboat_by_line(std::vector<CanboatMessage> messages);

// The fixture's percent-encoding undone ("%" alone is the empty string).
[[nodiscard]] std::string canboat_unpercent(const std::string& s);

}  // namespace usv::test
