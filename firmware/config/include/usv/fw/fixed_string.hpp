#pragma once
// Fixed-capacity, NUL-terminated string for configuration values (interface names, paths,
// board and mission names). The firmware holds its configuration for the whole run, so
// these live inline in the config structs instead of on the heap.
#include <array>
#include <cstddef>
#include <string_view>

namespace usv::fw {

template <std::size_t N>
class FixedString {
  static_assert(N >= 2, "room for at least one character and the terminator");

 public:
  // Longest string that fits (one byte is kept for the terminator).
  static constexpr std::size_t kCapacity = N - 1;

  FixedString() noexcept = default;

  // Copies s. O(len). Fails (returns false, content unchanged) when s is longer than
  // kCapacity or contains a NUL byte, so a value is never silently truncated.
  [[nodiscard]] bool assign(std::string_view s) noexcept {
    if (s.size() > kCapacity || s.find('\0') != std::string_view::npos) return false;
    for (std::size_t i = 0; i < s.size(); ++i) buf_[i] = s[i];
    buf_[s.size()] = '\0';
    len_ = s.size();
    return true;
  }

  // O(1), cannot fail.
  [[nodiscard]] const char* c_str() const noexcept { return buf_.data(); }
  [[nodiscard]] std::string_view view() const noexcept { return {buf_.data(), len_}; }
  [[nodiscard]] std::size_t size() const noexcept { return len_; }
  [[nodiscard]] bool empty() const noexcept { return len_ == 0; }

 private:
  std::array<char, N> buf_{};
  std::size_t len_ = 0;
};

}  // namespace usv::fw
