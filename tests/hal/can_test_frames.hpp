#pragma once
// Test frames shared by the HAL's contract suites: each carries a sequence number in its
// first four data bytes (len >= 4), so a receiver can check order, loss and duplicates
// against what was sent; the brute-force filter reference the suites compare with; and
// the instantiation-name generator the suites share.
#include <cstdint>
#include <string>
#include <vector>

#include "usv/hal/can_filter_set.hpp"
#include "usv/hal/can_frame.hpp"

namespace usv::hal::test {

inline CanFrame make_frame(std::uint32_t id, bool extended, std::uint8_t len, std::uint32_t seq) {
  CanFrame f;
  f.id = id;
  f.extended = extended;
  f.len = len;
  for (std::uint8_t i = 0; i < 8; ++i) {
    f.data[i] =
        i < len ? static_cast<std::uint8_t>((seq >> (8 * (i % 4))) + i * 0x11u) : std::uint8_t{0};
  }
  if (len >= 4) {
    f.data[0] = static_cast<std::uint8_t>(seq);
    f.data[1] = static_cast<std::uint8_t>(seq >> 8);
    f.data[2] = static_cast<std::uint8_t>(seq >> 16);
    f.data[3] = static_cast<std::uint8_t>(seq >> 24);
  }
  return f;
}

inline std::uint32_t seq_of(const CanFrame& f) {
  return static_cast<std::uint32_t>(f.data[0]) | static_cast<std::uint32_t>(f.data[1]) << 8 |
         static_cast<std::uint32_t>(f.data[2]) << 16 | static_cast<std::uint32_t>(f.data[3]) << 24;
}

// Whether filters would let f through, written bit by bit from the rule in words (an empty
// set passes everything; otherwise some filter of the frame's format whose mask bits all
// agree between its id and the frame's id), independently of filter_accepts().
inline bool reference_accepts(const std::vector<CanFilter>& filters, const CanFrame& f) {
  if (filters.empty()) return true;
  for (const CanFilter& flt : filters) {
    if (flt.extended != f.extended) continue;
    bool all_agree = true;
    for (unsigned bit = 0; bit < 32 && all_agree; ++bit) {
      const bool cared = ((flt.mask >> bit) & 1u) != 0;
      const bool want = ((flt.id >> bit) & 1u) != 0;
      const bool have = ((f.id >> bit) & 1u) != 0;
      if (cared && want != have) all_agree = false;
    }
    if (all_agree) return true;
  }
  return false;
}

// Test names say the backend through the instantiation prefix; the type adds nothing.
struct BackendName {
  template <class T>
  static std::string GetName(int) {
    return "backend";
  }
};

}  // namespace usv::hal::test
