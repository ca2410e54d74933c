#pragma once
// Exact comparison of two floating-point results: the same bit pattern, so -0 differs from
// +0 and a NaN equals the same NaN. For tests of changes meant to keep every result as it
// was, where == would pass a sign of zero flipped and fail every NaN.
#include <cstdint>
#include <cstring>
#include <type_traits>

namespace usv::test {

template <typename T>
[[nodiscard]] bool same_bits(const T& a, const T& b) {
  static_assert(std::is_floating_point_v<T>, "a float or a double");
  using Bits = std::conditional_t<sizeof(T) == 8, std::uint64_t, std::uint32_t>;
  static_assert(sizeof(Bits) == sizeof(T), "a float or a double");
  Bits ua = 0;
  Bits ub = 0;
  std::memcpy(&ua, &a, sizeof a);
  std::memcpy(&ub, &b, sizeof b);
  return ua == ub;
}

}  // namespace usv::test
