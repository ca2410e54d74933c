#pragma once
// In-process CAN network for unit tests and the lock-step simulator: the same CanBus
// semantics as the SocketCAN backend on a vcan, without an OS.
//
//   ManualClock clock;
//   LoopbackNetwork net(clock);
//   LoopbackBus fw(net, 64), sim(net, 256);   // two nodes, RX queues of 64 and 256
//
// Semantics (shared with SocketCanBus, checked by tests/hal/can_bus_contract.hpp):
// - A frame sent by one node is delivered, in send order, to every OTHER attached node
//   whose filters accept it (the sender does not receive its own frames, like a raw
//   socket without CAN_RAW_RECV_OWN_MSGS). Its timestamp_us is the network clock's
//   now_us() at the send.
// - Each node has a bounded RX ring; a frame arriving at a full ring is dropped and
//   counted in that node's rx_dropped_overflow (like a full socket receive buffer).
// - Down (a node, or the whole network): send -> kDown (tx_errors), receive and
//   wait_readable -> kDown, nothing is delivered to it; frames already queued stay and
//   are delivered after the link comes back up. Transitions count down_events and
//   recoveries.
// - Bus-off (test hook, as an error frame would report it): send -> kBusOff (tx_errors),
//   receive keeps delivering; leaves bus-off on restart or a received frame.
// - TX-full (test hook): send -> kWouldBlock, counted in tx_dropped_full.
//
// Threads: none are used and nothing blocks (wait_readable never sleeps: in a lock-step
// run no frame can arrive while the caller waits, so it returns at once). The network
// and its nodes share state without locks: a test that drives nodes from two threads
// must hold one mutex around every call on any node of the network (and around clock
// changes); with that, all operations are safe.
//
// Memory: the RX ring is allocated once in the constructor; no heap afterwards.
#include <cstddef>
#include <cstdint>
#include <memory>

#include "usv/hal/can_bus.hpp"
#include "usv/hal/can_filter_set.hpp"
#include "usv/hal/clock.hpp"

namespace usv::hal {

class LoopbackBus;

class LoopbackNetwork {
 public:
  static constexpr std::size_t kMaxNodes = 16;

  // The clock stamps every delivered frame; it must outlive the network.
  explicit LoopbackNetwork(const MonotonicClock& clock) noexcept : clock_(clock) {}
  ~LoopbackNetwork();
  LoopbackNetwork(const LoopbackNetwork&) = delete;
  LoopbackNetwork& operator=(const LoopbackNetwork&) = delete;

  // Whole network down (every node reports kDown) or back up. O(nodes).
  void set_down(bool down) noexcept;
  [[nodiscard]] bool is_down() const noexcept { return down_; }

  [[nodiscard]] std::size_t node_count() const noexcept { return count_; }
  [[nodiscard]] const MonotonicClock& clock() const noexcept { return clock_; }

 private:
  friend class LoopbackBus;
  bool attach(LoopbackBus* node) noexcept;
  void detach(LoopbackBus* node) noexcept;
  void broadcast(const LoopbackBus* from, const CanFrame& frame) noexcept;

  const MonotonicClock& clock_;
  LoopbackBus* nodes_[kMaxNodes] = {};
  std::size_t count_ = 0;
  bool down_ = false;
};

class LoopbackBus final : public CanBus {
 public:
  // Attaches to net (which must outlive the node) with an RX ring of rx_capacity frames
  // (at least 1). Allocates the ring here, once. If the network already has kMaxNodes
  // nodes the node stays detached: attached() is false and every call returns kIoError.
  LoopbackBus(LoopbackNetwork& net, std::size_t rx_capacity);
  ~LoopbackBus() override;

  // CanBus. All O(1) except send, O(nodes x filters), and set_filters, O(filters). No
  // heap, no blocking. Filters (CanFilterSet) apply on delivery, as the kernel's do.
  [[nodiscard]] CanStatus send(const CanFrame& frame) noexcept override;
  [[nodiscard]] CanStatus receive(CanFrame& frame) noexcept override;
  [[nodiscard]] CanStatus wait_readable(std::uint32_t timeout_us) noexcept override;
  [[nodiscard]] CanStatus set_filters(const CanFilter* filters,
                                      std::size_t count) noexcept override;
  [[nodiscard]] CanBusState state() const noexcept override;
  [[nodiscard]] const CanCounters& counters() const noexcept override { return counters_; }

  [[nodiscard]] bool attached() const noexcept { return attached_; }
  [[nodiscard]] std::size_t rx_capacity() const noexcept { return capacity_; }
  [[nodiscard]] std::size_t rx_queued() const noexcept { return size_; }

  // Test hooks (fault injection), all O(1).
  void set_down(bool down) noexcept;     // this node's link down / up
  void inject_bus_off() noexcept;        // as a CAN_ERR_BUSOFF error frame would
  void inject_error_passive() noexcept;  // as CAN_ERR_CRTL_{RX,TX}_PASSIVE would
  void inject_restart() noexcept;        // as CAN_ERR_RESTARTED would
  void set_tx_full(bool full) noexcept { tx_full_ = full; }

 private:
  friend class LoopbackNetwork;
  void deliver(const CanFrame& frame) noexcept;  // from the network
  void update_link() noexcept;                   // re-derive kDown from node + network
  [[nodiscard]] bool link_down() const noexcept;

  LoopbackNetwork& net_;
  std::unique_ptr<CanFrame[]> ring_;
  std::size_t capacity_;
  std::size_t head_ = 0;  // oldest frame
  std::size_t size_ = 0;
  CanFilterSet filters_;
  CanCounters counters_{};
  CanBusState controller_ = CanBusState::kErrorActive;  // error-active/passive/bus-off
  bool node_down_ = false;
  bool was_down_ = false;  // last observed link state, for transition counting
  bool tx_full_ = false;
  bool attached_ = false;
};

}  // namespace usv::hal
