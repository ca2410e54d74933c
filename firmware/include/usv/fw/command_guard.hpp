#pragma once
// Command guard, the fourth stage: what the rudder is ordered when the controller's answer
// cannot be used, and the last line of checks every order passes before it is sent.
// - certified(): the controller's certified command, remembered for a fallback.
// - fallback(): an uncertified solve is not sent: the last certified command is held for
//   kMaxFallbackHoldTicks ticks (feasible for both limits), then the order goes to centre
//   (at the rate limit, through sanitise()).
// - hold_or_centre(): the board's heading-loss action (hold the last order, or centre).
// - sanitise(): finite (else the last order), within the amplitude and rate limits, zero
//   inside the dead band. Its result is the order of the tick (last_rad()).
// O(1) per call, no heap, nothing fails: every order that leaves is finite and in limits.
#include <cstdint>

#include "usv/fw/board_config.hpp"
#include "usv/fw/diagnostics.hpp"

namespace usv::fw {

class CommandGuard {
 public:
  static constexpr std::uint32_t kMaxFallbackHoldTicks = 5;

  explicit CommandGuard(const BoardConfig& board) noexcept : board_(board) {}

  [[nodiscard]] double certified(double cmd_rad) noexcept;
  [[nodiscard]] double fallback() noexcept;
  [[nodiscard]] double hold_or_centre() const noexcept;
  // The tick's order from cmd_rad. blocked_nonfinite: cmd_rad was not finite (the caller
  // raises the control fault). Counted in diag (nonfinite_blocked, command_clamped).
  [[nodiscard]] double sanitise(double cmd_rad, FirmwareDiagnostics& diag,
                                bool& blocked_nonfinite) noexcept;
  // Rudder centred (shutdown): the order is 0 from now.
  void centre() noexcept { last_rad_ = 0.0; }
  // The order sent last (0 before the first tick).
  [[nodiscard]] double last_rad() const noexcept { return last_rad_; }

 private:
  const BoardConfig& board_;
  double last_rad_ = 0;
  double last_certified_rad_ = 0;
  std::uint32_t fallback_run_ = 0;  // consecutive uncertified ticks
};

}  // namespace usv::fw
