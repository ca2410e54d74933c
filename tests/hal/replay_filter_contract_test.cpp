// The acceptance-filter contract against the replay's bus (usv::fw::make_replay_bus, the
// bus run_replay() feeds the autopilot through), so an offline replay accepts and refuses
// frames exactly as the kernel does on the boat (label unit).
#include <cstdio>
#include <memory>

#include "can_filter_contract.hpp"
#include "usv/fw/replay.hpp"

namespace usv::hal::test {
namespace {

// The log grows as frames are carried: the replay's bus reads it in order, and frames
// stamped 0 are deliverable at the replay time it starts with.
struct ReplayFilterBackend {
  ~ReplayFilterBackend() {
    bus.reset();
    if (out != nullptr) std::fclose(out);
  }
  bool setup(std::string& why) {
    out = std::tmpfile();
    if (out == nullptr) {
      why = "tmpfile() failed";
      return false;
    }
    bus = fw::make_replay_bus(log, out, "can0");
    return bus != nullptr;
  }
  CanBus& rx() { return *bus; }
  std::vector<CanFrame> carry(const std::vector<CanFrame>& frames) {
    for (CanFrame f : frames) {
      f.timestamp_us = 0;
      log.push_back(f);
    }
    std::vector<CanFrame> got;
    CanFrame f;
    while (bus->receive(f) == CanStatus::kOk) got.push_back(f);
    return got;
  }

  std::vector<CanFrame> log;
  std::FILE* out = nullptr;
  std::unique_ptr<CanBus> bus;
};

INSTANTIATE_TYPED_TEST_SUITE_P(Replay, CanFilterContract, ReplayFilterBackend, BackendName);

}  // namespace
}  // namespace usv::hal::test
