#pragma once
// Monotonic clock. Time is passed into the control code as now_us, never read by it,
// so the simulator can drive the loop and runs repeat exactly.
#include <cstdint>

namespace usv::hal {

class MonotonicClock {
 public:
  virtual ~MonotonicClock() = default;
  MonotonicClock() = default;
  MonotonicClock(const MonotonicClock&) = delete;
  MonotonicClock& operator=(const MonotonicClock&) = delete;

  // Microseconds since an arbitrary fixed origin; never goes backwards. O(1), cannot fail.
  [[nodiscard]] virtual std::uint64_t now_us() const noexcept = 0;

  // Sleep until now_us() >= deadline_us (absolute deadline, so periodic loops do not
  // drift). Returns immediately if the deadline has passed. Cannot fail.
  virtual void sleep_until_us(std::uint64_t deadline_us) noexcept = 0;
};

}  // namespace usv::hal
