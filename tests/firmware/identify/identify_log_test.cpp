// identify_from_candump(): synthetic candump logs of a zig-zag on a plant written here
// (first-order Nomoto with a rudder offset and a slewing servo, RK4 at 1 ms), encoded with
// the project's encoders, and a real recording of a Raymarine autopilot.
#include "usv/fw/identify_log.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include "usv/n2k/candump_log.hpp"
#include "usv/n2k/messages.hpp"

namespace {

using usv::fw::identify_from_candump;
using usv::fw::IdentifyLogResult;
using usv::fw::IdentifyLogSettings;
using usv::fw::IdentifyLogStatus;

constexpr double kDeg = 0.017453292519943295;
constexpr double kTwoPi = 6.283185307179586;

struct LogSpec {
  double K = 0.6, T = 1.2, offset_deg = 1.5;
  double speed_mps = 2.5;
  double duration_s = 180.0;
  bool rate_pgn = true;  // 127251; false: heading only
  double rate_noise_degps = 0.1;
  double heading_noise_deg = 0.0;
};

void line(std::ostringstream& out, const usv::hal::CanFrame& f, double t) {
  char buf[128];
  std::size_t n = 0;
  const auto us = static_cast<std::uint64_t>(std::llround(t * 1e6)) + 1700000000000000ull;
  ASSERT_EQ(usv::n2k::format_candump_line(f, "can0", us, buf, sizeof buf, n),
            usv::n2k::CandumpStatus::kOk);
  out << buf << '\n';
}

// 10 Hz rate, heading, rudder; 5 Hz SOG; the zig-zag is IMO's 10/10.
std::string zigzag_log(const LogSpec& p, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> nr(0.0, p.rate_noise_degps * kDeg);
  std::normal_distribution<double> nh(0.0, p.heading_noise_deg * kDeg);
  double psi = 1.0, r = p.K * p.offset_deg * kDeg, d = 0.0, order = 10.0 * kDeg;
  const double psi0 = psi, dt = 0.001, slew = 40.0 * kDeg;
  auto f = [&](double r_, double d_, double& dpsi, double& dr, double& dd) {
    dpsi = r_;
    dr = (p.K * (d_ + p.offset_deg * kDeg) - r_) / p.T;
    dd = slew * std::tanh((order - d_) / (0.2 * kDeg));
  };
  std::ostringstream out;
  const int steps = static_cast<int>(p.duration_s / dt);
  for (int i = 0; i < steps; ++i) {
    const double t = i * dt;
    if (i % 100 == 0) {
      if (order > 0.0 && psi - psi0 >= 10.0 * kDeg) order = -10.0 * kDeg;
      if (order < 0.0 && psi - psi0 <= -10.0 * kDeg) order = 10.0 * kDeg;
      usv::hal::CanFrame fr;
      if (p.rate_pgn) {
        usv::n2k::RateOfTurn m;
        m.rate_radps = r + nr(rng);
        EXPECT_EQ(usv::n2k::encode(m, 204, fr), usv::n2k::EncodeStatus::kOk);
        line(out, fr, t);
      }
      usv::n2k::VesselHeading hm;
      hm.heading_rad = std::fmod(psi + nh(rng) + 10.0 * kTwoPi, kTwoPi);
      hm.reference = usv::n2k::DirectionReference::kTrue;
      EXPECT_EQ(usv::n2k::encode(hm, 204, fr), usv::n2k::EncodeStatus::kOk);
      line(out, fr, t + 0.0003);
      usv::n2k::Rudder rm;
      rm.instance = 0;
      rm.direction_order = usv::n2k::RudderDirectionOrder::kNoOrder;
      rm.position_rad = d;
      EXPECT_EQ(usv::n2k::encode(rm, 172, fr), usv::n2k::EncodeStatus::kOk);
      line(out, fr, t + 0.0005);
      if (i % 200 == 0) {
        usv::n2k::CogSogRapid sm;
        sm.cog_reference = usv::n2k::DirectionReference::kTrue;
        sm.cog_rad = std::fmod(psi + 10.0 * kTwoPi, kTwoPi);
        sm.sog_mps = p.speed_mps;
        EXPECT_EQ(usv::n2k::encode(sm, 10, fr), usv::n2k::EncodeStatus::kOk);
        line(out, fr, t + 0.0007);
      }
    }
    // RK4 on (psi, r, d).
    double a1, b1, c1, a2, b2, c2, a3, b3, c3, a4, b4, c4;
    f(r, d, a1, b1, c1);
    f(r + 0.5 * dt * b1, d + 0.5 * dt * c1, a2, b2, c2);
    f(r + 0.5 * dt * b2, d + 0.5 * dt * c2, a3, b3, c3);
    f(r + dt * b3, d + dt * c3, a4, b4, c4);
    psi += dt / 6.0 * (a1 + 2 * a2 + 2 * a3 + a4);
    r += dt / 6.0 * (b1 + 2 * b2 + 2 * b3 + b4);
    d += dt / 6.0 * (c1 + 2 * c2 + 2 * c3 + c4);
  }
  return out.str();
}

IdentifyLogResult run(const std::string& log, const IdentifyLogSettings& s = {}) {
  std::istringstream in(log);
  return identify_from_candump(in, s);
}

TEST(IdentifyLog, SyntheticZigZagWithRateOfTurn) {
  LogSpec p;
  const IdentifyLogResult r = run(zigzag_log(p, 1u));
  ASSERT_EQ(r.status, IdentifyLogStatus::kOk) << r.message;
  EXPECT_FALSE(r.rate_from_heading);
  EXPECT_NEAR(r.fit.K_per_s, p.K, 0.10 * p.K);
  EXPECT_NEAR(r.fit.T_s, p.T, 0.15 * p.T);
  EXPECT_NEAR(r.fit.rudder_offset_rad / kDeg, p.offset_deg, 0.5);
  EXPECT_NEAR(r.speed_mps, p.speed_mps, 1e-9);
  EXPECT_EQ(r.segments, 1);
  EXPECT_EQ(r.bad_lines, 0u);
  const std::string table = usv::fw::vessel_table(r);
  EXPECT_NE(table.find("[vessel]\nK = "), std::string::npos) << table;
  EXPECT_NE(table.find("speed_mps = 2.50"), std::string::npos) << table;
}

TEST(IdentifyLog, SyntheticZigZagRateFromHeading) {
  LogSpec p;
  p.K = 0.9;
  p.T = 1.8;
  p.offset_deg = -2.0;
  p.rate_pgn = false;
  p.heading_noise_deg = 0.01;
  const IdentifyLogResult r = run(zigzag_log(p, 2u));
  ASSERT_EQ(r.status, IdentifyLogStatus::kOk) << r.message;
  EXPECT_TRUE(r.rate_from_heading);
  EXPECT_NEAR(r.fit.K_per_s, p.K, 0.10 * p.K);
  EXPECT_NEAR(r.fit.T_s, p.T, 0.15 * p.T);
  EXPECT_NEAR(r.fit.rudder_offset_rad / kDeg, p.offset_deg, 0.5);
}

// Heading noise of 0.5 deg differenced over 0.1 s is 7 deg/s of rate noise: the fit must
// refuse (residual far above 1 deg/s), not report a biased model.
TEST(IdentifyLog, NoisyHeadingOnlyRefusedAsPoorFit) {
  LogSpec p;
  p.rate_pgn = false;
  p.heading_noise_deg = 0.5;
  const IdentifyLogResult r = run(zigzag_log(p, 7u));
  ASSERT_EQ(r.status, IdentifyLogStatus::kFitRefused) << r.message;
  EXPECT_NE(r.fit.status, usv::control::IdentifyStatus::kOk) << r.message;
  std::printf("noisy heading: %s\n", r.message.c_str());
}

TEST(IdentifyLog, TooSlowRefused) {
  LogSpec p;
  p.speed_mps = 0.3;
  p.duration_s = 40.0;
  const IdentifyLogResult r = run(zigzag_log(p, 3u));
  EXPECT_EQ(r.status, IdentifyLogStatus::kTooSlow) << r.message;
  EXPECT_TRUE(usv::fw::vessel_table(r).empty());
}

TEST(IdentifyLog, MissingSignalsRefused) {
  EXPECT_EQ(run("").status, IdentifyLogStatus::kNoRate);
  // Rate and heading only: no rudder.
  std::string log = zigzag_log(LogSpec{}, 4u);
  std::istringstream in(log);
  std::ostringstream no_rudder, no_speed;
  for (std::string l; std::getline(in, l);) {
    if (l.find("09F10DAC") == std::string::npos) no_rudder << l << "\n";  // 127245 from 172
    if (l.find("09F8020A") == std::string::npos) no_speed << l << "\n";   // 129026 from 10
  }
  EXPECT_EQ(run(no_rudder.str()).status, IdentifyLogStatus::kNoRudder);
  EXPECT_EQ(run(no_speed.str()).status, IdentifyLogStatus::kNoSpeed);
}

TEST(IdentifyLog, GarbageCountedNotFatal) {
  std::string log = zigzag_log(LogSpec{}, 5u);
  log.insert(0, "garbage line\n(12.5) can0 123#XYZ\n(1.0) can0 09F11322#0102\n");
  const IdentifyLogResult r = run(log);
  EXPECT_EQ(r.status, IdentifyLogStatus::kOk) << r.message;
  EXPECT_GE(r.bad_lines + r.decode_errors, 2u);
}

TEST(IdentifyLog, MainWritesVesselTableOrReason) {
  const std::string path = ::testing::TempDir() + "identify_main_test.log";
  {
    std::ofstream f(path);
    f << zigzag_log(LogSpec{}, 6u);
  }
  std::FILE* out = std::tmpfile();
  std::FILE* err = std::tmpfile();
  ASSERT_NE(out, nullptr);
  ASSERT_NE(err, nullptr);
  EXPECT_EQ(usv::fw::identify_main(path.c_str(), out, err), 0);
  std::rewind(out);
  char buf[2048] = {};
  const std::size_t n = std::fread(buf, 1, sizeof buf - 1, out);
  const std::string text(buf, n);
  const std::size_t at = text.find("[vessel]\nK = ");
  ASSERT_NE(at, std::string::npos) << text;
  EXPECT_NEAR(std::stod(text.substr(at + 13)), 0.6, 0.06) << text;  // LogSpec's K
  EXPECT_NE(text.find("\nT = "), std::string::npos) << text;
  EXPECT_EQ(usv::fw::identify_main("/nonexistent/identify.log", out, err), 2);
  {
    std::ofstream f(path);
    f << "(1.0) can0 09F11322#0102\n";
  }
  EXPECT_EQ(usv::fw::identify_main(path.c_str(), out, err), 1);
  std::fclose(out);
  std::fclose(err);
  std::remove(path.c_str());
}

#ifdef USV_REAL_N2K_DIR
// A Raymarine EV-1 autopilot moving the rudder from -17 to +15 deg over the whole log. The log has
// no speed at all, and the rate of turn stays within +-0.5 deg/s (the boat hardly turns: moored or
// nearly so), so it must be refused, with the rudder span and the rate variation stated.
TEST(IdentifyLog, RealRaymarineEv1) {
  std::ifstream in(std::string(USV_REAL_N2K_DIR) + "/canboat-ydnu02-raymarine-ev1.candump.log");
  ASSERT_TRUE(in.good());
  std::stringstream buf;
  buf << in.rdbuf();
  const IdentifyLogResult r = run(buf.str());
  EXPECT_EQ(r.status, IdentifyLogStatus::kNoSpeed) << r.message;
  EXPECT_EQ(r.frames, 28428u);
  IdentifyLogSettings s;
  s.require_speed = false;
  const IdentifyLogResult q = run(buf.str(), s);
  ASSERT_EQ(q.status, IdentifyLogStatus::kFitRefused) << q.message;
  EXPECT_EQ(q.fit.status, usv::control::IdentifyStatus::kNotExcited) << q.message;
  EXPECT_FALSE(q.rate_from_heading);
  EXPECT_NEAR(q.fit.rudder_min_rad / kDeg, -17.2, 0.3);
  // The longest stretch without a gap in rudder feedback (123..200 s) reaches +9.5 deg.
  EXPECT_GT((q.fit.rudder_max_rad - q.fit.rudder_min_rad) / kDeg, 20.0);
  EXPECT_LT(q.fit.rate_std_radps / kDeg, 0.5);
  EXPECT_NE(q.message.find("does not excite the dynamics: rudder -17"), std::string::npos)
      << q.message;
  std::printf("real log: %s\n", q.message.c_str());
  // Forced past the excitation limits, the fit says what the data hold: the rate does not
  // follow the rudder (b = -9e-5, K about -0.005 1/s): refused, never a model.
  s.fit.min_rudder_span_rad = 0.0;
  s.fit.min_rate_std_radps = 0.0;
  const IdentifyLogResult forced = run(buf.str(), s);
  std::printf(
      "forced: status %s, K %.4f T %.3f offset %.2f deg rms %.3f rel_std %.3g cond %.3g "
      "a %.5f b %.6f\n",
      usv::control::to_string(forced.fit.status), forced.fit.K_per_s, forced.fit.T_s,
      forced.fit.rudder_offset_rad / kDeg, forced.fit.residual_rms_degps, forced.fit.rel_std,
      forced.fit.condition, forced.fit.a, forced.fit.b);
  EXPECT_NE(forced.fit.status, usv::control::IdentifyStatus::kOk);
  // The command line's answer: no speed, and without one it would not excite either.
  std::FILE* out = std::tmpfile();
  std::FILE* err = std::tmpfile();
  ASSERT_NE(out, nullptr);
  ASSERT_NE(err, nullptr);
  EXPECT_EQ(
      usv::fw::identify_main(
          (std::string(USV_REAL_N2K_DIR) + "/canboat-ydnu02-raymarine-ev1.candump.log").c_str(),
          out, err),
      1);
  std::rewind(err);
  char msg[1024] = {};
  const std::string said(msg, std::fread(msg, 1, sizeof msg - 1, err));
  EXPECT_NE(said.find("no speed"), std::string::npos) << said;
  EXPECT_NE(said.find("without a speed: does not excite the dynamics"), std::string::npos) << said;
  std::fclose(out);
  std::fclose(err);
  EXPECT_LT(std::fabs(forced.fit.b / (1.0 - forced.fit.a)), 0.05);
}
#endif

}  // namespace
