#pragma once
// Plausibility gates of the navigation estimate: a sensor sample the boat cannot have
// produced is refused before it reaches the estimate, so one bad fix or heading never ends
// a mission or turns the boat.
// - A fix farther from the last accepted one than the boat can go in the time between
//   them (the larger of kMaxSpeed_mps and 1.5 x the speed over ground), plus a GNSS error
//   margin (kPositionMargin_m + 6 sigma of the board's position noise), is refused.
// - A heading that moved from the last accepted one by more than the boat's maximum turn
//   rate allows in the time between them, plus a margin (kHeadingMargin_deg + 6 sigma of
//   the board's heading noise), is refused. The heading is compared as the compass sent it
//   (before the variation is added), so a variation that appears or changes is no step.
// - A rate of turn beyond the maximum turn rate plus 6 sigma of the rate noise is refused.
// The maximum turn rate is twice the Nomoto model's steady rate at full rudder
// (2 K delta_max: the model's own limit with room for waves and model error), at least
// kMinTurnRate_degps.
// A persistent offset (a GNSS or compass source switch, a sensor re-mounted) is not a
// glitch: refused samples that agree with each other (each within the gate of the previous
// refused one) for kReinitAfter_s are accepted as a re-initialisation of the gate. An
// accepted sample in between ends that run: a value that flips back and forth never
// re-initialises.
//
//   ContinuityGate g;
//   switch (g.check(a, b, rx_us, bound_per_s, margin, reinit_after_us, metric)) { ... }
//
// Cost: O(1) per sample, no heap, nothing fails (the verdict is the result).
#include <cstdint>

#include "usv/fw/board_config.hpp"

namespace usv::fw {

enum class GateVerdict : std::uint8_t {
  kAccepted,       // plausible: stored
  kRejected,       // implausible: refused and counted
  kReinitialised,  // a persistent offset, accepted as a new start of the gate
};

// The stated limits, and the ones the board's vessel model and sensor noise give.
struct PlausibilityLimits {
  static constexpr double kMaxSpeed_mps = 15.0;       // ~30 kn: faster than any small USV
  static constexpr double kPositionMargin_m = 20.0;   // GNSS error and multipath jumps
  static constexpr double kHeadingMargin_deg = 5.0;   // compass error on top of its noise
  static constexpr double kMinTurnRate_degps = 10.0;  // floor of the maximum turn rate
  static constexpr double kRateMargin_degps = 1.0;
  static constexpr double kReinitAfter_s = 3.0;  // an offset this long is a new start

  double position_margin_m = kPositionMargin_m;
  double heading_margin_rad = 0;
  double max_turn_rate_radps = 0;
  double rate_margin_radps = 0;
  std::uint64_t reinit_after_us = static_cast<std::uint64_t>(kReinitAfter_s * 1e6);
};

// O(1). A board without a usable model (K or the rudder limit not positive/finite) gets
// the floor of the turn rate.
[[nodiscard]] PlausibilityLimits plausibility_limits(const BoardConfig& board) noexcept;

// The speed bound of fixes at a speed over ground (NaN or negative: no SOG).
[[nodiscard]] double plausible_speed_mps(double sog_mps) noexcept;

// The continuity of one quantity: a point in the plane (metres) or an angle (radians,
// the second coordinate unused).
class ContinuityGate {
 public:
  enum class Metric : std::uint8_t { kPlane, kAngle };

  // A sample (a, b) at t_us. bound_per_s: how far the quantity can move per second;
  // margin: how far it may be off at once. The first sample is accepted.
  GateVerdict check(double a, double b, std::uint64_t t_us, double bound_per_s, double margin,
                    std::uint64_t reinit_after_us, Metric metric) noexcept;
  void reset() noexcept { *this = ContinuityGate{}; }
  [[nodiscard]] bool primed() const noexcept { return have_; }

 private:
  static double distance(double a0, double b0, double a1, double b1, Metric m) noexcept;
  bool have_ = false;
  double a_ = 0, b_ = 0;
  std::uint64_t t_us_ = 0;
  // A run of refused samples that agree with each other: a re-initialisation candidate.
  bool run_ = false;
  double run_a_ = 0, run_b_ = 0;
  std::uint64_t run_since_us_ = 0, run_last_us_ = 0;
};

}  // namespace usv::fw
