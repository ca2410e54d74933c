#include "usv/fw/replay.hpp"

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string_view>

#include "usv/fw/autopilot.hpp"
#include "usv/fw/runners.hpp"
#include "usv/hal/can_bus.hpp"
#include "usv/n2k/can_id.hpp"
#include "usv/n2k/candump_log.hpp"

namespace usv::fw {
namespace {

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

int run_replay(const BoardConfig& board, const MissionConfig& mission, const char* log_path,
               const char* out_dir, Logger& logger, ReplayResult& result, std::string& error) {
  result = ReplayResult{};
  std::FILE* in = std::fopen(log_path, "r");
  if (in == nullptr) {
    error = std::string(log_path) + ": cannot open: " + std::strerror(errno);
    return 1;
  }
  std::vector<hal::CanFrame> frames;
  std::vector<std::uint64_t> own_ticks;
  std::vector<std::size_t> own_index;
  char iface[32] = "can0";
  bool have_iface = false;
  char line[512];
  while (std::fgets(line, sizeof line, in) != nullptr) {
    ++result.lines;
    n2k::CandumpRecord rec;
    const n2k::CandumpStatus s = n2k::parse_candump_line(std::string_view(line), rec);
    if (s == n2k::CandumpStatus::kSkip) {
      ++result.skipped_lines;
      continue;
    }
    if (s != n2k::CandumpStatus::kOk) {
      ++result.bad_lines;
      char msg[96];
      std::snprintf(msg, sizeof msg, "replay: %s:%llu: %s line ignored", log_path,
                    static_cast<unsigned long long>(result.lines), n2k::to_string(s));
      logger.line(msg);
      continue;
    }
    if (!have_iface) {
      std::snprintf(iface, sizeof iface, "%.*s", static_cast<int>(rec.interface_len),
                    rec.interface.data());
      have_iface = true;
    }
    rec.frame.timestamp_us = rec.timestamp_us;
    if (!frames.empty() && rec.timestamp_us < frames.back().timestamp_us) {
      // candump logs are in receive order; a step back is kept in place (stamp clamped) so
      // frame order is preserved.
      rec.frame.timestamp_us = frames.back().timestamp_us;
    }
    frames.push_back(rec.frame);
    if (rec.frame.extended) {
      const n2k::CanId id = n2k::parse_id(rec.frame.id);
      if (id.pgn == n2k::pgn::kRudder && id.source == board.preferred_address) {
        own_ticks.push_back(rec.frame.timestamp_us);
        own_index.push_back(frames.size() - 1);
      }
    }
  }
  std::fclose(in);
  result.frames = frames.size();
  if (frames.empty()) {
    error = std::string(log_path) + ": no CAN frames in the log";
    return 1;
  }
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
  char why[256] = {};
  if (ap.init(why, sizeof why) != AutopilotStatus::kOk) {
    error = why;
    std::fclose(out);
    return 1;
  }
  std::vector<std::uint64_t> ticks;
  if (!own_ticks.empty()) {
    result.ticks_from_log = true;
    ticks = own_ticks;
  } else {
    for (std::uint64_t t = frames.front().timestamp_us + kTickPeriodUs;
         t <= frames.back().timestamp_us + kTickPeriodUs; t += kTickPeriodUs) {
      ticks.push_back(t);
    }
  }
  // Start (address claim) just before the first tick, as the real run did.
  const std::uint64_t t0 = frames.front().timestamp_us;
  bus.set_time(t0, 0);
  ap.start(t0);
  for (std::size_t i = 0; i < ticks.size(); ++i) {
    if (result.ticks_from_log) {
      bus.set_time(ticks[i], own_index[i]);
    } else {
      bus.set_time(ticks[i]);
    }
    ap.run_tick(ticks[i]);
    TickStart t;
    t.index = i;
    t.due_us = ticks[i];
    t.now_us = ticks[i];
    csv.write_row(ap, t, false);
  }
  result.ticks = ticks.size();
  result.frames_sent = bus.sent();
  csv.close();
  std::fclose(out);
  return 0;
}

}  // namespace usv::fw
