#pragma once
// The autopilot's end of the CAN bus: every frame in and out passes here, and the bus's
// health follows from the results (the bus-fault alarm; a claim again after a recovery,
// since others may have missed ours meanwhile).
// - send(): every frame but the address claim; held back (and counted) while the address
//   is not ours (ISO 11783-5: only the claim until then).
// - transmit(): the bus itself (the claim and the request for claims).
// O(1) per call, no heap, nothing fails: results are counted in FirmwareDiagnostics.
#include <cstdint>

#include "usv/fw/address_claim.hpp"
#include "usv/fw/alarm_log.hpp"
#include "usv/fw/diagnostics.hpp"
#include "usv/hal/can_bus.hpp"

namespace usv::fw {

class BusPort {
 public:
  // Keeps references: all must outlive the port.
  BusPort(hal::CanBus& bus, const AddressClaimer& claims, FirmwareDiagnostics& diag,
          AlarmLog& alarms) noexcept
      : bus_(bus), claims_(claims), diag_(diag), alarms_(alarms) {}

  void send(const hal::CanFrame& f, std::uint64_t now_us) noexcept {
    if (!claims_.may_transmit(now_us)) {
      ++diag_.tx_held_back;
      return;
    }
    transmit(f, now_us);
  }
  void transmit(const hal::CanFrame& f, std::uint64_t now_us) noexcept;
  [[nodiscard]] hal::CanStatus receive(hal::CanFrame& f) noexcept { return bus_.receive(f); }
  [[nodiscard]] hal::CanBusState state() const noexcept { return bus_.state(); }
  [[nodiscard]] hal::CanStatus set_filters(const hal::CanFilter* f, std::size_t n) noexcept {
    return bus_.set_filters(f, n);
  }
  [[nodiscard]] bool may_transmit(std::uint64_t now_us) const noexcept {
    return claims_.may_transmit(now_us);
  }

  // The bus's answer to a receive or send: a fault raises the bus-fault alarm, the first
  // success after one clears it and asks for a claim again.
  void result(hal::CanStatus s, std::uint64_t now_us) noexcept {
    if (s == hal::CanStatus::kOk && !faulted_) return;  // the common case, every frame
    change(s, now_us);
  }
  // An interface that comes back idle: its state says so even with nothing to read.
  void recover_if_idle(std::uint64_t now_us) noexcept {
    if (faulted_ && bus_.state() == hal::CanBusState::kErrorActive) {
      result(hal::CanStatus::kOk, now_us);
    }
  }
  // True once after a recovery: claim again (and ask for everyone's claims).
  [[nodiscard]] bool take_reclaim() noexcept {
    const bool r = reclaim_;
    reclaim_ = false;
    return r;
  }

 private:
  void change(hal::CanStatus s, std::uint64_t now_us) noexcept;

  hal::CanBus& bus_;
  const AddressClaimer& claims_;
  FirmwareDiagnostics& diag_;
  AlarmLog& alarms_;
  bool faulted_ = false;
  bool reclaim_ = false;
};

}  // namespace usv::fw
