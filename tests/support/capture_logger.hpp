#pragma once
// A Logger that keeps every line, for tests that check what a stage or the autopilot said.
// Allocates (one string a line): test code only, never in a no-allocation scope.
#include <string>
#include <vector>

#include "usv/fw/telemetry.hpp"

namespace usv::fw::test {

class Lines final : public Logger {
 public:
  void line(const char* text) noexcept override { lines.emplace_back(text); }
  // How many of the lines contain `needle`.
  [[nodiscard]] int count(const std::string& needle) const {
    int n = 0;
    for (const auto& l : lines) n += l.find(needle) != std::string::npos ? 1 : 0;
    return n;
  }
  std::vector<std::string> lines;
};

}  // namespace usv::fw::test
