#pragma once
// MonotonicClock on CLOCK_MONOTONIC (Linux/POSIX). This is the time base of every
// receive timestamp the HAL produces: SocketCanBus converts kernel stamps onto it.
#include <cstdint>

#include "usv/hal/clock.hpp"

namespace usv::hal {

class PosixMonotonicClock final : public MonotonicClock {
 public:
  // One clock_gettime(CLOCK_MONOTONIC) (a vDSO call, ~20-50 ns). Cannot fail on Linux.
  [[nodiscard]] std::uint64_t now_us() const noexcept override;

  // clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME): absolute, so a periodic loop that
  // adds its period to the previous deadline never drifts. Restarted after EINTR, so a
  // signal cannot cut the sleep short. Wake-up latency is the scheduler's (tens of us on
  // an idle core, more under load); never early.
  void sleep_until_us(std::uint64_t deadline_us) noexcept override;
};

// The same reading as PosixMonotonicClock::now_us() without an object (for backends).
[[nodiscard]] std::uint64_t posix_monotonic_now_us() noexcept;

}  // namespace usv::hal
