// Fuzz target: the mission file loader (firmware/config: mission_loader.cpp,
// toml_reader.cpp) on arbitrary text, through load_mission_from_string.
//
// Promises checked besides memory safety, undefined behaviour and hangs: a refusal has a
// status, a message that starts with the file name, and the same status in the error; an
// accepted mission has 2..64 finite waypoints, at most 16 obstacles with finite figures
// and a positive diameter, a finite datum, and horizons with 1 <= Nc <= Np.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "fuzz_check.hpp"
#include "usv/fw/mission_config.hpp"

namespace {
constexpr std::string_view kName = "fuzz-mission.toml";
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  usv::fw::MissionConfig m;
  usv::fw::ConfigError err;
  const usv::fw::ConfigStatus s = usv::fw::load_mission_from_string(text, kName, m, err);
  if (s != usv::fw::ConfigStatus::kOk) {
    USV_FUZZ_REQUIRE(err.status == s);
    USV_FUZZ_REQUIRE(!err.message.empty());
    USV_FUZZ_REQUIRE(std::string_view(err.message).substr(0, kName.size()) == kName);
    return 0;
  }
  USV_FUZZ_REQUIRE(!m.name.empty());
  USV_FUZZ_REQUIRE(m.waypoint_count >= 2 && m.waypoint_count <= usv::fw::kMaxWaypoints);
  for (std::size_t i = 0; i < m.waypoint_count; ++i) {
    USV_FUZZ_REQUIRE(std::isfinite(m.waypoints[i].x_m) && std::isfinite(m.waypoints[i].y_m));
  }
  USV_FUZZ_REQUIRE(std::isfinite(m.datum_lat_deg) && std::isfinite(m.datum_lon_deg));
  USV_FUZZ_REQUIRE(std::fabs(m.datum_lat_deg) <= 90.0 && std::fabs(m.datum_lon_deg) <= 180.0);
  USV_FUZZ_REQUIRE(std::isfinite(m.acceptance_radius_m) && m.acceptance_radius_m > 0.0);
  USV_FUZZ_REQUIRE(m.obstacle_count <= usv::fw::kMaxObstacles);
  for (std::size_t i = 0; i < m.obstacle_count; ++i) {
    const usv::fw::MissionObstacle& o = m.obstacles[i];
    USV_FUZZ_REQUIRE(std::isfinite(o.x_m) && std::isfinite(o.y_m) && std::isfinite(o.vx_mps) &&
                     std::isfinite(o.vy_mps) && std::isfinite(o.safety_factor) &&
                     std::isfinite(o.eta) && std::isfinite(o.xi));
    USV_FUZZ_REQUIRE(std::isfinite(o.diameter_m) && o.diameter_m > 0.0);
  }
  const usv::fw::ControllerConfig& c = m.controller;
  USV_FUZZ_REQUIRE(c.Nc >= 1 && c.Nc <= c.Np);
  USV_FUZZ_REQUIRE(std::isfinite(c.Ts_s) && c.Ts_s > 0.0);
  USV_FUZZ_REQUIRE(std::isfinite(c.q_r) && std::isfinite(c.q_psi) && std::isfinite(c.q_e) &&
                   std::isfinite(c.R) && std::isfinite(c.H) && std::isfinite(c.risk_gain) &&
                   std::isfinite(c.xi_per_s));
  USV_FUZZ_REQUIRE(!c.K_per_s || (std::isfinite(*c.K_per_s) && *c.K_per_s > 0.0));
  USV_FUZZ_REQUIRE(!c.T_s || (std::isfinite(*c.T_s) && *c.T_s > 0.0));
  // The note for a scenario file used as a mission is built from what was accepted.
  (void)usv::fw::simulator_only_note(m, kName);
  return 0;
}
