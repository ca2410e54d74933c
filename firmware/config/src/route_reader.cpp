#include "route_reader.hpp"

#include <cmath>
#include <string>

#include "usv/control/angles.hpp"
#include "usv/control/geodesy.hpp"

namespace usv::fw::detail {
namespace {

// An array of 2-element numeric arrays, each element in its range.
ConfigStatus read_pairs(Reader& rd, const toml::node& n, const std::string& key, const Range& first,
                        const Range& second, const char* shape, std::size_t& count,
                        double (&a)[kMaxWaypoints][2]) {
  const std::string accepted = "an array of 2 to " + std::to_string(kMaxWaypoints) + " " + shape;
  const toml::array* arr = n.as_array();
  if (arr == nullptr) {
    return rd.fail(ConfigStatus::kWrongType, key, &n,
                   "wrong type: expected " + accepted + ", got " + detail::type_name(n));
  }
  if (arr->size() > kMaxWaypoints) {
    return rd.fail(ConfigStatus::kTooMany, key, &n,
                   std::to_string(arr->size()) + " waypoints (accepted: " + accepted + ")");
  }
  if (arr->size() < 2) {
    return rd.fail(ConfigStatus::kOutOfRange, key, &n,
                   std::to_string(arr->size()) + " waypoint(s): a route needs at least one leg " +
                       "(accepted: " + accepted + ")");
  }
  for (std::size_t i = 0; i < arr->size(); ++i) {
    const toml::node& e = *arr->get(i);
    const std::string ek = key + "[" + std::to_string(i) + "]";
    const toml::array* p = e.as_array();
    if (p == nullptr || p->size() != 2) {
      return rd.fail(ConfigStatus::kWrongType, ek, &e,
                     std::string("wrong type: expected ") + shape + ", got " +
                         (p == nullptr ? std::string(detail::type_name(e))
                                       : "an array of " + std::to_string(p->size())));
    }
    USV_TRY(rd.number_node(*p->get(0), ek + "[0]", first, a[i][0]));
    USV_TRY(rd.number_node(*p->get(1), ek + "[1]", second, a[i][1]));
  }
  count = arr->size();
  return ConfigStatus::kOk;
}

}  // namespace

ConfigStatus read_route(Reader& rd, const toml::table& root, MissionConfig& m) {
  const toml::table* t = nullptr;
  USV_TRY(rd.table(root, "", "route", true, t));
  USV_TRY(rd.check_keys(
      *t, "route",
      {"waypoints_m", "waypoints_deg", "datum_lat_deg", "datum_lon_deg", "acceptance_radius_m"}));
  const toml::node* wm = get(t, "waypoints_m");
  const toml::node* wd = get(t, "waypoints_deg");
  if (wm != nullptr && wd != nullptr) {
    return rd.fail(ConfigStatus::kInconsistent, "route.waypoints_deg", wd,
                   "give either route.waypoints_m or route.waypoints_deg, not both");
  }
  if (wm == nullptr && wd == nullptr) {
    return rd.fail(ConfigStatus::kMissingKey, "route.waypoints_m", t,
                   "missing required key: route.waypoints_m ([[x_m, y_m], ...], x east, y north) "
                   "or route.waypoints_deg ([[lat_deg, lon_deg], ...])");
  }
  const Range lat_r{-85.0, 85.0, "deg"};
  const Range lon_r{-180.0, 180.0, "deg"};
  const bool have_lat = get(t, "datum_lat_deg") != nullptr;
  const bool have_lon = get(t, "datum_lon_deg") != nullptr;
  // waypoints_m without a datum would leave GNSS positions (129025) unusable.
  const bool datum_required = wm != nullptr;
  if (datum_required || have_lat || have_lon) {
    USV_TRY(rd.number(t, "route", "datum_lat_deg", lat_r, true, m.datum_lat_deg));
    USV_TRY(rd.number(t, "route", "datum_lon_deg", lon_r, true, m.datum_lon_deg));
    m.datum_given = true;
  }
  USV_TRY(rd.number(t, "route", "acceptance_radius_m", Range{0.5, 50.0, "m"}, false,
                    m.acceptance_radius_m));

  double pts[kMaxWaypoints][2] = {};
  std::size_t n = 0;
  if (wm != nullptr) {
    const Range xy{-kMaxLocal_m, kMaxLocal_m, "m"};
    USV_TRY(read_pairs(rd, *wm, "route.waypoints_m", xy, xy, "[x_m, y_m] pairs", n, pts));
    for (std::size_t i = 0; i < n; ++i) m.waypoints[i] = Waypoint{pts[i][0], pts[i][1]};
  } else {
    m.route_given_in_degrees = true;
    const Range wlat{-90.0, 90.0, "deg"};
    USV_TRY(read_pairs(rd, *wd, "route.waypoints_deg", wlat, lon_r, "[lat_deg, lon_deg] pairs", n,
                       pts));
    if (!m.datum_given) {
      m.datum_lat_deg = pts[0][0];
      m.datum_lon_deg = pts[0][1];
      m.datum_given = true;
      if (!(std::fabs(m.datum_lat_deg) <= 85.0)) {
        return rd.fail(ConfigStatus::kOutOfRange, "route.waypoints_deg[0][0]",
                       wd->as_array()->get(0),
                       "the first waypoint is the default datum and must be within " +
                           detail::range_text(lat_r) + " (or give route.datum_lat_deg)");
      }
    }
  }
  control::GeodeticDatum datum{};
  if (control::make_datum(control::deg_to_rad(m.datum_lat_deg),
                          control::deg_to_rad(m.datum_lon_deg), 0.0,
                          datum) != control::GeodesyStatus::kOk) {
    return rd.fail(
        ConfigStatus::kOutOfRange, "route.datum_lat_deg", get(t, "datum_lat_deg"),
        "cannot build a local frame at this datum (accepted: " + detail::range_text(lat_r) + ")");
  }
  const toml::array* wa = (wm != nullptr ? wm : wd)->as_array();
  for (std::size_t i = 0; i < n; ++i) {
    // The firmware takes a position fix only where control::geodetic_to_local accepts it
    // (SensorInputs): a local point within kGeodesyMaxRange_m of the datum. A waypoint in
    // degrees is checked with that function; one in metres with local_to_geodetic, which
    // applies the same limit to the local point. So a route --check passes is a route
    // whose fixes are taken, and its straight legs stay inside the accepted disc.
    control::LocalPoint p{};
    bool ok = true;
    if (wm != nullptr) {
      control::GeodeticPoint g{};
      ok =
          control::local_to_geodetic(datum, pts[i][0], pts[i][1], g) == control::GeodesyStatus::kOk;
    } else {
      ok = control::geodetic_to_local(datum, control::deg_to_rad(pts[i][0]),
                                      control::deg_to_rad(pts[i][1]),
                                      p) == control::GeodesyStatus::kOk;
    }
    if (!ok) {
      const std::string km = detail::number_text(control::kGeodesyMaxRange_m / 1000.0);
      const std::string at =
          wm != nullptr
              ? " (" + detail::number_text(std::hypot(pts[i][0], pts[i][1]) / 1000.0) + " km)"
              : "";
      return rd.fail(ConfigStatus::kOutOfRange,
                     std::string(wm != nullptr ? "route.waypoints_m[" : "route.waypoints_deg[") +
                         std::to_string(i) + "]",
                     wa != nullptr ? wa->get(i) : nullptr,
                     "farther than " + km + " km from the datum" + at +
                         ": the firmware refuses every position fix there (the local frame is "
                         "a tangent plane of that radius; accepted: within " +
                         km + " km of route.datum_lat_deg/datum_lon_deg)");
    }
    if (wd != nullptr) m.waypoints[i] = Waypoint{p.east_m, p.north_m};
  }
  m.waypoint_count = n;
  const toml::node* wn = wm != nullptr ? wm : wd;
  const std::string wkey = wm != nullptr ? "route.waypoints_m" : "route.waypoints_deg";
  for (std::size_t i = 1; i < n; ++i) {
    const double d = std::hypot(m.waypoints[i].x_m - m.waypoints[i - 1].x_m,
                                m.waypoints[i].y_m - m.waypoints[i - 1].y_m);
    if (!(d >= m.acceptance_radius_m)) {
      return rd.fail(
          ConfigStatus::kInconsistent, wkey + "[" + std::to_string(i) + "]", wn->as_array()->get(i),
          "only " + detail::number_text(d) + " m from waypoint " + std::to_string(i - 1) +
              " (accepted: consecutive waypoints at least route.acceptance_radius_m = " +
              detail::number_text(m.acceptance_radius_m) + " m apart)");
    }
  }
  return ConfigStatus::kOk;
}

}  // namespace usv::fw::detail
