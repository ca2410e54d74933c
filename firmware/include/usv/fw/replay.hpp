#pragma once
// Replay: the same Autopilot::run_tick, fed offline from a recorded candump -L log.
//
// The log is read whole through read_bounded_file (a regular file of at most
// kMaxReplayLogBytes) and split by n2k::CandumpReader: a line longer than
// kMaxCandumpLogLine, one holding a NUL byte and one the parser refuses is a bad line,
// reported with its exact line number and skipped whole.
//
// Time comes from the log, and only forward. A frame stamped before the last accepted
// one (a backward step) or more than kReplayMaxForwardJumpUs after it (a "future"
// timestamp: a clock set wrong, a corrupted stamp) is a bad line: counted and reported,
// never allowed to move the replay clock.
//
// Tick times: the autopilot's own 127245 frames in the log (our source address) mark the
// ticks the log was recorded on, when they are the log's clock: one per 80 ms slot of the
// grid anchored at the first of them, within the first half of the slot (a real tick
// sends late, never early); a second own frame in a slot or one in the second half is
// not a tick (a spoofer or a duplicate; counted). They are the clock when they mark at
// least half of the slots the log spans; otherwise ticks are an 80 ms grid from the
// first frame's time, so a few frames spoofed from our address cannot stand in for the
// clock. Either way the tick list is never stored: ticks are produced as the replay
// runs. On the grid, a silence longer than kReplaySilenceSkipUs is ticked through for
// that long, then the ticks up to the next frame are skipped (counted and reported)
// rather than run one by one.
//
// Before each tick every logged frame stamped at or before the tick time is delivered
// (through the same acceptance filters the kernel would apply), with its logged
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
#include "usv/fw/modes.hpp"
#include "usv/fw/telemetry.hpp"
#include "usv/hal/can_bus.hpp"
#include "usv/hal/can_frame.hpp"

namespace usv::fw {

// A timestamp this far after the last accepted one is refused as a future timestamp:
// a day, longer than any pause in one recording (a log spliced from two days is two
// logs).
inline constexpr std::uint64_t kReplayMaxForwardJumpUs = 86'400'000'000ULL;
// No log is stamped after this (the year 5138; candump's stamps are Unix time): a later
// stamp is a future timestamp whatever came before, which keeps the tick arithmetic far
// from 64-bit overflow.
inline constexpr std::uint64_t kReplayMaxTimestampUs = 100'000'000'000'000'000ULL;
// A silence this long is ticked through before the rest of it is skipped: longer than
// the longest silence the board's timeouts react to (timeouts.position_s at most 60 s,
// then timeouts.dead_reckoning_limit_s at most 120 s), so every failsafe has fired.
inline constexpr std::uint64_t kReplaySilenceSkipUs = 200'000'000ULL;
// At most this many bad lines are reported one by one; the rest are counted.
inline constexpr std::uint64_t kReplayMaxBadLineMessages = 20;

struct ReplayResult {
  std::uint64_t lines = 0;
  std::uint64_t frames = 0;
  std::uint64_t skipped_lines = 0;        // not starting with '(' (as canplayer)
  std::uint64_t bad_lines = 0;            // refused (reported with the line number), all kinds
  std::uint64_t backward_timestamps = 0;  // of bad_lines: stamped before the last frame
  std::uint64_t future_timestamps = 0;    // of bad_lines: beyond kReplayMaxForwardJumpUs
  std::uint64_t own_frames_off_grid = 0;  // own 127245 frames not taken as ticks
  std::uint64_t ticks = 0;
  std::uint64_t skipped_ticks = 0;  // grid slots not run: silences, slots the log lacks
  std::uint64_t gaps = 0;           // silences whose ticks were skipped
  std::uint64_t frames_sent = 0;
  bool ticks_from_log = false;  // tick times taken from our own 127245 frames
  double engaged_at_s = 0.0;    // --engage: accepted this long after the first frame (NaN: never)
  std::uint64_t engage_refusals = 0;  // --engage: commands refused before (or instead of) that
};

// Runs the replay. Offline: allocates (the log and its frames are held in memory, at
// most kMaxReplayLogBytes plus one CanFrame a line), file I/O; time linear in the log's
// size and span (silences skipped as above). Returns 0 on success; 1 with a message in
// `error` when the log cannot be read (missing, not a regular file, over the limit),
// holds no frame, the outputs cannot be written, or the Autopilot refuses the
// configuration.
// With engage (usv-autopilot --engage): the operator's command `engage_command` is given
// at the first tick at or after engage_at_s seconds from the log's first frame, and again
// once a second of log time while the mode machine refuses it (each refusal logged with
// its reason); result.engaged_at_s tells when it was accepted (NaN: never).
struct ReplayEngage {
  bool engage = false;
  ModeCommand command = ModeCommand::kHeadingHold;
  double at_s = 5.0;
};
int run_replay(const BoardConfig& board, const MissionConfig& mission, const char* log_path,
               const char* out_dir, Logger& logger, ReplayResult& result, std::string& error,
               const ReplayEngage& engage = ReplayEngage{});

// The bus run_replay() reads the log through, over frames (in log order; they must
// outlive it): receive() hands out, in order, each frame stamped at or before the replay
// time (0 until the replay sets it) that passes the acceptance filters; send() writes a
// candump -L line for iface to out (which must stay open). Public so that the HAL's filter
// contract (tests/hal/can_filter_contract.hpp) runs on the replay as on every backend.
// Allocates the bus once; no heap in its calls.
[[nodiscard]] std::unique_ptr<hal::CanBus> make_replay_bus(const std::vector<hal::CanFrame>& frames,
                                                           std::FILE* out, const char* iface);

}  // namespace usv::fw
