#pragma once
// CAN bus interface. Modelled on ArduPilot's AP_HAL::CANIface and Zephyr's CAN API:
// send/receive never block, waiting is a separate call with a timeout, every call
// returns a status value, faults are counted in CanCounters (which only grow).
//
// Context: one thread owns a CanBus; calls are not thread-safe.
// Backends: LoopbackBus (loopback_bus.hpp, in-process) and SocketCanBus
// (socketcan_bus.hpp); tests/hal/can_bus_contract.hpp is the executable specification.
#include <cstddef>
#include <cstdint>

#include "usv/hal/can_filter_set.hpp"
#include "usv/hal/can_frame.hpp"

namespace usv::hal {

enum class CanStatus : std::uint8_t {
  kOk,               // frame sent / received / wait satisfied
  kWouldBlock,       // receive: nothing queued; send: TX queue full (frame counted as dropped)
  kTimeout,          // wait: no frame within the timeout
  kDown,             // interface administratively down or gone; recoverable
  kBusOff,           // controller bus-off; recoverable when the bus recovers
  kInvalidArgument,  // bad frame (len > 8, id out of range) or too many filters
  kIoError,          // any other OS error (errno counted in CanCounters::last_errno)
};

[[nodiscard]] constexpr const char* to_string(CanStatus s) noexcept {
  switch (s) {
    case CanStatus::kOk:
      return "ok";
    case CanStatus::kWouldBlock:
      return "would-block";
    case CanStatus::kTimeout:
      return "timeout";
    case CanStatus::kDown:
      return "down";
    case CanStatus::kBusOff:
      return "bus-off";
    case CanStatus::kInvalidArgument:
      return "invalid-argument";
    case CanStatus::kIoError:
      return "io-error";
  }
  return "?";
}

enum class CanBusState : std::uint8_t { kErrorActive, kErrorPassive, kBusOff, kDown };

[[nodiscard]] constexpr const char* to_string(CanBusState s) noexcept {
  switch (s) {
    case CanBusState::kErrorActive:
      return "error-active";
    case CanBusState::kErrorPassive:
      return "error-passive";
    case CanBusState::kBusOff:
      return "bus-off";
    case CanBusState::kDown:
      return "down";
  }
  return "?";
}

// Diagnostics: monotonically increasing counters, never reset by the backend.
struct CanCounters {
  std::uint64_t tx_frames = 0;            // accepted by the driver / queue
  std::uint64_t tx_dropped_full = 0;      // refused because the TX queue was full
  std::uint64_t tx_errors = 0;            // refused for any other reason (down, bus-off, io)
  std::uint64_t rx_frames = 0;            // delivered to the caller
  std::uint64_t rx_dropped_overflow = 0;  // lost before delivery (queue/socket overflow)
  std::uint64_t rx_error_frames = 0;      // error frames seen (not delivered as data)
  std::uint64_t bus_off_events = 0;
  std::uint64_t down_events = 0;  // transitions into kDown
  std::uint64_t recoveries = 0;   // transitions back to kErrorActive
  int last_errno = 0;
};

// What set_filters() returns for a CanFilterSet::assign() result. O(1).
[[nodiscard]] constexpr CanStatus to_can_status(CanFilterSetStatus s) noexcept {
  return s == CanFilterSetStatus::kOk ? CanStatus::kOk : CanStatus::kInvalidArgument;
}

class CanBus {
 public:
  virtual ~CanBus() = default;
  CanBus() = default;
  CanBus(const CanBus&) = delete;
  CanBus& operator=(const CanBus&) = delete;

  // Queue one frame for transmission. Never blocks. O(1).
  // kOk, kWouldBlock (queue full, counted in tx_dropped_full), kDown, kBusOff,
  // kInvalidArgument, kIoError.
  [[nodiscard]] virtual CanStatus send(const CanFrame& frame) noexcept = 0;

  // Take the oldest received frame (with its receive timestamp). Never blocks. O(1).
  // kOk, kWouldBlock (nothing queued), kDown, kIoError.
  [[nodiscard]] virtual CanStatus receive(CanFrame& frame) noexcept = 0;

  // Wait until a frame can be received or timeout_us elapses.
  // kOk, kTimeout, kDown, kIoError. timeout_us == 0 polls. kOk means receive() should be
  // called; it may still give kWouldBlock when only controller error reports were queued.
  // In-process backends (loopback) never sleep: they answer at once.
  [[nodiscard]] virtual CanStatus wait_readable(std::uint32_t timeout_us) noexcept = 0;

  // Replace the acceptance filters (at most kMaxCanFilters; zero filters = accept all).
  // Validity and matching are CanFilterSet's (can_filter_set.hpp), the same on every
  // backend; a refused set (kInvalidArgument) leaves the previous filters in force.
  // Applied where the backend can (the kernel for SocketCAN). kOk, kInvalidArgument, or
  // kIoError (SocketCAN: the kernel refused the set).
  [[nodiscard]] virtual CanStatus set_filters(const CanFilter* filters,
                                              std::size_t count) noexcept = 0;

  // Current controller state; backends refresh it on every call above.
  [[nodiscard]] virtual CanBusState state() const noexcept = 0;

  [[nodiscard]] virtual const CanCounters& counters() const noexcept = 0;
};

}  // namespace usv::hal
