#pragma once
// The scalar type of control/: double by default, float when USV_SCALAR_FLOAT is defined
// (the float preset and the Cortex-M4F build). Every control/ type is built from it.
#include <Eigen/Core>
#include <cstdint>
#include <cstring>
#include <type_traits>

namespace usv::control {

#if defined(USV_SCALAR_FLOAT)
using Scalar = float;
#else
using Scalar = double;
#endif

// Number of model states: x = [r, psi_bar, e, U_sum].
inline constexpr int kNx = 4;
// Number of tracked outputs per prediction step (r, psi_bar and e or e - U_sum).
inline constexpr int kNy = 3;

using StateVec = Eigen::Matrix<Scalar, kNx, 1>;
using Mat4 = Eigen::Matrix<Scalar, kNx, kNx>;
using Vec4 = Eigen::Matrix<Scalar, kNx, 1>;
using Row4 = Eigen::Matrix<Scalar, 1, kNx>;

// True when the build uses float (tests pick their tolerances from this).
inline constexpr bool kScalarIsFloat = sizeof(Scalar) == sizeof(float);

// Bit-for-bit equality of two floating-point values, for caches that keep a result for the
// very argument it came from and for tests of changes meant to keep every result as it was
// (-0 and +0 differ; a NaN equals the same NaN, where == would fail it). Cost: two copies and
// an integer compare. Cannot fail.
template <typename T>
[[nodiscard]] inline bool same_bits(T a, T b) noexcept {
  static_assert(std::is_floating_point_v<T>, "a float or a double");
  using Bits = std::conditional_t<sizeof(T) == 8, std::uint64_t, std::uint32_t>;
  static_assert(sizeof(Bits) == sizeof(T), "a float or a double");
  Bits ua = 0;
  Bits ub = 0;
  std::memcpy(&ua, &a, sizeof a);
  std::memcpy(&ub, &b, sizeof b);
  return ua == ub;
}

}  // namespace usv::control
