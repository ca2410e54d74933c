#pragma once
// The mission file: route, static obstacles and controller settings. Its schema is a
// subset of the simulator's scenario schema (docs/scenarios.md: same [route], [[obstacle]]
// and [controller] tables and keys), so a scenario file is a valid mission file; the
// tables only the simulator uses are accepted and reported, any other unknown key is an
// error. Schema, units, defaults and ranges: docs/configuration.md.
//
// Fixed-size storage only, so the firmware holds no heap for its mission after start-up.
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "usv/control/tuning_defaults.hpp"
#include "usv/fw/colreg_keys.hpp"
#include "usv/fw/config_error.hpp"
#include "usv/fw/fixed_string.hpp"

namespace usv::fw {

inline constexpr std::size_t kMaxWaypoints = 64;
inline constexpr std::size_t kMaxObstacles = 16;

// Local metric frame: x east, y north, metres, origin at the datum.
struct Waypoint {
  double x_m = 0.0;
  double y_m = 0.0;
};

// A circular obstacle known before departure (the paper's eqs. 8-11 parameters). A
// nonzero velocity makes it a moving obstacle predicted at constant velocity from t = 0.
struct MissionObstacle {
  double x_m = 0.0;
  double y_m = 0.0;
  double diameter_m = 0.0;     // required, > 0
  double safety_factor = 0.0;  // lambda0, required: influence distance d0 = lambda0 * a
  double eta = 0.0;            // repulsive gain, required
  double xi = 0.0;             // attractive gain, required
  double vx_mps = 0.0;         // optional, east
  double vy_mps = 0.0;         // optional, north
};

enum class Discretisation : std::uint8_t {
  kEuler,  // "euler": Ad = I + A Ts, the paper's choice
  kZoh,    // "zoh": exact zero-order-hold discretisation
};

// Stable file spelling ("euler", "zoh"). O(1), cannot fail.
[[nodiscard]] const char* to_string(Discretisation d) noexcept;

// [controller]: every key optional; the member initialisers are the firmware's defaults.
struct ControllerConfig {
  int Np = 60;  // prediction horizon (steps); (Np, Nc) must be a compiled pair
  int Nc = 10;  // control horizon (steps), Nc <= Np
  double Ts_s = control::tuning::kTs_s;  // must equal the firmware tick
  // Q = [q_r, q_psi, q_e]: weights on r, psi_bar, e - U_sum (control/.../tuning_defaults.hpp)
  double q_r = control::tuning::kQr;
  double q_psi = control::tuning::kQpsi;
  double q_e = control::tuning::kQe;
  double R = control::tuning::kR;  // rudder move weight
  double H = control::tuning::kH;  // risk weight (changes J, never the optimal U: paper-notes)
  // The model the controller believes; unset = the board's vessel K and T.
  std::optional<double> K_per_s;
  std::optional<double> T_s;
  double risk_gain = 20.0;  // k_r: lateral repulsion -> U_sum rate
  double xi_per_s = 0.15;   // decay rate of the risk state U_sum back to the path
  Discretisation discretisation = Discretisation::kZoh;
};

// Simulator-only parts of a scenario file that the firmware accepted and ignores.
enum SimulatorOnlyFlags : std::uint32_t {
  kSimDurationS = 1u << 0,    // top-level duration_s
  kSimSeed = 1u << 1,         // top-level seed
  kSimVessel = 1u << 2,       // [vessel]
  kSimStart = 1u << 3,        // [start]
  kSimEnvironment = 1u << 4,  // [environment]
  kSimFault = 1u << 5,        // [[fault]]
  kSimIdentify = 1u << 6,     // [identify] (the simulator's cue for the IDENTIFY command)
  kSimTraffic = 1u << 7,      // [[traffic]] (the simulator's vessels; the firmware sees AIS)
};

struct MissionConfig {
  FixedString<64> name;  // required

  // [route]
  std::array<Waypoint, kMaxWaypoints> waypoints{};  // local frame (converted if given in deg)
  std::size_t waypoint_count = 0;                   // 2..kMaxWaypoints
  double datum_lat_deg = 0.0;                       // geodetic datum of the local frame (WGS-84)
  double datum_lon_deg = 0.0;
  bool datum_given = false;             // false: waypoints_m without a datum (129025 unusable)
  bool route_given_in_degrees = false;  // the file used waypoints_deg
  double acceptance_radius_m = 3.0;

  // [[obstacle]]
  std::array<MissionObstacle, kMaxObstacles> obstacles{};
  std::size_t obstacle_count = 0;

  // [controller]
  ControllerConfig controller;

  // [colreg]: the keys given replace the board's (BoardConfig::colreg), key by key.
  ColregKeys colreg;

  // OR of SimulatorOnlyFlags found in the file (0 for a plain mission file).
  std::uint32_t simulator_only = 0;
};

// Parses and validates a mission (or scenario) file. Allocates while parsing (start-up
// only); file I/O. On success fills `out` (defaults for every optional key, waypoints
// in the local frame) and returns kOk; on failure returns the first problem, fills `err`
// and leaves `out` unspecified. Failure modes: every ConfigStatus except kOk.
[[nodiscard]] ConfigStatus load_mission(const std::string& path, MissionConfig& out,
                                        ConfigError& err);

// Same, from TOML text in memory; `source_name` stands in for the path in messages.
[[nodiscard]] ConfigStatus load_mission_from_string(std::string_view toml_text,
                                                    std::string_view source_name,
                                                    MissionConfig& out, ConfigError& err);

// The one-line note to log once when a scenario file is used as a mission, e.g.
// `scenario.toml: simulator-only, ignored by the firmware: duration_s, seed, [vessel]`.
// Empty when mission.simulator_only == 0. Allocates (start-up only); cannot fail.
[[nodiscard]] std::string simulator_only_note(const MissionConfig& mission,
                                              std::string_view source_name);

}  // namespace usv::fw
