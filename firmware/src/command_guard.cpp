#include "usv/fw/command_guard.hpp"

#include <cassert>
#include <cmath>

namespace usv::fw {

double CommandGuard::certified(double cmd_rad) noexcept {
  if (std::isfinite(cmd_rad)) {
    last_certified_rad_ = cmd_rad;
    fallback_run_ = 0;
  }
  return cmd_rad;
}

double CommandGuard::fallback() noexcept {
  ++fallback_run_;
  return fallback_run_ <= kMaxFallbackHoldTicks ? last_certified_rad_ : 0.0;
}

double CommandGuard::hold_or_centre() const noexcept {
  return board_.heading_loss_action == HeadingLossAction::kHold ? last_rad_ : 0.0;
}

double CommandGuard::sanitise(double cmd_rad, FirmwareDiagnostics& diag,
                              bool& blocked_nonfinite) noexcept {
  const BoardConfig& b = board_;
  blocked_nonfinite = !std::isfinite(cmd_rad);
  if (blocked_nonfinite) {
    ++diag.nonfinite_blocked;
    cmd_rad = last_rad_;
  }
  double c = cmd_rad;
  const double lim = b.rudder_limit_rad;
  if (c > lim) c = lim;
  if (c < -lim) c = -lim;
  if (b.rudder_rate_limit_radps > 0.0) {
    const double step = b.rudder_rate_limit_radps * static_cast<double>(b.tick_period_us) * 1e-6;
    if (c > last_rad_ + step) c = last_rad_ + step;
    if (c < last_rad_ - step) c = last_rad_ - step;
  }
  if (std::fabs(c) < b.rudder_deadband_rad) c = 0.0;
  if (c != cmd_rad) ++diag.command_clamped;
  assert(std::isfinite(c) && std::fabs(c) <= lim && "every order sent is finite and in limits");
  last_rad_ = c;
  return c;
}

}  // namespace usv::fw
