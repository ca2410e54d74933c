// The heading's reference through the stages' own APIs: a true heading used as sent; a
// magnetic one made true with the frame's variation, else the board's, else the World
// Magnetic Model at the last fix; none of them: magnetic, TRACK refused, an alarm. Real
// recorded 127250 frames (tests/data/real-n2k, all magnetic) through SensorInputs.
#include "usv/fw/magnetic_variation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string_view>

#include "stage_fixtures.hpp"
#include "usv/control/angles.hpp"
#include "usv/control/geomag.hpp"
#include "usv/fw/modes.hpp"
#include "usv/fw/sensor_inputs.hpp"
#include "usv/fw/supervisor.hpp"
#include "usv/n2k/candump_log.hpp"

namespace usv::fw::test::magnetic_variation_test {
namespace {

using control::kPi;
double deg(double d) { return d * kPi / 180.0; }

// Amsterdam, where the recorded B&G boat is moored.
constexpr double kLatDeg = 52.37, kLonDeg = 4.90;

TEST(BuildDate, DecimalYearOfCompilerDates) {
  double y = 0;
  ASSERT_TRUE(decimal_year_from_build_date("Jan  1 2025", y));
  EXPECT_DOUBLE_EQ(y, 2025.0);
  ASSERT_TRUE(decimal_year_from_build_date("Jul  2 2026", y));  // day 183 of 365
  EXPECT_NEAR(y, 2026.0 + 182.0 / 365.0, 1e-12);
  ASSERT_TRUE(decimal_year_from_build_date("Dec 31 2028", y));  // a leap year: day 366
  EXPECT_NEAR(y, 2028.0 + 365.0 / 366.0, 1e-12);
  ASSERT_TRUE(decimal_year_from_build_date(__DATE__, y));
  EXPECT_GT(y, 2024.0);
  for (const char* bad : {"", "Foo  1 2025", "Jan 1 2025", "Jan 00 2025", "Jan 32 2025",
                          "Jan  1 20x5", "Jan  1 2025 "}) {
    EXPECT_FALSE(decimal_year_from_build_date(bad, y)) << bad;
  }
  EXPECT_FALSE(decimal_year_from_build_date(nullptr, y));
}

TEST(MagneticVariation, TrueHeadingIsUsedAsSentBitForBit) {
  BoardConfig b = two_source_board();
  b.magnetic_variation_deg = 10.0;  // must not touch a true heading
  MagneticVariation mv(b);
  n2k::VesselHeading m;
  m.heading_rad = 1.2345;
  m.variation_rad = 0.5;
  m.reference = n2k::DirectionReference::kTrue;
  HeadingSample h = mv.to_true(m);
  EXPECT_EQ(h.heading_rad, 1.2345);
  EXPECT_TRUE(h.is_true);
  EXPECT_EQ(h.source, VariationSource::kNone);
  EXPECT_EQ(h.variation_rad, 0.0);
  EXPECT_FALSE(h.reference_unknown);
}

// Reference "not available": neither taken as true nor made true, whatever variation the
// frame, the board or the model offers (it may be magnetic or true: adding a variation
// would be as wrong as not adding it).
TEST(MagneticVariation, ReferenceNotAvailableIsNeverTrue) {
  BoardConfig b = two_source_board();
  b.magnetic_variation_deg = 10.0;
  MagneticVariation mv(b);
  mv.set_decimal_year(2026.0);
  mv.position(0.9, 0.1, 1000000);
  ASSERT_TRUE(mv.have_wmm());
  n2k::VesselHeading m;
  m.heading_rad = 1.2345;
  m.variation_rad = 0.05;
  const double bus = 0.04;
  const HeadingSample h = mv.to_true(m, &bus);
  EXPECT_FALSE(h.is_true);
  EXPECT_TRUE(h.reference_unknown);
  EXPECT_EQ(h.heading_rad, 1.2345);
  EXPECT_EQ(h.variation_rad, 0.0);
  EXPECT_EQ(h.source, VariationSource::kNone);
}

TEST(MagneticVariation, FrameVariationAndDeviationFirst) {
  BoardConfig b = two_source_board();
  b.magnetic_variation_deg = -15.0;  // the frame's own variation wins over the board's
  MagneticVariation mv(b);
  n2k::VesselHeading m = magnetic(deg(359.0));
  m.deviation_rad = deg(1.5);
  m.variation_rad = deg(2.4);
  const HeadingSample h = mv.to_true(m);
  EXPECT_TRUE(h.is_true);
  EXPECT_EQ(h.source, VariationSource::kFrame);
  EXPECT_DOUBLE_EQ(h.variation_rad, deg(2.4));
  EXPECT_NEAR(h.heading_rad, deg(2.9), 1e-12);  // 359 + 1.5 + 2.4 = 362.9, wrapped
}

TEST(MagneticVariation, BoardKeyWhenTheFrameHasNone) {
  BoardConfig b = two_source_board();
  b.magnetic_variation_deg = -15.0;
  MagneticVariation mv(b);
  mv.set_decimal_year(2026.0);
  mv.position(deg(kLatDeg), deg(kLonDeg), 1000000);  // the board key still comes first
  const HeadingSample h = mv.to_true(magnetic(deg(10.0)));
  EXPECT_TRUE(h.is_true);
  EXPECT_EQ(h.source, VariationSource::kBoard);
  EXPECT_NEAR(h.heading_rad, deg(355.0), 1e-12);  // 10 - 15, wrapped into [0, 360)
}

TEST(MagneticVariation, WorldMagneticModelAtTheFixElseMagnetic) {
  BoardConfig b = two_source_board();
  MagneticVariation mv(b);
  mv.set_decimal_year(2026.0);
  HeadingSample h = mv.to_true(magnetic(deg(100.0)));
  EXPECT_FALSE(h.is_true);  // no fix yet: nothing to make it true with
  EXPECT_EQ(h.source, VariationSource::kNone);
  EXPECT_NEAR(h.heading_rad, deg(100.0), 1e-12);
  mv.position(deg(kLatDeg), deg(kLonDeg), 1000000);
  ASSERT_TRUE(mv.have_wmm());
  h = mv.to_true(magnetic(deg(100.0)));
  EXPECT_TRUE(h.is_true);
  EXPECT_EQ(h.source, VariationSource::kWmm);
  // The model itself is tested against its published test values (tests/geomag); here: the
  // firmware uses it at the fix and the date, with the sign east-positive. The recorded
  // Dutch GNSS receivers of 2022 sent 2.35-2.37 deg E; the field drifts east ~0.2 deg/yr.
  double ref = 0;
  ASSERT_EQ(control::wmm_declination_rad(deg(kLatDeg), deg(kLonDeg), 0.0, 2026.0, ref),
            control::GeomagStatus::kOk);
  EXPECT_DOUBLE_EQ(h.variation_rad, ref);
  EXPECT_GT(h.variation_rad, deg(2.0));
  EXPECT_LT(h.variation_rad, deg(4.0));
  EXPECT_NEAR(h.heading_rad, deg(100.0) + ref, 1e-12);
}

TEST(MagneticVariation, ModelEvaluatedAtMostOnceASecond) {
  BoardConfig b = two_source_board();
  MagneticVariation mv(b);
  mv.set_decimal_year(2026.0);
  for (std::uint64_t t = 0; t < 3000000; t += 100000) {  // 10 Hz fixes for 3 s
    mv.position(deg(kLatDeg), deg(kLonDeg), 1000000 + t);
  }
  EXPECT_EQ(mv.wmm_evaluations(), 3u);
  // Where it is evaluated matters: the Caribbean is well west of Amsterdam.
  mv.position(deg(12.0), deg(-68.0), 5000000);
  EXPECT_EQ(mv.wmm_evaluations(), 4u);
  EXPECT_LT(mv.wmm_declination_rad(), deg(-8.0));
}

TEST(MagneticVariation, NoDateNoModel) {
  BoardConfig b = two_source_board();
  MagneticVariation mv(b);
  mv.set_decimal_year(std::nan(""));
  mv.position(deg(kLatDeg), deg(kLonDeg), 1000000);
  EXPECT_FALSE(mv.have_wmm());
  mv.set_decimal_year(2010.0);  // before the built-in models
  mv.position(deg(kLatDeg), deg(kLonDeg), 3000000);
  EXPECT_FALSE(mv.have_wmm());
  EXPECT_FALSE(mv.to_true(magnetic(1.0)).is_true);
}

struct Inputs {
  BoardConfig board = two_source_board();
  AddressClaimer claims{0x1234, 100};
  SensorInputs in{board, claims};
  FirmwareDiagnostics diag;
  CountingLogger log;
  void heading(const n2k::VesselHeading& m, std::uint64_t t) {
    in.take(SensorRole::kHeading, frame_of(m, 10), 10, t, true, diag, log);
  }
};

TEST(SensorInputsVariation, LoggedOncePerChangeNotPerFrame) {
  Inputs t;
  n2k::VesselHeading m = magnetic(deg(50.0));
  m.variation_rad = deg(2.4);
  for (int i = 0; i < 10; ++i) t.heading(m, 1000000 + 100000u * static_cast<unsigned>(i));
  EXPECT_EQ(t.log.lines, 1);
  EXPECT_TRUE(t.in.values().heading_true);
  EXPECT_EQ(t.in.values().variation_source, VariationSource::kFrame);
  EXPECT_NEAR(t.in.values().heading_rad, deg(52.4), 2e-4);  // the field's 1e-4 rad steps
  m.variation_rad = deg(2.45);  // within 0.1 deg: not a change worth a line
  t.heading(m, 2100000);
  EXPECT_EQ(t.log.lines, 1);
  m.variation_rad.reset();  // no variation, no board key, no fix: magnetic
  t.heading(m, 2200000);
  EXPECT_EQ(t.log.lines, 2);
  EXPECT_FALSE(t.in.values().heading_true);
  t.heading(m, 2300000);
  EXPECT_EQ(t.log.lines, 2);
}

TEST(SensorInputsVariation, TrueHeadingsLogNothing) {
  Inputs t;
  n2k::VesselHeading m;
  m.heading_rad = 1.0;
  m.reference = n2k::DirectionReference::kTrue;
  for (int i = 0; i < 5; ++i) t.heading(m, 1000000 + 100000u * static_cast<unsigned>(i));
  EXPECT_EQ(t.log.lines, 0);
  EXPECT_TRUE(t.in.values().heading_true);
}

TEST(SensorInputsVariation, FixFeedsTheModel) {
  Inputs t;
  t.in.set_decimal_year(2026.0);
  control::GeodeticDatum datum{};
  ASSERT_EQ(control::make_datum(deg(kLatDeg), deg(kLonDeg), 0.0, datum),
            control::GeodesyStatus::kOk);
  t.in.set_datum(datum);
  n2k::PositionRapid p;
  p.latitude_deg = kLatDeg + 0.001;
  p.longitude_deg = kLonDeg;
  t.in.take(SensorRole::kPosition, frame_of(p, 10), 10, 1000000, true, t.diag, t.log);
  ASSERT_TRUE(t.in.variation().have_wmm());
  t.heading(magnetic(deg(90.0)), 1050000);
  EXPECT_TRUE(t.in.values().heading_true);
  EXPECT_EQ(t.in.values().variation_source, VariationSource::kWmm);
  EXPECT_NEAR(t.in.values().heading_rad, deg(90.0) + t.in.variation().wmm_declination_rad(), 1e-4);
}

// Two 127250 frames of the recorded B&G boat (can0-1.candump.log, first of each source):
// the ZG100 compass (128) sends its own variation, 0.0318 rad; the Precision-9 (23) none.
TEST(SensorInputsVariation, RealRecordedMagneticFrames) {
  Inputs t;
  t.board.sources.heading.address[0] = 128;
  t.board.sources.heading.address[1] = 23;
  n2k::CandumpRecord r;
  ASSERT_EQ(n2k::parse_candump_line("(1669809629.710663) can0 09F11280#00FF35FF7F3E01FD", r),
            n2k::CandumpStatus::kOk);
  t.in.take(SensorRole::kHeading, r.frame, 128, r.timestamp_us, true, t.diag, t.log);
  EXPECT_EQ(t.diag.frames_rejected, 0u);
  EXPECT_TRUE(t.in.values().heading_true);
  EXPECT_EQ(t.in.values().variation_source, VariationSource::kFrame);
  // 0x35FF = 13823 e-4 rad magnetic, + 0x013E = 318 e-4 rad variation (canboat: 79.2 deg
  // magnetic, variation 1.82 deg).
  EXPECT_NEAR(t.in.values().heading_rad, 1.3823 + 0.0318, 1e-12);
  EXPECT_NEAR(control::rad_to_deg(t.in.values().heading_rad), 79.2 + 1.82, 0.01);

  // The Precision-9, with the board's variation (what the bus's GNSS said: 2.37 deg E).
  Inputs u;
  u.board.sources.heading.address[0] = 23;
  u.board.magnetic_variation_deg = 2.37;
  ASSERT_EQ(n2k::parse_candump_line("(1669809629.705799) can0 09F11217#00409CFF7FFF7FFD", r),
            n2k::CandumpStatus::kOk);
  u.in.take(SensorRole::kHeading, r.frame, 23, r.timestamp_us, true, u.diag, u.log);
  EXPECT_EQ(u.diag.frames_rejected, 0u);
  EXPECT_TRUE(u.in.values().heading_true);
  EXPECT_EQ(u.in.values().variation_source, VariationSource::kBoard);
  EXPECT_NEAR(u.in.values().heading_rad, 4.0 + deg(2.37), 1e-12);
  // Without the board key (and no fix): magnetic, as sent.
  Inputs w;
  w.board.sources.heading.address[0] = 23;
  w.in.take(SensorRole::kHeading, r.frame, 23, r.timestamp_us, true, w.diag, w.log);
  EXPECT_FALSE(w.in.values().heading_true);
  EXPECT_NEAR(w.in.values().heading_rad, 4.0, 1e-12);
}

TEST(TrueHeadingAlarm, MagneticWithoutVariationRaisesItAndTrackIsRefused) {
  BoardConfig board = two_source_board();
  AddressClaimer claims{0x1234, 100};
  SensorInputs in{board, claims};
  ModeMachine modes;
  CountingLogger log;
  AlarmLog alarms{log, modes};
  FirmwareDiagnostics diag;
  Supervisor sup{board, alarms, diag, log};
  in.take(SensorRole::kHeading, frame_of(magnetic(1.0), 10), 10, 1000000, true, diag, log);
  sup.sensors(1000000, in, false);
  EXPECT_TRUE(alarms.active(Alarm::kNoTrueHeading));
  EngageConditions c{true, true, true};
  c.heading_true = in.values().heading_true;
  EXPECT_EQ(modes.command(ModeCommand::kTrack, 0.0, c).reason, ModeReason::kRefusedNoTrueHeading);
  EXPECT_STREQ(to_string(ModeReason::kRefusedNoTrueHeading),
               "refused:magnetic-heading-no-variation");
  EXPECT_EQ(modes.mode(), Mode::kStandby);
  // Heading hold works in magnetic.
  EXPECT_EQ(modes.command(ModeCommand::kHeadingHold, 1.0, c).to, Mode::kHeadingHold);
  // A variation arrives (the frame's): the alarm clears, TRACK is accepted.
  n2k::VesselHeading m = magnetic(1.0);
  m.variation_rad = 0.05;
  in.take(SensorRole::kHeading, frame_of(m, 10), 10, 1100000, true, diag, log);
  sup.sensors(1100000, in, false);
  EXPECT_FALSE(alarms.active(Alarm::kNoTrueHeading));
  c.heading_true = in.values().heading_true;
  EXPECT_EQ(modes.command(ModeCommand::kTrack, 0.0, c).to, Mode::kTrack);
}

}  // namespace
}  // namespace usv::fw::test::magnetic_variation_test
