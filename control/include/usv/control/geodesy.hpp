#pragma once
// WGS-84 geodetic <-> local east-north tangent plane around a datum.
//
// The local frame of the whole project (x east, y north, metres; see angles.hpp) is the
// east/north part of the exact ENU frame of the datum: a point on the datum's ellipsoidal
// height is converted geodetic -> ECEF -> ENU and "up" is dropped. The inverse finds the
// point at the datum's height whose ENU east/north are the given ones (fixed-point
// iteration on the meridian/prime-vertical radii; contraction factor ~(d/R)^2, so 4
// iterations reach well below a micrometre at 50 km).
//
// Always double, whatever control::Scalar is: a float carries ~7 digits, i.e. 0.5 m on an
// ECEF coordinate of 6.4e6 m, useless for millimetre positions. The firmware and the
// simulator both convert through these functions, so their round trip is consistent.
// No heap, no I/O, no exceptions.
#include <cmath>
#include <cstdint>

namespace usv::control {

enum class GeodesyStatus : std::uint8_t {
  kOk = 0,
  kNonFinite,           // a NaN or infinite argument
  kLatitudeOutOfRange,  // |lat| > 90 deg, or a datum within 1 deg of a pole (east undefined)
  kTooFar,              // farther than kGeodesyMaxRange_m from the datum
  kNoDatum,             // the datum was never set successfully
};

// Beyond this the tangent plane is a poor "local" frame (the dropped "up" exceeds 200 m);
// the boat operates within a few km of its datum.
inline constexpr double kGeodesyMaxRange_m = 50000.0;

namespace wgs84 {
inline constexpr double kA_m = 6378137.0;          // semi-major axis
inline constexpr double kF = 1.0 / 298.257223563;  // flattening
inline constexpr double kE2 = kF * (2.0 - kF);     // first eccentricity squared
}  // namespace wgs84

struct GeodeticPoint {
  double lat_rad = 0.0;
  double lon_rad = 0.0;
  double height_m = 0.0;  // ellipsoidal
};

struct LocalPoint {
  double east_m = 0.0;
  double north_m = 0.0;
};

// Everything about the datum that each conversion would otherwise recompute.
struct GeodeticDatum {
  GeodeticPoint origin{};
  double sin_lat = 0.0, cos_lat = 1.0, sin_lon = 0.0, cos_lon = 1.0;
  double ecef_x_m = 0.0, ecef_y_m = 0.0, ecef_z_m = 0.0;
  double meridian_radius_m = wgs84::kA_m;  // M at the datum (north-south curvature)
  double normal_radius_m = wgs84::kA_m;    // N at the datum (east-west curvature)
  bool valid = false;
};

namespace geodesy_detail {
inline void to_ecef(double lat, double lon, double h, double& x, double& y, double& z) noexcept {
  const double sl = std::sin(lat), cl = std::cos(lat);
  const double n = wgs84::kA_m / std::sqrt(1.0 - wgs84::kE2 * sl * sl);
  x = (n + h) * cl * std::cos(lon);
  y = (n + h) * cl * std::sin(lon);
  z = (n * (1.0 - wgs84::kE2) + h) * sl;
}
inline bool finite3(double a, double b, double c) noexcept {
  return std::isfinite(a) && std::isfinite(b) && std::isfinite(c);
}
constexpr double kPiD = 3.14159265358979323846;
}  // namespace geodesy_detail

// Sets up a datum. Cost: ~6 trig calls. Fails (datum left invalid) on non-finite input,
// |lat| >= 89 deg (east/north ill-defined near a pole) or |lon| > pi.
[[nodiscard]] inline GeodesyStatus make_datum(double lat_rad, double lon_rad, double height_m,
                                              GeodeticDatum& out) noexcept {
  out.valid = false;
  if (!geodesy_detail::finite3(lat_rad, lon_rad, height_m)) return GeodesyStatus::kNonFinite;
  if (std::fabs(lat_rad) >= 89.0 * geodesy_detail::kPiD / 180.0 ||
      std::fabs(lon_rad) > geodesy_detail::kPiD)
    return GeodesyStatus::kLatitudeOutOfRange;
  out.origin = GeodeticPoint{lat_rad, lon_rad, height_m};
  out.sin_lat = std::sin(lat_rad);
  out.cos_lat = std::cos(lat_rad);
  out.sin_lon = std::sin(lon_rad);
  out.cos_lon = std::cos(lon_rad);
  geodesy_detail::to_ecef(lat_rad, lon_rad, height_m, out.ecef_x_m, out.ecef_y_m, out.ecef_z_m);
  const double w2 = 1.0 - wgs84::kE2 * out.sin_lat * out.sin_lat;
  out.normal_radius_m = wgs84::kA_m / std::sqrt(w2);
  out.meridian_radius_m = wgs84::kA_m * (1.0 - wgs84::kE2) / (w2 * std::sqrt(w2));
  out.valid = true;
  return GeodesyStatus::kOk;
}

// Geodetic point (at the datum's height) -> local east/north. Exact ENU, "up" dropped.
// Cost: ~5 trig calls and a sqrt. Fails on an invalid datum, non-finite input, |lat| > 90
// deg, or a result farther than kGeodesyMaxRange_m (out left unchanged on failure).
[[nodiscard]] inline GeodesyStatus geodetic_to_local(const GeodeticDatum& datum, double lat_rad,
                                                     double lon_rad, LocalPoint& out) noexcept {
  if (!datum.valid) return GeodesyStatus::kNoDatum;
  if (!std::isfinite(lat_rad) || !std::isfinite(lon_rad)) return GeodesyStatus::kNonFinite;
  if (std::fabs(lat_rad) > geodesy_detail::kPiD / 2.0) return GeodesyStatus::kLatitudeOutOfRange;
  double x = 0.0, y = 0.0, z = 0.0;
  geodesy_detail::to_ecef(lat_rad, lon_rad, datum.origin.height_m, x, y, z);
  const double dx = x - datum.ecef_x_m, dy = y - datum.ecef_y_m, dz = z - datum.ecef_z_m;
  const double east = -datum.sin_lon * dx + datum.cos_lon * dy;
  const double north =
      -datum.sin_lat * datum.cos_lon * dx - datum.sin_lat * datum.sin_lon * dy + datum.cos_lat * dz;
  if (!(std::hypot(east, north) <= kGeodesyMaxRange_m)) return GeodesyStatus::kTooFar;
  out.east_m = east;
  out.north_m = north;
  return GeodesyStatus::kOk;
}

// Local east/north -> geodetic point at the datum's height (the exact inverse of
// geodetic_to_local). Cost: 5 forward conversions (~30 trig calls). Fails on an invalid
// datum, non-finite input or a point farther than kGeodesyMaxRange_m.
[[nodiscard]] inline GeodesyStatus local_to_geodetic(const GeodeticDatum& datum, double east_m,
                                                     double north_m, GeodeticPoint& out) noexcept {
  if (!datum.valid) return GeodesyStatus::kNoDatum;
  if (!std::isfinite(east_m) || !std::isfinite(north_m)) return GeodesyStatus::kNonFinite;
  if (!(std::hypot(east_m, north_m) <= kGeodesyMaxRange_m)) return GeodesyStatus::kTooFar;
  const double h = datum.origin.height_m;
  const double m = datum.meridian_radius_m + h;
  const double n = datum.normal_radius_m + h;
  // Start from the curvature (equirectangular) estimate, then correct the residual through
  // the same local metric: the residual shrinks by ~(d/R)^2 per pass.
  double lat = datum.origin.lat_rad + north_m / m;
  double lon = datum.origin.lon_rad + east_m / (n * datum.cos_lat);
  for (int it = 0; it < 4; ++it) {
    LocalPoint p{};
    // Within range by construction; a failure here can only be a pathological datum.
    if (geodetic_to_local(datum, lat, lon, p) != GeodesyStatus::kOk) break;
    lat += (north_m - p.north_m) / m;
    lon += (east_m - p.east_m) / (n * std::cos(lat));
  }
  if (lon > geodesy_detail::kPiD) lon -= 2.0 * geodesy_detail::kPiD;
  if (lon <= -geodesy_detail::kPiD) lon += 2.0 * geodesy_detail::kPiD;
  out = GeodeticPoint{lat, lon, h};
  return GeodesyStatus::kOk;
}

}  // namespace usv::control
