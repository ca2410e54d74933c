// Fuzz target: the simulator's scenario loader (sim_host/src/scenario.cpp) on arbitrary
// text, through load_scenario_from_string.
//
// Promises checked besides memory safety, undefined behaviour and hangs: a refusal has a
// status, a message that starts with the file name, and the same status in the error; an
// accepted scenario has a finite positive duration, finite vessel, start, route,
// obstacle, environment and fault figures, and at least two waypoints.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_check.hpp"
#include "usv/sim/scenario.hpp"

namespace {
const std::string kName = "fuzz-scenario.toml";

bool finite(std::initializer_list<double> values) {
  for (const double v : values) {
    if (!std::isfinite(v)) return false;
  }
  return true;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  usv::sim::Scenario sc;
  usv::sim::ScenarioError err;
  const usv::sim::ScenarioStatus s = usv::sim::load_scenario_from_string(text, kName, sc, err);
  if (s != usv::sim::ScenarioStatus::kOk) {
    USV_FUZZ_REQUIRE(err.status == s);
    USV_FUZZ_REQUIRE(!err.message.empty());
    USV_FUZZ_REQUIRE(err.message.compare(0, kName.size(), kName) == 0);
    return 0;
  }
  USV_FUZZ_REQUIRE(std::isfinite(sc.duration_s) && sc.duration_s > 0.0);
  const usv::sim::VesselSpec& v = sc.vessel;
  USV_FUZZ_REQUIRE(finite({v.K_per_s, v.T_s, v.speed_mps, v.rudder_limit_rad, v.rudder_rate_radps,
                           v.rudder_deadband_rad}));
  USV_FUZZ_REQUIRE(v.T_s > 0.0 && v.rudder_limit_rad > 0.0 && v.rudder_rate_radps > 0.0);
  USV_FUZZ_REQUIRE(
      finite({sc.start.x_m, sc.start.y_m, sc.start.heading_rad, sc.start.yaw_rate_radps}));
  USV_FUZZ_REQUIRE(sc.route.waypoints.size() >= 2);
  for (const usv::sim::Waypoint& w : sc.route.waypoints) USV_FUZZ_REQUIRE(finite({w.x_m, w.y_m}));
  USV_FUZZ_REQUIRE(
      finite({sc.route.datum_lat_deg, sc.route.datum_lon_deg, sc.route.acceptance_radius_m}));
  for (const usv::sim::ObstacleSpec& o : sc.obstacles) {
    USV_FUZZ_REQUIRE(
        finite({o.x_m, o.y_m, o.diameter_m, o.safety_factor, o.eta, o.xi, o.vx_mps, o.vy_mps}));
    USV_FUZZ_REQUIRE(o.diameter_m > 0.0);
  }
  const usv::sim::EnvironmentSpec& e = sc.environment;
  USV_FUZZ_REQUIRE(finite({e.current_mps, e.current_to_rad, e.heading_noise_rad, e.rate_noise_radps,
                           e.position_noise_m, e.wave_yaw_rate_radps, e.wave_correlation_s,
                           e.sensor_latency_s, e.obstacle_range_m}));
  for (const usv::sim::FaultSpec& f : sc.faults) {
    USV_FUZZ_REQUIRE(finite({f.start_s, f.end_s}));
  }
  return 0;
}
