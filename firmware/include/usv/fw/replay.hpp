#pragma once
// Replay: the same Autopilot::run_tick, fed offline from a recorded candump -L log.
//
// Time comes from the log. Tick times: the timestamps of the autopilot's own 127245
// frames in the log (our source address), when the log has them, so a sea-trial log is
// re-run on exactly the ticks it was recorded on; otherwise an 80 ms grid from the first
// frame's time. Before each tick every logged frame stamped at or before the tick time is
// delivered (through the same acceptance filters the kernel would apply), with its logged
// timestamp as the receive time. The autopilot's own logged frames are ignored (counted as
// own-address frames), so the output is what the code under test would have sent.
//
// Outputs in out_dir: commands.log (candump -L of every frame it would have sent, stamped
// with the tick time) and ticks.csv (CsvWriter columns, timing columns 0).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "usv/fw/board_config.hpp"
#include "usv/fw/mission_config.hpp"
#include "usv/fw/telemetry.hpp"
#include "usv/hal/can_bus.hpp"
#include "usv/hal/can_frame.hpp"

namespace usv::fw {

struct ReplayResult {
  std::uint64_t lines = 0;
  std::uint64_t frames = 0;
  std::uint64_t skipped_lines = 0;  // not starting with '(' (as canplayer)
  std::uint64_t bad_lines = 0;      // malformed (reported with the line number)
  std::uint64_t ticks = 0;
  std::uint64_t frames_sent = 0;
  bool ticks_from_log = false;  // tick times taken from our own 127245 frames
};

// Runs the replay. Offline: allocates (the log is loaded into memory), file I/O.
// Returns 0 on success; 1 with a message in `error` when the log cannot be read, the
// outputs cannot be written, or the Autopilot refuses the configuration.
int run_replay(const BoardConfig& board, const MissionConfig& mission, const char* log_path,
               const char* out_dir, Logger& logger, ReplayResult& result, std::string& error);

// The bus run_replay() reads the log through, over frames (in log order; they must
// outlive it): receive() hands out, in order, each frame stamped at or before the replay
// time (0 until the replay sets it) that passes the acceptance filters; send() writes a
// candump -L line for iface to out (which must stay open). Public so that the HAL's filter
// contract (tests/hal/can_filter_contract.hpp) runs on the replay as on every backend.
// Allocates the bus once; no heap in its calls.
[[nodiscard]] std::unique_ptr<hal::CanBus> make_replay_bus(const std::vector<hal::CanFrame>& frames,
                                                           std::FILE* out, const char* iface);

}  // namespace usv::fw
