#include "usv/fw/replay.hpp"

#include <sys/stat.h>

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <string_view>

#include "usv/fw/autopilot.hpp"
#include "usv/fw/bounded_file.hpp"
#include "usv/fw/runners.hpp"
#include "usv/hal/can_bus.hpp"
#include "usv/n2k/can_id.hpp"
#include "usv/n2k/candump_log.hpp"
#include "usv/n2k/candump_reader.hpp"

namespace usv::fw {
namespace {

// The output directory and its parents, as `mkdir -p` makes them (a replay of a sea trial
// should not fail because DIR is new). False with a message naming the part that is not a
// directory or cannot be made.
bool make_directories(const std::string& dir, std::string& error) {
  if (dir.empty()) {
    error = "--out: empty directory name";
    return false;
  }
  for (std::size_t end = 1; end <= dir.size(); ++end) {
    if (end < dir.size() && dir[end] != '/') continue;
    const std::string part = dir.substr(0, end);
    struct stat st {};
    if (::stat(part.c_str(), &st) == 0) {
      if (!S_ISDIR(st.st_mode)) {
        error = part + ": not a directory";
        return false;
      }
      continue;
    }
    if (::mkdir(part.c_str(), 0755) != 0 && errno != EEXIST) {
      error = part + ": cannot create directory: " + std::strerror(errno);
      return false;
    }
  }
  return true;
}

// A CanBus over the loaded log: receive() hands out frames stamped at or before the
// current tick time; send() appends a candump line to the output log.
class ReplayBus final : public hal::CanBus {
 public:
  ReplayBus(const std::vector<hal::CanFrame>& frames, std::FILE* out, const char* iface)
      : frames_(frames), out_(out), iface_(iface) {}

  // Frames up to now_us are deliverable; with end_index, only those before that position
  // in the log (the frames logged before our own command of this tick).
  void set_time(std::uint64_t now_us, std::size_t end_index = SIZE_MAX) noexcept {
    now_us_ = now_us;
    end_index_ = end_index;
  }
  [[nodiscard]] std::uint64_t sent() const noexcept { return sent_; }

  hal::CanStatus send(const hal::CanFrame& frame) noexcept override {
    char line[128];
    std::size_t n = 0;
    if (n2k::format_candump_line(frame, iface_, now_us_, line, sizeof line, n) !=
        n2k::CandumpStatus::kOk) {
      ++counters_.tx_errors;
      return hal::CanStatus::kInvalidArgument;
    }
    std::fprintf(out_, "%s\n", line);
    ++counters_.tx_frames;
    ++sent_;
    return hal::CanStatus::kOk;
  }

  hal::CanStatus receive(hal::CanFrame& frame) noexcept override {
    while (deliverable()) {
      const hal::CanFrame& f = frames_[next_++];
      if (!filters_.matches(f)) continue;
      frame = f;
      ++counters_.rx_frames;
      return hal::CanStatus::kOk;
    }
    return hal::CanStatus::kWouldBlock;
  }

  hal::CanStatus wait_readable(std::uint32_t) noexcept override {
    return deliverable() ? hal::CanStatus::kOk : hal::CanStatus::kTimeout;
  }

  hal::CanStatus set_filters(const hal::CanFilter* filters, std::size_t count) noexcept override {
    return hal::to_can_status(filters_.assign(filters, count));
  }

  [[nodiscard]] hal::CanBusState state() const noexcept override {
    return hal::CanBusState::kErrorActive;
  }
  [[nodiscard]] const hal::CanCounters& counters() const noexcept override { return counters_; }

 private:
  bool deliverable() const noexcept {
    return next_ < frames_.size() && next_ < end_index_ && frames_[next_].timestamp_us <= now_us_;
  }

  const std::vector<hal::CanFrame>& frames_;
  std::FILE* out_;
  const char* iface_;
  std::size_t next_ = 0;
  std::size_t end_index_ = SIZE_MAX;
  std::uint64_t now_us_ = 0;
  std::uint64_t sent_ = 0;
  hal::CanFilterSet filters_;  // the kernel's rule, applied as each logged frame is read
  hal::CanCounters counters_{};
};

}  // namespace

std::unique_ptr<hal::CanBus> make_replay_bus(const std::vector<hal::CanFrame>& frames,
                                             std::FILE* out, const char* iface) {
  return std::make_unique<ReplayBus>(frames, out, iface);
}

namespace {

// Refuses a line with its exact number; the first kReplayMaxBadLineMessages are reported.
void bad_line(Logger& logger, const char* log_path, std::uint64_t line, const char* why,
              ReplayResult& result) {
  ++result.bad_lines;
  if (result.bad_lines > kReplayMaxBadLineMessages) return;
  const std::string msg = std::string("replay: ") + log_path + ":" + std::to_string(line) + ": " +
                          why + " line ignored" +
                          (result.bad_lines == kReplayMaxBadLineMessages
                               ? " (further bad lines are counted, not listed)"
                               : "");
  logger.line(msg.c_str());
}

// The tick grid: tick k at base_us + k * kTickPeriodUs.
struct Grid {
  std::uint64_t base_us = 0;
  [[nodiscard]] std::uint64_t at(std::uint64_t k) const noexcept {
    return base_us + k * kTickPeriodUs;
  }
  // The slot holding t (t >= base_us).
  [[nodiscard]] std::uint64_t slot(std::uint64_t t_us) const noexcept {
    return (t_us - base_us) / kTickPeriodUs;
  }
};

// An own 127245 frame taken as the time of its slot's tick.
struct OwnTick {
  std::uint64_t slot = 0;
  std::size_t index = 0;  // in the frame list
};

}  // namespace

int run_replay(const BoardConfig& board, const MissionConfig& mission, const char* log_path,
               const char* out_dir, Logger& logger, ReplayResult& result, std::string& error,
               const ReplayEngage& engage) {
  result = ReplayResult{};
  std::string text;
  if (read_bounded_file(log_path, InputKind::kReplayLog, text, error) != FileReadStatus::kOk) {
    return 1;
  }
  std::vector<hal::CanFrame> frames;
  std::vector<std::size_t> own;  // indices of own 127245 frames
  char iface[32] = "can0";
  bool have_iface = false;
  n2k::CandumpReader reader{std::string_view(text)};
  for (;;) {
    n2k::CandumpRecord rec;
    const n2k::CandumpReader::Result r = reader.next(rec);
    if (r == n2k::CandumpReader::Result::kEnd) break;
    if (r == n2k::CandumpReader::Result::kRejected) {
      bad_line(logger, log_path, reader.line_number(), reader.last_reason(), result);
      continue;
    }
    if (rec.timestamp_us > kReplayMaxTimestampUs) {
      ++result.future_timestamps;
      bad_line(logger, log_path, reader.line_number(), "future-timestamp", result);
      continue;
    }
    if (!frames.empty()) {
      const std::uint64_t last = frames.back().timestamp_us;
      // candump logs are in receive order: a frame stamped before the last one, or far
      // beyond it, carries a wrong stamp and must not move the replay clock.
      if (rec.timestamp_us < last) {
        ++result.backward_timestamps;
        bad_line(logger, log_path, reader.line_number(), "backward-timestamp", result);
        continue;
      }
      if (rec.timestamp_us - last > kReplayMaxForwardJumpUs) {
        ++result.future_timestamps;
        bad_line(logger, log_path, reader.line_number(), "future-timestamp", result);
        continue;
      }
    }
    if (!have_iface) {
      std::snprintf(iface, sizeof iface, "%.*s", static_cast<int>(rec.interface_len),
                    rec.interface.data());
      have_iface = true;
    }
    rec.frame.timestamp_us = rec.timestamp_us;
    frames.push_back(rec.frame);
    if (rec.frame.extended) {
      const n2k::CanId id = n2k::parse_id(rec.frame.id);
      if (id.pgn == n2k::pgn::kRudder && id.source == board.preferred_address) {
        own.push_back(frames.size() - 1);
      }
    }
  }
  text = std::string();  // the frames hold what is needed
  result.lines = reader.stats().lines;
  result.skipped_lines = reader.stats().skipped;
  result.frames = frames.size();
  if (frames.empty()) {
    error = std::string(log_path) + ": no CAN frames in the log";
    return 1;
  }
  // The grid's phase is that of our own first 127245 frame when there is one (the ticks
  // the log was recorded on), else one period after the first frame; it starts at its
  // first point after the first frame, so the ticks before our first command (the
  // address claim's hold-off) are replayed too.
  const std::uint64_t first_us = frames.front().timestamp_us;
  const std::uint64_t last_us = frames.back().timestamp_us;
  Grid grid;
  if (own.empty()) {
    grid.base_us = first_us + kTickPeriodUs;
  } else {
    const std::uint64_t anchor = frames[own.front()].timestamp_us;
    const std::uint64_t back = anchor > first_us ? (anchor - first_us - 1) / kTickPeriodUs : 0;
    grid.base_us = anchor - back * kTickPeriodUs;
  }
  // One own frame per slot, in the first half of it (a tick sends late, never early).
  std::vector<OwnTick> own_ticks;
  for (const std::size_t i : own) {
    const std::uint64_t t = frames[i].timestamp_us;
    const std::uint64_t k = grid.slot(t);
    const bool new_slot = own_ticks.empty() || k > own_ticks.back().slot;
    if (new_slot && t - grid.at(k) < kTickPeriodUs / 2) {
      own_ticks.push_back(OwnTick{k, i});
    } else {
      ++result.own_frames_off_grid;
    }
  }
  result.ticks_from_log = !own_ticks.empty();
  // On the plain grid the last tick is the first one after the last frame. With our own
  // frames, it is the slot of the last of them, or the first grid point at or after the
  // last frame if that comes later (a log that goes on after our last command).
  std::uint64_t last_slot = (last_us + kTickPeriodUs - grid.base_us) / kTickPeriodUs;
  if (!own_ticks.empty()) {
    last_slot = (last_us - grid.base_us + kTickPeriodUs - 1) / kTickPeriodUs;
    if (own_ticks.back().slot > last_slot) last_slot = own_ticks.back().slot;
  }

  if (!make_directories(out_dir, error)) return 1;
  const std::string cmd_path = std::string(out_dir) + "/commands.log";
  const std::string csv_path = std::string(out_dir) + "/ticks.csv";
  std::FILE* out = std::fopen(cmd_path.c_str(), "w");
  if (out == nullptr) {
    error = cmd_path + ": cannot write: " + std::strerror(errno);
    return 1;
  }
  CsvWriter csv;
  if (!csv.open(csv_path.c_str())) {
    error = csv_path + ": cannot write: " + std::strerror(errno);
    std::fclose(out);
    return 1;
  }
  ReplayBus bus(frames, out, iface);
  Autopilot ap(board, mission, bus, logger);
  char why[1024] = {};
  if (ap.init(why, sizeof why) != AutopilotStatus::kOk) {
    error = why;
    std::fclose(out);
    return 1;
  }
  // Start (address claim) at the first frame, as the real run did.
  bus.set_time(first_us, 0);
  ap.start(first_us);
  std::size_t next_own = 0;
  std::size_t seen = 0;    // frames stamped at or before the last tick's time
  std::size_t before = 0;  // frames stamped before this tick's grid time
  std::uint64_t last_frame_us = first_us;
  // --engage: after the tick, so the command sees that tick's sensor state, as an
  // operator's command arriving between ticks does.
  bool engaged = false;
  result.engaged_at_s = std::nan("");
  std::uint64_t engage_next_us = first_us + static_cast<std::uint64_t>(engage.at_s * 1e6);
  for (std::uint64_t k = 0; k <= last_slot; ++k) {
    std::uint64_t now = grid.at(k);
    if (seen < frames.size() && frames[seen].timestamp_us > now &&
        now - last_frame_us > kReplaySilenceSkipUs) {
      // Ticked through the silence long enough: skip to the slot of the next frame.
      const std::uint64_t to = grid.slot(frames[seen].timestamp_us);
      std::uint64_t stop = to;
      if (next_own < own_ticks.size() && own_ticks[next_own].slot < stop) {
        stop = own_ticks[next_own].slot;
      }
      if (stop > k) {
        result.skipped_ticks += stop - k;
        ++result.gaps;
        char msg[160];
        std::snprintf(
            msg, sizeof msg, "replay: %.1f s without a frame after t=%.6f s: %llu ticks skipped",
            static_cast<double>(frames[seen].timestamp_us - last_frame_us) * 1e-6,
            static_cast<double>(last_frame_us) * 1e-6, static_cast<unsigned long long>(stop - k));
        logger.line(msg);
        k = stop;
        now = grid.at(k);
      }
    }
    while (before < frames.size() && frames[before].timestamp_us < now) ++before;
    if (next_own < own_ticks.size() && own_ticks[next_own].slot == k) {
      const std::size_t idx = own_ticks[next_own].index;
      now = frames[idx].timestamp_us;
      bus.set_time(now, idx);
      ++next_own;
    } else if (result.ticks_from_log) {
      // A tick that sent nothing (the claim hold-off, a silence of ours): a frame stamped
      // at its very instant was, as at our logged ticks, taken after it.
      bus.set_time(now, before);
    } else {
      bus.set_time(now);
    }
    while (seen < frames.size() && frames[seen].timestamp_us <= now) {
      last_frame_us = frames[seen].timestamp_us;
      ++seen;
    }
    ap.run_tick(now);
    if (engage.engage && !engaged && now >= engage_next_us) {
      const std::uint64_t refused = ap.diagnostics().commands_refused;
      ap.operator_command(engage.command, now);
      if (ap.diagnostics().commands_refused == refused) {
        engaged = true;
        result.engaged_at_s = static_cast<double>(now - first_us) * 1e-6;
      } else {
        ++result.engage_refusals;
        engage_next_us = now + 1'000'000;  // again in a second of log time
      }
    }
    TickStart t;
    t.index = k;
    t.due_us = grid.at(k);
    t.now_us = now;
    csv.write_row(ap, t, false);
    ++result.ticks;
  }
  result.frames_sent = bus.sent();
  csv.close();
  std::fclose(out);
  return 0;
}

}  // namespace usv::fw
