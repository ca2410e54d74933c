#include "usv/n2k/candump_log.hpp"

namespace usv::n2k {
namespace {

constexpr char kHex[] = "0123456789ABCDEF";

int hex_value(char c) noexcept {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

bool valid_interface_char(char c) noexcept {
  // Linux refuses '/', ':' and whitespace in interface names; '#' and '(' would break
  // this format.
  return c > ' ' && c < 127 && c != '/' && c != ':' && c != '#' && c != '(' && c != ')';
}

bool is_trailing_space(char c) noexcept { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; }

// Appends to a bounded buffer, remembering overflow.
struct Writer {
  char* buf = nullptr;
  std::size_t cap = 0;
  std::size_t n = 0;
  bool overflow = false;
  void put(char c) noexcept {
    if (n + 1 < cap) {
      buf[n++] = c;
    } else {
      overflow = true;
    }
  }
  void hex(std::uint64_t v, int digits) noexcept {
    for (int i = digits - 1; i >= 0; --i) put(kHex[(v >> (4 * i)) & 0xFu]);
  }
  void dec(std::uint64_t v, int min_digits) noexcept {
    char tmp[20];
    int k = 0;
    do {
      tmp[k++] = static_cast<char>('0' + v % 10);
      v /= 10;
    } while (v != 0);
    while (k < min_digits) tmp[k++] = '0';
    while (k > 0) put(tmp[--k]);
  }
};

}  // namespace

CandumpStatus format_candump_line(const hal::CanFrame& frame, std::string_view interface,
                                  std::uint64_t timestamp_us, char* buf, std::size_t capacity,
                                  std::size_t& written) noexcept {
  if (interface.empty() || interface.size() > kMaxInterfaceName) {
    return CandumpStatus::kBadInterface;
  }
  for (char c : interface) {
    if (!valid_interface_char(c)) return CandumpStatus::kBadInterface;
  }
  if (frame.len > 8) return CandumpStatus::kBadFrame;
  if (frame.extended ? frame.id > hal::CanFrame::kExtIdMask
                     : frame.id > hal::CanFrame::kStdIdMask) {
    return CandumpStatus::kBadFrame;
  }
  if (buf == nullptr || capacity == 0) return CandumpStatus::kBufferTooSmall;
  Writer w{buf, capacity};
  w.put('(');
  w.dec(timestamp_us / 1000000u, 1);
  w.put('.');
  w.dec(timestamp_us % 1000000u, 6);
  w.put(')');
  w.put(' ');
  for (char c : interface) w.put(c);
  w.put(' ');
  w.hex(frame.id, frame.extended ? 8 : 3);
  w.put('#');
  for (std::uint8_t i = 0; i < frame.len; ++i) w.hex(frame.data[i], 2);
  if (w.overflow) return CandumpStatus::kBufferTooSmall;
  buf[w.n] = '\0';
  written = w.n;
  return CandumpStatus::kOk;
}

CandumpStatus parse_candump_line(std::string_view line, CandumpRecord& out) noexcept {
  if (line.empty() || line[0] != '(') return CandumpStatus::kSkip;
  std::size_t i = 1;
  const std::size_t n = line.size();

  // (seconds.microseconds)
  std::uint64_t secs = 0;
  std::size_t digits = 0;
  while (i < n && line[i] >= '0' && line[i] <= '9') {
    const auto d = static_cast<std::uint64_t>(line[i] - '0');
    if (secs > (UINT64_MAX - d) / 10u) return CandumpStatus::kBadTimestamp;
    secs = secs * 10u + d;
    ++i;
    ++digits;
  }
  if (digits == 0 || i >= n || line[i] != '.') return CandumpStatus::kBadTimestamp;
  ++i;
  std::uint64_t usecs = 0;
  digits = 0;
  while (i < n && line[i] >= '0' && line[i] <= '9') {
    usecs = usecs * 10u + static_cast<std::uint64_t>(line[i] - '0');
    ++i;
    ++digits;
    if (digits > 6) return CandumpStatus::kBadTimestamp;
  }
  if (digits != 6 || i >= n || line[i] != ')') return CandumpStatus::kBadTimestamp;
  ++i;
  if (secs > (UINT64_MAX - usecs) / 1000000u) return CandumpStatus::kBadTimestamp;
  const std::uint64_t ts = secs * 1000000u + usecs;

  // ' ' interface ' '
  if (i >= n || line[i] != ' ') return CandumpStatus::kBadInterface;
  ++i;
  const std::size_t if_start = i;
  while (i < n && line[i] != ' ') {
    if (!valid_interface_char(line[i])) return CandumpStatus::kBadInterface;
    ++i;
  }
  const std::size_t if_len = i - if_start;
  if (if_len == 0 || if_len > kMaxInterfaceName || i >= n) return CandumpStatus::kBadInterface;
  ++i;

  // id
  const std::size_t id_start = i;
  std::uint32_t id = 0;
  while (i < n && line[i] != '#') {
    const int v = hex_value(line[i]);
    if (v < 0 || i - id_start >= 8) return CandumpStatus::kBadId;
    id = (id << 4) | static_cast<std::uint32_t>(v);
    ++i;
  }
  const std::size_t id_len = i - id_start;
  if (i >= n || (id_len != 3 && id_len != 8)) return CandumpStatus::kBadId;
  const bool extended = id_len == 8;
  if (extended ? id > hal::CanFrame::kExtIdMask : id > hal::CanFrame::kStdIdMask) {
    return CandumpStatus::kBadId;  // includes error frames (CAN_ERR_FLAG set)
  }
  ++i;  // '#'

  if (i < n && line[i] == '#') return CandumpStatus::kCanFd;
  if (i < n && (line[i] == 'R' || line[i] == 'r')) return CandumpStatus::kRemoteFrame;

  hal::CanFrame f;
  f.id = id;
  f.extended = extended;
  std::uint8_t len = 0;
  while (i < n && !is_trailing_space(line[i])) {
    const int hi = hex_value(line[i]);
    if (hi < 0 || i + 1 >= n) return CandumpStatus::kBadData;
    const int lo = hex_value(line[i + 1]);
    if (lo < 0 || len >= 8) return CandumpStatus::kBadData;
    f.data[len++] = static_cast<std::uint8_t>((hi << 4) | lo);
    i += 2;
  }
  while (i < n && is_trailing_space(line[i])) ++i;
  if (i != n) return CandumpStatus::kBadData;
  f.len = len;
  f.timestamp_us = ts;

  out.timestamp_us = ts;
  out.interface.fill('\0');
  for (std::size_t k = 0; k < if_len; ++k) out.interface[k] = line[if_start + k];
  out.interface_len = if_len;
  out.frame = f;
  return CandumpStatus::kOk;
}

}  // namespace usv::n2k
