#pragma once
// Scenario files (TOML) as docs/scenarios.md describes them. The schema is a superset of
// the firmware's mission file: the same [route], [[obstacle]] and [controller] tables, plus
// the simulator-only top-level duration_s/seed and the [vessel], [start], [environment] and
// [[fault]] and [[traffic]] tables. Extra keys the simulator does not know are allowed (the
// firmware's own loader is stricter); unknown enum strings, unknown fault kinds, missing required
// keys, wrong types and out-of-range values are errors whose message names the file and key.
//
// Loading allocates (strings, vectors): it runs before a simulation, never inside one.
#include <cstdint>
#include <string>
#include <vector>

#include "usv/sim/plant.hpp"

namespace usv::sim {

struct Waypoint {
  double x_m = 0.0;
  double y_m = 0.0;
};

struct ObstacleSpec {
  double x_m = 0.0;
  double y_m = 0.0;
  double diameter_m = 0.0;
  double safety_factor = 8.0;  // lambda0: influence distance = lambda0 * radius
  double eta = 12.0;
  double xi = 0.001;
  double vx_mps = 0.0;  // east
  double vy_mps = 0.0;  // north
};

enum class FaultKind : std::uint8_t {
  kHeadingStop,         // 127250 not sent
  kHeadingFreeze,       // 127250 keeps the value of the window's start
  kRateStop,            // 127251 not sent
  kRateFreeze,          // 127251 frozen
  kPositionStop,        // 129025 not sent
  kPositionFreeze,      // 129025 frozen
  kCogSogStop,          // 129026 not sent
  kRudderFeedbackStop,  // 127245 position feedback not sent
  kRudderJam,           // rudder stays where it is, whatever is ordered
  kObstacleSensorStop,  // no obstacle detections
};
inline constexpr std::size_t kFaultKinds = 10;

[[nodiscard]] const char* to_string(FaultKind k) noexcept;

struct FaultSpec {
  FaultKind kind = FaultKind::kHeadingStop;
  double start_s = 0.0;
  double end_s = 0.0;  // the fault is active for start_s <= t < end_s
};

struct VesselSpec {
  double K_per_s = 0.6463;
  double T_s = 1.0674;
  double speed_mps = 2.0;
  PlantModel model = PlantModel::kNomoto1;
  double rudder_limit_rad = 0.5235987755982988;
  double rudder_rate_radps = 0.6981317007977318;
  double rudder_deadband_rad = 0.0;
  // The rudder's (jet nozzle's) neutral error: the plant turns as if the rudder were at
  // angle + offset (T r' + r = K (delta + offset)); the feedback reports the angle.
  double rudder_offset_rad = 0.0;
  // maneuvering3dof: the hull's length, to which CyberShip II is Froude-scaled (the
  // SL-20Y's 1.05 m by default; 1.255 m is the model ship itself).
  double length_m = 1.05;
};

struct StartSpec {
  double x_m = 0.0;
  double y_m = 0.0;
  double heading_rad = 0.0;  // compass
  double yaw_rate_radps = 0.0;
};

struct RouteSpec {
  std::vector<Waypoint> waypoints;
  double datum_lat_deg = 0.0;
  double datum_lon_deg = 0.0;
  double acceptance_radius_m = 3.0;
};

struct EnvironmentSpec {
  double current_mps = 0.0;
  double current_to_rad = 0.0;  // compass direction the water flows towards
  double heading_noise_rad = 0.0;
  double rate_noise_radps = 0.0;
  double position_noise_m = 0.0;
  // 1-sigma white noise on each axis (east, north) of the GNSS's ground velocity, from which
  // 129026's COG and SOG are taken: a receiver's COG wanders the more the slower the boat.
  double velocity_noise_mps = 0.0;
  double wave_yaw_rate_radps = 0.0;  // RMS yaw rate the disturbance causes, rudder fixed
  double wave_correlation_s = 2.0;
  double sensor_latency_s = 0.0;   // heading, rate and position all arrive this late
  double obstacle_range_m = 60.0;  // the perception node reports obstacles within this range
  // The compass: true, or magnetic (it sends true heading - magnetic_variation_rad, the
  // simulated local variation, + = east), with that variation in 127250's own field or not;
  // the GNSS sends 127258 Magnetic Variation with it at 1 Hz, or not.
  bool heading_magnetic = false;
  double magnetic_variation_rad = 0.0;
  bool variation_in_heading = false;
  bool variation_from_gnss = false;
};

// [identify]: the simulator sends the IDENTIFY command at start_s instead of TRACK, and
// TRACK once the manoeuvre has ended (the mode left IDENTIFY).
struct IdentifySpec {
  bool enabled = false;
  double start_s = 0.0;
};

// One leg of a traffic vessel: from t_s on it steers course_rad at speed_mps (a change is
// instantaneous: the vessel's turn is not modelled).
struct TrafficLeg {
  double t_s = 0.0;
  double course_rad = 0.0;  // compass, true
  double speed_mps = 0.0;
};

enum class AisClassSpec : std::uint8_t { kA, kB };
enum class TrafficNavStatus : std::uint8_t { kUnderWay, kAtAnchor, kMoored };

// Another vessel ([[traffic]]): a hull that moves at constant velocity between legs and
// broadcasts AIS through the simulator's transponder (unless ais = false). The firmware
// knows it only from the bus.
struct TrafficSpec {
  std::uint32_t mmsi = 0;
  AisClassSpec ais_class = AisClassSpec::kA;
  std::string name;  // up to 20 AIS characters (upper case, digits, space, punctuation)
  double length_m = 0.0;
  double beam_m = 0.0;
  double x_m = 0.0;  // at t = 0: metres east / north of the route origin
  double y_m = 0.0;
  double course_rad = 0.0;  // compass, true (first leg)
  double speed_mps = 0.0;
  std::vector<TrafficLeg> legs;  // later legs, t_s increasing; empty = one leg
  TrafficNavStatus nav_status = TrafficNavStatus::kUnderWay;
  bool ais = true;  // false: a vessel without a transponder (seen by nobody on the bus)
};

struct Scenario {
  std::string name;
  std::string path;  // where it was loaded from ("" for strings)
  double duration_s = 60.0;
  std::uint64_t seed = 1;
  VesselSpec vessel;
  StartSpec start;
  RouteSpec route;
  std::vector<ObstacleSpec> obstacles;
  EnvironmentSpec environment;
  std::vector<FaultSpec> faults;
  IdentifySpec identify;
  std::vector<TrafficSpec> traffic;
};

// At most this many [[traffic]] vessels in one scenario.
inline constexpr std::size_t kMaxTraffic = 64;

// Seeds are 32-bit: in a scenario's `seed` and on usv-sim's command line.
inline constexpr std::int64_t kMaxSeed = 4294967295;

enum class ScenarioStatus : std::uint8_t {
  kOk,
  kFileError,   // cannot be opened or read
  kParseError,  // not valid TOML
  kMissingKey,
  kWrongType,
  kOutOfRange,
  kUnknownValue,  // enum string or fault kind not known
  kUnknownKey,    // a key or table the schema does not have (a misspelling is not ignored)
};

[[nodiscard]] const char* to_string(ScenarioStatus s) noexcept;

struct ScenarioError {
  ScenarioStatus status = ScenarioStatus::kOk;
  std::string key;      // dotted path, e.g. "vessel.K" or "fault[1].kind"
  std::string message;  // "file:line: key: what (accepted range)"
};

// Parse and validate a scenario file. Allocates; cost linear in the file size.
// On failure `out` is unspecified and `err` holds the first problem found.
[[nodiscard]] ScenarioStatus load_scenario(const std::string& path, Scenario& out,
                                           ScenarioError& err);

// Same from a string; `source_name` stands in for the file name in messages.
[[nodiscard]] ScenarioStatus load_scenario_from_string(const std::string& text,
                                                       const std::string& source_name,
                                                       Scenario& out, ScenarioError& err);

}  // namespace usv::sim
