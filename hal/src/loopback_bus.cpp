#include "usv/hal/loopback_bus.hpp"

#include <cassert>

namespace usv::hal {

LoopbackNetwork::~LoopbackNetwork() {
  // Nodes normally die first; if not, cut them loose so they do not touch freed memory.
  for (std::size_t i = 0; i < count_; ++i) nodes_[i]->attached_ = false;
}

bool LoopbackNetwork::attach(LoopbackBus* node) noexcept {
  if (count_ >= kMaxNodes) return false;
  nodes_[count_++] = node;
  return true;
}

void LoopbackNetwork::detach(LoopbackBus* node) noexcept {
  for (std::size_t i = 0; i < count_; ++i) {
    if (nodes_[i] == node) {
      // Keep attach order (delivery order is by node, any order is fine, but stable
      // order keeps multi-node runs reproducible).
      for (std::size_t j = i + 1; j < count_; ++j) nodes_[j - 1] = nodes_[j];
      nodes_[--count_] = nullptr;
      return;
    }
  }
}

void LoopbackNetwork::set_down(bool down) noexcept {
  down_ = down;
  for (std::size_t i = 0; i < count_; ++i) nodes_[i]->update_link();
}

void LoopbackNetwork::broadcast(const LoopbackBus* from, const CanFrame& frame) noexcept {
  CanFrame stamped = frame;
  stamped.timestamp_us = clock_.now_us();
  // Bytes past len do not exist on the wire (SocketCAN delivers them as zero).
  for (std::size_t i = stamped.len; i < stamped.data.size(); ++i) stamped.data[i] = 0;
  for (std::size_t i = 0; i < count_; ++i) {
    if (nodes_[i] != from) nodes_[i]->deliver(stamped);
  }
}

LoopbackBus::LoopbackBus(LoopbackNetwork& net, std::size_t rx_capacity)
    : net_(net),
      ring_(new CanFrame[rx_capacity == 0 ? 1 : rx_capacity]),
      capacity_(rx_capacity == 0 ? 1 : rx_capacity),
      attached_(net_.attach(this)) {  // last: attach may deliver into the ring at once
  update_link();
}

LoopbackBus::~LoopbackBus() {
  if (attached_) net_.detach(this);
}

// A node off any network (over the node limit, or its network destroyed first) is down;
// net_ is not touched then.
bool LoopbackBus::link_down() const noexcept { return !attached_ || node_down_ || net_.is_down(); }

void LoopbackBus::update_link() noexcept {
  const bool down = link_down();
  if (down && !was_down_) ++counters_.down_events;
  if (!down && was_down_) ++counters_.recoveries;
  was_down_ = down;
}

CanBusState LoopbackBus::state() const noexcept {
  return link_down() ? CanBusState::kDown : controller_;
}

CanStatus LoopbackBus::send(const CanFrame& frame) noexcept {
  if (!attached_) {
    ++counters_.tx_errors;
    return CanStatus::kIoError;
  }
  if (!frame_is_valid(frame)) {
    ++counters_.tx_errors;
    return CanStatus::kInvalidArgument;
  }
  if (link_down()) {
    ++counters_.tx_errors;
    return CanStatus::kDown;
  }
  if (controller_ == CanBusState::kBusOff) {
    ++counters_.tx_errors;
    return CanStatus::kBusOff;
  }
  if (tx_full_) {
    ++counters_.tx_dropped_full;
    return CanStatus::kWouldBlock;
  }
  ++counters_.tx_frames;
  net_.broadcast(this, frame);
  return CanStatus::kOk;
}

void LoopbackBus::deliver(const CanFrame& frame) noexcept {
  if (link_down()) return;  // not on the bus: the frame never reaches this node
  if (!filters_.matches(frame)) return;
  if (size_ == capacity_) {
    ++counters_.rx_dropped_overflow;
    return;
  }
  // The ring: head_ indexes the oldest of size_ frames, never more than capacity_.
  assert(head_ < capacity_ && size_ < capacity_);
  ring_[(head_ + size_) % capacity_] = frame;
  ++size_;
}

CanStatus LoopbackBus::receive(CanFrame& frame) noexcept {
  if (!attached_) return CanStatus::kIoError;
  if (link_down()) return CanStatus::kDown;
  if (size_ == 0) return CanStatus::kWouldBlock;
  assert(head_ < capacity_ && size_ <= capacity_);
  frame = ring_[head_];
  head_ = (head_ + 1) % capacity_;
  --size_;
  ++counters_.rx_frames;
  if (controller_ == CanBusState::kBusOff) {
    // A controller that receives is back on the bus (SocketCanBus does the same).
    controller_ = CanBusState::kErrorActive;
    ++counters_.recoveries;
  }
  return CanStatus::kOk;
}

CanStatus LoopbackBus::wait_readable(std::uint32_t /*timeout_us*/) noexcept {
  if (!attached_) return CanStatus::kIoError;
  if (link_down()) return CanStatus::kDown;
  return size_ > 0 ? CanStatus::kOk : CanStatus::kTimeout;
}

CanStatus LoopbackBus::set_filters(const CanFilter* filters, std::size_t count) noexcept {
  return to_can_status(filters_.assign(filters, count));
}

void LoopbackBus::set_down(bool down) noexcept {
  node_down_ = down;
  update_link();
}

void LoopbackBus::inject_bus_off() noexcept {
  ++counters_.rx_error_frames;
  if (controller_ != CanBusState::kBusOff) {
    controller_ = CanBusState::kBusOff;
    ++counters_.bus_off_events;
  }
}

void LoopbackBus::inject_error_passive() noexcept {
  ++counters_.rx_error_frames;
  if (controller_ == CanBusState::kErrorActive) controller_ = CanBusState::kErrorPassive;
}

void LoopbackBus::inject_restart() noexcept {
  ++counters_.rx_error_frames;
  if (controller_ != CanBusState::kErrorActive) {
    controller_ = CanBusState::kErrorActive;
    ++counters_.recoveries;
  }
}

}  // namespace usv::hal
