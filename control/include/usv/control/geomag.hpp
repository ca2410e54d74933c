#pragma once
// World Magnetic Model (WMM2020 and WMM2025): the geomagnetic main field, and from it the
// magnetic declination (variation) that turns a magnetic heading into a true one, at a
// WGS-84 geodetic position and a decimal year.
//
// Most compasses on a real NMEA 2000 bus send magnetic headings, and a boat without a GNSS
// receiver that sends PGN 127258 has no other source of the variation; an error of the
// local variation (2 deg in the North Sea, 15 deg in the Caribbean) goes straight into the
// heading the autopilot steers.
//
// Model choice by date (recordings go back years): WMM2020 on [2020.0, 2025.0), WMM2025 on
// [2025.0, 2030.0]; any other date is refused (kDateOutOfRange). Each model's documentation
// gives its validity as its five-year interval (NCEI: WMM2020 "valid for 2020.0 - 2025.0",
// WMM2025 "2025.0 - 2030.0"); the secular variation is a linear forecast that only degrades
// beyond it, so nothing is extrapolated: not WMM2020 before 2020.0 (WMM2015 covered that),
// not WMM2025 after 2030.0. The switch at 2025.0 follows the epochs, not the release dates
// (WMM2025 came out in December 2024): one date gives one model, whenever it is evaluated.
// At the switch the declination jumps by the older model's forecast error (0.12 deg at 52N
// 4E, measured in tests/geomag).
//
// Equations (the model description of the WMM2020 and WMM2025 technical reports):
//   geodetic (lat, lon, h) -> geocentric spherical (lat', lon, r) on WGS-84;
//   g(t) = g(t0) + (t - t0) g', h(t) likewise;
//   X' =  sum_n (a/r)^(n+2) sum_m (g cos m lon + h sin m lon) dP(n,m)/d theta
//   Y' =  sum_n (a/r)^(n+2) sum_m m (g sin m lon - h cos m lon) P(n,m) / cos lat'
//   Z' = -sum_n (n+1) (a/r)^(n+2) sum_m (g cos m lon + h sin m lon) P(n,m)
// with P the Schmidt semi-normalised associated Legendre functions of cos theta = sin lat'
// (theta the geocentric colatitude), a = 6371200 m, n = 1..12; then rotated by lat' - lat
// into the ellipsoidal frame: X = X' cos(lat' - lat) - Z' sin(lat' - lat), Y = Y',
// Z = X' sin(lat' - lat) + Z' cos(lat' - lat); H = |(X, Y)|, F = |(X, Y, Z)|,
// I = atan2(Z, H), D = atan2(Y, X). Written from those equations (no code copied); the
// Legendre functions by the standard three-term recursion in the degree, column by column.
//
// Signs (headings from north, clockwise, as in docs/conventions.md): declination positive east
// (magnetic north east of true north), so true = magnetic + declination; inclination positive down;
// X north, Y east, Z down, in nT.
//
// Templated on the scalar: float for the Cortex-M4F (single-precision FPU; the float path
// converts nothing to double but the date check), double on the host. Measured
// (tests/geomag, docs/geomag.md): in double, within the printed rounding (0.05 nT, 0.005
// deg) of all 112 of NOAA's published test values and within 0.001 nT and 2e-6 deg of an
// independent implementation at 120 points; in float, within 0.04 nT and 1e-4 deg of it.
//
// No heap, no I/O, no exceptions, no state. Stack: three arrays of 13 scalars. Read-only
// tables built at compile time per scalar type: 3.7 kB (float), 7.4 kB (double).
#include <cmath>
#include <cstdint>

#include "usv/control/angles.hpp"
#include "usv/control/geodesy.hpp"
#include "usv/control/geomag_coefficients.hpp"

namespace usv::control {

enum class GeomagStatus : std::uint8_t {
  kOk = 0,
  kNonFinite,            // a NaN or infinite argument
  kDateOutOfRange,       // outside [kWmmFirstValid_year, kWmmLastValid_year]
  kLatitudeOutOfRange,   // |lat| > 90 deg
  kLongitudeOutOfRange,  // |lon| > 360 deg (a garbage value, not a longitude)
  kNearPole,             // within kGeomagPoleExclusion_rad of a geographic pole
  kHeightOutOfRange,     // outside [kWmmMinHeight_m, kWmmMaxHeight_m]
};

enum class WmmModel : std::uint8_t { kWmm2020 = 0, kWmm2025 };

// Where the declination can be trusted, from the horizontal field H (the WMM2020 and
// WMM2025 reports' zones near the magnetic poles, where a compass is unreliable and the
// declination changes fast with position): blackout H < 2000 nT, caution H < 6000 nT.
enum class GeomagZone : std::uint8_t { kNormal = 0, kCaution, kBlackout };

inline constexpr double kWmmFirstValid_year = 2020.0;
inline constexpr double kWmmSwitch_year = 2025.0;  // first instant of WMM2025
inline constexpr double kWmmLastValid_year = 2030.0;
// The reports' stated altitude range: 1 km below the ellipsoid to 850 km above it.
inline constexpr double kWmmMinHeight_m = -1000.0;
inline constexpr double kWmmMaxHeight_m = 850000.0;
inline constexpr double kGeomagBlackoutH_nT = 2000.0;
inline constexpr double kGeomagCautionH_nT = 6000.0;
// At a geographic pole there is no meridian and Y' divides by cos lat' = 0. 1e-4 rad is
// 640 m from the pole, far beyond any boat's business.
inline constexpr double kGeomagPoleExclusion_rad = 1e-4;
// The WMM reference radius (not the mean Earth radius).
inline constexpr double kWmmReferenceRadius_m = 6371200.0;

template <typename S>
struct GeomagneticField {
  S north_nT = 0;  // X
  S east_nT = 0;   // Y
  S down_nT = 0;   // Z
  S horizontal_nT = 0;
  S total_nT = 0;
  S inclination_rad = 0;  // positive down
  S declination_rad = 0;  // positive east: true = magnetic + declination
  WmmModel model = WmmModel::kWmm2025;
  GeomagZone zone = GeomagZone::kNormal;
};

// The model for a decimal year (see the date rule above). Cost: two comparisons. Fails with
// kNonFinite or kDateOutOfRange (out left unchanged).
[[nodiscard]] inline GeomagStatus select_wmm_model(double decimal_year, WmmModel& out) noexcept {
  if (!std::isfinite(decimal_year)) return GeomagStatus::kNonFinite;
  if (!(decimal_year >= kWmmFirstValid_year && decimal_year <= kWmmLastValid_year))
    return GeomagStatus::kDateOutOfRange;
  out = decimal_year < kWmmSwitch_year ? WmmModel::kWmm2020 : WmmModel::kWmm2025;
  return GeomagStatus::kOk;
}

// Decimal year of a UTC date given as NMEA 2000 sends it (126992 System Time, 129029 GNSS
// Position Data: days since 1970-01-01 and seconds since midnight), as the WMM software
// counts it: year + (day_of_year - 1 + seconds / 86400) / days_in_year. Cost: a few integer
// divisions (proleptic Gregorian calendar, no loop). Fails with kNonFinite on a NaN or
// infinite seconds and kDateOutOfRange on seconds outside [0, 86401) (86400.x is a leap
// second) or days outside [0, 2^30); out left unchanged on failure. The result is not
// checked against the models' range: select_wmm_model() does that.
[[nodiscard]] inline GeomagStatus decimal_year_from_days(std::int64_t days_since_1970,
                                                         double seconds_of_day,
                                                         double& out) noexcept {
  if (!std::isfinite(seconds_of_day)) return GeomagStatus::kNonFinite;
  if (!(seconds_of_day >= 0.0 && seconds_of_day < 86401.0) || days_since_1970 < 0 ||
      days_since_1970 >= (std::int64_t{1} << 30))
    return GeomagStatus::kDateOutOfRange;
  // Year of the day (civil-from-days in 400-year eras counted from 0000-03-01).
  const std::int64_t z = days_since_1970 + 719468;
  const std::int64_t era = z / 146097;
  const std::int64_t doe = z - era * 146097;                                       // [0, 146096]
  const std::int64_t yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;  // [0, 399]
  const std::int64_t doy_mar = doe - (365 * yoe + yoe / 4 - yoe / 100);            // from March 1
  const std::int64_t mp = (5 * doy_mar + 2) / 153;                                 // 0 = March
  const std::int64_t year = yoe + era * 400 + (mp >= 10 ? 1 : 0);
  // Days since 1970 of January 1 of that year (days-from-civil of (year - 1)-03-01 + 306).
  const std::int64_t y1 = year - 1;
  const std::int64_t era1 = y1 / 400;
  const std::int64_t yoe1 = y1 - era1 * 400;
  const std::int64_t jan1 = era1 * 146097 + yoe1 * 365 + yoe1 / 4 - yoe1 / 100 + 306 - 719468;
  const bool leap = (year % 4 == 0 && year % 100 != 0) || year % 400 == 0;
  const double days_in_year = leap ? 366.0 : 365.0;
  const double day_fraction =
      static_cast<double>(days_since_1970 - jan1) + seconds_of_day / 86400.0;
  out = static_cast<double>(year) + day_fraction / days_in_year;
  return GeomagStatus::kOk;
}

namespace geomag_detail {

constexpr int kN = wmm_data::kWmmDegree;
constexpr int kTriangle = (kN + 1) * (kN + 2) / 2;  // (n, m) with 0 <= m <= n <= 12

constexpr int index(int n, int m) { return n * (n + 1) / 2 + m; }

// Newton's square root, usable at compile time (std::sqrt is not constexpr in C++17).
constexpr double const_sqrt(double x) {
  double r = x > 1.0 ? x : 1.0;
  for (int i = 0; i < 64; ++i) r = 0.5 * (r + x / r);
  return r;
}

// Factors of the Schmidt semi-normalised recursion, once at compile time:
//   P(n, n) = diag(n) sin(theta) P(n-1, n-1)                      (n >= 2)
//   P(n, m) = a(n, m) cos(theta) P(n-1, m) - b(n, m) P(n-2, m)     (n > m)
// diag(n) = sqrt((2n - 1) / 2n), a = (2n - 1) / sqrt(n^2 - m^2),
// b = sqrt((n - 1)^2 - m^2) / sqrt(n^2 - m^2).
struct RecursionFactors {
  double diag[kN + 1]{};
  double a[kTriangle]{};
  double b[kTriangle]{};
};

constexpr RecursionFactors make_recursion_factors() {
  RecursionFactors f{};
  for (int n = 2; n <= kN; ++n) f.diag[n] = const_sqrt((2.0 * n - 1.0) / (2.0 * n));
  for (int n = 1; n <= kN; ++n) {
    for (int m = 0; m < n; ++m) {
      const double den = const_sqrt(static_cast<double>(n * n - m * m));
      f.a[index(n, m)] = (2.0 * n - 1.0) / den;
      f.b[index(n, m)] = const_sqrt(static_cast<double>((n - 1) * (n - 1) - m * m)) / den;
    }
  }
  return f;
}

// The factors and coefficients converted to the scalar once, at compile time: on the
// Cortex-M4F a double -> float conversion is a library call, ~360 of them per evaluation.
template <typename S>
struct Tables {
  S diag[kN + 1]{};
  S a[kTriangle]{};
  S b[kTriangle]{};
  S g[2][kTriangle]{};  // [model][index(n, m)], index 0 unused
  S h[2][kTriangle]{};
  S g_dot[2][kTriangle]{};
  S h_dot[2][kTriangle]{};
};

template <typename S>
constexpr Tables<S> make_tables() {
  const RecursionFactors f = make_recursion_factors();
  Tables<S> t{};
  for (int i = 0; i <= kN; ++i) t.diag[i] = static_cast<S>(f.diag[i]);
  for (int i = 0; i < kTriangle; ++i) {
    t.a[i] = static_cast<S>(f.a[i]);
    t.b[i] = static_cast<S>(f.b[i]);
  }
  const wmm_data::WmmCoefficient* models[2] = {wmm_data::kWmm2020Coefficients,
                                               wmm_data::kWmm2025Coefficients};
  for (int k = 0; k < 2; ++k) {
    for (int i = 0; i < wmm_data::kWmmCoefficientCount; ++i) {
      const wmm_data::WmmCoefficient& c = models[k][i];
      const int j = index(c.n, c.m);
      t.g[k][j] = static_cast<S>(c.g_nT);
      t.h[k][j] = static_cast<S>(c.h_nT);
      t.g_dot[k][j] = static_cast<S>(c.g_dot_nT_per_year);
      t.h_dot[k][j] = static_cast<S>(c.h_dot_nT_per_year);
    }
  }
  return t;
}

template <typename S>
inline constexpr Tables<S> kTables = make_tables<S>();

}  // namespace geomag_detail

// The WMM field at a geodetic point (latitude, longitude in rad, height above the WGS-84
// ellipsoid in m) and decimal year, the model chosen by select_wmm_model().
// Cost: O(N^2) for degree N = 12: the 91 Legendre values and derivatives by recursion and
// the 90-term sums, about 2500 floating-point operations, plus 2 sin/cos for the longitude
// (the multiples by angle addition), sin/cos of the latitude, one atan2 for the geocentric
// latitude, sin/cos of its difference, 3 sqrt and 2 atan2 for H, F, I, D.
// Fails (out left unchanged) with: kNonFinite, kDateOutOfRange, kLatitudeOutOfRange
// (|lat| > pi/2), kLongitudeOutOfRange (|lon| > 2 pi), kNearPole (within
// kGeomagPoleExclusion_rad of a pole), kHeightOutOfRange.
template <typename S>
[[nodiscard]] GeomagStatus wmm_field(S lat_rad, S lon_rad, S height_m, S decimal_year,
                                     GeomagneticField<S>& out) noexcept {
  using geomag_detail::index;
  using geomag_detail::kN;
  if (!std::isfinite(lat_rad) || !std::isfinite(lon_rad) || !std::isfinite(height_m) ||
      !std::isfinite(decimal_year))
    return GeomagStatus::kNonFinite;
  WmmModel model{};
  const GeomagStatus date_status = select_wmm_model(static_cast<double>(decimal_year), model);
  if (date_status != GeomagStatus::kOk) return date_status;
  const S half_pi = static_cast<S>(kPi / 2.0);
  if (std::fabs(lat_rad) > half_pi) return GeomagStatus::kLatitudeOutOfRange;
  if (std::fabs(lon_rad) > static_cast<S>(2.0 * kPi)) return GeomagStatus::kLongitudeOutOfRange;
  if (std::fabs(lat_rad) > half_pi - static_cast<S>(kGeomagPoleExclusion_rad))
    return GeomagStatus::kNearPole;
  if (!(height_m >= static_cast<S>(kWmmMinHeight_m) && height_m <= static_cast<S>(kWmmMaxHeight_m)))
    return GeomagStatus::kHeightOutOfRange;

  const geomag_detail::Tables<S>& t = geomag_detail::kTables<S>;
  const int k = model == WmmModel::kWmm2020 ? 0 : 1;
  const S epoch = model == WmmModel::kWmm2020 ? static_cast<S>(wmm_data::kWmm2020Epoch_year)
                                              : static_cast<S>(wmm_data::kWmm2025Epoch_year);
  const S dt_year = decimal_year - epoch;

  // Geodetic -> geocentric spherical on WGS-84. atan2(z, p) rather than asin(z / r): the
  // same angle, but well conditioned near the poles (asin loses half the digits there,
  // 0.02 deg in float at 89 deg).
  const S sin_lat = std::sin(lat_rad), cos_lat = std::cos(lat_rad);
  const S e2 = static_cast<S>(wgs84::kE2);
  const S rc = static_cast<S>(wgs84::kA_m) / std::sqrt(S(1) - e2 * sin_lat * sin_lat);
  const S p = (rc + height_m) * cos_lat;
  const S z = (rc * (S(1) - e2) + height_m) * sin_lat;
  const S r = std::sqrt(p * p + z * z);
  const S lat_gc = std::atan2(z, p);
  const S cos_t = z / r;  // cos(colatitude) = sin(lat')
  const S sin_t = p / r;  // sin(colatitude) = cos(lat') > 0 away from the poles

  // cos(m lon), sin(m lon) by angle addition; (a / r)^(n + 2).
  S cos_ml[kN + 1], sin_ml[kN + 1], ratio_pow[kN + 1];
  cos_ml[0] = S(1);
  sin_ml[0] = S(0);
  const S cl = std::cos(lon_rad), sl = std::sin(lon_rad);
  for (int m = 1; m <= kN; ++m) {
    cos_ml[m] = cos_ml[m - 1] * cl - sin_ml[m - 1] * sl;
    sin_ml[m] = sin_ml[m - 1] * cl + cos_ml[m - 1] * sl;
  }
  const S ratio = static_cast<S>(kWmmReferenceRadius_m) / r;
  ratio_pow[0] = ratio * ratio;
  for (int n = 1; n <= kN; ++n) ratio_pow[n] = ratio_pow[n - 1] * ratio;

  // Column by column (fixed m), the recursion in n needs only the two previous degrees;
  // the diagonal P(m, m) is carried from column to column.
  S x_gc = 0, y_gc = 0, z_gc = 0;
  S p_diag = S(1), dp_diag = S(0);  // P(0, 0), dP(0, 0)/d theta
  for (int m = 0; m <= kN; ++m) {
    if (m == 1) {
      dp_diag = cos_t;  // P(1, 1) = sin theta (semi-normalised: no sqrt(1/2))
      p_diag = sin_t;
    } else if (m >= 2) {
      const S d = t.diag[m];
      dp_diag = d * (sin_t * dp_diag + cos_t * p_diag);
      p_diag = d * sin_t * p_diag;
    }
    S p_prev = 0, dp_prev = 0;           // P(n - 2, m)
    S p_cur = p_diag, dp_cur = dp_diag;  // P(n - 1, m) after the shift below
    for (int n = m; n <= kN; ++n) {
      if (n > m) {
        const S a = t.a[index(n, m)];
        const S b = t.b[index(n, m)];
        const S p_next = a * cos_t * p_cur - b * p_prev;
        const S dp_next = a * (cos_t * dp_cur - sin_t * p_cur) - b * dp_prev;
        p_prev = p_cur;
        dp_prev = dp_cur;
        p_cur = p_next;
        dp_cur = dp_next;
      }
      if (n == 0) continue;  // no monopole term
      const int j = index(n, m);
      const S g = t.g[k][j] + dt_year * t.g_dot[k][j];
      const S h = t.h[k][j] + dt_year * t.h_dot[k][j];
      const S gc = g * cos_ml[m] + h * sin_ml[m];
      const S gs = g * sin_ml[m] - h * cos_ml[m];
      x_gc += ratio_pow[n] * gc * dp_cur;
      y_gc += ratio_pow[n] * static_cast<S>(m) * gs * p_cur;
      z_gc -= ratio_pow[n] * static_cast<S>(n + 1) * gc * p_cur;
    }
  }
  y_gc /= sin_t;

  // Rotate from the geocentric to the ellipsoidal (geodetic) frame.
  const S psi = lat_gc - lat_rad;
  const S cpsi = std::cos(psi), spsi = std::sin(psi);
  GeomagneticField<S> f{};
  f.north_nT = x_gc * cpsi - z_gc * spsi;
  f.east_nT = y_gc;
  f.down_nT = x_gc * spsi + z_gc * cpsi;
  f.horizontal_nT = std::sqrt(f.north_nT * f.north_nT + f.east_nT * f.east_nT);
  f.total_nT = std::sqrt(f.horizontal_nT * f.horizontal_nT + f.down_nT * f.down_nT);
  f.inclination_rad = std::atan2(f.down_nT, f.horizontal_nT);
  f.declination_rad = std::atan2(f.east_nT, f.north_nT);
  f.model = model;
  f.zone = f.horizontal_nT < static_cast<S>(kGeomagBlackoutH_nT)  ? GeomagZone::kBlackout
           : f.horizontal_nT < static_cast<S>(kGeomagCautionH_nT) ? GeomagZone::kCaution
                                                                  : GeomagZone::kNormal;
  out = f;
  return GeomagStatus::kOk;
}

// Declination alone (rad, positive east). Cost and failure modes: those of wmm_field(),
// which it calls (the declination needs the whole X and Y sums anyway).
template <typename S>
[[nodiscard]] GeomagStatus wmm_declination_rad(S lat_rad, S lon_rad, S height_m, S decimal_year,
                                               S& declination_rad) noexcept {
  GeomagneticField<S> f{};
  const GeomagStatus s = wmm_field(lat_rad, lon_rad, height_m, decimal_year, f);
  if (s == GeomagStatus::kOk) declination_rad = f.declination_rad;
  return s;
}

}  // namespace usv::control
