// CommandGuard through its own API: limits, rate limit, dead band, non-finite orders, the
// fallback hold and ramp, the heading-loss action.
#include "usv/fw/command_guard.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace usv::fw::test::command_guard_test {
namespace {

struct Guard {
  BoardConfig board;
  FirmwareDiagnostics diag;
  CommandGuard g{board};
  bool blocked = false;
  double run(double cmd) { return g.sanitise(cmd, diag, blocked); }
};

TEST(CommandGuard, RateLimitThenAmplitudeLimit) {
  Guard t;
  const double step = t.board.rudder_rate_limit_radps * 0.08;  // per 80 ms tick
  EXPECT_NEAR(t.run(1.0), step, 1e-12);
  EXPECT_NEAR(t.run(1.0), 2 * step, 1e-12);
  double c = 0;
  for (int i = 0; i < 20; ++i) c = t.run(1.0);
  EXPECT_DOUBLE_EQ(c, t.board.rudder_limit_rad);
  EXPECT_DOUBLE_EQ(t.g.last_rad(), t.board.rudder_limit_rad);
  EXPECT_EQ(t.diag.command_clamped, 22u);
  EXPECT_FALSE(t.blocked);
}

TEST(CommandGuard, DeadBandSendsZero) {
  Guard t;
  t.board.rudder_deadband_rad = 0.01;
  EXPECT_EQ(t.run(0.005), 0.0);
  EXPECT_EQ(t.run(-0.009), 0.0);
  EXPECT_DOUBLE_EQ(t.run(0.02), 0.02);
}

TEST(CommandGuard, NonFiniteKeepsTheLastOrder) {
  Guard t;
  EXPECT_DOUBLE_EQ(t.run(0.03), 0.03);
  EXPECT_DOUBLE_EQ(t.run(std::nan("")), 0.03);
  EXPECT_TRUE(t.blocked);
  EXPECT_EQ(t.diag.nonfinite_blocked, 1u);
  EXPECT_DOUBLE_EQ(t.run(INFINITY), 0.03);
  EXPECT_EQ(t.diag.nonfinite_blocked, 2u);
  EXPECT_DOUBLE_EQ(t.run(0.04), 0.04);
  EXPECT_FALSE(t.blocked);
}

TEST(CommandGuard, FallbackHoldsTheCertifiedThenCentres) {
  Guard t;
  EXPECT_EQ(t.g.certified(0.1), 0.1);
  for (std::uint32_t i = 1; i <= CommandGuard::kMaxFallbackHoldTicks; ++i) {
    EXPECT_EQ(t.g.fallback(), 0.1) << i;
  }
  EXPECT_EQ(t.g.fallback(), 0.0);
  EXPECT_EQ(t.g.fallback(), 0.0);
  // A certified command ends the run: the next fallback holds again.
  (void)t.g.certified(-0.05);
  EXPECT_EQ(t.g.fallback(), -0.05);
}

TEST(CommandGuard, NonFiniteCertifiedIsNotRemembered) {
  Guard t;
  (void)t.g.certified(0.1);
  (void)t.g.certified(std::nan(""));
  EXPECT_EQ(t.g.fallback(), 0.1);
}

TEST(CommandGuard, HeadingLossActionHoldsOrCentres) {
  Guard t;
  (void)t.run(0.02);
  t.board.heading_loss_action = HeadingLossAction::kCentre;
  EXPECT_EQ(t.g.hold_or_centre(), 0.0);
  t.board.heading_loss_action = HeadingLossAction::kHold;
  EXPECT_DOUBLE_EQ(t.g.hold_or_centre(), 0.02);
  t.g.centre();
  EXPECT_EQ(t.g.hold_or_centre(), 0.0);
}

}  // namespace
}  // namespace usv::fw::test::command_guard_test
