// Model validation and discretisation (see model.hpp).
#include "usv/control/model.hpp"

#include <cmath>

#include "usv/control/tuning_defaults.hpp"

namespace usv::control {

const char* to_string(ModelStatus s) noexcept {
  switch (s) {
    case ModelStatus::kOk:
      return "ok";
    case ModelStatus::kNonFinite:
      return "a model parameter is not finite";
    case ModelStatus::kGainNotPositive:
      return "Nomoto gain K must be > 0";
    case ModelStatus::kTimeConstantNotPositive:
      return "Nomoto time constant T must be > 0";
    case ModelStatus::kSpeedOutOfRange:
      return "speed must be within [0.3, 5] m/s";
    case ModelStatus::kSamplePeriodInvalid:
      return "sample period Ts must be in (0, 1] s";
    case ModelStatus::kXiNegative:
      return "risk decay xi must be >= 0";
    case ModelStatus::kRiskGainNegative:
      return "risk gain k_r must be >= 0";
    case ModelStatus::kBadDiscretisation:
      return "unknown discretisation";
  }
  return "unknown model status";
}

ModelStatus validate(const ModelParams& p) noexcept {
  const Scalar v[] = {p.K, p.T_s, p.speed_mps, p.xi_per_s, p.risk_gain, p.Ts_s};
  for (Scalar x : v)
    if (!std::isfinite(x)) return ModelStatus::kNonFinite;
  if (p.K <= Scalar(0)) return ModelStatus::kGainNotPositive;
  if (p.T_s <= Scalar(0)) return ModelStatus::kTimeConstantNotPositive;
  // Tiny tolerance so a speed clamped to the bound in float passes.
  if (p.speed_mps < kMinSpeed_mps * Scalar(0.9999) || p.speed_mps > kMaxSpeed_mps * Scalar(1.0001))
    return ModelStatus::kSpeedOutOfRange;
  if (p.Ts_s <= Scalar(0) || p.Ts_s > Scalar(1)) return ModelStatus::kSamplePeriodInvalid;
  if (p.xi_per_s < Scalar(0)) return ModelStatus::kXiNegative;
  if (p.risk_gain < Scalar(0)) return ModelStatus::kRiskGainNegative;
  if (p.discretisation != Discretisation::kEuler &&
      p.discretisation != Discretisation::kZeroOrderHold)
    return ModelStatus::kBadDiscretisation;
  return ModelStatus::kOk;
}

ModelStatus continuous_model(const ModelParams& p, ContinuousModel& out) noexcept {
  const ModelStatus s = validate(p);
  if (s != ModelStatus::kOk) return s;
  ContinuousModel m;
  m.A.setZero();
  m.A(0, 0) = -Scalar(1) / p.T_s;
  m.A(1, 0) = Scalar(1);
  m.A(2, 1) = p.speed_mps;
  m.A(3, 2) = -p.xi_per_s;
  m.B.setZero();
  m.B(0) = p.K / p.T_s;
  m.D_risk.setZero();
  m.D_risk(3) = p.speed_mps * p.risk_gain;
  m.G_drift.setZero();
  m.G_drift(2) = Scalar(1);
  out = m;
  return ModelStatus::kOk;
}

namespace {
using Mat7 = Eigen::Matrix<double, 7, 7>;

// exp(M) by scaling and squaring with a degree-12 Taylor polynomial (Horner). With the
// scaled norm below 0.5 the truncation error is < 0.5^13 / 13! ~ 2e-14 relative.
Mat7 expm(const Mat7& M) noexcept {
  const double norm = M.cwiseAbs().colwise().sum().maxCoeff();
  int s = 0;
  if (norm > 0.5) s = static_cast<int>(std::ceil(std::log2(norm / 0.5)));
  const Mat7 A = M / std::ldexp(1.0, s);
  Mat7 E = Mat7::Identity();
  for (int k = 12; k >= 1; --k) {
    const Mat7 t = Mat7::Identity() + (A * E) / static_cast<double>(k);
    E = t;
  }
  for (int i = 0; i < s; ++i) {
    const Mat7 t = E * E;
    E = t;
  }
  return E;
}
}  // namespace

ModelStatus discretise(const ModelParams& p, DiscreteModel& out) noexcept {
  ContinuousModel c;
  const ModelStatus s = continuous_model(p, c);
  if (s != ModelStatus::kOk) return s;
  DiscreteModel d;
  if (p.discretisation == Discretisation::kEuler) {
    d.A = Mat4::Identity() + c.A * p.Ts_s;
    d.B = c.B * p.Ts_s;
    d.D_risk = c.D_risk * p.Ts_s;
    d.G_drift = c.G_drift * p.Ts_s;
  } else {
    // Inputs held over the tick: exp([A B D G; 0] Ts) = [Ad Bd Dd Gd; 0 I].
    Mat7 M = Mat7::Zero();
    const double ts = static_cast<double>(p.Ts_s);
    M.block<4, 4>(0, 0) = c.A.cast<double>() * ts;
    M.block<4, 1>(0, 4) = c.B.cast<double>() * ts;
    M.block<4, 1>(0, 5) = c.D_risk.cast<double>() * ts;
    M.block<4, 1>(0, 6) = c.G_drift.cast<double>() * ts;
    const Mat7 E = expm(M);
    d.A = E.block<4, 4>(0, 0).cast<Scalar>();
    d.B = E.block<4, 1>(0, 4).cast<Scalar>();
    d.D_risk = E.block<4, 1>(0, 5).cast<Scalar>();
    d.G_drift = E.block<4, 1>(0, 6).cast<Scalar>();
  }
  out = d;
  return ModelStatus::kOk;
}

ModelParams sl20y_default_model() noexcept {
  ModelParams p{};
  p.K = Scalar(0.6463);
  p.T_s = Scalar(1.0674);
  p.speed_mps = Scalar(2.0);
  // The model the control tests and usv-mpc are validated with (double and float). The
  // firmware's tuned defaults (xi 0.15, k_r 20) live in tuning_defaults.hpp; in float they
  // are at the edge of the Np >= 60 solver's precision (docs/control.md).
  p.xi_per_s = Scalar(0.1);
  p.risk_gain = Scalar(5.0);
  p.Ts_s = Scalar(tuning::kTs_s);
  p.discretisation = Discretisation::kZeroOrderHold;
  return p;
}

}  // namespace usv::control
