// The CanBus and acceptance-filter contract suites against the in-process loopback
// backend (label unit).
#include "can_bus_contract.hpp"
#include "can_filter_contract.hpp"
#include "usv/hal/loopback_bus.hpp"
#include "usv/hal/manual_clock.hpp"

namespace usv::hal::test {
namespace {

struct LoopbackBackend {
  static constexpr bool kRealTime = false;
  static constexpr std::uint64_t kTimestampSlackUs = 0;  // stamped from the same clock

  bool setup(std::string& /*why*/) { return a.attached() && c.attached(); }
  CanBus& tx() { return a; }
  CanBus& rx() { return c; }
  std::uint64_t now_us() { return clock.now_us(); }
  void let_time_pass(std::uint64_t us) { clock.advance_us(us); }
  void set_link_up(bool up) { net.set_down(!up); }
  void inject_bus_off_at_rx() { c.inject_bus_off(); }
  void inject_error_passive_at_rx() { c.inject_error_passive(); }
  void inject_restart_at_rx() { c.inject_restart(); }
  std::uint64_t system_drops() { return 0; }

  ManualClock clock{5000000};
  LoopbackNetwork net{clock};
  // Queue sizes in the range of a default SocketCAN receive buffer.
  LoopbackBus a{net, 256};
  LoopbackBus c{net, 256};
};

INSTANTIATE_TYPED_TEST_SUITE_P(Loopback, CanBusContract, LoopbackBackend, BackendName);

struct LoopbackFilterBackend {
  bool setup(std::string& why) {
    if (!a.attached() || !c.attached()) why = "loopback nodes not attached";
    return a.attached() && c.attached();
  }
  CanBus& rx() { return c; }
  std::vector<CanFrame> carry(const std::vector<CanFrame>& frames) {
    for (const CanFrame& f : frames) EXPECT_EQ(a.send(f), CanStatus::kOk);
    std::vector<CanFrame> got;
    CanFrame f;
    while (c.receive(f) == CanStatus::kOk) got.push_back(f);
    return got;
  }

  ManualClock clock{5000000};
  LoopbackNetwork net{clock};
  LoopbackBus a{net, 16};
  LoopbackBus c{net, 1024};  // holds a whole carry() without overflow
};

INSTANTIATE_TYPED_TEST_SUITE_P(Loopback, CanFilterContract, LoopbackFilterBackend, BackendName);

}  // namespace
}  // namespace usv::hal::test
