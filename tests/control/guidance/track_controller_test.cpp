// TrackController contract: statuses (bad input vs solver fallback), the risk reaching the
// rudder, speed scheduling (the precomputed table: entries equal fresh configurations,
// hysteresis, clamping, capacity, stability over every entry), limits always honoured, and no heap
// in step() over thousands of ticks.
#include "usv/control/track_controller.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <random>

#include "alloc_counter.hpp"
#include "closed_loop_harness.hpp"
#include "scalar_cast.hpp"

namespace {
using namespace usv::control;
using usv::control::test::default_config;
using usv::control::test::deg2rad;

using Ctl = TrackController<60, 10>;

using usv::control::test::D;
using usv::control::test::S;
// Grid speeds are computed in Scalar: compare them to decimal speeds within its rounding.
constexpr double kSpeedTol = kScalarIsFloat ? 1e-6 : 1e-9;

std::unique_ptr<Ctl> make_controller(const TrackControllerConfig& c) {
  auto ctl = std::make_unique<Ctl>();
  EXPECT_EQ(ctl->configure(c), TrackConfigStatus::kOk);
  return ctl;
}

// Eastbound route along y = 0.
void set_east_route(Ctl& ctl) {
  Waypoint w[2] = {{0, 0}, {S(500), 0}};
  ASSERT_EQ(ctl.set_route(w, 2), RouteStatus::kOk);
}

NavInput on_path(double x, double speed = 2.0) {
  NavInput in{};
  in.x_m = S(x);
  in.y_m = 0;
  in.heading_rad = S(deg2rad(90));
  in.speed_mps = S(speed);
  return in;
}

TEST(TrackController, NotConfiguredNoPathAndBadInputAreDistinctHeldCommands) {
  Ctl* raw = new Ctl();
  std::unique_ptr<Ctl> ctl(raw);
  TrackOutput out;
  EXPECT_EQ(ctl->step(on_path(0), out), TrackStatus::kNotConfigured);
  EXPECT_EQ(D(out.rudder_cmd_rad), 0.0);
  ASSERT_EQ(ctl->configure(default_config(2.0)), TrackConfigStatus::kOk);
  EXPECT_EQ(ctl->step(on_path(0), out), TrackStatus::kNoPath);
  EXPECT_FALSE(command_computed(out.status));
  set_east_route(*ctl);
  NavInput in = on_path(0);
  in.y_m = S(5);  // 5 m to port: a real command
  ASSERT_EQ(ctl->step(in, out), TrackStatus::kOk);
  const double cmd = D(out.rudder_cmd_rad);
  EXPECT_GT(cmd, 0.0);  // to port of the track -> steer to starboard
  for (double bad : {double(NAN), double(INFINITY)}) {
    NavInput b = in;
    b.heading_rad = S(bad);
    EXPECT_EQ(ctl->step(b, out), TrackStatus::kInvalidInput);
    EXPECT_EQ(D(out.rudder_cmd_rad), cmd);  // held
    b = in;
    b.rudder_prev_rad = S(bad);
    EXPECT_EQ(ctl->step(b, out), TrackStatus::kInvalidInput);
  }
  NavInput neg = in;
  neg.speed_mps = S(-1);
  EXPECT_EQ(ctl->step(neg, out), TrackStatus::kInvalidInput);
  EXPECT_FALSE(command_computed(TrackStatus::kInvalidInput));
  EXPECT_TRUE(command_computed(TrackStatus::kSolverFallback));
  EXPECT_EQ(ctl->diagnostics().invalid_inputs, 5u);
  EXPECT_EQ(ctl->diagnostics().no_path_ticks, 1u);
  EXPECT_EQ(ctl->diagnostics().not_configured_ticks, 1u);
}

TEST(TrackController, RejectsBadConfigurations) {
  auto ctl = std::make_unique<Ctl>();
  TrackControllerConfig c = default_config(2.0);
  c.model.K = S(-1);
  EXPECT_EQ(ctl->configure(c), TrackConfigStatus::kMpcRejected);
  EXPECT_EQ(ctl->mpc_status(), MpcStatus::kModelInvalid);
  EXPECT_FALSE(ctl->configured());
  c = default_config(2.0);
  c.guidance.arrival_radius_m = 0;
  EXPECT_EQ(ctl->configure(c), TrackConfigStatus::kGuidanceParams);
  c = default_config(2.0);
  c.risk.min_gap_m = 0;
  EXPECT_EQ(ctl->configure(c), TrackConfigStatus::kRiskParams);
  c = default_config(2.0);
  c.current.time_constant_s = -1;
  EXPECT_EQ(ctl->configure(c), TrackConfigStatus::kCurrentParams);
}

// Largest |T| entry of an Mpc configured like the controller's entry in use (the table
// keeps no T: only what a solve reads).
double t_max_of(const Ctl& ctl, const TrackControllerConfig& c) {
  auto m = std::make_unique<Ctl::MpcType>();
  ModelParams p = c.model;
  p.speed_mps = ctl.mpc().configured_speed_mps();
  EXPECT_EQ(m->configure(p, c.weights, c.limits, c.output, c.mpc_settings), MpcStatus::kOk);
  double t_max = 0;
  for (int r = 0; r < Ctl::MpcType::kNY; ++r)
    for (int col = 0; col < 60; ++col) t_max = std::fmax(t_max, std::fabs(D(m->T_entry(r, col))));
  return t_max;
}

TEST(TrackController, TheImplementedRiskColumnIsNotZero) {
  // Paper-notes item 1: with the paper's output matrix T = 0 and the risk cannot act. With
  // the tracked offset e - U_sum the risk reaches the outputs, hence the rudder.
  TrackControllerConfig c = default_config(2.0);
  auto ctl = make_controller(c);
  EXPECT_GT(t_max_of(*ctl, c), 1e-3);
  EXPECT_GT(std::fabs(D(ctl->mpc().gain_risk().cwiseAbs().maxCoeff())), 0.0);
  c.output = OutputSelection::kPaperRUpsiE;
  auto paper = make_controller(c);
  EXPECT_EQ(t_max_of(*paper, c), 0.0);
  EXPECT_EQ(D(paper->mpc().gain_risk().cwiseAbs().maxCoeff()), 0.0);
}

TEST(TrackController, AnObstacleAheadChangesTheCommandToStarboard) {
  auto free_ctl = make_controller(default_config(2.0));
  auto risk_ctl = make_controller(default_config(2.0));
  set_east_route(*free_ctl);
  set_east_route(*risk_ctl);
  NavInput in = on_path(0);
  NavInput with = in;
  with.obstacle_count = 1;
  with.obstacles[0] = Obstacle{42, S(15), 0, S(2.5), 0, 0, S(8), S(12)};  // on the path
  TrackOutput a, b;
  double max_diff = 0;
  for (int k = 0; k < 5; ++k) {
    ASSERT_EQ(free_ctl->step(in, a), TrackStatus::kOk);
    ASSERT_EQ(risk_ctl->step(with, b), TrackStatus::kOk);
    max_diff = std::fmax(max_diff, std::fabs(D(b.rudder_cmd_rad) - D(a.rudder_cmd_rad)));
  }
  EXPECT_NEAR(D(a.rudder_cmd_rad), 0.0, 1e-9);   // on the path, nothing to do
  EXPECT_GT(D(b.rudder_cmd_rad), deg2rad(1.0));  // deadlock resolved: starboard
  EXPECT_GT(max_diff, deg2rad(1.0));
  EXPECT_GT(D(b.risk_now), 0.0);
  EXPECT_GT(D(b.offset_m), 0.0);
  EXPECT_EQ(b.obstacles_engaged, 1);
  EXPECT_NEAR(D(b.min_obstacle_gap_m), 12.5, 1e-4);
  EXPECT_GT(D(risk_ctl->last_input().risk.cwiseAbs().maxCoeff()), 0.0);
}

TEST(TrackController, InvalidObstacleIsReportedButTheCommandIsComputed) {
  auto ctl = make_controller(default_config(2.0));
  set_east_route(*ctl);
  NavInput in = on_path(0);
  in.obstacle_count = 2;
  in.obstacles[0] = Obstacle{1, S(15), 0, S(2.5), 0, 0, S(8), S(12)};
  in.obstacles[1] = Obstacle{2, S(NAN), 0, S(2.5), 0, 0, S(8), S(12)};
  TrackOutput out;
  EXPECT_EQ(ctl->step(in, out), TrackStatus::kObstacleRejected);
  EXPECT_TRUE(command_computed(out.status));
  EXPECT_EQ(out.obstacles_rejected, 1);
  EXPECT_EQ(out.obstacles_engaged, 1);
  EXPECT_GT(D(out.rudder_cmd_rad), 0.0);
  in.obstacle_count = 99;  // more than kMaxObstacles: clamped, not a crash
  EXPECT_TRUE(command_computed(ctl->step(in, out)));
}

TEST(TrackController, SolverCapIsReportedAsFallbackNotAsBadInput) {
  TrackControllerConfig c = default_config(2.0);
  c.mpc_settings.max_iterations = 1;
  // The dual QR form: it starts from the unconstrained optimum and needs one change per
  // active bound here; kAuto's primal start already lands on this state's optimum.
  c.mpc_settings.method = usv::control::SolverMethod::kDualActiveSetQR;
  auto ctl = make_controller(c);
  set_east_route(*ctl);
  NavInput in = on_path(0);
  in.y_m = S(40);  // far off: most bounds active, one active-set change is not enough
  in.heading_rad = S(deg2rad(0));
  TrackOutput out;
  const TrackStatus st = ctl->step(in, out);
  EXPECT_EQ(st, TrackStatus::kSolverFallback);
  EXPECT_TRUE(out.fallback);
  EXPECT_TRUE(command_computed(st));
  EXPECT_TRUE(std::isfinite(D(out.rudder_cmd_rad)));
  EXPECT_LE(std::fabs(D(out.rudder_cmd_rad)), deg2rad(30) + 1e-6);
  EXPECT_LE(std::fabs(D(out.rudder_cmd_rad)), deg2rad(40) * 0.08 + 1e-6);  // from u_prev = 0
  EXPECT_EQ(ctl->diagnostics().solver_fallbacks, 1u);
}

TEST(TrackController, GainsFollowTheSpeedAndClampingIsReported) {
  auto ctl = make_controller(default_config(2.0));
  set_east_route(*ctl);
  ASSERT_EQ(ctl->speed_entries(), 48);
  EXPECT_NEAR(D(ctl->speed_spacing_mps()), 0.1, kSpeedTol);
  TrackOutput out;
  ASSERT_EQ(ctl->step(on_path(0, 2.05), out), TrackStatus::kOk);
  EXPECT_FALSE(out.gain_switched);
  EXPECT_NEAR(D(out.scheduled_speed_mps), 2.0, 1e-6);
  ASSERT_EQ(ctl->step(on_path(0.2, 3.0), out), TrackStatus::kOk);
  EXPECT_TRUE(out.gain_switched);
  EXPECT_NEAR(D(out.scheduled_speed_mps), 3.0, 1e-6);
  EXPECT_EQ(D(out.scheduled_speed_mps), D(ctl->mpc().configured_speed_mps()));
  ASSERT_EQ(ctl->step(on_path(0.4, 0.0), out), TrackStatus::kOk);  // at rest: clamped, said
  EXPECT_TRUE(out.speed_clamped);
  EXPECT_TRUE(out.gain_switched);
  EXPECT_EQ(out.speed_entry, 0);
  EXPECT_EQ(D(out.scheduled_speed_mps), D(kMinSpeed_mps));
  ASSERT_EQ(ctl->step(on_path(0.6, 9.0), out), TrackStatus::kOk);
  EXPECT_TRUE(out.speed_clamped);
  EXPECT_EQ(out.speed_entry, 47);
  EXPECT_EQ(D(out.scheduled_speed_mps), D(kMaxSpeed_mps));
  // Just inside the bound: no longer clamped, the bound's entry is still within the band.
  ASSERT_EQ(ctl->step(on_path(0.8, 4.97), out), TrackStatus::kOk);
  EXPECT_FALSE(out.speed_clamped);
  EXPECT_FALSE(out.gain_switched);
  EXPECT_EQ(ctl->diagnostics().gain_switches, 3u);
  EXPECT_EQ(ctl->diagnostics().speed_clamped_ticks, 2u);
  // Nothing was rebuilt: every entry still holds the gains of its own grid speed.
  const Scalar spacing = (kMaxSpeed_mps - kMinSpeed_mps) / S(ctl->speed_entries() - 1);
  for (int i = 0; i + 1 < ctl->speed_entries(); ++i)
    EXPECT_EQ(D(ctl->speed_table(i).configured_speed_mps()),
              D(kMinSpeed_mps + spacing * static_cast<Scalar>(i)));
  EXPECT_EQ(D(ctl->speed_table(ctl->speed_entries() - 1).configured_speed_mps()), D(kMaxSpeed_mps));
}

TEST(TrackController, SpeedSelectionHasHysteresis) {
  auto ctl = make_controller(default_config(2.0));
  set_east_route(*ctl);
  TrackOutput out;
  double x = 0;
  auto at = [&](double v) {
    x += 0.1;
    EXPECT_TRUE(command_computed(ctl->step(on_path(x, v), out)));
    return D(out.scheduled_speed_mps);
  };
  // Spacing 0.1 m/s, hysteresis 0.25 spacing: keep the entry until |v - entry| > 0.075.
  EXPECT_NEAR(at(2.0), 2.0, kSpeedTol);
  EXPECT_NEAR(at(2.05), 2.0, kSpeedTol);  // the midpoint: no switch yet
  EXPECT_NEAR(at(2.07), 2.0, kSpeedTol);
  EXPECT_NEAR(at(2.08), 2.1, kSpeedTol);  // beyond the band: the nearest entry
  EXPECT_NEAR(at(2.05), 2.1, kSpeedTol);  // back at the midpoint: kept
  EXPECT_NEAR(at(2.03), 2.1, kSpeedTol);
  EXPECT_NEAR(at(2.02), 2.0, kSpeedTol);
  const std::uint32_t before = ctl->diagnostics().gain_switches;
  EXPECT_EQ(before, 2u);
  // A speed wandering around the midpoint (log noise of +-0.02 m/s) never flaps.
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> n(-0.02, 0.02);
  for (int k = 0; k < 500; ++k) {
    const double g = at(2.05 + n(rng));
    ASSERT_TRUE(std::fabs(g - 2.0) < kSpeedTol || std::fabs(g - 2.1) < kSpeedTol) << g;
  }
  EXPECT_EQ(ctl->diagnostics().gain_switches, before);
  // A jump selects the nearest entry directly (one switch, not a walk through the table).
  EXPECT_NEAR(at(4.44), 4.4, kSpeedTol);
  EXPECT_EQ(ctl->diagnostics().gain_switches, before + 1);
  // The gain in use is never further than 0.75 spacing from the speed, over a slow ramp.
  for (int k = 0; k <= 470; ++k) {
    const double v = 5.0 - 0.01 * k;
    ASSERT_LE(std::fabs(at(v) - v), 0.075 + kSpeedTol) << v;
  }
}

TEST(TrackController, EachTableEntryEqualsAFreshlyConfiguredMpc) {
  const TrackControllerConfig c = default_config(2.0);
  auto ctl = make_controller(c);
  set_east_route(*ctl);
  // A state far off the track, turning: most bounds of the horizon active.
  MpcInput<60> hard{};
  hard.x0 << S(0.2), S(0.9), S(-25), S(1.5);
  hard.u_prev_rad = S(deg2rad(-20));
  for (int k = 0; k < 60; ++k) hard.risk(k) = S(0.05 * std::sin(0.2 * k));
  MpcInput<60> soft{};
  soft.x0 << S(0.01), S(0.02), S(0.3), 0;
  TrackOutput out;
  double x = 0;
  for (double v : {0.3, 0.34, 1.37, 2.0, 2.46, 3.14159, 4.9, 4.99, 5.0}) {
    x += 0.1;
    ASSERT_TRUE(command_computed(ctl->step(on_path(x, v), out)));
    const double w = D(out.scheduled_speed_mps);
    ASSERT_LE(std::fabs(w - v), 0.075 + kSpeedTol);
    const Ctl::CacheType& e = ctl->speed_table(out.speed_entry);
    ASSERT_EQ(D(e.configured_speed_mps()), w);
    auto fresh = std::make_unique<Ctl::MpcType>();
    ModelParams p = c.model;
    p.speed_mps = S(w);
    ASSERT_EQ(fresh->configure(p, c.weights, c.limits, c.output, c.mpc_settings), MpcStatus::kOk);
    // Same inputs, same arithmetic: the cached gains are the fresh ones (to rounding).
    const double gscale = D(fresh->gain_x().cwiseAbs().maxCoeff());
    EXPECT_LE(D((e.gain_x() - fresh->gain_x()).cwiseAbs().maxCoeff()), 1e-12 * gscale) << v;
    const double pscale = D(fresh->gain_risk().cwiseAbs().maxCoeff());
    EXPECT_LE(D((e.gain_risk() - fresh->gain_risk()).cwiseAbs().maxCoeff()), 1e-12 * pscale) << v;
    const double hscale = D(fresh->hessian_inverse().cwiseAbs().maxCoeff());
    EXPECT_LE(D((e.hessian_inverse() - fresh->hessian_inverse()).cwiseAbs().maxCoeff()),
              1e-12 * hscale)
        << v;
    EXPECT_LE(D((e.discrete_model().A - fresh->discrete_model().A).cwiseAbs().maxCoeff()), 1e-12);
    // And a constrained solve with the entry, by a workspace of its own (cold).
    auto ws = std::make_unique<Ctl::WorkspaceType>();
    for (const MpcInput<60>* in : {&hard, &soft}) {
      MpcSolution<10> a, b;
      ASSERT_EQ(ws->solve(e, *in, a), SolveStatus::kOptimal);
      ASSERT_EQ(fresh->solve(*in, b), SolveStatus::kOptimal);
      ASSERT_TRUE(a.certified && b.certified);
      EXPECT_LE(D((a.U - b.U).cwiseAbs().maxCoeff()), kScalarIsFloat ? 1e-4 : kSpeedTol) << v;
      EXPECT_EQ(a.active_count, b.active_count) << v;
    }
  }
  // And the gains do differ between speeds (the test would see a table of one entry).
  EXPECT_GT(D((ctl->speed_table(0).gain_x() - ctl->speed_table(47).gain_x()).norm()), 1e-3);
}

TEST(TrackController, SpeedTableStoresPerSpeedOnlyWhatASolveReads) {
  // One cache per speed; the workspace (scratch, warm start) and F, Phi (configure()'s
  // scratch) once. A workspace or F and Phi per entry would take more than the bound.
  using Cache = MpcCache<60, 10>;
  constexpr std::size_t kOnce = sizeof(MpcWorkspace<60, 10>) + sizeof(MpcPrediction<60, 10>);
  constexpr std::size_t kRest = 32 * 1024;  // guidance, risk, current, last input/solution
  EXPECT_LE(sizeof(Ctl), Ctl::kSpeedCapacity * sizeof(Cache) + kOnce + kRest);
  EXPECT_LT(sizeof(Cache), sizeof(Mpc<60, 10>) / 2);
  // At most 1.2 MiB at the default horizons in double (0.6 MiB in float).
  EXPECT_LE(sizeof(Ctl), (kScalarIsFloat ? 6u : 12u) * 1024u * 1024u / 10u) << sizeof(Ctl);
}

TEST(TrackController, SpeedTableCapacityAndStepAreChecked) {
  using Small = TrackController<60, 10, 10>;
  auto small = std::make_unique<Small>();
  TrackControllerConfig c = default_config(2.0);
  EXPECT_EQ(small->configure(c), TrackConfigStatus::kSpeedTableTooSmall);  // 48 > 10
  EXPECT_FALSE(small->configured());
  c.mpc_settings.speed_step_mps = S(0.5);  // ceil(4.7 / 0.5) + 1 = 11 > 10
  EXPECT_EQ(small->configure(c), TrackConfigStatus::kSpeedTableTooSmall);
  c.mpc_settings.speed_step_mps = S(0.6);  // 9 entries, spacing 4.7 / 8
  ASSERT_EQ(small->configure(c), TrackConfigStatus::kOk);
  EXPECT_EQ(small->speed_entries(), 9);
  EXPECT_NEAR(D(small->speed_spacing_mps()), 4.7 / 8, 1e-6);
  EXPECT_EQ(D(small->speed_table(8).configured_speed_mps()), D(kMaxSpeed_mps));
  EXPECT_EQ(D(small->speed_table(0).configured_speed_mps()), D(kMinSpeed_mps));
  c.mpc_settings.speed_step_mps = S(0);
  EXPECT_EQ(small->configure(c), TrackConfigStatus::kMpcRejected);
  EXPECT_EQ(speed_grid_entries(S(0.1)), 48);
  EXPECT_EQ(speed_grid_entries(S(0.25)), 20);
  EXPECT_EQ(speed_grid_entries(S(10)), 2);
  EXPECT_EQ(speed_grid_entries(S(NAN)), 0);
  // The given speed itself is validated too.
  c = default_config(2.0);
  c.model.speed_mps = S(7);
  EXPECT_EQ(small->configure(c), TrackConfigStatus::kMpcRejected);
  EXPECT_EQ(small->mpc_status(), MpcStatus::kModelInvalid);
}

TEST(TrackController, StabilityCheckCoversEveryTableEntryAndNamesTheSpeed) {
  // The default tuning at the firmware's horizons is stable over the whole table.
  auto ctl = make_controller(default_config(2.0));
  ClosedLoopReport rep;
  Scalar at = 0;
  EXPECT_EQ(check_speed_table_stable(*ctl, rep, at), AnalysisStatus::kOk);
  EXPECT_LT(rep.spectral_radius, 1.0);
  // At Np = Nc = 10 the same tuning is not stable over the whole table (with the move weight
  // R = 8 already at the lowest speed, 0.3 m/s; with R = 5 it was above ~4 m/s): the check
  // must fail and name the first unstable entry.
  auto ten = std::make_unique<TrackController<10, 10>>();
  ASSERT_EQ(ten->configure(default_config(2.0)), TrackConfigStatus::kOk);
  ASSERT_EQ(check_speed_table_stable(*ten, rep, at), AnalysisStatus::kUnstable);
  EXPECT_GT(rep.spectral_radius, 1.0 - 1e-9);
  // Independently: a fresh Mpc at that speed is unstable, and at every entry below it stable.
  const TrackControllerConfig c = default_config(2.0);
  auto m = std::make_unique<Mpc<10, 10>>();
  ModelParams p = c.model;
  p.speed_mps = at;
  ASSERT_EQ(m->configure(p, c.weights, c.limits, c.output), MpcStatus::kOk);
  ClosedLoopReport r2;
  EXPECT_EQ(check_closed_loop_stable(*m, r2), AnalysisStatus::kUnstable);
  for (int i = 0; i < ten->speed_entries(); ++i) {
    const Scalar v = ten->speed_table(i).configured_speed_mps();
    if (!(v < at)) break;
    p.speed_mps = v;
    ASSERT_EQ(m->configure(p, c.weights, c.limits, c.output), MpcStatus::kOk);
    EXPECT_EQ(check_closed_loop_stable(*m, r2), AnalysisStatus::kOk) << D(v);
  }
  EXPECT_GE(D(at), D(kMinSpeed_mps) - 1e-9);
  EXPECT_LT(D(at), 5.0 + 1e-9);
}

TEST(TrackController, CommandAlwaysWithinAmplitudeAndRateBoundsOnRandomInputs) {
  auto ctl = make_controller(default_config(2.0));
  Waypoint w[4] = {{0, 0}, {S(50), 0}, {S(50), S(50)}, {S(-20), S(80)}};
  ASSERT_EQ(ctl->set_route(w, 4), RouteStatus::kOk);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(-1, 1);
  TrackOutput out;
  const double rate_step = deg2rad(40) * 0.08;
  for (int k = 0; k < 1500; ++k) {
    NavInput in{};
    in.x_m = S(30 + 60 * U(rng));
    in.y_m = S(30 + 60 * U(rng));
    in.heading_rad = S(4 * U(rng));
    in.yaw_rate_radps = S(0.5 * U(rng));
    const int speed_step = k / 50;  // a new speed every 50 ticks
    in.speed_mps = S(2.6 + 2.4 * std::sin(0.3 * speed_step));
    in.rudder_prev_rad = S(deg2rad(30) * U(rng));
    in.obstacle_count = k % 3;
    for (int i = 0; i < in.obstacle_count; ++i)
      in.obstacles[static_cast<std::size_t>(i)] = Obstacle{static_cast<std::uint32_t>(i),
                                                           S(30 + 40 * U(rng)),
                                                           S(30 + 40 * U(rng)),
                                                           S(1 + U(rng) * 0.9),
                                                           S(U(rng)),
                                                           S(U(rng)),
                                                           S(6),
                                                           S(10)};
    const TrackStatus st = ctl->step(in, out);
    ASSERT_TRUE(command_computed(st)) << to_string(st);
    const double cmd = D(out.rudder_cmd_rad);
    ASSERT_TRUE(std::isfinite(cmd));
    ASSERT_LE(std::fabs(cmd), deg2rad(30) + 1e-6);
    ASSERT_LE(std::fabs(cmd - D(in.rudder_prev_rad)), rate_step + 1e-6) << k;
  }
  EXPECT_EQ(ctl->diagnostics().solver_fallbacks, 0u);
}

TEST(TrackController, HeadingHoldOnTheLineNeedsNoRudder) {
  auto ctl = make_controller(default_config(2.0));
  ASSERT_EQ(ctl->set_heading_hold(S(10), S(20), S(deg2rad(300))), RouteStatus::kOk);
  NavInput in{};
  in.x_m = S(10);
  in.y_m = S(20);
  in.heading_rad = S(deg2rad(300));
  in.speed_mps = S(2);
  TrackOutput out;
  ASSERT_EQ(ctl->step(in, out), TrackStatus::kOk);
  EXPECT_NEAR(D(out.rudder_cmd_rad), 0.0, 1e-9);
  EXPECT_NEAR(D(out.psi_path_rad), deg2rad(300), 1e-5);
  EXPECT_FALSE(out.arrived);
}

// move_line moves the HEADING_HOLD line and keeps the controller's state (here the command
// a tick with bad input holds); set_heading_hold resets it.
TEST(TrackController, MoveLineMovesTheLineAndKeepsTheState) {
  auto ctl = make_controller(default_config(2.0));
  ASSERT_EQ(ctl->set_heading_hold(0, 0, 0), RouteStatus::kOk);
  NavInput in{};
  in.x_m = S(3);  // 3 m to starboard of the northbound line
  in.y_m = S(10);
  in.heading_rad = 0;
  in.speed_mps = S(2);
  TrackOutput out;
  ASSERT_EQ(ctl->step(in, out), TrackStatus::kOk);
  EXPECT_NEAR(D(out.xte_m), 3.0, 1e-5);
  const double turning_cmd = D(out.rudder_cmd_rad);
  ASSERT_LT(turning_cmd, -1e-3);  // to port, towards the line
  NavInput bad = in;
  bad.heading_rad = std::numeric_limits<Scalar>::quiet_NaN();

  ASSERT_EQ(ctl->move_line(S(3), S(10), 0), RouteStatus::kOk);
  ASSERT_EQ(ctl->step(bad, out), TrackStatus::kInvalidInput);
  EXPECT_EQ(D(out.rudder_cmd_rad), turning_cmd);  // the state kept
  ASSERT_EQ(ctl->step(in, out), TrackStatus::kOk);
  EXPECT_NEAR(D(out.xte_m), 0.0, 1e-5);  // on the moved line
  EXPECT_NEAR(D(out.path_angle_rad), 0.0, 1e-6);

  EXPECT_EQ(ctl->move_line(std::numeric_limits<Scalar>::quiet_NaN(), 0, 0),
            RouteStatus::kNonFinite);
  in.x_m = S(5);
  ASSERT_EQ(ctl->step(in, out), TrackStatus::kOk);
  EXPECT_NEAR(D(out.xte_m), 2.0, 1e-5);  // the line where it was

  ASSERT_EQ(ctl->set_heading_hold(S(5), S(10), 0), RouteStatus::kOk);
  ASSERT_EQ(ctl->step(bad, out), TrackStatus::kInvalidInput);
  EXPECT_EQ(D(out.rudder_cmd_rad), 0.0);  // reset
}

// The capture band: the solve sees the cross-track error bounded to +-capture_m (so a
// fresh controller 10 m off computes what one without the band computes 4 m off, bit for
// bit), the output reports the real error, inside the band nothing changes, and a band that
// is negative or not finite is refused.
TEST(TrackController, CaptureBandBoundsTheErrorTheSolveSees) {
  TrackControllerConfig bad = default_config(2.0);
  auto refused = std::make_unique<Ctl>();
  bad.capture_m = S(-1);
  EXPECT_EQ(refused->configure(bad), TrackConfigStatus::kGuidanceParams);
  bad.capture_m = std::numeric_limits<Scalar>::quiet_NaN();
  EXPECT_EQ(refused->configure(bad), TrackConfigStatus::kGuidanceParams);
  EXPECT_FALSE(refused->configured());

  TrackControllerConfig banded = default_config(2.0);
  banded.capture_m = S(4);
  const auto first_tick = [](const TrackControllerConfig& c, double x_m, TrackOutput& out,
                             double& solve_e_m) {
    auto ctl = std::make_unique<Ctl>();
    ASSERT_EQ(ctl->configure(c), TrackConfigStatus::kOk);
    ASSERT_EQ(ctl->set_heading_hold(0, 0, 0), RouteStatus::kOk);  // northbound line x = 0
    NavInput in{};
    in.x_m = S(x_m);
    in.y_m = S(10);
    in.speed_mps = S(2);
    ASSERT_EQ(ctl->step(in, out), TrackStatus::kOk);
    solve_e_m = D(ctl->last_input().x0(2));
  };
  for (const double side : {1.0, -1.0}) {
    TrackOutput far{}, edge{}, inside_banded{}, inside_plain{};
    double e_far = 0, e_edge = 0, e_in_banded = 0, e_in_plain = 0;
    first_tick(banded, 10 * side, far, e_far);
    first_tick(default_config(2.0), 4 * side, edge, e_edge);
    EXPECT_NEAR(D(far.xte_m), 10 * side, 1e-5);  // the real error is reported
    EXPECT_EQ(e_far, e_edge);                    // the solve sees the band's edge
    EXPECT_EQ(D(far.rudder_cmd_rad), D(edge.rudder_cmd_rad));
    first_tick(banded, 2 * side, inside_banded, e_in_banded);
    first_tick(default_config(2.0), 2 * side, inside_plain, e_in_plain);
    EXPECT_EQ(e_in_banded, e_in_plain);
    EXPECT_EQ(D(inside_banded.rudder_cmd_rad), D(inside_plain.rudder_cmd_rad));
  }
}

// A long approach from outside the capture band: the offset (U_sum) must not integrate the
// bounded error while the boat is outside the band (with no obstacle it stays exactly 0
// there), so the capture overshoots the line by little. Integrating the bounded error, the
// offset settled at -capture_m on the way in and the boat overshot by 2.3-2.8 m (usv-sim,
// 15-60 m off at 2 and 4 m/s); the bound here is 1 m.
TEST(TrackController, ApproachFromOutsideTheCaptureBandDoesNotWindTheOffset) {
  for (const double start_m : {15.0, -15.0, 40.0}) {
    for (const double speed : {2.0, 4.0}) {
      TrackControllerConfig c = default_config(speed);
      c.capture_m = S(4);
      auto ctl = make_controller(c);
      ASSERT_EQ(ctl->set_heading_hold(0, 0, 0), RouteStatus::kOk);  // northbound line x = 0
      test::PlantParams pp;
      pp.speed_mps = speed;
      test::NomotoPlant plant(pp);
      plant.state().x = start_m;
      NavInput in{};
      TrackOutput out;
      double overshoot_m = 0;
      bool crossed = false;
      int outside_ticks = 0, wound_ticks = 0;
      for (int k = 0; k < 2500; ++k) {
        test::sense(plant.state(), speed, in);
        const double offset_before = D(ctl->offset_m());
        ASSERT_TRUE(command_computed(ctl->step(in, out))) << to_string(out.status);
        if (std::fabs(D(out.xte_m) - offset_before) > 4.0) {
          ++outside_ticks;
          if (D(ctl->offset_m()) != 0.0) ++wound_ticks;
        }
        // Cross-track error is positive to starboard of the line: the start side's sign.
        const double x = plant.state().x;
        if (x * start_m <= 0) crossed = true;
        if (crossed) overshoot_m = std::fmax(overshoot_m, -x * (start_m > 0 ? 1.0 : -1.0));
        plant.advance(D(out.rudder_cmd_rad), 0.08);
      }
      EXPECT_TRUE(crossed) << start_m << " m at " << speed << " m/s";
      EXPECT_GT(outside_ticks, 20) << start_m << " m at " << speed << " m/s";
      EXPECT_EQ(wound_ticks, 0) << start_m << " m at " << speed << " m/s";
      EXPECT_LT(overshoot_m, 1.0) << start_m << " m at " << speed << " m/s";
      EXPECT_LT(std::fabs(plant.state().x), 0.05) << start_m << " m at " << speed << " m/s";
    }
  }
}

// A vessel overtaking close to starboard (a moving obstacle, its 30 m safety domain): the
// risk pushes the offset to port faster than the boat follows, so the boat is soon outside
// the capture band, and the solve then sees the error moved to the band's edge. Its
// predicted offset drifts from the rollout's by that shift; with the push's clip judged
// on the rollout's offset the push that holds the offset was cut to nothing, the solve
// predicted the offset decaying back unopposed and turned to starboard, toward the vessel
// (39 deg in usv-sim, the firmware's run). The boat must turn away, to port, and never
// toward it.
TEST(TrackController, OutsideTheCaptureBandARiskPushIsFollowedNotFought) {
  TrackControllerConfig c = default_config(1.0);
  c.capture_m = S(4);
  auto ctl = make_controller(c);
  ASSERT_EQ(ctl->set_heading_hold(0, 0, 0), RouteStatus::kOk);  // northbound line x = 0
  test::PlantParams pp;
  pp.speed_mps = 1.0;
  test::NomotoPlant plant(pp);
  NavInput in{};
  TrackOutput out;
  double max_stbd_deg = 0, min_heading_deg = 0;
  int outside = 0;
  for (int k = 0; k < 400; ++k) {
    const double t_s = 0.08 * k;
    test::sense(plant.state(), 1.0, in);
    in.obstacle_count = 1;
    in.obstacles[0] = Obstacle{7, S(8), S(-30 + 1.8 * t_s), S(30), 0, S(1.8), S(1.5), S(10)};
    const double offset_before = D(ctl->offset_m());
    ASSERT_TRUE(command_computed(ctl->step(in, out))) << to_string(out.status);
    if (std::fabs(D(out.xte_m) - offset_before) > 4.0) ++outside;
    plant.advance(D(out.rudder_cmd_rad), 0.08);
    const double h = std::remainder(plant.state().psi, 2 * M_PI) * 180 / M_PI;
    max_stbd_deg = std::fmax(max_stbd_deg, h);
    min_heading_deg = std::fmin(min_heading_deg, h);
  }
  EXPECT_GT(outside, 10) << "the boat never lagged the offset by more than the band";
  EXPECT_LT(max_stbd_deg, 2.0) << "turned toward the vessel overtaking to starboard";
  EXPECT_LT(min_heading_deg, -10.0) << "never turned away from it";
}

TEST(TrackController, NoHeapInStepOverThousandsOfTicks) {
  auto ctl = make_controller(default_config(2.0));
  test::Scenario sc = test::scenario3(2.0);
  ASSERT_EQ(ctl->set_route(sc.route.data(), 2), RouteStatus::kOk);
  test::NomotoPlant plant(test::PlantParams{});
  plant.state().x = sc.x0;
  plant.state().y = sc.y0;
  plant.state().psi = sc.heading0_rad;
  NavInput in{};
  TrackOutput out;
  usv::test::AllocScope scope;
  for (int k = 0; k < 4000; ++k) {
    const double speed = k < 2000 ? 2.0 : 2.5 + 0.5 * std::sin(k * 0.01);  // entry switches too
    plant.set_speed(speed);
    test::sense(plant.state(), speed, in);
    in.obstacle_count = 2;
    in.obstacles[0] = Obstacle{1, S(30), S(30), S(1.5), 0, 0, S(5), S(10)};
    in.obstacles[1] = Obstacle{2, S(50), S(50), S(3), 0, 0, S(5), S(15)};
    if (!command_computed(ctl->step(in, out))) FAIL() << to_string(out.status);
    plant.advance(D(out.rudder_cmd_rad), 0.08);
  }
  EXPECT_EQ(scope.allocations(), 0u);
  EXPECT_GT(ctl->diagnostics().gain_switches, 5u);
  EXPECT_GT(ctl->risk_model().side_rule().diagnostics().engagements, 0u);
}

}  // namespace
