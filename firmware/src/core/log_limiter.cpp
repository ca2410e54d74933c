#include "usv/fw/log_limiter.hpp"

namespace usv::fw {

void LineBudget::flush(const char* kind, Logger& log, std::uint64_t now_us,
                       const char* state) noexcept {
  if (!due(now_us)) return;
  if (held_ > 0) {
    ++summaries_;
    log_event(log, now_us,
              "%s: %llu more line(s) not logged in the %.0f s from t=%.6f (%u logged)%s%s", kind,
              static_cast<unsigned long long>(held_), static_cast<double>(kLogWindowUs) * 1e-6,
              static_cast<double>(start_us_) * 1e-6, shown_, state != nullptr ? "; " : "",
              state != nullptr ? state : "");
  }
  open_ = false;
  shown_ = 0;
  held_ = 0;
}

bool LineBudget::admit(const char* kind, Logger& log, std::uint64_t now_us,
                       const char* state) noexcept {
  flush(kind, log, now_us, state);
  if (!open_) {
    open_ = true;
    start_us_ = now_us;
  }
  if (shown_ < burst_) {
    ++shown_;
    return true;
  }
  ++held_;
  ++held_total_;
  return false;
}

}  // namespace usv::fw
