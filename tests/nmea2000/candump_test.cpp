// candump -L lines: can-utils' documented example, round trips of random frames (11- and
// 29-bit, 0-8 bytes), malformed lines with their specific status, and the istream reader.
#include <gtest/gtest.h>

#include <cstdio>
#include <random>
#include <sstream>
#include <string>

#include "alloc_counter.hpp"
#include "usv/n2k/candump_log.hpp"
#include "usv/n2k/candump_reader.hpp"
#include "usv/n2k/messages.hpp"

namespace usv::n2k {
namespace {

TEST(Candump, ExampleLineParses) {
  CandumpRecord r;
  ASSERT_EQ(parse_candump_line("(1700000000.010000) can0 09F11223#01AE1EFF7FFF7FFD", r),
            CandumpStatus::kOk);
  EXPECT_EQ(r.timestamp_us, 1700000000010000ull);
  EXPECT_EQ(r.interface_name(), "can0");
  EXPECT_EQ(r.frame.id, 0x09F11223u);
  EXPECT_TRUE(r.frame.extended);
  EXPECT_EQ(r.frame.len, 8);
  const std::uint8_t want[] = {0x01, 0xAE, 0x1E, 0xFF, 0x7F, 0xFF, 0x7F, 0xFD};
  for (int i = 0; i < 8; ++i) EXPECT_EQ(r.frame.data[static_cast<std::size_t>(i)], want[i]);
  EXPECT_EQ(r.frame.timestamp_us, r.timestamp_us);
  // And it is the golden 127250 frame.
  VesselHeading h;
  DecodeDiagnostics d;
  ASSERT_EQ(decode(r.frame, h, d), DecodeStatus::kOk);
  EXPECT_EQ(h.heading_rad, 0.7854);
}

TEST(Candump, ExampleLineFormats) {
  hal::CanFrame f;
  f.id = 0x09F11223;
  f.len = 8;
  f.data = {0x01, 0xAE, 0x1E, 0xFF, 0x7F, 0xFF, 0x7F, 0xFD};
  char buf[kMaxCandumpLine + 1];
  std::size_t n = 0;
  ASSERT_EQ(format_candump_line(f, "can0", 1700000000010000ull, buf, sizeof buf, n),
            CandumpStatus::kOk);
  EXPECT_EQ(std::string(buf, n), "(1700000000.010000) can0 09F11223#01AE1EFF7FFF7FFD");
  EXPECT_EQ(std::string(buf), std::string(buf, n));
}

TEST(Candump, ShortIdsZeroBytesAndZeroTime) {
  hal::CanFrame f;
  f.id = 0x123;
  f.extended = false;
  f.len = 0;
  char buf[kMaxCandumpLine + 1];
  std::size_t n = 0;
  ASSERT_EQ(format_candump_line(f, "vcan0", 0, buf, sizeof buf, n), CandumpStatus::kOk);
  EXPECT_STREQ(buf, "(0.000000) vcan0 123#");
  CandumpRecord r;
  ASSERT_EQ(parse_candump_line(buf, r), CandumpStatus::kOk);
  EXPECT_FALSE(r.frame.extended);
  EXPECT_EQ(r.frame.id, 0x123u);
  EXPECT_EQ(r.frame.len, 0);
}

// Random frames -> line -> frame, compared to a line written independently with
// snprintf in candump's own format ("(%010lu.%06lu) %*s %08X#%02X...").
TEST(Candump, RandomRoundTripMatchesSnprintf) {
  std::mt19937_64 rng(99);
  const char* ifaces[] = {"can0", "vcan1", "slcan0", "a", "abcdefghijklmno"};
  for (int i = 0; i < 5000; ++i) {
    hal::CanFrame f;
    f.extended = rng() % 2 == 0;
    f.id = static_cast<std::uint32_t>(rng()) & (f.extended ? 0x1FFFFFFFu : 0x7FFu);
    f.len = static_cast<std::uint8_t>(rng() % 9);
    for (std::size_t b = 0; b < f.len; ++b) f.data[b] = static_cast<std::uint8_t>(rng());
    const std::uint64_t ts = rng() % 4000000000000000ull;
    const char* iface = ifaces[rng() % 5];
    char buf[kMaxCandumpLine + 1];
    std::size_t n = 0;
    ASSERT_EQ(format_candump_line(f, iface, ts, buf, sizeof buf, n), CandumpStatus::kOk);
    char ref[128];
    int k = std::snprintf(ref, sizeof ref, "(%llu.%06llu) %s ",
                          static_cast<unsigned long long>(ts / 1000000),
                          static_cast<unsigned long long>(ts % 1000000), iface);
    k += f.extended
             ? std::snprintf(ref + k, sizeof ref - static_cast<std::size_t>(k), "%08X#", f.id)
             : std::snprintf(ref + k, sizeof ref - static_cast<std::size_t>(k), "%03X#", f.id);
    for (std::size_t b = 0; b < f.len; ++b) {
      k += std::snprintf(ref + k, sizeof ref - static_cast<std::size_t>(k), "%02X", f.data[b]);
    }
    ASSERT_STREQ(buf, ref);
    CandumpRecord r;
    std::string line(buf);
    if (i % 3 == 0) line += "\r\n";  // files written on other systems
    ASSERT_EQ(parse_candump_line(line, r), CandumpStatus::kOk) << line;
    ASSERT_EQ(r.timestamp_us, ts);
    ASSERT_EQ(r.interface_name(), iface);
    ASSERT_EQ(r.frame.id, f.id);
    ASSERT_EQ(r.frame.extended, f.extended);
    ASSERT_EQ(r.frame.len, f.len);
    for (std::size_t b = 0; b < f.len; ++b) ASSERT_EQ(r.frame.data[b], f.data[b]);
  }
}

TEST(Candump, LowercaseHexAccepted) {
  CandumpRecord r;
  ASSERT_EQ(parse_candump_line("(1.000001) can0 09f11223#01ae", r), CandumpStatus::kOk);
  EXPECT_EQ(r.frame.id, 0x09F11223u);
  EXPECT_EQ(r.frame.data[1], 0xAE);
  EXPECT_EQ(r.timestamp_us, 1000001u);
}

TEST(Candump, MalformedLines) {
  struct Case {
    const char* line;
    CandumpStatus want;
  };
  const Case cases[] = {
      {"", CandumpStatus::kSkip},
      {"# comment", CandumpStatus::kSkip},
      {" (1.000000) can0 123#00", CandumpStatus::kSkip},
      {"can0  123   [1]  00", CandumpStatus::kSkip},  // candump's default format
      {"(1.00000) can0 123#00", CandumpStatus::kBadTimestamp},
      {"(1.0000000) can0 123#00", CandumpStatus::kBadTimestamp},
      {"(.000000) can0 123#00", CandumpStatus::kBadTimestamp},
      {"(1,000000) can0 123#00", CandumpStatus::kBadTimestamp},
      {"(1.000000 can0 123#00", CandumpStatus::kBadTimestamp},
      {"(99999999999999999999.000000) can0 123#00", CandumpStatus::kBadTimestamp},
      {"(18446744073709.551616) can0 123#00", CandumpStatus::kBadTimestamp},
      {"(1.000000)can0 123#00", CandumpStatus::kBadInterface},
      {"(1.000000)  123#00", CandumpStatus::kBadInterface},
      {"(1.000000) can0", CandumpStatus::kBadInterface},
      {"(1.000000) abcdefghijklmnop 123#00", CandumpStatus::kBadInterface},
      {"(1.000000) can0 12#00", CandumpStatus::kBadId},
      {"(1.000000) can0 1234#00", CandumpStatus::kBadId},
      {"(1.000000) can0 123456789#00", CandumpStatus::kBadId},
      {"(1.000000) can0 800#00", CandumpStatus::kBadId},
      {"(1.000000) can0 20000004#0000000000000000", CandumpStatus::kBadId},  // error frame
      {"(1.000000) can0 12G#00", CandumpStatus::kBadId},
      {"(1.000000) can0 123", CandumpStatus::kBadId},
      {"(1.000000) can0 123#R", CandumpStatus::kRemoteFrame},
      {"(1.000000) can0 09F11223#R8", CandumpStatus::kRemoteFrame},
      {"(1.000000) can0 123##1001122", CandumpStatus::kCanFd},
      {"(1.000000) can0 123#0", CandumpStatus::kBadData},
      {"(1.000000) can0 123#0G", CandumpStatus::kBadData},
      {"(1.000000) can0 123#001122334455667788", CandumpStatus::kBadData},
      {"(1.000000) can0 123#00 11", CandumpStatus::kBadData},
      {"(1.000000) can0 123#00.11", CandumpStatus::kBadData},
      {"(1.000000) can0 123#00 T", CandumpStatus::kBadData},
  };
  for (const auto& c : cases) {
    CandumpRecord r;
    EXPECT_EQ(parse_candump_line(c.line, r), c.want)
        << "'" << c.line << "' -> " << to_string(parse_candump_line(c.line, r));
  }
}

TEST(Candump, FormatRefusals) {
  hal::CanFrame f;
  f.id = 0x09F11223;
  f.len = 8;
  char buf[kMaxCandumpLine + 1];
  std::size_t n = 0;
  EXPECT_EQ(format_candump_line(f, "can0", 0, buf, 10, n), CandumpStatus::kBufferTooSmall);
  EXPECT_EQ(format_candump_line(f, "", 0, buf, sizeof buf, n), CandumpStatus::kBadInterface);
  EXPECT_EQ(format_candump_line(f, "has space", 0, buf, sizeof buf, n),
            CandumpStatus::kBadInterface);
  EXPECT_EQ(format_candump_line(f, "abcdefghijklmnop", 0, buf, sizeof buf, n),
            CandumpStatus::kBadInterface);
  f.len = 9;
  EXPECT_EQ(format_candump_line(f, "can0", 0, buf, sizeof buf, n), CandumpStatus::kBadFrame);
  f.len = 8;
  f.extended = false;
  EXPECT_EQ(format_candump_line(f, "can0", 0, buf, sizeof buf, n), CandumpStatus::kBadFrame);
  // The longest line fits in kMaxCandumpLine + 1 exactly.
  f.extended = true;
  f.id = 0x1FFFFFFF;
  ASSERT_EQ(format_candump_line(f, "abcdefghijklmno", UINT64_MAX, buf, sizeof buf, n),
            CandumpStatus::kOk);
  EXPECT_EQ(n, kMaxCandumpLine);
  EXPECT_EQ(format_candump_line(f, "abcdefghijklmno", UINT64_MAX, buf, sizeof buf - 1, n),
            CandumpStatus::kBufferTooSmall);
}

TEST(Candump, CoreFunctionsDoNotAllocate) {
  hal::CanFrame f;
  f.id = 0x09F11223;
  f.len = 8;
  char buf[kMaxCandumpLine + 1];
  std::size_t n = 0;
  CandumpRecord r;
  usv::test::AllocScope scope;
  for (int i = 0; i < 1000; ++i) {
    ASSERT_EQ(format_candump_line(f, "can0", static_cast<std::uint64_t>(i), buf, sizeof buf, n),
              CandumpStatus::kOk);
    ASSERT_EQ(parse_candump_line(std::string_view(buf, n), r), CandumpStatus::kOk);
  }
  EXPECT_EQ(scope.allocations(), 0u);
}

TEST(CandumpReader, SkipsRejectsAndReads) {
  std::istringstream in(
      "# recorded by candump -L\n"
      "(1700000000.010000) can0 09F11223#01AE1EFF7FFF7FFD\n"
      "\n"
      "(1700000000.020000) can0 123#R\n"
      "(1700000000.030000) can0 09F11323#01006A1800FFFFFF\r\n");
  CandumpReader reader(in);
  CandumpRecord r;
  ASSERT_EQ(reader.next(r), CandumpReader::Result::kFrame);
  EXPECT_EQ(r.frame.id, 0x09F11223u);
  EXPECT_EQ(reader.line_number(), 2u);
  ASSERT_EQ(reader.next(r), CandumpReader::Result::kRejected);
  EXPECT_EQ(reader.last_status(), CandumpStatus::kRemoteFrame);
  EXPECT_EQ(reader.line_number(), 4u);
  ASSERT_EQ(reader.next(r), CandumpReader::Result::kFrame);
  EXPECT_EQ(r.timestamp_us, 1700000000030000ull);
  ASSERT_EQ(reader.next(r), CandumpReader::Result::kEnd);
  EXPECT_EQ(reader.stats().frames, 2u);
  EXPECT_EQ(reader.stats().skipped, 2u);
  EXPECT_EQ(reader.stats().rejected, 1u);
}

// Lines of any length are read whole, from a stream and from text in memory alike: a
// line over the limit or holding a NUL is one rejected line, never partly parsed.
TEST(CandumpReader, LongLinesAndNulBytesAreOneBadLineEach) {
  const std::string frame = "(1.000000) can0 09F11223#01AE1EFF7FFF7FFD";
  std::string text = frame + "\n";
  text += "#" + std::string(600, 'y') + frame + "\n";                          // 2: comment
  text += std::string(kMaxCandumpLogLine + 1, '#') + frame + "\n";             // 3: too long
  text += frame + std::string(kMaxCandumpLogLine - frame.size(), ' ') + "\n";  // 4: at limit
  text += std::string("(2.000000) can0 09F11223#01") + '\0' + "AE\n";          // 5: NUL
  text += frame;                                                               // 6: no '\n'
  for (int from_stream = 0; from_stream < 2; ++from_stream) {
    std::istringstream in(text);
    CandumpReader by_stream(in);
    CandumpReader by_text{std::string_view(text)};
    CandumpReader& reader = from_stream != 0 ? by_stream : by_text;
    CandumpRecord r;
    ASSERT_EQ(reader.next(r), CandumpReader::Result::kFrame);
    EXPECT_EQ(reader.line_number(), 1u);
    ASSERT_EQ(reader.next(r), CandumpReader::Result::kRejected);
    EXPECT_EQ(reader.line_number(), 3u);
    EXPECT_EQ(reader.last_fault(), CandumpLineFault::kTooLong);
    EXPECT_STREQ(reader.last_reason(), "line-too-long");
    ASSERT_EQ(reader.next(r), CandumpReader::Result::kFrame);
    EXPECT_EQ(reader.line_number(), 4u);
    ASSERT_EQ(reader.next(r), CandumpReader::Result::kRejected);
    EXPECT_EQ(reader.line_number(), 5u);
    EXPECT_STREQ(reader.last_reason(), "nul-byte");
    ASSERT_EQ(reader.next(r), CandumpReader::Result::kFrame);
    EXPECT_EQ(reader.line_number(), 6u);
    EXPECT_EQ(reader.last_fault(), CandumpLineFault::kNone);
    ASSERT_EQ(reader.next(r), CandumpReader::Result::kEnd);
    EXPECT_EQ(reader.stats().frames, 3u);
    EXPECT_EQ(reader.stats().skipped, 1u);
    EXPECT_EQ(reader.stats().rejected, 2u);
  }
}

}  // namespace
}  // namespace usv::n2k
