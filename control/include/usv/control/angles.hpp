#pragma once
// The project's single angle and sign convention (see docs/conventions.md).
//   Local frame: x east, y north, metres.
//   Heading psi: compass, from north, clockwise, rad (as NMEA 2000 sends it).
//   Yaw rate r: positive turning to starboard (clockwise seen from above), rad/s.
//   Rudder delta: positive to starboard, which turns the vessel to starboard (K > 0).
//   Cross-track error e: positive when the vessel is to starboard of the track.
// With these signs the paper's equations (e' = w psi_bar, psi_bar' = r, T r' + r = K delta)
// hold unchanged. The paper's own angles (counter-clockwise from the X axis) are
// converted exactly once, by compass_from_paper_rad(), when a scenario is translated.
#include <cmath>

namespace usv::control {

inline constexpr double kPi = 3.14159265358979323846;

template <typename S>
[[nodiscard]] constexpr S deg_to_rad(S deg) noexcept {
  return deg * static_cast<S>(kPi / 180.0);
}
template <typename S>
[[nodiscard]] constexpr S rad_to_deg(S rad) noexcept {
  return rad * static_cast<S>(180.0 / kPi);
}

// std::fmod(a, 2 pi) (2 pi rounded to S), the same bits for every input, without the call
// for the angles met in practice: for |a| < 2 pi fmod returns a itself, and for
// 2 pi <= |a| < 4 pi it returns +-(|a| - 2 pi) (the sign of a, also for a zero result),
// which the subtraction gives exactly (its operands are within a factor of two of each
// other: Sterbenz's lemma). Elsewhere, and for NaN and infinities, std::fmod. Cost: two
// compares, or one fmod.
template <typename S>
[[nodiscard]] S fmod_two_pi(S a) noexcept {
  const S two_pi = static_cast<S>(2.0 * kPi);
  const S m = std::fabs(a);
  if (m < two_pi) return a;
  if (m < two_pi + two_pi) {
    const S r = m - two_pi;  // for a = -2 pi, -0 as fmod's (the sign of a)
    return a > S(0) ? r : -r;
  }
  return std::fmod(a, two_pi);
}

// Wrap to (-pi, pi]. Cost: a few compares (one fmod beyond 3 pi). Finite input gives
// finite output; NaN stays NaN.
template <typename S>
[[nodiscard]] S wrap_pi(S a) noexcept {
  const S two_pi = static_cast<S>(2.0 * kPi);
  S w = fmod_two_pi(a + static_cast<S>(kPi));
  if (w <= S(0)) w += two_pi;
  return w - static_cast<S>(kPi);
}

// Wrap to [0, 2 pi): compass headings on the bus. Cost as wrap_pi.
template <typename S>
[[nodiscard]] S wrap_two_pi(S a) noexcept {
  const S two_pi = static_cast<S>(2.0 * kPi);
  S w = fmod_two_pi(a);
  if (w < S(0)) w += two_pi;
  if (w >= two_pi) w -= two_pi;
  return w;
}

// The paper measures angles counter-clockwise from the X (east) axis.
template <typename S>
[[nodiscard]] S compass_from_paper_rad(S paper_rad) noexcept {
  return wrap_two_pi(static_cast<S>(kPi / 2.0) - paper_rad);
}

// Unit velocity direction of a compass heading in the local (east, north) frame.
template <typename S>
[[nodiscard]] S east_component(S heading_rad) noexcept {
  return std::sin(heading_rad);
}
template <typename S>
[[nodiscard]] S north_component(S heading_rad) noexcept {
  return std::cos(heading_rad);
}

}  // namespace usv::control
