#include "usv/sim/loopback_peer.hpp"

#include <algorithm>
#include <cstdio>

#include "usv/fw/autopilot.hpp"
#include "usv/fw/board_config.hpp"
#include "usv/fw/lockstep_bus.hpp"
#include "usv/fw/mission_config.hpp"
#include "usv/fw/telemetry.hpp"

namespace usv::sim {

struct LoopbackFirmware::Impl {
  // The firmware's log lines into a file, one a line; nothing when there is no file. A line
  // that cannot be written is dropped (the Logger contract: it cannot fail); the run's
  // outputs do not depend on it. (A member type of Impl, not in an anonymous namespace:
  // Impl has external linkage.)
  class FileLogger final : public fw::Logger {
   public:
    explicit FileLogger(std::FILE* f) : f_(f) {}
    void line(const char* text) noexcept override {
      if (f_ != nullptr) std::fprintf(f_, "%s\n", text);
    }
    void identified(const char* vessel_table) noexcept override {
      if (f_ != nullptr) std::fprintf(f_, "identified [vessel] table:\n%s\n", vessel_table);
    }

   private:
    std::FILE* f_;
  };

  Impl(hal::LoopbackNetwork& net, std::FILE* log) : bus(net, 4096), logger(log) {}
  fw::BoardConfig board;
  fw::MissionConfig mission;
  hal::LoopbackBus bus;
  std::unique_ptr<fw::LockstepBus> lockstep;  // over bus, once the board file is read
  FileLogger logger;
  std::unique_ptr<fw::Autopilot> ap;
  std::uint64_t iterations_max = 0;
  std::uint64_t sim_now_us = 0;
};

LoopbackFirmware::LoopbackFirmware(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
LoopbackFirmware::~LoopbackFirmware() = default;

std::unique_ptr<LoopbackFirmware> LoopbackFirmware::create(const std::string& board_path,
                                                           const std::string& scenario_path,
                                                           hal::LoopbackNetwork& net,
                                                           std::FILE* log, std::string& error) {
  auto impl = std::make_unique<Impl>(net, log);
  fw::ConfigError err;
  if (fw::load_board(board_path, impl->board, err) != fw::ConfigStatus::kOk) {
    error = err.message;
    return nullptr;
  }
  if (fw::load_mission(scenario_path, impl->mission, err) != fw::ConfigStatus::kOk) {
    error = err.message;
    return nullptr;
  }
  impl->lockstep =
      std::make_unique<fw::LockstepBus>(impl->bus, impl->board.proprietary_manufacturer_code);
  impl->ap =
      std::make_unique<fw::Autopilot>(impl->board, impl->mission, *impl->lockstep, impl->logger);
  char why[256] = {};
  if (impl->ap->init(why, sizeof why) != fw::AutopilotStatus::kOk) {
    error = std::string("autopilot init: ") + why;
    return nullptr;
  }
  impl->ap->start(0);
  return std::unique_ptr<LoopbackFirmware>(new LoopbackFirmware(std::move(impl)));
}

bool LoopbackFirmware::pump(std::uint64_t now_us) {
  (void)now_us;  // time comes from the clock frame, as in usv-autopilot --lockstep
  bool ran = false;
  fw::ClockMsg c;
  // The same sequence as fw::run_lockstep (firmware/src/runners.cpp): frames before the
  // clock frame are handled at the previous tick's time, then the tick runs at the clock's.
  for (;;) {
    impl_->ap->receive_frames(impl_->sim_now_us);
    if (!impl_->lockstep->take_clock(c)) break;
    if (c.time_us >= impl_->sim_now_us) impl_->sim_now_us = c.time_us;
    impl_->ap->run_tick(impl_->sim_now_us);
    impl_->iterations_max =
        std::max<std::uint64_t>(impl_->iterations_max, impl_->ap->last_tick().iterations);
    ran = true;
  }
  return ran;
}

void LoopbackFirmware::collect(FirmwareFigures& fig) const {
  const fw::FirmwareDiagnostics& d = impl_->ap->diagnostics();
  fig.qp_iterations_max = impl_->iterations_max;
  fig.qp_fallbacks = d.solver_fallbacks;
  fig.tick_overruns = d.overruns;
  fig.frames_rejected += d.frames_rejected;
}

}  // namespace usv::sim
