// Files that were accepted without a word, from the shared reliability set
// (tests/data/reliability/README.md), and the route limit --check shares with the firmware.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

#include "usv/control/geodesy.hpp"
#include "usv/fw/board_config.hpp"
#include "usv/fw/config_error.hpp"
#include "usv/fw/mission_config.hpp"

namespace usv::fw {
namespace {

std::string rel(const char* name) {
  return std::string(USV_SOURCE_DIR "/tests/data/reliability/") + name;
}

TEST(MissionRouteLimit, FarRouteIsRefusedNamingTheWaypointAndWhy) {
  MissionConfig m;
  ConfigError e;
  // 56.6 km from the datum: each coordinate within +-50,000 m, the point outside the
  // 50 km disc where position fixes are taken.
  EXPECT_EQ(load_mission(rel("mission_far.toml"), m, e), ConfigStatus::kOutOfRange);
  EXPECT_EQ(e.key, "route.waypoints_m[0]");
  EXPECT_EQ(e.line, 3u);
  EXPECT_NE(e.message.find("56.56854249 km"), std::string::npos) << e.message;
  EXPECT_NE(e.message.find("refuses every position fix"), std::string::npos) << e.message;
  EXPECT_EQ(load_mission(rel("mission_near.toml"), m, e), ConfigStatus::kOk) << e.message;
}

TEST(MissionRouteLimit, TheLoaderAcceptsExactlyWhereTheFirmwareTakesFixes) {
  // Around the disc's edge, on eight bearings: the loader accepts a waypoint iff a fix at
  // that point passes geodetic_to_local, the function SensorInputs takes fixes through.
  control::GeodeticDatum datum{};
  const double lat0 = 30.25 * M_PI / 180.0;
  const double lon0 = 120.15 * M_PI / 180.0;
  ASSERT_EQ(control::make_datum(lat0, lon0, 0.0, datum), control::GeodesyStatus::kOk);
  int accepted = 0;
  int refused = 0;
  for (double bearing_deg = 0.0; bearing_deg < 360.0; bearing_deg += 45.0) {
    const double s = std::sin(bearing_deg * M_PI / 180.0);
    const double c = std::cos(bearing_deg * M_PI / 180.0);
    // The fix's latitude and longitude: from the inverse at 49 km, scaled along the
    // bearing (good to a few metres, far less than the radii's distance from the edge).
    control::GeodeticPoint g49{};
    ASSERT_EQ(control::local_to_geodetic(datum, 49000.0 * s, 49000.0 * c, g49),
              control::GeodesyStatus::kOk);
    for (double r_m : {45000.0, 49000.0, 49500.0, 50500.0, 51000.0, 56000.0}) {
      const std::string text =
          "name = \"edge\"\n[route]\ndatum_lat_deg = 30.25\n"
          "datum_lon_deg = 120.15\nwaypoints_m = [[0.0, 0.0], [" +
          std::to_string(r_m * s) + ", " + std::to_string(r_m * c) + "]]\n";
      MissionConfig m;
      ConfigError e;
      const bool loader_ok = load_mission_from_string(text, "edge.toml", m, e) == ConfigStatus::kOk;
      const double k = r_m / 49000.0;
      control::LocalPoint p{};
      const bool fix_ok = control::geodetic_to_local(datum, lat0 + (g49.lat_rad - lat0) * k,
                                                     lon0 + (g49.lon_rad - lon0) * k,
                                                     p) == control::GeodesyStatus::kOk;
      EXPECT_EQ(loader_ok, fix_ok) << r_m << " m at " << bearing_deg << " deg: " << e.message;
      if (!loader_ok) {
        EXPECT_EQ(e.key.rfind("route.waypoints_m[1]", 0), 0u) << e.key;
      }
      (loader_ok ? accepted : refused) += 1;
    }
  }
  EXPECT_EQ(accepted, 24);
  EXPECT_EQ(refused, 24);
}

TEST(MissionConfig, ObstacleOnStartOrGoalIsRefused) {
  MissionConfig m;
  ConfigError e;
  EXPECT_EQ(load_mission(rel("mission_obstacle_on_start.toml"), m, e), ConfigStatus::kInconsistent);
  EXPECT_EQ(e.key, "obstacle[0]");
  EXPECT_EQ(e.line, 12u);
  EXPECT_NE(e.message.find("covers waypoint 0 (the start)"), std::string::npos) << e.message;
  EXPECT_EQ(load_mission(rel("mission_obstacle_on_goal.toml"), m, e), ConfigStatus::kInconsistent);
  EXPECT_NE(e.message.find("covers waypoint 1 (the goal)"), std::string::npos) << e.message;
  EXPECT_NE(e.message.find("inside its 25 m radius"), std::string::npos) << e.message;
  // The shipped mission it was made from (the obstacle 70 m along the route) loads.
  EXPECT_EQ(load_mission(USV_SOURCE_DIR "/boards/host-sim/mission.toml", m, e), ConfigStatus::kOk)
      << e.message;
}

TEST(MissionConfig, MovingObstacleOverAWaypointIsAccepted) {
  const std::string text =
      "name = \"m\"\n[route]\ndatum_lat_deg = 30.25\ndatum_lon_deg = 120.15\n"
      "waypoints_m = [[0.0, 0.0], [140.0, 140.0]]\n[[obstacle]]\nx_m = 0.0\ny_m = 0.0\n"
      "diameter_m = 5.0\nsafety_factor = 8.0\neta = 12.0\nxi = 0.001\nvx_mps = 1.0\n";
  MissionConfig m;
  ConfigError e;
  EXPECT_EQ(load_mission_from_string(text, "m.toml", m, e), ConfigStatus::kOk) << e.message;
}

TEST(MissionConfig, InfluenceDistanceIsBounded) {
  const auto mission = [](const char* diameter, const char* factor) {
    return std::string(
               "name = \"m\"\n[route]\ndatum_lat_deg = 30.25\ndatum_lon_deg = 120.15\n"
               "waypoints_m = [[0.0, 0.0], [140.0, 140.0]]\n[[obstacle]]\nx_m = 5000.0\n"
               "y_m = 0.0\ndiameter_m = ") +
           diameter + "\nsafety_factor = " + factor + "\neta = 12.0\nxi = 0.001\n";
  };
  MissionConfig m;
  ConfigError e;
  // 500 m across, factor 50: a 12.5 km repulsion band.
  EXPECT_EQ(load_mission_from_string(mission("500.0", "50.0"), "m.toml", m, e),
            ConfigStatus::kInconsistent);
  EXPECT_EQ(e.key, "obstacle[0].safety_factor");
  EXPECT_NE(e.message.find("d0 = safety_factor * diameter_m / 2 = 12500 m"), std::string::npos)
      << e.message;
  EXPECT_NE(e.message.find("at most 1000 m"), std::string::npos) << e.message;
  EXPECT_EQ(load_mission_from_string(mission("40.0", "50.0"), "m.toml", m, e), ConfigStatus::kOk)
      << e.message;
}

TEST(BoardConfig, InterfaceNameIsALinuxName) {
  BoardConfig b;
  ConfigError e;
  EXPECT_EQ(load_board(rel("board_iface_newline.toml"), b, e), ConfigStatus::kOutOfRange);
  EXPECT_EQ(e.key, "can.interface");
  EXPECT_EQ(e.line, 15u);
  EXPECT_NE(e.message.find("\"can\\x0a0\""), std::string::npos) << e.message;
  std::ifstream in(USV_SOURCE_DIR "/boards/host-sim/board.toml");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string shipped = ss.str();
  const std::string key = "interface = \"vcan0\"";
  ASSERT_NE(shipped.find(key), std::string::npos);
  const auto with = [&](const std::string& name) {
    std::string t = shipped;
    t.replace(t.find(key), key.size(), "interface = \"" + name + "\"");
    return t;
  };
  for (const char* bad :
       {".", "..", "can\\t0", "a/b", "can:0", "can 0", "caf\\u00e9", "x\\u007f"}) {
    EXPECT_EQ(load_board_from_string(with(bad), "b.toml", b, e), ConfigStatus::kOutOfRange) << bad;
    EXPECT_EQ(e.key, "can.interface") << bad;
  }
  for (const char* good : {"can0", "vcan0", "can-1_x.2", "..."}) {
    EXPECT_EQ(load_board_from_string(with(good), "b.toml", b, e), ConfigStatus::kOk)
        << good << ": " << e.message;
  }
}

}  // namespace
}  // namespace usv::fw
