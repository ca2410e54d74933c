#pragma once
// The dispatch of received frames to the stage each is for (docs/architecture.md, step 3):
//   60928 -> Network::on_claim;  our own source address -> counted, dropped;
//   a sensor PGN -> SensorInputs::take;  59904 -> Network / Publisher (or a NACK);
//   the proprietary command -> decoded and trust-checked, handed back to the caller (the
//   mode machine is the Autopilot's);  the obstacle PGNs -> ObstacleTracks.
// Owns only the rate limit of its own log line (untrusted commands). Its inputs are the
// stages it feeds and, per frame, the time and our position estimate (where a detection is
// placed).
//
//   FrameRouter router(board, network, port, alarms, inputs, obstacles, publisher, diag, log);
//   CommandMsg c;
//   if (router.route(frame, now_us, x_m, y_m, c)) handle_command(c, now_us);
//   router.flush(now_us);                              // once per tick
//
// O(1) per frame (a claim: O(addresses)); no heap; nothing fails (counted in diag).
#include <cstdint>

#include "usv/fw/alarm_log.hpp"
#include "usv/fw/board_config.hpp"
#include "usv/fw/bus_codec.hpp"
#include "usv/fw/bus_port.hpp"
#include "usv/fw/diagnostics.hpp"
#include "usv/fw/log_limiter.hpp"
#include "usv/fw/network.hpp"
#include "usv/fw/obstacles.hpp"
#include "usv/fw/publisher.hpp"
#include "usv/fw/sensor_inputs.hpp"
#include "usv/fw/telemetry.hpp"
#include "usv/fw/traffic.hpp"
#include "usv/hal/can_frame.hpp"

namespace usv::fw {

class FrameRouter {
 public:
  // Keeps references: all must outlive the router.
  FrameRouter(const BoardConfig& board, Network& network, BusPort& port, AlarmLog& alarms,
              SensorInputs& inputs, ObstacleTracks& obstacles, Publisher& publisher,
              FirmwareDiagnostics& diag, Logger& log) noexcept
      : board_(board),
        network_(network),
        port_(port),
        alarms_(alarms),
        inputs_(inputs),
        obstacles_(obstacles),
        publisher_(publisher),
        diag_(diag),
        log_(log) {}

  // One frame at now_us (its time is its receive time, or now_us without one). Returns
  // true with `cmd` filled when it is a valid command from the trusted command source;
  // everything else is handled here. (x_m, y_m): our position now, for detections.
  [[nodiscard]] bool route(const hal::CanFrame& f, std::uint64_t now_us, double x_m, double y_m,
                           CommandMsg& cmd) noexcept;
  // The stage AIS frames go to (kept: it must outlive the router). Without one they are
  // counted as unhandled PGNs.
  void set_traffic(Traffic* traffic) noexcept { traffic_ = traffic; }
  // Once per tick: the summary of rate-limited lines.
  void flush(std::uint64_t now_us) noexcept;

 private:
  void iso_request(const hal::CanFrame& f, std::uint8_t destination, std::uint64_t now_us) noexcept;
  // A decoded perception frame (65400/65401) from `sa`: true when it is ours, trusted and
  // valid; otherwise counted (not ours, untrusted, rejected) and false.
  [[nodiscard]] bool perception_frame_ok(n2k::DecodeStatus s, std::uint8_t sa) noexcept;

  const BoardConfig& board_;
  Network& network_;
  BusPort& port_;
  AlarmLog& alarms_;
  SensorInputs& inputs_;
  ObstacleTracks& obstacles_;
  Publisher& publisher_;
  FirmwareDiagnostics& diag_;
  Logger& log_;
  Traffic* traffic_ = nullptr;
  LineBudget untrusted_lines_;  // the log lines of untrusted commands (a flood)
};

}  // namespace usv::fw
