#pragma once
// The lock-step simulation over a CAN bus. Per 0.08 s tick k (t_k = k * 80 ms):
//   1. the sensor frames due in (t_{k-1}, t_k] were sent while integrating up to t_k;
//   2. the simulator sends the clock frame for tick k (PGN 65404);
//   3. it waits for the autopilot's 127245 angle order of that tick (timeout counted,
//      the previous order kept), logging every frame it sees;
//   4. it records the trajectory row of t_k and integrates to t_{k+1} in fixed RK4 steps
//      with that order, sending sensor frames when they fall due.
// Nothing in the loop reads the wall clock (it is used only for timeouts and --realtime),
// so a run over a real vcan and a run over the in-process loopback give the same frames
// and the same trajectory.
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "usv/hal/can_bus.hpp"
#include "usv/hal/clock.hpp"
#include "usv/hal/manual_clock.hpp"
#include "usv/sim/metrics.hpp"
#include "usv/sim/scenario.hpp"
#include "usv/sim/sim_frames.hpp"

namespace usv::sim {

// Whatever stands on the other side of the bus.
class FirmwarePeer {
 public:
  virtual ~FirmwarePeer() = default;
  FirmwarePeer() = default;
  FirmwarePeer(const FirmwarePeer&) = delete;
  FirmwarePeer& operator=(const FirmwarePeer&) = delete;
  // In-process: let the firmware take the frames queued for it and run its tick when it
  // finds the clock frame. A separate process needs nothing here (returns false).
  virtual bool pump(std::uint64_t now_us) = 0;
  // Figures only the firmware knows, after the run (in-process only; default: nothing).
  virtual void collect(FirmwareFigures& fig) const { (void)fig; }
  [[nodiscard]] virtual bool in_process() const = 0;
};

struct RunOptions {
  std::string out_dir;         // trajectory.csv, metrics.json, candump.log go here
  std::string iface = "sim0";  // interface name written into candump.log
  std::string bus_mode = "loopback";
  std::uint64_t step_us = 10000;                // integration step (divides 80,000)
  std::uint32_t tick_timeout_ms = 5000;         // wait for each 127245 (external firmware)
  std::uint32_t startup_timeout_ms = 60000;     // wait for the autopilot's address claim
  std::uint32_t max_consecutive_timeouts = 25;  // then the run is abandoned
  bool realtime = false;                        // pace ticks at 80 ms of wall time
  bool progress = false;                        // one progress line per simulated second on stderr
  double stop_after_goal_s = 2.0;               // keep running this long after the goal is reached
};

enum class RunStatus : std::uint8_t {
  kOk,           // ran to the goal or duration, no collision
  kCollision,    // ran, but the hull touched an obstacle
  kNoFirmware,   // the autopilot never answered (startup or too many timeouts)
  kBusError,     // sending failed persistently
  kOutputError,  // an output file could not be written
};

[[nodiscard]] const char* to_string(RunStatus s) noexcept;

struct RunResult {
  RunStatus status = RunStatus::kOk;
  std::string message;
  Metrics metrics;
  std::vector<TrajectoryRow> rows;
};

// Runs the scenario. `bus` is the simulator's node; `wall` times the waits; `stamp` (may
// be null) is set to the simulated time before each send so a loopback network stamps
// frames deterministically; `peer` is the in-process firmware or null for a separate
// process. Allocates (rows, logs). Cost: duration / step RK4 steps plus the frames.
[[nodiscard]] RunResult run_lockstep(const Scenario& sc, const SimAddresses& addresses,
                                     hal::CanBus& bus, hal::MonotonicClock& wall,
                                     hal::ManualClock* stamp, FirmwarePeer* peer,
                                     const RunOptions& opt);

// Formats one candump -L line "(sssssssss.uuuuuu) iface ID#DATA". O(len).
[[nodiscard]] std::string candump_line(const hal::CanFrame& f, std::uint64_t t_us,
                                       const std::string& iface);

}  // namespace usv::sim
