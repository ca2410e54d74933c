// Plant against closed-form solutions, RK4's order of accuracy, the rudder servo.
#include "usv/sim/plant.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "usv/sim/actuator.hpp"

namespace usv::sim {
namespace {

// Not kK/kT/kU: in a unity build this namespace is shared with the other test sources,
// and a speed named kU would silently hide plant.hpp's state index kU in them.
constexpr double kNomotoK_1ps = 0.6463;
constexpr double kNomotoT_s = 1.0674;
constexpr double kSpeed_mps = 2.0;

PlantState run(const PlantParams& p, PlantState x, const PlantInput& u, double t_end, double dt) {
  const int n = static_cast<int>(std::llround(t_end / dt));
  for (int i = 0; i < n; ++i) x = plant_step(p, x, u, dt);
  return x;
}

TEST(Nomoto1, StepResponseMatchesClosedForm) {
  const PlantParams p =
      make_plant_params(PlantModel::kNomoto1, kNomotoK_1ps, kNomotoT_s, kSpeed_mps);
  PlantInput u;
  u.rudder_rad = 0.2;
  PlantState x{};
  const double dt = 0.01;
  for (int i = 1; i <= 500; ++i) {
    x = plant_step(p, x, u, dt);
    const double t = i * dt;
    // T r' + r = K d, r(0) = 0  ->  r = K d (1 - e^(-t/T)), psi = K d (t - T (1 - e^(-t/T)))
    const double r = kNomotoK_1ps * 0.2 * (1.0 - std::exp(-t / kNomotoT_s));
    const double psi = kNomotoK_1ps * 0.2 * (t - kNomotoT_s * (1.0 - std::exp(-t / kNomotoT_s)));
    ASSERT_NEAR(x[kR], r, 1e-9) << "t=" << t;
    ASSERT_NEAR(x[kPsi], psi, 1e-9) << "t=" << t;
  }
}

TEST(Nomoto2, StepResponseMatchesClosedFormAndSteadyGain) {
  const PlantParams p =
      make_plant_params(PlantModel::kNomoto2, kNomotoK_1ps, kNomotoT_s, kSpeed_mps);
  EXPECT_NEAR(p.T1_s + p.T2_s - p.T3_s, kNomotoT_s, 1e-12);  // tuned to the same T
  PlantInput u;
  u.rudder_rad = -0.15;  // held (no rate term)
  PlantState x{};
  const double dt = 0.005;
  const double T1 = p.T1_s, T2 = p.T2_s;
  for (int i = 1; i <= 4000; ++i) {
    x = plant_step(p, x, u, dt);
    const double t = i * dt;
    const double r =
        kNomotoK_1ps * u.rudder_rad *
        (1.0 - T1 / (T1 - T2) * std::exp(-t / T1) + T2 / (T1 - T2) * std::exp(-t / T2));
    ASSERT_NEAR(x[kR], r, 1e-8) << "t=" << t;
  }
  EXPECT_NEAR(x[kR], kNomotoK_1ps * u.rudder_rad, 1e-4);
}

// Steady turn: r = K delta, so the circle's radius is U / (K delta). Measured from the
// positions over one full circle after the transient (centroid + mean distance).
double measured_radius(PlantModel model, double delta) {
  const PlantParams p = make_plant_params(model, kNomotoK_1ps, kNomotoT_s, kSpeed_mps);
  PlantInput u;
  u.rudder_rad = delta;
  PlantState x = run(p, PlantState{}, u, 30.0, 0.01);
  const double period = 2.0 * 3.14159265358979323846 / (kNomotoK_1ps * std::fabs(delta));
  const int n = static_cast<int>(period / 0.01);
  double sx = 0, sy = 0;
  std::vector<std::pair<double, double>> pts;
  for (int i = 0; i < n; ++i) {
    x = plant_step(p, x, u, 0.01);
    pts.emplace_back(x[kX], x[kY]);
    sx += x[kX];
    sy += x[kY];
  }
  const double cx = sx / n, cy = sy / n;
  double sr = 0;
  for (const auto& q : pts) sr += std::hypot(q.first - cx, q.second - cy);
  return sr / n;
}

TEST(Nomoto1, TurningCircleRadiusIsSpeedOverKDelta) {
  for (double delta : {0.1, 0.3, -0.5236}) {
    const double expected = kSpeed_mps / (kNomotoK_1ps * std::fabs(delta));
    EXPECT_NEAR(measured_radius(PlantModel::kNomoto1, delta), expected, 1e-3 * expected)
        << "delta=" << delta;
  }
}

TEST(Nomoto2, TurningCircleWithSwayIsSlightlyLargerButSameTurnRate) {
  // With sway v = -c r the ground speed is sqrt(U^2 + v^2): radius = that / (K delta).
  const double delta = 0.3;
  const double r = kNomotoK_1ps * delta;
  const double v = 0.1 * r;
  const double expected = std::hypot(kSpeed_mps, v) / r;
  EXPECT_NEAR(measured_radius(PlantModel::kNomoto2, delta), expected, 1e-3 * expected);
}

TEST(Rk4, FourthOrderConvergence) {
  // Reference: the same model at a 100x finer step. The error at t = 8 s must fall by
  // ~2^4 = 16 each time the step halves.
  const PlantParams p =
      make_plant_params(PlantModel::kNomoto1, kNomotoK_1ps, kNomotoT_s, kSpeed_mps);
  PlantInput u;
  u.rudder_rad = 0.4;
  PlantState x0{};
  x0[kPsi] = 0.3;
  const PlantState ref = run(p, x0, u, 8.0, 0.0008);
  double prev = 0.0;
  for (double dt : {0.2, 0.1, 0.05}) {
    const PlantState x = run(p, x0, u, 8.0, dt);
    const double err = std::hypot(x[kX] - ref[kX], x[kY] - ref[kY]);
    if (prev > 0.0) {
      const double order = std::log2(prev / err);
      EXPECT_GT(order, 3.7) << "dt=" << dt;
      EXPECT_LT(order, 4.3) << "dt=" << dt;
    }
    prev = err;
  }
}

TEST(Kinematics, CurrentAddsToGroundVelocity) {
  const PlantParams p =
      make_plant_params(PlantModel::kNomoto1, kNomotoK_1ps, kNomotoT_s, kSpeed_mps);
  PlantInput u;
  u.current_east_mps = 0.5;  // flowing east
  PlantState x{};
  x[kPsi] = 0.0;  // heading north
  x = run(p, x, u, 10.0, 0.01);
  EXPECT_NEAR(x[kX], 5.0, 1e-9);
  EXPECT_NEAR(x[kY], 20.0, 1e-9);
}

TEST(RudderServo, RateLimitSaturationAndDeadband) {
  RudderParams rp;
  rp.limit_rad = 0.5;
  rp.rate_radps = 0.4;
  rp.deadband_rad = 0.01;
  RudderServo s(rp);
  for (int i = 0; i < 100; ++i) s.step(1.0, 0.01);  // 1 s at 0.4 rad/s
  EXPECT_NEAR(s.angle_rad(), 0.4, 1e-12);
  for (int i = 0; i < 100; ++i) s.step(1.0, 0.01);
  EXPECT_NEAR(s.angle_rad(), 0.5, 1e-12);  // saturated
  s.step(0.495, 0.01);                     // inside the dead-band: no motion
  EXPECT_NEAR(s.angle_rad(), 0.5, 1e-12);
  s.step(std::nan(""), 0.01);  // ignored
  EXPECT_NEAR(s.angle_rad(), 0.5, 1e-12);
  s.set_jammed(true);
  for (int i = 0; i < 100; ++i) s.step(-0.5, 0.01);
  EXPECT_NEAR(s.angle_rad(), 0.5, 1e-12);
  s.set_jammed(false);
  s.step(-0.5, 0.01);
  EXPECT_NEAR(s.angle_rad(), 0.496, 1e-12);
  EXPECT_NEAR(s.rate_radps(), -0.4, 1e-9);
}

// The nozzle offset: T r' + r = K (delta + delta0), so with the rudder at -delta0 the hull
// goes straight and at 0 it settles into the turn K delta0; both models, RK4 at 10 ms.
TEST(Plant, RudderOffsetShiftsTheNeutral) {
  for (const PlantModel model : {PlantModel::kNomoto1, PlantModel::kNomoto2}) {
    PlantParams p = make_plant_params(model, kNomotoK_1ps, kNomotoT_s, kSpeed_mps);
    p.rudder_offset_rad = 0.03;
    PlantInput u;
    u.rudder_rad = -0.03;
    const PlantState straight = run(p, PlantState{}, u, 20.0, 0.01);
    EXPECT_NEAR(straight[kR], 0.0, 1e-12);
    EXPECT_NEAR(straight[kPsi], 0.0, 1e-12);
    u.rudder_rad = 0.0;
    const PlantState turning = run(p, PlantState{}, u, 40.0, 0.01);
    EXPECT_NEAR(turning[kR], kNomotoK_1ps * 0.03, 1e-6) << to_string(model);
    // Without an offset the same input keeps the hull straight.
    p.rudder_offset_rad = 0.0;
    EXPECT_EQ(run(p, PlantState{}, u, 5.0, 0.01)[kR], 0.0);
  }
}

}  // namespace
}  // namespace usv::sim
