#include "usv/fw/telemetry.hpp"

#include <cstdio>

namespace usv::fw {

void log_event(Logger& logger, std::uint64_t now_us, const char* fmt, ...) noexcept {
  char buf[kLogLineMax];
  const int head = std::snprintf(buf, sizeof buf, "t=%llu.%06llu ",
                                 static_cast<unsigned long long>(now_us / 1000000u),
                                 static_cast<unsigned long long>(now_us % 1000000u));
  if (head > 0 && static_cast<std::size_t>(head) < sizeof buf) {
    va_list ap;
    va_start(ap, fmt);
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wformat-nonliteral"
    std::vsnprintf(buf + head, sizeof buf - static_cast<std::size_t>(head), fmt, ap);
#pragma GCC diagnostic pop
    va_end(ap);
  }
  logger.line(buf);
}

}  // namespace usv::fw
