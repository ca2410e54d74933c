#include <cstdio>

#include "usv/sim/runner.hpp"

namespace usv::sim {

std::string candump_line(const hal::CanFrame& f, std::uint64_t t_us, const std::string& iface) {
  char buf[96];
  int n = std::snprintf(buf, sizeof buf, "(%010llu.%06llu) %s ",
                        static_cast<unsigned long long>(t_us / 1000000u),
                        static_cast<unsigned long long>(t_us % 1000000u), iface.c_str());
  std::string line(buf, n > 0 ? static_cast<std::size_t>(n) : 0u);
  if (f.extended) {
    std::snprintf(buf, sizeof buf, "%08X#",
                  static_cast<unsigned>(f.id & hal::CanFrame::kExtIdMask));
  } else {
    std::snprintf(buf, sizeof buf, "%03X#",
                  static_cast<unsigned>(f.id & hal::CanFrame::kStdIdMask));
  }
  line += buf;
  for (std::size_t i = 0; i < f.len && i < 8; ++i) {
    std::snprintf(buf, sizeof buf, "%02X", static_cast<unsigned>(f.data[i]));
    line += buf;
  }
  return line;
}

}  // namespace usv::sim
