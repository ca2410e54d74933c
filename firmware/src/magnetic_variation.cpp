#include "usv/fw/magnetic_variation.hpp"

#include <cmath>
#include <cstring>

#include "usv/control/angles.hpp"
#include "usv/control/geomag.hpp"

namespace usv::fw {

bool decimal_year_from_build_date(const char* date, double& year) noexcept {
  static constexpr const char* kMonths = "JanFebMarAprMayJunJulAugSepOctNovDec";
  if (date == nullptr || std::strlen(date) != 11) return false;
  int month = -1;
  for (int i = 0; i < 12; ++i) {
    if (std::strncmp(date, kMonths + 3 * i, 3) == 0) month = i + 1;
  }
  const auto digit = [](char c) { return c >= '0' && c <= '9' ? c - '0' : -1; };
  const int d1 = date[4] == ' ' ? 0 : digit(date[4]);
  const int d2 = digit(date[5]);
  int y = 0;
  for (int i = 7; i < 11; ++i) {
    const int d = digit(date[i]);
    if (d < 0) return false;
    y = y * 10 + d;
  }
  if (month < 0 || d1 < 0 || d2 < 0 || date[3] != ' ' || date[6] != ' ') return false;
  const int day = d1 * 10 + d2;
  if (day < 1 || day > 31) return false;
  // Days since 1970-01-01 of the civil date (days-from-civil, eras from 0000-03-01).
  const std::int64_t yy = month <= 2 ? y - 1 : y;
  const std::int64_t era = yy / 400;
  const std::int64_t yoe = yy - era * 400;
  const std::int64_t mp = month > 2 ? month - 3 : month + 9;
  const std::int64_t doy = (153 * mp + 2) / 5 + day - 1;
  const std::int64_t doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  const std::int64_t days = era * 146097 + doe - 719468;
  double out = 0;
  if (control::decimal_year_from_days(days, 0.0, out) != control::GeomagStatus::kOk) return false;
  year = out;
  return true;
}

void MagneticVariation::set_decimal_year(double year) noexcept {
  year_ = year;
  control::WmmModel model{};
  year_ok_ = control::select_wmm_model(year, model) == control::GeomagStatus::kOk;
  wmm_ok_ = false;
  if (year_ok_ && have_fix_) evaluate();
}

void MagneticVariation::position(double lat_rad, double lon_rad, std::uint64_t rx_us) noexcept {
  have_fix_ = true;
  fix_lat_rad_ = lat_rad;
  fix_lon_rad_ = lon_rad;
  if (!year_ok_) return;
  if (wmm_evaluations_ != 0 && rx_us >= wmm_at_us_ && rx_us - wmm_at_us_ < 1000000) return;
  wmm_at_us_ = rx_us;
  evaluate();
}

void MagneticVariation::evaluate() noexcept {
  ++wmm_evaluations_;
  double d = 0;
  // Sea level: the height changes the declination by far less than the model's error.
  wmm_ok_ = control::wmm_declination_rad(fix_lat_rad_, fix_lon_rad_, 0.0, year_, d) ==
                control::GeomagStatus::kOk &&
            std::isfinite(d);
  if (wmm_ok_) wmm_rad_ = d;
}

HeadingSample MagneticVariation::to_true(const n2k::VesselHeading& m,
                                         const double* bus_variation_rad) const noexcept {
  HeadingSample h;
  const double sent = m.heading_rad ? *m.heading_rad : std::nan("");
  if (!m.reference) {  // neither true nor magnetic known: see the header
    h.heading_rad = sent;
    h.is_true = false;
    h.reference_unknown = true;
    return h;
  }
  if (*m.reference == n2k::DirectionReference::kTrue) {
    h.heading_rad = sent;  // as sent: bit for bit
    return h;
  }
  const double magnetic = sent + (m.deviation_rad ? *m.deviation_rad : 0.0);
  if (!m.variation_rad) return course_to_true(magnetic, bus_variation_rad);
  h.source = VariationSource::kFrame;
  h.variation_rad = *m.variation_rad;
  h.heading_rad = control::wrap_two_pi(magnetic + h.variation_rad);
  return h;
}

HeadingSample MagneticVariation::course_to_true(double magnetic,
                                                const double* bus_variation_rad) const noexcept {
  HeadingSample h;
  if (bus_variation_rad != nullptr) {
    h.source = VariationSource::k127258;
    h.variation_rad = *bus_variation_rad;
  } else if (board_.has_magnetic_variation()) {
    h.source = VariationSource::kBoard;
    h.variation_rad = control::deg_to_rad(board_.magnetic_variation_deg);
  } else if (wmm_ok_) {
    h.source = VariationSource::kWmm;
    h.variation_rad = wmm_rad_;
  } else {
    h.is_true = false;
    h.heading_rad = control::wrap_two_pi(magnetic);
    return h;
  }
  h.heading_rad = control::wrap_two_pi(magnetic + h.variation_rad);
  return h;
}

}  // namespace usv::fw
