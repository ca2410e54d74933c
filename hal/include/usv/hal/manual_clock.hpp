#pragma once
// MonotonicClock whose time is set by its owner (tests, the lock-step simulator), so
// runs repeat exactly and no test waits on the wall clock.
//
// Context: not thread-safe; a test that shares it between threads serialises access.
#include <cstdint>

#include "usv/hal/clock.hpp"

namespace usv::hal {

class ManualClock final : public MonotonicClock {
 public:
  explicit ManualClock(std::uint64_t start_us = 0) noexcept : now_us_(start_us) {}

  // O(1), cannot fail.
  [[nodiscard]] std::uint64_t now_us() const noexcept override { return now_us_; }

  // Nobody else can move time while the only actor sleeps, so time jumps to the
  // deadline (never backwards). O(1), cannot fail.
  void sleep_until_us(std::uint64_t deadline_us) noexcept override {
    if (deadline_us > now_us_) now_us_ = deadline_us;
  }

  // Set the time. A value earlier than now is ignored (the clock is monotonic) and
  // false is returned. O(1).
  bool set_us(std::uint64_t t_us) noexcept {
    if (t_us < now_us_) return false;
    now_us_ = t_us;
    return true;
  }

  // Move time forward by dt_us. O(1), cannot fail.
  void advance_us(std::uint64_t dt_us) noexcept { now_us_ += dt_us; }

 private:
  std::uint64_t now_us_;
};

}  // namespace usv::hal
