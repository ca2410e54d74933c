#include "usv/fw/bus_port.hpp"

namespace usv::fw {

void BusPort::transmit(const hal::CanFrame& f, std::uint64_t now_us) noexcept {
  const hal::CanStatus s = bus_.send(f);
  if (s == hal::CanStatus::kOk) {
    ++diag_.tx_frames;
  } else {
    ++diag_.tx_failed;
  }
  if (s != hal::CanStatus::kWouldBlock) result(s, now_us);
}

void BusPort::change(hal::CanStatus s, std::uint64_t now_us) noexcept {
  const bool fault =
      s == hal::CanStatus::kDown || s == hal::CanStatus::kBusOff || s == hal::CanStatus::kIoError;
  if (fault && !faulted_) {
    faulted_ = true;
    ++diag_.bus_fault_entries;
    alarms_.set(Alarm::kBusFault, true, now_us);
  } else if (s == hal::CanStatus::kOk && faulted_) {
    faulted_ = false;
    ++diag_.bus_recoveries;
    alarms_.set(Alarm::kBusFault, false, now_us);
    reclaim_ = true;  // others may have missed us: claim again
  }
}

}  // namespace usv::fw
