#include "usv/hal/posix_clock.hpp"

#include <cerrno>
#include <ctime>

namespace usv::hal {

std::uint64_t posix_monotonic_now_us() noexcept {
  timespec ts{};
  // CLOCK_MONOTONIC cannot fail with a valid pointer; it is not affected by settimeofday
  // or NTP steps (only slewed), which is what deadlines and timestamps need.
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::uint64_t>(ts.tv_sec) * 1000000u +
         static_cast<std::uint64_t>(ts.tv_nsec) / 1000u;
}

std::uint64_t PosixMonotonicClock::now_us() const noexcept { return posix_monotonic_now_us(); }

void PosixMonotonicClock::sleep_until_us(std::uint64_t deadline_us) noexcept {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(deadline_us / 1000000u);
  ts.tv_nsec = static_cast<long>((deadline_us % 1000000u) * 1000u);
  // Absolute deadline: an EINTR restart sleeps only the remainder, no drift.
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

}  // namespace usv::hal
