#pragma once
// Private: the [route] table of a mission file: the waypoints (in metres on the local frame,
// or in degrees), the datum of the local frame and the acceptance radius.
#include "toml_reader.hpp"
#include "usv/fw/mission_config.hpp"

namespace usv::fw::detail {

// The local frame is a tangent plane: geodesy refuses points beyond 50 km of the datum.
inline constexpr double kMaxLocal_m = 50000.0;

// [route] into m's datum, waypoints and acceptance radius: waypoints_m (with the datum) or
// waypoints_deg (the first waypoint the datum unless one is given), 2 to kMaxWaypoints of
// them, every one within control::kGeodesyMaxRange_m of the datum (where the firmware takes
// position fixes), consecutive ones at least acceptance_radius_m apart.
ConfigStatus read_route(Reader& rd, const toml::table& root, MissionConfig& m);

}  // namespace usv::fw::detail
