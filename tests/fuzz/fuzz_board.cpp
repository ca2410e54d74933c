// Fuzz target: the board file loader (firmware/config: board_loader.cpp, toml_reader.cpp)
// on arbitrary text, through load_board_from_string.
//
// Promises checked besides memory safety, undefined behaviour and hangs: a refusal has a
// status, a message that starts with the file name, and the same status in the error; an
// accepted board has finite, positive vessel and rudder figures within their documented
// ranges and NUL-terminated strings.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "fuzz_check.hpp"
#include "usv/fw/board_config.hpp"

namespace {
constexpr std::string_view kName = "fuzz-board.toml";
constexpr double kPi = 3.141592653589793;

bool finite_positive(double v) { return std::isfinite(v) && v > 0.0; }
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  usv::fw::BoardConfig board;
  usv::fw::ConfigError err;
  const usv::fw::ConfigStatus s = usv::fw::load_board_from_string(text, kName, board, err);
  if (s != usv::fw::ConfigStatus::kOk) {
    USV_FUZZ_REQUIRE(err.status == s);
    USV_FUZZ_REQUIRE(!err.message.empty());
    USV_FUZZ_REQUIRE(std::string_view(err.message).substr(0, kName.size()) == kName);
    return 0;
  }
  USV_FUZZ_REQUIRE(finite_positive(board.vessel_K_per_s) && finite_positive(board.vessel_T_s));
  USV_FUZZ_REQUIRE(finite_positive(board.nominal_speed_mps));
  USV_FUZZ_REQUIRE(finite_positive(board.rudder_limit_rad) && board.rudder_limit_rad <= kPi / 2);
  USV_FUZZ_REQUIRE(finite_positive(board.rudder_rate_limit_radps));
  USV_FUZZ_REQUIRE(std::isfinite(board.rudder_deadband_rad) && board.rudder_deadband_rad >= 0.0 &&
                   board.rudder_deadband_rad < board.rudder_limit_rad);
  USV_FUZZ_REQUIRE(board.preferred_address <= 253);
  USV_FUZZ_REQUIRE(board.proprietary_manufacturer_code <= 2047);
  USV_FUZZ_REQUIRE(board.heading_timeout_us > 0 && board.rate_timeout_us > 0);
  USV_FUZZ_REQUIRE(std::isfinite(board.off_track_alarm_m) &&
                   std::isfinite(board.off_heading_alarm_rad) &&
                   std::isfinite(board.rudder_jam_error_rad));
  USV_FUZZ_REQUIRE(std::isfinite(board.perception_safety_factor) &&
                   std::isfinite(board.perception_eta));
  USV_FUZZ_REQUIRE(std::isfinite(board.heading_noise_deg) &&
                   std::isfinite(board.rate_noise_degps) && std::isfinite(board.position_noise_m));
  USV_FUZZ_REQUIRE(!board.has_magnetic_variation() || std::isfinite(board.magnetic_variation_deg));
  USV_FUZZ_REQUIRE(!board.name.empty() && !board.can_interface.empty());
  return 0;
}
