// The CanBus and acceptance-filter contract suites against SocketCAN on a real kernel
// vcan (label vcan; run through scripts/vcan-run, which provides vcan0 and vcan1 and root).
#include <algorithm>
#include <cstdio>
#include <cstdlib>

#include "can_bus_contract.hpp"
#include "can_filter_contract.hpp"
#include "usv/hal/posix_clock.hpp"
#include "usv/hal/socketcan_bus.hpp"

namespace usv::hal::test {
namespace {

const char* test_ifname() {
  const char* env = std::getenv("USV_VCAN_IF");
  return env != nullptr && *env != '\0' ? env : "vcan0";
}

bool ip_link(const char* args) {
  std::string cmd = std::string("ip link set dev ") + test_ifname() + " " + args;
  return std::system(cmd.c_str()) == 0;
}

struct SocketCanBackend {
  static constexpr bool kRealTime = true;
  // Realtime->monotonic offset error plus emulation jitter under QEMU TCG.
  static constexpr std::uint64_t kTimestampSlackUs = 2000;

  ~SocketCanBackend() {
    if (touched_link) (void)ip_link("up");
  }
  bool setup(std::string& why) {
    SocketCanOptions opts;
    opts.recovery_retry_interval_us = 10000;  // keep the down/up test short
    const SocketCanOpenResult ra = a.open(test_ifname(), opts);
    const SocketCanOpenResult rc = c.open(test_ifname(), opts);
    if (ra.status != CanStatus::kOk || rc.status != CanStatus::kOk) {
      why = std::string(ra.message) + " / " + rc.message;
      return false;
    }
    return true;
  }
  CanBus& tx() { return a; }
  CanBus& rx() { return c; }
  std::uint64_t now_us() { return clock.now_us(); }
  void let_time_pass(std::uint64_t us) { clock.sleep_until_us(clock.now_us() + us); }
  void set_link_up(bool up) {
    touched_link = true;
    ASSERT_TRUE(ip_link(up ? "up" : "down"));
  }
  void inject(std::uint32_t error_class, std::uint8_t ctrl) {
    const std::uint8_t data[8] = {0, ctrl, 0, 0, 0, 0, 0, 0};
    ASSERT_EQ(a.inject_error_frame(error_class, data), CanStatus::kOk);
    ASSERT_EQ(c.wait_readable(1000000), CanStatus::kOk);
  }
  void inject_bus_off_at_rx() { inject(CanErrorClass::kBusOff, 0); }
  void inject_error_passive_at_rx() {
    inject(CanErrorClass::kController, CanErrorClass::kCtrlRxPassive);
  }
  void inject_restart_at_rx() { inject(CanErrorClass::kRestarted, 0); }
  // Sum over CPUs of the "dropped" column (2nd, hex) of /proc/net/softnet_stat.
  std::uint64_t system_drops() {
    std::FILE* f = std::fopen("/proc/net/softnet_stat", "r");
    if (f == nullptr) return 0;
    std::uint64_t sum = 0;
    char line[512];
    while (std::fgets(line, sizeof line, f) != nullptr) {
      unsigned long long processed = 0, dropped = 0;
      if (std::sscanf(line, "%llx %llx", &processed, &dropped) == 2) sum += dropped;
    }
    std::fclose(f);
    return sum;
  }

  PosixMonotonicClock clock;
  SocketCanBus a;
  SocketCanBus c;
  bool touched_link = false;
};

INSTANTIATE_TYPED_TEST_SUITE_P(SocketCan, CanBusContract, SocketCanBackend, BackendName);

// The kernel does the filtering here. A third socket without filters (the witness) hears
// every frame sent: the kernel hands each frame to all matching sockets of the interface
// in one pass, so once the witness holds a chunk, rx holds all of it that passed (give or
// take the end of that pass on another CPU: hence one short wait before the last drain),
// and no frame is missed for want of a long settling time.
struct SocketCanFilterBackend {
  static constexpr std::size_t kChunk = 64;  // well inside a default socket buffer

  bool setup(std::string& why) {
    const SocketCanOpenResult ra = a.open(test_ifname());
    const SocketCanOpenResult rc = c.open(test_ifname());
    const SocketCanOpenResult rw = witness.open(test_ifname());
    if (ra.status != CanStatus::kOk || rc.status != CanStatus::kOk || rw.status != CanStatus::kOk) {
      why = std::string(ra.message) + " / " + rc.message + " / " + rw.message;
      return false;
    }
    return true;
  }
  CanBus& rx() { return c; }
  std::vector<CanFrame> carry(const std::vector<CanFrame>& frames) {
    std::vector<CanFrame> got;
    for (std::size_t start = 0; start < frames.size(); start += kChunk) {
      const std::size_t end = std::min(frames.size(), start + kChunk);
      for (std::size_t i = start; i < end; ++i) {
        CanStatus s = a.send(frames[i]);
        for (int retry = 0; s == CanStatus::kWouldBlock && retry < 100; ++retry) {
          clock.sleep_until_us(clock.now_us() + 1000);
          s = a.send(frames[i]);
        }
        EXPECT_EQ(s, CanStatus::kOk) << to_string(s);
      }
      std::size_t heard = 0;
      while (heard < end - start) {
        CanFrame f;
        const CanStatus s = witness.receive(f);
        if (s == CanStatus::kOk) {
          ++heard;
        } else if (s != CanStatus::kWouldBlock ||
                   witness.wait_readable(2000000) != CanStatus::kOk) {
          ADD_FAILURE() << "witness heard " << heard << " of " << end - start << " frames";
          break;
        }
      }
      CanFrame f;
      while (c.receive(f) == CanStatus::kOk) got.push_back(f);
      if (c.wait_readable(1000) == CanStatus::kOk) {
        while (c.receive(f) == CanStatus::kOk) got.push_back(f);
      }
    }
    EXPECT_EQ(c.counters().rx_dropped_overflow, 0u);
    EXPECT_EQ(witness.counters().rx_dropped_overflow, 0u);
    return got;
  }

  PosixMonotonicClock clock;
  SocketCanBus a;
  SocketCanBus c;
  SocketCanBus witness;
};

INSTANTIATE_TYPED_TEST_SUITE_P(SocketCan, CanFilterContract, SocketCanFilterBackend, BackendName);

}  // namespace
}  // namespace usv::hal::test
