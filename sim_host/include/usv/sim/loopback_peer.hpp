#pragma once
// The firmware linked into the simulator for fast runs: a real usv::fw::Autopilot on its
// own LoopbackBus node, behind a fw::LockstepBus exactly as usv-autopilot --lockstep is. It
// sees only CAN frames; the simulator's clock frames, taken out by the LockstepBus, make it
// tick.
#include <cstdio>
#include <memory>
#include <string>

#include "usv/hal/loopback_bus.hpp"
#include "usv/sim/runner.hpp"

namespace usv::sim {

class LoopbackFirmware final : public FirmwarePeer {
 public:
  // Loads the board and mission files (the scenario file is the mission, as for
  // usv-autopilot --mission), builds the Autopilot, init() + start(0). Allocates.
  // Its log lines (what usv-autopilot writes to stderr) go to `log`, an open file the
  // caller owns and keeps open for the run (usv-sim: DIR/autopilot.log), or nowhere when
  // it is null. Returns null with a message when a file is bad or the controller refuses.
  static std::unique_ptr<LoopbackFirmware> create(const std::string& board_path,
                                                  const std::string& scenario_path,
                                                  hal::LoopbackNetwork& net, std::FILE* log,
                                                  std::string& error);
  ~LoopbackFirmware() override;

  bool pump(std::uint64_t now_us) override;
  void collect(FirmwareFigures& fig) const override;
  [[nodiscard]] bool in_process() const override { return true; }

 private:
  struct Impl;
  explicit LoopbackFirmware(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace usv::sim
