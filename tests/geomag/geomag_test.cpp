// Tests of control/include/usv/control/geomag.hpp (World Magnetic Model) against
// independent references:
//  (a) NOAA's published test values: WMM2025_TEST_VALUES.txt (12 points: 2025.0 and
//      2027.5, 0 and 100 km, three places, as in the reports' test-value tables) and
//      WMM2020_TEST_VALUES.txt (100 points), both from NOAA's coefficient zips, see
//      tests/geomag/PROVENANCE.md;
//  (b) the npm package geomagnetism 0.2.0 (a port of NOAA's C software) at 120 points,
//      recorded once in data/geomagnetism-0.2.0-fixture.csv by tools/make_fixture.js;
//  (c) the date rule, the calendar and the error values;
//  (d) float as well as double.
#include "usv/control/geomag.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "usv/control/angles.hpp"

namespace {

using usv::control::GeomagneticField;
using usv::control::GeomagStatus;
using usv::control::GeomagZone;
using usv::control::WmmModel;

struct Reference {
  double year = 0, height_km = 0, lat_deg = 0, lon_deg = 0;
  double x = 0, y = 0, z = 0, h = 0, f = 0, incl_deg = 0, decl_deg = 0;
};

std::string data_path(const char* name) { return std::string(USV_GEOMAG_DATA_DIR) + "/" + name; }

// Whitespace-separated columns, '#' comments. `order` maps the file's columns to Reference.
enum Col { kYear, kHeight, kLat, kLon, kX, kY, kZ, kH, kF, kIncl, kDecl, kSkip };

std::vector<Reference> read_table(const std::string& path, const std::vector<Col>& order,
                                  char sep) {
  std::vector<Reference> out;
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << path;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#' || line[0] == 'm') continue;  // comment, CSV header
    if (sep != ' ')
      for (char& c : line)
        if (c == sep) c = ' ';
    std::istringstream ss(line);
    Reference r;
    std::string tok;
    for (Col c : order) {
      if (!(ss >> tok)) break;
      double v = 0;
      if (c != kSkip) v = std::stod(tok);
      switch (c) {
        case kYear:
          r.year = v;
          break;
        case kHeight:
          r.height_km = v;
          break;
        case kLat:
          r.lat_deg = v;
          break;
        case kLon:
          r.lon_deg = v;
          break;
        case kX:
          r.x = v;
          break;
        case kY:
          r.y = v;
          break;
        case kZ:
          r.z = v;
          break;
        case kH:
          r.h = v;
          break;
        case kF:
          r.f = v;
          break;
        case kIncl:
          r.incl_deg = v;
          break;
        case kDecl:
          r.decl_deg = v;
          break;
        case kSkip:
          break;
      }
    }
    out.push_back(r);
  }
  return out;
}

std::vector<Reference> wmm2025_published() {
  // date, height km, lat, lon, X, Y, Z, H, F, I, D, GV, then rates
  return read_table(data_path("WMM2025_TEST_VALUES.txt"),
                    {kYear, kHeight, kLat, kLon, kX, kY, kZ, kH, kF, kIncl, kDecl}, ' ');
}
std::vector<Reference> wmm2020_published() {
  // date, height km, lat, lon, D, I, H, X, Y, Z, F, then rates
  return read_table(data_path("WMM2020_TEST_VALUES.txt"),
                    {kYear, kHeight, kLat, kLon, kDecl, kIncl, kH, kX, kY, kZ, kF}, ' ');
}
std::vector<Reference> npm_fixture() {
  return read_table(data_path("geomagnetism-0.2.0-fixture.csv"),
                    {kSkip, kYear, kHeight, kLat, kLon, kX, kY, kZ, kH, kF, kIncl, kDecl}, ',');
}

// Angle difference in degrees, wrapped (declinations near +-180 deg).
double angle_diff_deg(double a, double b) {
  double d = std::fmod(a - b + 540.0, 360.0) - 180.0;
  return std::fabs(d);
}

struct MaxErrors {
  double xyzhf_nT = 0, incl_deg = 0, decl_deg = 0, decl_away_from_poles_deg = 0;
  int points = 0;
};

template <typename S>
MaxErrors compare(const std::vector<Reference>& refs, double tol_nT, double tol_incl_deg,
                  double tol_decl_deg, const char* what) {
  MaxErrors e;
  for (const Reference& r : refs) {
    GeomagneticField<S> f{};
    const GeomagStatus st =
        usv::control::wmm_field<S>(usv::control::deg_to_rad(static_cast<S>(r.lat_deg)),
                                   usv::control::deg_to_rad(static_cast<S>(r.lon_deg)),
                                   static_cast<S>(r.height_km * 1000.0), static_cast<S>(r.year), f);
    EXPECT_EQ(st, GeomagStatus::kOk)
        << what << " at " << r.year << " " << r.lat_deg << " " << r.lon_deg;
    if (st != GeomagStatus::kOk) continue;
    ++e.points;
    const double dn[5] = {
        static_cast<double>(f.north_nT) - r.x, static_cast<double>(f.east_nT) - r.y,
        static_cast<double>(f.down_nT) - r.z, static_cast<double>(f.horizontal_nT) - r.h,
        static_cast<double>(f.total_nT) - r.f};
    for (double d : dn) {
      e.xyzhf_nT = std::fmax(e.xyzhf_nT, std::fabs(d));
      EXPECT_LE(std::fabs(d), tol_nT) << what << " at " << r.year << " " << r.height_km << " km "
                                      << r.lat_deg << " " << r.lon_deg;
    }
    const double di =
        std::fabs(usv::control::rad_to_deg(static_cast<double>(f.inclination_rad)) - r.incl_deg);
    const double dd = angle_diff_deg(
        usv::control::rad_to_deg(static_cast<double>(f.declination_rad)), r.decl_deg);
    e.incl_deg = std::fmax(e.incl_deg, di);
    e.decl_deg = std::fmax(e.decl_deg, dd);
    if (f.zone == GeomagZone::kNormal)
      e.decl_away_from_poles_deg = std::fmax(e.decl_away_from_poles_deg, dd);
    EXPECT_LE(di, tol_incl_deg) << what << " at " << r.year << " " << r.lat_deg << " " << r.lon_deg;
    // Where H is small the declination is sensitive to every nT (dD = dY / H): the
    // tolerance is the stated one, or what the field tolerance allows there.
    const double tol_d = std::fmax(tol_decl_deg, usv::control::rad_to_deg(tol_nT / r.h));
    EXPECT_LE(dd, tol_d) << what << " at " << r.year << " " << r.lat_deg << " " << r.lon_deg
                         << " H " << r.h;
  }
  std::printf(
      "%s: %d points, max |error| X Y Z H F %.4g nT, I %.3g deg, D %.3g deg (%.3g deg where H >= "
      "6000 nT)\n",
      what, e.points, e.xyzhf_nT, e.incl_deg, e.decl_deg, e.decl_away_from_poles_deg);
  return e;
}

// (a) Published values, printed to 0.1 nT and 0.01 deg: a correct evaluation is within half
// a unit of the last printed digit (plus a hair for the binary representation).
constexpr double kPrintedNt = 0.05 + 1e-6;
constexpr double kPrintedDeg = 0.005 + 1e-6;

TEST(GeomagPublished, Wmm2025ReportTableDouble) {
  const auto refs = wmm2025_published();
  ASSERT_EQ(refs.size(), 12u);
  const MaxErrors e =
      compare<double>(refs, kPrintedNt, kPrintedDeg, kPrintedDeg, "WMM2025 test values, double");
  EXPECT_EQ(e.points, 12);
}

TEST(GeomagPublished, Wmm2020TestValuesDouble) {
  const auto refs = wmm2020_published();
  ASSERT_EQ(refs.size(), 100u);
  const MaxErrors e =
      compare<double>(refs, kPrintedNt, kPrintedDeg, kPrintedDeg, "WMM2020 test values, double");
  EXPECT_EQ(e.points, 100);
}

// (d) float: the printed rounding plus float's own error (7 digits on fields of 6e4 nT).
TEST(GeomagPublished, BothTablesFloat) {
  compare<float>(wmm2025_published(), 0.15, 0.006, 0.006, "WMM2025 test values, float");
  compare<float>(wmm2020_published(), 0.15, 0.006, 0.006, "WMM2020 test values, float");
}

// (b) The independent implementation, to 6 decimals: the same model, so the two agree to
// rounding (the fixture's dates are rounded to 1e-6 year: < 1e-3 nT).
TEST(GeomagIndependent, GeomagnetismNpmDouble) {
  const auto refs = npm_fixture();
  ASSERT_EQ(refs.size(), 120u);
  const MaxErrors e = compare<double>(refs, 0.01, 1e-5, 1e-5, "geomagnetism 0.2.0, double");
  EXPECT_EQ(e.points, 120);
}

TEST(GeomagIndependent, GeomagnetismNpmFloat) {
  const MaxErrors e = compare<float>(npm_fixture(), 0.1, 0.001, 0.001, "geomagnetism 0.2.0, float");
  EXPECT_EQ(e.points, 120);
}

// The fixture spans the globe and both models: a check that the sample is what it claims.
TEST(GeomagIndependent, FixtureCoversGlobeAndBothModels) {
  const auto refs = npm_fixture();
  int n2020 = 0, n2025 = 0, south = 0, north = 0, west = 0, east = 0;
  for (const Reference& r : refs) {
    (r.year < 2025.0 ? n2020 : n2025)++;
    if (r.lat_deg < -45) ++south;
    if (r.lat_deg > 45) ++north;
    if (r.lon_deg < -90) ++west;
    if (r.lon_deg > 90) ++east;
  }
  EXPECT_GE(n2020, 50);
  EXPECT_GE(n2025, 50);
  EXPECT_GE(south, 10);
  EXPECT_GE(north, 10);
  EXPECT_GE(west, 20);
  EXPECT_GE(east, 20);
}

// (c) The date rule.
TEST(GeomagDateRule, ModelByDate) {
  WmmModel m = WmmModel::kWmm2025;
  EXPECT_EQ(usv::control::select_wmm_model(2020.0, m), GeomagStatus::kOk);
  EXPECT_EQ(m, WmmModel::kWmm2020);
  EXPECT_EQ(usv::control::select_wmm_model(2024.999999, m), GeomagStatus::kOk);
  EXPECT_EQ(m, WmmModel::kWmm2020);
  EXPECT_EQ(usv::control::select_wmm_model(2025.0, m), GeomagStatus::kOk);
  EXPECT_EQ(m, WmmModel::kWmm2025);
  EXPECT_EQ(usv::control::select_wmm_model(2030.0, m), GeomagStatus::kOk);
  EXPECT_EQ(m, WmmModel::kWmm2025);
  m = WmmModel::kWmm2020;
  EXPECT_EQ(usv::control::select_wmm_model(2019.999999, m), GeomagStatus::kDateOutOfRange);
  EXPECT_EQ(usv::control::select_wmm_model(2030.000001, m), GeomagStatus::kDateOutOfRange);
  EXPECT_EQ(usv::control::select_wmm_model(1970.0, m), GeomagStatus::kDateOutOfRange);
  EXPECT_EQ(usv::control::select_wmm_model(std::nan(""), m), GeomagStatus::kNonFinite);
  EXPECT_EQ(usv::control::select_wmm_model(INFINITY, m), GeomagStatus::kNonFinite);
  EXPECT_EQ(m, WmmModel::kWmm2020);  // unchanged by the failures
}

// The switch at 2025.0 really changes the coefficients: just before it the field is
// WMM2020's extrapolated to its end, at it WMM2025's epoch field (they differ by the
// secular-variation forecast error of five years: tens of nT).
TEST(GeomagDateRule, SwitchUsesTheOtherModel) {
  const double lat = usv::control::deg_to_rad(52.0), lon = usv::control::deg_to_rad(4.0);
  GeomagneticField<double> before{}, at{};
  ASSERT_EQ(usv::control::wmm_field(lat, lon, 0.0, 2025.0 - 1e-9, before), GeomagStatus::kOk);
  ASSERT_EQ(usv::control::wmm_field(lat, lon, 0.0, 2025.0, at), GeomagStatus::kOk);
  EXPECT_EQ(before.model, WmmModel::kWmm2020);
  EXPECT_EQ(at.model, WmmModel::kWmm2025);
  EXPECT_GT(std::fabs(before.total_nT - at.total_nT), 1.0);
  // ... and the jump in declination at the switch is small away from the magnetic poles.
  EXPECT_LT(std::fabs(usv::control::rad_to_deg(before.declination_rad - at.declination_rad)), 0.2);
  std::printf("switch at 2025.0, 52N 4E: dF %.1f nT, dD %.4f deg\n", before.total_nT - at.total_nT,
              usv::control::rad_to_deg(before.declination_rad - at.declination_rad));
}

// (c) Error values, each one alone; out unchanged.
template <typename S>
void check_errors() {
  const S lat = usv::control::deg_to_rad(S(52)), lon = usv::control::deg_to_rad(S(4));
  const S nan = std::numeric_limits<S>::quiet_NaN(), inf = std::numeric_limits<S>::infinity();
  GeomagneticField<S> f{};
  f.declination_rad = S(123);
  const auto call = [&](S la, S lo, S h, S y) {
    return usv::control::wmm_field<S>(la, lo, h, y, f);
  };
  EXPECT_EQ(call(nan, lon, 0, 2026), GeomagStatus::kNonFinite);
  EXPECT_EQ(call(lat, inf, 0, 2026), GeomagStatus::kNonFinite);
  EXPECT_EQ(call(lat, lon, nan, 2026), GeomagStatus::kNonFinite);
  EXPECT_EQ(call(lat, lon, 0, nan), GeomagStatus::kNonFinite);
  EXPECT_EQ(call(lat, lon, 0, S(2019.99)), GeomagStatus::kDateOutOfRange);
  EXPECT_EQ(call(lat, lon, 0, S(2030.01)), GeomagStatus::kDateOutOfRange);
  EXPECT_EQ(call(S(1.5708), lon, 0, 2026), GeomagStatus::kLatitudeOutOfRange);
  EXPECT_EQ(call(S(-1.5708), lon, 0, 2026), GeomagStatus::kLatitudeOutOfRange);
  EXPECT_EQ(call(lat, S(6.3), 0, 2026), GeomagStatus::kLongitudeOutOfRange);
  EXPECT_EQ(call(lat, S(-6.3), 0, 2026), GeomagStatus::kLongitudeOutOfRange);
  EXPECT_EQ(call(usv::control::deg_to_rad(S(89.999)), lon, 0, 2026), GeomagStatus::kNearPole);
  EXPECT_EQ(call(usv::control::deg_to_rad(S(-89.999)), lon, 0, 2026), GeomagStatus::kNearPole);
  EXPECT_EQ(call(lat, lon, S(-1001), 2026), GeomagStatus::kHeightOutOfRange);
  EXPECT_EQ(call(lat, lon, S(850001), 2026), GeomagStatus::kHeightOutOfRange);
  EXPECT_EQ(f.declination_rad, S(123));
  S d = S(7);
  EXPECT_EQ(usv::control::wmm_declination_rad<S>(lat, lon, 0, S(2031), d),
            GeomagStatus::kDateOutOfRange);
  EXPECT_EQ(d, S(7));
  // The edges themselves are accepted.
  EXPECT_EQ(call(lat, lon, S(-1000), 2020), GeomagStatus::kOk);
  EXPECT_EQ(call(lat, lon, S(850000), 2030), GeomagStatus::kOk);
  EXPECT_EQ(call(usv::control::deg_to_rad(S(89.99)), S(6.28), 0, 2026), GeomagStatus::kOk);
  EXPECT_TRUE(std::isfinite(f.declination_rad));
}

TEST(GeomagErrors, DoubleAndFloat) {
  check_errors<double>();
  check_errors<float>();
}

// Declination alone equals the field's, and its sign is east-positive: Amsterdam has an
// easterly variation, the US west coast east, the US east coast west (published charts).
TEST(GeomagConvention, DeclinationPositiveEast) {
  const auto decl_deg = [](double lat, double lon) {
    double d = 0;
    EXPECT_EQ(usv::control::wmm_declination_rad(usv::control::deg_to_rad(lat),
                                                usv::control::deg_to_rad(lon), 0.0, 2026.0, d),
              GeomagStatus::kOk);
    return usv::control::rad_to_deg(d);
  };
  EXPECT_GT(decl_deg(52.37, 4.90), 0.0);      // Amsterdam, about +2.5
  EXPECT_GT(decl_deg(37.8, -122.4), 10.0);    // San Francisco, about +13
  EXPECT_LT(decl_deg(42.36, -71.06), -10.0);  // Boston, about -14
}

// Zones from H: the published 2020 points near the north magnetic pole.
TEST(GeomagZones, FromHorizontalField) {
  const auto zone = [](double lat, double lon, double h_m, double year) {
    GeomagneticField<double> f{};
    EXPECT_EQ(usv::control::wmm_field(usv::control::deg_to_rad(lat), usv::control::deg_to_rad(lon),
                                      h_m, year, f),
              GeomagStatus::kOk);
    return f.zone;
  };
  EXPECT_EQ(zone(89, -121, 28000, 2020.0), GeomagZone::kBlackout);  // H 1510.0 nT
  EXPECT_EQ(zone(80, -96, 48000, 2020.0), GeomagZone::kBlackout);   // H 1910.8 nT
  EXPECT_EQ(zone(82, 87, 54000, 2020.0), GeomagZone::kCaution);     // H 2487.8 nT
  EXPECT_EQ(zone(72, -115, 67000, 2022.0), GeomagZone::kCaution);   // H 4703.2 nT
  EXPECT_EQ(zone(43, 93, 65000, 2020.0), GeomagZone::kNormal);      // H 24377.2 nT
}

// (c) The calendar: NMEA 2000 days since 1970 and seconds -> decimal year, against a plain
// day-by-day count over 1970..2149 (every leap-year rule: 2000 leap, 2100 not).
TEST(GeomagCalendar, DecimalYearFromDays) {
  int year = 1970, day_of_year = 0;
  for (std::int64_t days = 0; days < 65536; ++days) {
    const bool leap = (year % 4 == 0 && year % 100 != 0) || year % 400 == 0;
    const int len = leap ? 366 : 365;
    double y = 0;
    ASSERT_EQ(usv::control::decimal_year_from_days(days, 0.0, y), GeomagStatus::kOk);
    ASSERT_DOUBLE_EQ(y, year + static_cast<double>(day_of_year) / len) << days;
    ASSERT_EQ(usv::control::decimal_year_from_days(days, 43200.0, y), GeomagStatus::kOk);
    ASSERT_DOUBLE_EQ(y, year + (day_of_year + 0.5) / len) << days;
    if (++day_of_year == len) {
      day_of_year = 0;
      ++year;
    }
  }
  double y = 0;
  ASSERT_EQ(usv::control::decimal_year_from_days(20089, 0.0, y), GeomagStatus::kOk);  // 2025-01-01
  EXPECT_EQ(y, 2025.0);
  y = 42.0;
  EXPECT_EQ(usv::control::decimal_year_from_days(-1, 0.0, y), GeomagStatus::kDateOutOfRange);
  EXPECT_EQ(usv::control::decimal_year_from_days(20089, -0.1, y), GeomagStatus::kDateOutOfRange);
  EXPECT_EQ(usv::control::decimal_year_from_days(20089, 86401.0, y), GeomagStatus::kDateOutOfRange);
  EXPECT_EQ(usv::control::decimal_year_from_days(20089, std::nan(""), y), GeomagStatus::kNonFinite);
  EXPECT_EQ(y, 42.0);
}

}  // namespace
