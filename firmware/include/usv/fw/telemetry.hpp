#pragma once
// Telemetry: one compact line per state change and per alarm (stderr, i.e. journald on
// the board). The Autopilot writes through a Logger passed in, so tests capture lines and
// the simulator can silence them. Formatting uses a fixed stack buffer: no heap.
#include <cstdarg>
#include <cstddef>
#include <cstdint>

namespace usv::fw {

class Logger {
 public:
  virtual ~Logger() = default;
  Logger() = default;
  Logger(const Logger&) = delete;
  Logger& operator=(const Logger&) = delete;
  // One complete line without the trailing newline. Must not block for long (the tick
  // calls it on state changes only). Cannot fail (a logger drops what it cannot write).
  virtual void line(const char* text) noexcept = 0;
  // An identification manoeuvre succeeded: `vessel_table` is the board file [vessel]
  // table to paste in (several lines). The platform's logger writes it to the board's
  // [identify] output_path; it is never loaded. Called once per manoeuvre, from the tick
  // that ends it. Default: nothing (the result is also logged as a line).
  virtual void identified(const char* vessel_table) noexcept { (void)vessel_table; }
};

// Discards everything (fast simulation runs).
class NullLogger final : public Logger {
 public:
  void line(const char*) noexcept override {}
};

inline constexpr std::size_t kLogLineMax = 192;

// Formats "t=<seconds> <message>" into a kLogLineMax buffer (truncated if longer) and
// passes it to logger. Cost: one vsnprintf. Cannot fail.
void log_event(Logger& logger, std::uint64_t now_us, const char* fmt, ...) noexcept
    __attribute__((format(printf, 3, 4)));

}  // namespace usv::fw
