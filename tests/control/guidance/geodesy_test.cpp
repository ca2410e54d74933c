// Geodesy against an independent long-double reference: the full geodetic -> ECEF -> ENU
// chain written out here again, and a round trip through the inverse.
#include "usv/control/geodesy.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace {
using usv::control::GeodesyStatus;
using usv::control::GeodeticDatum;
using usv::control::GeodeticPoint;
using usv::control::LocalPoint;

constexpr long double kPiL = 3.141592653589793238462643383279502884L;

struct EnuL {
  long double e, n, u;
};

// Reference: WGS-84 geodetic to ECEF, ECEF difference rotated into the datum's ENU.
EnuL reference_enu(long double lat0, long double lon0, long double h0, long double lat,
                   long double lon, long double h) {
  const long double a = 6378137.0L, f = 1.0L / 298.257223563L, e2 = f * (2.0L - f);
  auto ecef = [&](long double la, long double lo, long double hh, long double& x, long double& y,
                  long double& z) {
    const long double n = a / std::sqrt(1.0L - e2 * std::sin(la) * std::sin(la));
    x = (n + hh) * std::cos(la) * std::cos(lo);
    y = (n + hh) * std::cos(la) * std::sin(lo);
    z = (n * (1.0L - e2) + hh) * std::sin(la);
  };
  long double x0, y0, z0, x, y, z;
  ecef(lat0, lon0, h0, x0, y0, z0);
  ecef(lat, lon, h, x, y, z);
  const long double dx = x - x0, dy = y - y0, dz = z - z0;
  EnuL r{};
  r.e = -std::sin(lon0) * dx + std::cos(lon0) * dy;
  r.n = -std::sin(lat0) * std::cos(lon0) * dx - std::sin(lat0) * std::sin(lon0) * dy +
        std::cos(lat0) * dz;
  r.u = std::cos(lat0) * std::cos(lon0) * dx + std::cos(lat0) * std::sin(lon0) * dy +
        std::sin(lat0) * dz;
  return r;
}

double deg(double d) { return d * static_cast<double>(kPiL) / 180.0; }

struct DatumCase {
  double lat_deg, lon_deg, h_m;
};
const DatumCase kDatums[] = {{0.0, 0.0, 0.0},    {30.52, 114.31, 20.0}, {-33.86, 151.21, 0.0},
                             {70.0, -20.0, 5.0}, {51.5, 179.99, 0.0},   {-60.0, -179.995, 100.0}};

TEST(Geodesy, ForwardMatchesLongDoubleEnuWithinMicrometres) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> off(-0.05, 0.05);  // ~5 km in latitude
  double worst = 0.0;
  for (const DatumCase& dc : kDatums) {
    GeodeticDatum datum;
    ASSERT_EQ(usv::control::make_datum(deg(dc.lat_deg), deg(dc.lon_deg), dc.h_m, datum),
              GeodesyStatus::kOk);
    for (int i = 0; i < 500; ++i) {
      const double lat = deg(dc.lat_deg + off(rng));
      double lon = deg(dc.lon_deg + off(rng) / std::cos(deg(dc.lat_deg)));
      if (lon > static_cast<double>(kPiL)) lon -= 2.0 * static_cast<double>(kPiL);
      if (lon < -static_cast<double>(kPiL)) lon += 2.0 * static_cast<double>(kPiL);
      LocalPoint p;
      ASSERT_EQ(usv::control::geodetic_to_local(datum, lat, lon, p), GeodesyStatus::kOk);
      const EnuL r = reference_enu(deg(dc.lat_deg), deg(dc.lon_deg), dc.h_m, lat, lon, dc.h_m);
      worst = std::fmax(worst, std::fabs(p.east_m - static_cast<double>(r.e)));
      worst = std::fmax(worst, std::fabs(p.north_m - static_cast<double>(r.n)));
    }
  }
  EXPECT_LT(worst, 1e-6);  // a micrometre; the requirement is a millimetre
}

TEST(Geodesy, InverseIsExactToAMillimetreOverTenKilometres) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> off(-10000.0, 10000.0);
  double worst = 0.0;
  for (const DatumCase& dc : kDatums) {
    GeodeticDatum datum;
    ASSERT_EQ(usv::control::make_datum(deg(dc.lat_deg), deg(dc.lon_deg), dc.h_m, datum),
              GeodesyStatus::kOk);
    for (int i = 0; i < 500; ++i) {
      const double e = off(rng), n = off(rng);
      GeodeticPoint g;
      ASSERT_EQ(usv::control::local_to_geodetic(datum, e, n, g), GeodesyStatus::kOk);
      EXPECT_DOUBLE_EQ(g.height_m, dc.h_m);
      // Checked with the independent reference, not with our own forward function.
      const EnuL r =
          reference_enu(deg(dc.lat_deg), deg(dc.lon_deg), dc.h_m, g.lat_rad, g.lon_rad, dc.h_m);
      worst = std::fmax(worst, std::fabs(static_cast<double>(r.e) - e));
      worst = std::fmax(worst, std::fabs(static_cast<double>(r.n) - n));
      EXPECT_LE(std::fabs(g.lon_rad), static_cast<double>(kPiL));
    }
  }
  EXPECT_LT(worst, 1e-3);
  EXPECT_LT(worst, 1e-5);  // in fact far better than required
}

TEST(Geodesy, KnownDistancesOnTheEquator) {
  GeodeticDatum datum;
  ASSERT_EQ(usv::control::make_datum(0.0, 0.0, 0.0, datum), GeodesyStatus::kOk);
  LocalPoint p;
  // One arc-minute of latitude at the equator is 1842.9 m on WGS-84 (meridian radius
  // a (1 - e2) = 6335439 m); one of longitude is a * pi / 10800 = 1855.3 m (arc, the chord
  // is shorter by ~6 mm).
  ASSERT_EQ(usv::control::geodetic_to_local(datum, deg(1.0 / 60.0), 0.0, p), GeodesyStatus::kOk);
  EXPECT_NEAR(p.north_m, 6335439.327 * deg(1.0 / 60.0), 0.05);
  EXPECT_NEAR(p.east_m, 0.0, 1e-9);
  ASSERT_EQ(usv::control::geodetic_to_local(datum, 0.0, deg(1.0 / 60.0), p), GeodesyStatus::kOk);
  EXPECT_NEAR(p.east_m, 6378137.0 * std::sin(deg(1.0 / 60.0)), 1e-6);
  EXPECT_NEAR(p.north_m, 0.0, 1e-9);
}

TEST(Geodesy, ErrorsAreValues) {
  GeodeticDatum datum;
  EXPECT_EQ(usv::control::make_datum(NAN, 0.0, 0.0, datum), GeodesyStatus::kNonFinite);
  EXPECT_FALSE(datum.valid);
  EXPECT_EQ(usv::control::make_datum(deg(89.5), 0.0, 0.0, datum),
            GeodesyStatus::kLatitudeOutOfRange);
  EXPECT_EQ(usv::control::make_datum(0.0, deg(181.0), 0.0, datum),
            GeodesyStatus::kLatitudeOutOfRange);
  LocalPoint p{1.0, 2.0};
  GeodeticPoint g;
  EXPECT_EQ(usv::control::geodetic_to_local(datum, 0.0, 0.0, p), GeodesyStatus::kNoDatum);
  EXPECT_EQ(usv::control::local_to_geodetic(datum, 0.0, 0.0, g), GeodesyStatus::kNoDatum);
  ASSERT_EQ(usv::control::make_datum(deg(45.0), deg(7.0), 0.0, datum), GeodesyStatus::kOk);
  EXPECT_EQ(usv::control::geodetic_to_local(datum, INFINITY, 0.0, p), GeodesyStatus::kNonFinite);
  EXPECT_EQ(usv::control::geodetic_to_local(datum, deg(91.0), 0.0, p),
            GeodesyStatus::kLatitudeOutOfRange);
  EXPECT_EQ(usv::control::geodetic_to_local(datum, deg(46.0), deg(7.0), p),
            GeodesyStatus::kTooFar);  // 111 km north
  EXPECT_EQ(p.east_m, 1.0);           // untouched on failure
  EXPECT_EQ(usv::control::local_to_geodetic(datum, 60000.0, 0.0, g), GeodesyStatus::kTooFar);
  EXPECT_EQ(usv::control::local_to_geodetic(datum, NAN, 0.0, g), GeodesyStatus::kNonFinite);
}

}  // namespace
