// The date the World Magnetic Model is evaluated at: the build date until a trusted source
// (listed as `position` or `variation`) sends the bus's date in 126992 System Time or the
// first frame of 129029 GNSS Position Data. The date picks the model (WMM2020 before
// 2025.0, WMM2025 from then) and the secular change: a recording of 2022 replayed by a
// build of 2026 must use WMM2020 at 2022. References: the days-from-civil rule written out
// here, control::wmm_declination_rad (itself tested against NOAA's test values), and the
// 127258 the chartplotters on the recorded bus sent.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <fstream>
#include <string>

#include "stage_fixtures.hpp"
#include "usv/control/angles.hpp"
#include "usv/control/geodesy.hpp"
#include "usv/control/geomag.hpp"
#include "usv/fw/sensor_inputs.hpp"
#include "usv/n2k/can_id.hpp"
#include "usv/n2k/candump_log.hpp"
#include "usv/n2k/pgns.hpp"

namespace usv::fw::test::bus_date_test {
namespace {

using control::deg_to_rad;

// Days since 1970-01-01 of a civil date, counted the long way (a loop over years and
// months), independent of the era arithmetic under test.
std::uint16_t days_of(int y, int m, int d) {
  static constexpr int kDays[] = {31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  const auto leap = [](int yy) { return (yy % 4 == 0 && yy % 100 != 0) || yy % 400 == 0; };
  int n = 0;
  for (int yy = 1970; yy < y; ++yy) n += leap(yy) ? 366 : 365;
  for (int mm = 1; mm < m; ++mm) n += kDays[mm - 1] + (mm == 2 && leap(y) ? 1 : 0);
  return static_cast<std::uint16_t>(n + d - 1);
}

hal::CanFrame system_time(std::uint16_t days, std::uint32_t time_1e4s, std::uint8_t source) {
  hal::CanFrame f;
  n2k::CanId id;
  id.priority = 3;
  id.pgn = n2k::pgn::kSystemTime;
  id.source = source;
  EXPECT_EQ(n2k::compose_id(id, f.id), n2k::IdStatus::kOk);
  f.extended = true;
  f.len = 8;
  f.data = {0x01,
            0xF0,  // GPS, reserved bits set
            static_cast<std::uint8_t>(days & 0xFF),
            static_cast<std::uint8_t>(days >> 8),
            static_cast<std::uint8_t>(time_1e4s & 0xFF),
            static_cast<std::uint8_t>((time_1e4s >> 8) & 0xFF),
            static_cast<std::uint8_t>((time_1e4s >> 16) & 0xFF),
            static_cast<std::uint8_t>(time_1e4s >> 24)};
  return f;
}

// Frame `index` of a 129029 fast packet (43 bytes) whose date is `days`.
hal::CanFrame gnss_frame(std::uint16_t days, std::uint8_t index, std::uint8_t source) {
  hal::CanFrame f;
  n2k::CanId id;
  id.priority = 3;
  id.pgn = n2k::pgn::kGnssPositionData;
  id.source = source;
  EXPECT_EQ(n2k::compose_id(id, f.id), n2k::IdStatus::kOk);
  f.extended = true;
  f.len = 8;
  f.data = {
      static_cast<std::uint8_t>(0x40 | index), 43,   0x01, static_cast<std::uint8_t>(days & 0xFF),
      static_cast<std::uint8_t>(days >> 8),    0x00, 0x00, 0x00};
  if (index != 0)
    f.data = {static_cast<std::uint8_t>(0x40 | index), 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF};
  return f;
}

constexpr double kLatDeg = 52.5317638;  // the can0-1 mooring (Lelystad, NL)
constexpr double kLonDeg = 5.441162;

struct Rig {
  Rig() {
    trust_two(board.sources.variation);  // 10 and 11 are position and variation sources
    control::GeodeticDatum datum{};
    EXPECT_EQ(control::make_datum(deg_to_rad(kLatDeg), deg_to_rad(kLonDeg), 0.0, datum),
              control::GeodesyStatus::kOk);
    in.set_datum(datum);
    in.set_decimal_year(2026.97);  // a build of December 2026
  }
  BoardConfig board = two_source_board();
  AddressClaimer claims{0x1234, 100};
  SensorInputs in{board, claims};
  FirmwareDiagnostics diag;
  CountingLogger log;
  void date(const hal::CanFrame& f, std::uint64_t t) {
    const n2k::CanId id = n2k::parse_id(f.id);
    in.take_date(id.pgn, f, id.source, t, diag, log);
  }
  void fix(std::uint64_t t) {
    n2k::PositionRapid p;
    p.latitude_deg = kLatDeg;
    p.longitude_deg = kLonDeg;
    in.take(SensorRole::kPosition, frame_of(p, 10), 10, t, true, diag, log);
  }
  void magnetic_heading(double rad, std::uint64_t t) {
    n2k::VesselHeading m;
    m.heading_rad = rad;
    m.reference = n2k::DirectionReference::kMagnetic;
    in.take(SensorRole::kHeading, frame_of(m, 10), 10, t, true, diag, log);
  }
};

double wmm_deg(double year) {
  double d = 0;
  EXPECT_EQ(control::wmm_declination_rad(deg_to_rad(kLatDeg), deg_to_rad(kLonDeg), 0.0, year, d),
            control::GeomagStatus::kOk);
  return control::rad_to_deg(d);
}

TEST(BusDate, DatesArePgnsOfTheirOwn) {
  EXPECT_TRUE(SensorInputs::is_date_pgn(126992));
  EXPECT_TRUE(SensorInputs::is_date_pgn(129029));
  EXPECT_FALSE(SensorInputs::is_date_pgn(129025));
  SensorRole r{};
  EXPECT_FALSE(SensorInputs::role_of(126992, r));
}

TEST(BusDate, SystemTimeYearsBeforeTheBuildPicksWmm2020AndItsVariation) {
  Rig t;
  t.fix(1000000);
  const double build_deg = control::rad_to_deg(t.in.variation().wmm_declination_rad());
  EXPECT_NEAR(build_deg, wmm_deg(2026.97), 1e-9);
  // 2021-07-02 12:00 UTC: day 182 of 365, so 2021 + (182 + 0.5) / 365.
  t.date(system_time(days_of(2021, 7, 2), 432000000u, 10), 1100000);
  const double year = 2021.0 + 182.5 / 365.0;
  EXPECT_NEAR(t.in.variation().decimal_year(), year, 1e-9);
  EXPECT_EQ(t.in.date_source(), DateSource::k126992);
  control::WmmModel model{};
  ASSERT_EQ(control::select_wmm_model(t.in.variation().decimal_year(), model),
            control::GeomagStatus::kOk);
  EXPECT_EQ(model, control::WmmModel::kWmm2020);
  // Evaluated again at once at the last fix, without waiting for the next one.
  ASSERT_TRUE(t.in.variation().have_wmm());
  const double bus_deg = control::rad_to_deg(t.in.variation().wmm_declination_rad());
  EXPECT_NEAR(bus_deg, wmm_deg(year), 1e-9);
  // Secular change of ~0.2 deg a year here: the two dates differ by far more than the
  // tolerance, so the build date's value cannot pass for the bus date's.
  EXPECT_GT(std::fabs(bus_deg - build_deg), 0.5);
  t.magnetic_heading(1.0, 1200000);
  EXPECT_EQ(t.in.values().variation_source, VariationSource::kWmm);
  EXPECT_NEAR(t.in.values().heading_rad, 1.0 + deg_to_rad(bus_deg), 1e-9);
  // Back to 2026 by a trusted 129029: WMM2025.
  t.date(gnss_frame(days_of(2026, 1, 1), 0, 11), 1300000);
  EXPECT_NEAR(t.in.variation().decimal_year(), 2026.0, 1e-12);
  EXPECT_EQ(t.in.date_source(), DateSource::k129029);
  ASSERT_EQ(control::select_wmm_model(t.in.variation().decimal_year(), model),
            control::GeomagStatus::kOk);
  EXPECT_EQ(model, control::WmmModel::kWmm2025);
  EXPECT_NEAR(control::rad_to_deg(t.in.variation().wmm_declination_rad()), wmm_deg(2026.0), 1e-9);
  EXPECT_EQ(t.diag.frames_rejected, 0u);
}

TEST(BusDate, UntrustedUnavailableOutOfRangeAndOtherFramesChangeNothing) {
  Rig t;
  t.fix(1000000);
  const std::uint32_t evaluations = t.in.variation().wmm_evaluations();
  t.date(system_time(days_of(2021, 7, 2), 0, 12), 1100000);  // 12 is trusted for nothing
  EXPECT_EQ(t.diag.frames_untrusted, 1u);
  t.date(system_time(0xFFFF, 0, 10), 1100000);  // date not available
  t.date(system_time(0xFFFE, 0, 10), 1100000);
  EXPECT_EQ(t.diag.frames_rejected, 2u);
  // 2013 (the Garmin recording's bus) and 2006 (a GNSS week roll-over of 2025): no model.
  t.date(system_time(days_of(2013, 3, 1), 0, 10), 1200000);
  t.date(gnss_frame(days_of(2006, 4, 1), 0, 10), 1200000);
  EXPECT_EQ(t.diag.dates_out_of_model_range, 2u);
  EXPECT_EQ(t.log.lines, 1);  // one line for the out-of-range dates
  // A later frame of 129029 carries no date: not read.
  t.date(gnss_frame(days_of(2021, 7, 2), 3, 10), 1300000);
  // The same day again: nothing to evaluate.
  t.date(system_time(days_of(2026, 12, 21), 0, 10), 1300000);
  EXPECT_EQ(t.diag.frames_rejected, 2u);
  EXPECT_EQ(t.in.date_source(), DateSource::kBuild);
  EXPECT_DOUBLE_EQ(t.in.variation().decimal_year(), 2026.97);
  EXPECT_EQ(t.in.variation().wmm_evaluations(), evaluations);
}

#ifdef USV_REAL_N2K_DIR
// The recorded B&G boat of 2022-11-30 (can0-1): the Zeus S9 iGPS at 21 sends 129025,
// 126992 and 129029. Trusted for position only (its 127258 unused), a build of 2026 must
// take the bus's date and make the Precision-9's magnetic headings true with WMM2020 at
// 2022.91, which agrees with the 2.37 deg E the bus's chartplotters sent in 127258.
TEST(BusDate, RealBusDateGivesTheRecordingsVariation) {
  std::ifstream in(USV_REAL_N2K_DIR "/canboat-can0-1.candump.log");
  ASSERT_TRUE(in.good());
  BoardConfig board;
  board.sources.heading.address[0] = 23;
  board.sources.heading.address_rank[0] = 0;
  board.sources.heading.count = 1;
  board.sources.position.address[0] = 21;
  board.sources.position.address_rank[0] = 0;
  board.sources.position.count = 1;
  board.vessel_K_per_s = 0.2;
  board.vessel_T_s = 2.0;
  AddressClaimer claims{0x1234, 100};
  SensorInputs inputs{board, claims};
  inputs.set_decimal_year(2026.97);
  control::GeodeticDatum datum{};
  ASSERT_EQ(control::make_datum(deg_to_rad(kLatDeg), deg_to_rad(kLonDeg), 0.0, datum),
            control::GeodesyStatus::kOk);
  inputs.set_datum(datum);
  FirmwareDiagnostics diag;
  CountingLogger log;
  std::size_t dates = 0, wmm_headings = 0;
  for (std::string line; std::getline(in, line);) {
    n2k::CandumpRecord r;
    if (n2k::parse_candump_line(line, r) != n2k::CandumpStatus::kOk) continue;
    const n2k::CanId id = n2k::parse_id(r.frame.id);
    if (SensorInputs::is_date_pgn(id.pgn)) {
      inputs.take_date(id.pgn, r.frame, id.source, r.timestamp_us, diag, log);
      if (id.source == 21) ++dates;
      continue;
    }
    SensorRole role{};
    if (!SensorInputs::role_of(id.pgn, role)) continue;
    if (role != SensorRole::kHeading && role != SensorRole::kPosition) continue;
    inputs.take(role, r.frame, id.source, r.timestamp_us, true, diag, log);
    if (role == SensorRole::kHeading && id.source == 23 &&
        inputs.values().variation_source == VariationSource::kWmm) {
      ++wmm_headings;
    }
  }
  EXPECT_GT(dates, 100u);  // 59 126992 and 58 first frames of 129029
  EXPECT_NE(inputs.date_source(), DateSource::kBuild);
  const double year = 2022.0 + (days_of(2022, 11, 30) - days_of(2022, 1, 1)) / 365.0;
  EXPECT_NEAR(inputs.variation().decimal_year(), year, 1.0 / 365.0);
  control::WmmModel model{};
  ASSERT_EQ(control::select_wmm_model(inputs.variation().decimal_year(), model),
            control::GeomagStatus::kOk);
  EXPECT_EQ(model, control::WmmModel::kWmm2020);
  EXPECT_GT(wmm_headings, 1100u);
  EXPECT_EQ(inputs.values().variation_source, VariationSource::kWmm);
  const double v_deg = control::rad_to_deg(inputs.values().variation_rad);
  EXPECT_NEAR(v_deg, wmm_deg(inputs.variation().decimal_year()), 0.001);
  EXPECT_NEAR(v_deg, control::rad_to_deg(0.0413), 0.15);  // the bus's own 127258
  EXPECT_GT(std::fabs(v_deg - wmm_deg(2026.97)), 0.5);
  EXPECT_EQ(diag.dates_out_of_model_range, 0u);
}
#endif

}  // namespace
}  // namespace usv::fw::test::bus_date_test
