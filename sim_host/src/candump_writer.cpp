#include "usv/n2k/candump_log.hpp"
#include "usv/sim/runner.hpp"

namespace usv::sim {

// The project's one candump -L formatter (usv_nmea2000), so the simulator's logs replay
// through the firmware's --replay and canplayer alike.
std::string candump_line(const hal::CanFrame& f, std::uint64_t t_us, const std::string& iface) {
  char buf[n2k::kMaxCandumpLine + 1];
  std::size_t n = 0;
  if (n2k::format_candump_line(f, iface, t_us, buf, sizeof buf, n) != n2k::CandumpStatus::kOk) {
    return "# unloggable frame";  // canplayer skips lines that do not start with '('
  }
  return std::string(buf, n);
}

}  // namespace usv::sim
