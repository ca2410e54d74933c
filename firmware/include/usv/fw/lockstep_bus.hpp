#pragma once
// Lock-step simulation as a bus adapter: the simulator's clock frames are taken out of the
// stream here, so the Autopilot never sees the simulator's clock, only frames and times.
// Used by usv-autopilot --lockstep (over a SocketCanBus on vcan) and by usv-sim's
// in-process firmware (over a LoopbackBus), both through run_lockstep's sequence:
//
//   LockstepBus lock(socket_bus, board.proprietary_manufacturer_code);
//   Autopilot ap(board, mission, lock, log);
//   ClockMsg c;
//   for (;;) {
//     ap.receive_frames(sim_now);           // the frames sent before the clock frame
//     if (!lock.take_clock(c)) break;       // none yet: wait for more
//     sim_now = c.time_us;
//     ap.run_tick(sim_now);                 // frames after it are the next tick's
//   }
//
// - receive() hands out the frames of the bus beneath up to a clock frame of ours, which
//   it keeps (take_clock()); until then it answers kWouldBlock, so every frame sent
//   before a clock frame is taken before its tick runs, at the previous tick's time.
// - Every frame it hands out has timestamp_us = 0 (no receive time): the host's receive
//   clock is not the simulation's, so the autopilot takes a frame's time as the time it
//   handles it and its freshness from the tick that takes it.
// - set_filters() adds one filter for the clock frame's PGN to the caller's set.
// Cost: O(1) per call (decoding a clock frame: one proprietary decode); no heap.
// Threading: as the bus beneath (one thread).
#include <cstddef>
#include <cstdint>

#include "usv/fw/bus_codec.hpp"
#include "usv/hal/can_bus.hpp"

namespace usv::fw {

class LockstepBus final : public hal::CanBus {
 public:
  // Keeps a reference to `inner` (it must outlive this). mfr: the proprietary manufacturer
  // code the simulator's clock frames carry (the board file's).
  LockstepBus(hal::CanBus& inner, std::uint16_t mfr) noexcept : inner_(inner), mfr_(mfr) {}

  hal::CanStatus send(const hal::CanFrame& frame) noexcept override { return inner_.send(frame); }
  hal::CanStatus receive(hal::CanFrame& frame) noexcept override;
  // kOk at once while a clock frame is kept (receive() then answers kWouldBlock: the
  // runner takes the clock); else the bus beneath's wait.
  hal::CanStatus wait_readable(std::uint32_t timeout_us) noexcept override {
    return clock_kept_ ? hal::CanStatus::kOk : inner_.wait_readable(timeout_us);
  }
  // The caller's filters plus the clock frame's (kInvalidArgument when that makes more
  // than hal::kMaxCanFilters). Zero filters stay zero (accept all).
  hal::CanStatus set_filters(const hal::CanFilter* filters, std::size_t count) noexcept override;
  [[nodiscard]] hal::CanBusState state() const noexcept override { return inner_.state(); }
  [[nodiscard]] const hal::CanCounters& counters() const noexcept override {
    return inner_.counters();
  }

  // The clock frame receive() stopped at, once: true and its content, after which
  // receive() goes on with the frames after it. False when none is kept.
  [[nodiscard]] bool take_clock(ClockMsg& clock) noexcept {
    if (!clock_kept_) return false;
    clock = clock_;
    clock_kept_ = false;
    return true;
  }
  // Clock frames taken from the bus so far.
  [[nodiscard]] std::uint64_t clock_frames() const noexcept { return clock_frames_; }
  // The acceptance filter that passes the clock frames (any source).
  [[nodiscard]] static hal::CanFilter clock_filter() noexcept;

 private:
  hal::CanBus& inner_;
  std::uint16_t mfr_;
  ClockMsg clock_{};
  bool clock_kept_ = false;
  std::uint64_t clock_frames_ = 0;
  n2k::DecodeDiagnostics decode_{};
};

}  // namespace usv::fw
