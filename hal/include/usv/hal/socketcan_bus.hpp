#pragma once
// CanBus on a Linux SocketCAN interface (can0 on the SL-20Y, vcan0 in tests): one raw
// socket (PF_CAN, SOCK_RAW, CAN_RAW), non-blocking. This header includes no OS header;
// hal/src/socketcan_bus.cpp is the only file that includes <linux/can.h>.
//
//   SocketCanBus bus;
//   if (auto r = bus.open("can0"); r.status != CanStatus::kOk) { log(r.message); ... }
//
// - Filters: set_filters() validates the set as CanFilterSet does on every backend and
//   installs it as CAN_RAW_FILTER in the kernel (CAN_EFF_FLAG from CanFilter::extended;
//   RTR frames never pass), which then accepts exactly the frames CanFilterSet::matches
//   (tests/hal/can_filter_contract.hpp checks it on a real vcan). A standard filter that
//   can match nothing (an id bit above bit 10 under its mask) is not given to the kernel,
//   which would cut its mask to 11 bits and accept frames. Frames filtered out never
//   cost the socket buffer.
// - Error frames: CAN_RAW_ERR_FILTER takes controller reports (bus-off, error-passive,
//   back to error-active, restarted, controller overflows); they update state() and the
//   counters (rx_error_frames, bus_off_events, recoveries, rx_dropped_overflow for
//   controller overflows) and are never delivered as data. While bus-off, send() returns
//   kBusOff; bus-off ends with a "restarted" or "error-active" report, a received data
//   frame, or a down/up of the interface.
// - Timestamps: the kernel's receive stamp (SO_TIMESTAMPNS, CLOCK_REALTIME) mapped onto
//   CLOCK_MONOTONIC (the base of PosixMonotonicClock::now_us()) with an offset measured
//   by bracketing a realtime read between two monotonic reads (narrowest of up to 8), refreshed
//   every Options::clock_offset_refresh_us. Error: half the bracket width (typically < 1 us) plus
//   any realtime step or NTP slew since the last refresh (a step is caught at the next
//   refresh). Results are clamped to [previous timestamp, now], so they never go
//   backwards and never lie in the future.
// - Kernel-side drops (full receive buffer) are counted from SO_RXQ_OVFL on each frame
//   and from SO_MEMINFO whenever the queue is found empty, so after receive() returns
//   kWouldBlock, rx_frames + rx_dropped_overflow covers every frame the kernel offered.
// - send(): ENOBUFS/EAGAIN (TX queue or socket buffer full) -> kWouldBlock counted in
//   tx_dropped_full; never blocks.
// - Down: ENETDOWN (interface set down) or ENODEV/ENXIO (interface removed) -> kDown,
//   down_events. From every later send/receive/wait call, at most once per
//   Options::recovery_retry_interval_us, the interface is probed: same ifindex and up ->
//   traffic resumes; same name with a new ifindex (re-created) -> the socket is re-opened
//   and the filters re-applied. Each return to service counts in recoveries. With
//   Options::expected_bitrate_bps set, a real controller that comes back at another bit
//   rate stays down (bitrate_refusals()).
//
// Context: one thread owns the object (calls are not thread-safe). No heap at all.
#include <cstddef>
#include <cstdint>

// The bit-rate check (SocketCanOptions::expected_bitrate_bps) is judge_can_bitrate()'s;
// start-up code that opens a bus runs it too.
#include "usv/hal/can_bitrate.hpp"
#include "usv/hal/can_bus.hpp"
#include "usv/hal/can_filter_set.hpp"

namespace usv::hal {

struct SocketCanOptions {
  std::uint32_t recovery_retry_interval_us = 100000;  // probe rate while kDown
  std::uint32_t clock_offset_refresh_us = 1000000;    // realtime->monotonic re-measure
  int rcvbuf_bytes = 0;  // SO_RCVBUF (0: kernel default, about 200 frames on 64-bit)
  int sndbuf_bytes = 0;  // SO_SNDBUF (0: kernel default)
  // Bit rate the interface must have when it returns to service (0: not checked). While
  // the kernel reports a real controller at another bit rate, a recovery probe leaves the
  // bus down (counted in SocketCanBus::bitrate_refusals()): a node at the wrong bit rate
  // would disturb every frame on the bus. Virtual interfaces and controllers that report
  // no bit timing are not held back. Costs one rtnetlink query per probe while down.
  std::uint32_t expected_bitrate_bps = 0;
};

struct SocketCanOpenResult {
  CanStatus status = CanStatus::kIoError;  // kOk, kDown (no such interface), kIoError
  int error_number = 0;                    // errno of the failing call, 0 on success
  const char* message = "";                // for people; valid while the bus lives
};

// Error classes for inject_error_frame(), values of <linux/can/error.h>.
struct CanErrorClass {
  static constexpr std::uint32_t kController = 0x004u;  // CAN_ERR_CRTL, details in data[1]
  static constexpr std::uint32_t kBusOff = 0x040u;      // CAN_ERR_BUSOFF
  static constexpr std::uint32_t kRestarted = 0x100u;   // CAN_ERR_RESTARTED
  // data[1] bits with kController (CAN_ERR_CRTL_*).
  static constexpr std::uint8_t kCtrlRxOverflow = 0x01u;
  static constexpr std::uint8_t kCtrlTxOverflow = 0x02u;
  static constexpr std::uint8_t kCtrlRxPassive = 0x10u;
  static constexpr std::uint8_t kCtrlTxPassive = 0x20u;
  static constexpr std::uint8_t kCtrlActive = 0x40u;
};

class SocketCanBus final : public CanBus {
 public:
  SocketCanBus() noexcept = default;
  ~SocketCanBus() override;  // closes the socket

  // Opens ifname (at most 15 characters) with opts: socket, bind, timestamps, overflow
  // counting, error filter, accept-all filter. A few syscalls, no heap. Re-opening an
  // open bus closes it first. Failures (the bus stays closed, calls return kIoError):
  //   kIoError + EAFNOSUPPORT: "this kernel has no SocketCAN: use scripts/vcan-run";
  //   kDown + ENODEV: no such interface; kIoError: any other errno (in the message).
  [[nodiscard]] SocketCanOpenResult open(const char* ifname,
                                         const SocketCanOptions& opts = {}) noexcept;
  void close() noexcept;
  [[nodiscard]] bool is_open() const noexcept { return fd_ >= 0; }
  [[nodiscard]] const char* ifname() const noexcept { return ifname_; }
  // Recovery probes that found a real controller at a bit rate other than
  // SocketCanOptions::expected_bitrate_bps (only grows), and the last such bit rate.
  [[nodiscard]] std::uint64_t bitrate_refusals() const noexcept { return bitrate_refusals_; }
  [[nodiscard]] std::uint32_t refused_bitrate_bps() const noexcept { return refused_bitrate_bps_; }

  // CanBus (see can_bus.hpp). send: one send(2). receive: one recvmsg(2) per frame
  // (error frames consumed in the same call, at most 64 per call). wait_readable: one
  // poll(2). Every call may add one rate-limited recovery probe (two ioctls, or a
  // re-open) while the interface is down.
  [[nodiscard]] CanStatus send(const CanFrame& frame) noexcept override;
  [[nodiscard]] CanStatus receive(CanFrame& frame) noexcept override;
  [[nodiscard]] CanStatus wait_readable(std::uint32_t timeout_us) noexcept override;
  [[nodiscard]] CanStatus set_filters(const CanFilter* filters,
                                      std::size_t count) noexcept override;
  [[nodiscard]] CanBusState state() const noexcept override;
  [[nodiscard]] const CanCounters& counters() const noexcept override { return counters_; }

  // Transmits an error-class frame (CAN_ERR_FLAG | error_class, 8 data bytes). Real
  // controllers generate these; on a vcan the other sockets receive it exactly like a
  // controller report, which is how tests and fault-injection tools exercise the error
  // path. Same statuses as send().
  [[nodiscard]] CanStatus inject_error_frame(std::uint32_t error_class,
                                             const std::uint8_t (&data)[8]) noexcept;

 private:
  [[nodiscard]] int open_socket(int ifindex) noexcept;  // fd or -errno
  [[nodiscard]] int apply_filters(int fd) const noexcept;
  void enter_down(int err, bool gone) noexcept;
  [[nodiscard]] bool try_recover() noexcept;  // rate-limited; true if back in service
  void handle_error_frame(std::uint32_t err_class, const std::uint8_t* data) noexcept;
  void account_kernel_drops(std::uint32_t cumulative) noexcept;
  void refresh_kernel_drops() noexcept;
  void refresh_clock_offset(std::uint64_t now_us) noexcept;
  [[nodiscard]] std::uint64_t to_monotonic_us(std::int64_t realtime_ns) noexcept;
  [[nodiscard]] CanStatus raw_send(std::uint32_t can_id, std::uint8_t len,
                                   const std::uint8_t* data) noexcept;

  int fd_ = -1;
  int ifindex_ = 0;
  char ifname_[16] = {};
  char message_[160] = {};
  SocketCanOptions opts_{};
  CanFilterSet filters_;  // kept to re-apply on a re-opened socket
  CanCounters counters_{};
  CanBusState controller_ = CanBusState::kErrorActive;
  bool down_ = false;
  bool gone_ = false;  // interface removed: re-open by name when it returns
  std::uint64_t next_probe_us_ = 0;
  std::uint32_t kernel_drops_seen_ = 0;  // last cumulative sk_drops value
  std::int64_t realtime_minus_mono_ns_ = 0;
  std::uint64_t offset_measured_us_ = 0;
  bool offset_valid_ = false;
  std::uint64_t last_timestamp_us_ = 0;
  std::uint64_t bitrate_refusals_ = 0;
  std::uint32_t refused_bitrate_bps_ = 0;
};

}  // namespace usv::hal
