#pragma once
// HeadingFilter: a Kalman filter for heading and yaw rate on the controller's own Nomoto
// model, driven by the rudder the autopilot commanded. Noisy heading and rate samples fed
// straight to the MPC make it chase the noise (hundreds of small rudder reversals a minute
// in the sensor-noise scenario); the model knows how fast the heading can really change.
//
// State x = [psi, r, b]:
//   psi' = r                              compass heading, rad (angles.hpp)
//   r'   = (K delta + b - r) / T          first-order Nomoto, delta = commanded rudder
//   b'   = -b / tau + w_b                 yaw disturbance (waves, wind, rudder offset) in
//                                         units of K delta (rad/s of steady turn rate)
// plus white noise w_r on r' for what the model misses (K, T error, higher-order hull).
// b is a first-order Gauss-Markov process of stationary RMS sigma_b: a slowly varying push
// the filter can learn, so the rate need not be trusted to the raw samples alone.
// Measurements: heading and yaw rate, each optional per tick (sequential scalar updates).
//
// Discretisation: exact zero-order hold for the input (exp of the augmented 4x4 matrix)
// and Van Loan's method for the process noise (exp of a 6x6 matrix), both once in
// configure(). Heading wrap is handled in one place, wrap_heading_innovation(), with
// angles.hpp: the innovation is wrapped to (-pi, pi] and the state heading to [0, 2 pi).
//
// PositionFilter (below) does the same for the position fix: in the sensor-noise scenario
// the 0.2 m position noise alone, straight into the cross-track error, causes as many
// reversals as the heading noise (measured: tests/control/guidance/heading_filter_test.cpp).
//
// Fixed-size, no heap, no exceptions. Not reentrant (one object per heading source).
#include <cmath>
#include <cstdint>

#include "usv/control/angles.hpp"
#include "usv/control/scalar.hpp"

namespace usv::control {

struct HeadingFilterParams {
  Scalar K_per_s = 0;                   // Nomoto gain (> 0)
  Scalar T_s = 0;                       // Nomoto time constant (> 0)
  Scalar Ts_s = 0;                      // tick period (0, 1]
  Scalar heading_sigma_rad = 0;         // heading measurement noise, 1 sigma (> 0)
  Scalar rate_sigma_radps = 0;          // yaw-rate measurement noise, 1 sigma (> 0)
  Scalar rate_walk_radps_per_rt_s = 0;  // sqrt of the PSD of w_r, rad/s per sqrt(s) (>= 0)
  Scalar disturbance_sigma_radps = 0;   // stationary RMS of b (>= 0)
  Scalar disturbance_tau_s = 2;         // correlation time of b (> 0)
  // An innovation beyond a gate (a jump the model cannot explain: a new heading source, a
  // sensor back after a gap) restarts the filter from the measurements. Gates > 0.
  Scalar heading_gate_rad = Scalar(0.35);
  Scalar rate_gate_radps = Scalar(0.35);
  // Ticks of prediction alone (no finite measurement) after which the estimate is no longer
  // offered (valid = false) and the filter waits for a measurement to restart. >= 0.
  int max_predict_only_ticks = 12;
};

enum class HeadingFilterConfigStatus : std::uint8_t {
  kOk = 0,
  kModelInvalid,  // K, T or Ts not finite / not positive, Ts > 1 s
  kNoiseInvalid,  // a sigma not finite or negative, a measurement sigma zero, tau <= 0
  kGateInvalid,   // a gate not finite / not positive, max_predict_only_ticks < 0
};

enum class HeadingFilterStatus : std::uint8_t {
  kOk = 0,           // predicted, corrected with both measurements
  kInitialised,      // first usable sample (after configure / reset): state from it
  kReinitialised,    // an innovation beyond its gate: restarted from the measurements
  kHeadingRejected,  // heading not finite: rejected; predicted and corrected with the rate
                     // (before initialisation: nothing to offer, valid = false)
  kRateRejected,     // rate not finite: rejected; predicted and corrected with the heading
  kPredictedOnly,    // neither measurement finite: both rejected, prediction only
  kInputRejected,    // rudder not finite: rejected, nothing changed (last estimate out)
  kNotConfigured,    // configure() never succeeded
};

[[nodiscard]] constexpr const char* to_string(HeadingFilterStatus s) noexcept {
  switch (s) {
    case HeadingFilterStatus::kOk:
      return "ok";
    case HeadingFilterStatus::kInitialised:
      return "initialised from the measurements";
    case HeadingFilterStatus::kReinitialised:
      return "innovation beyond its gate: restarted from the measurements";
    case HeadingFilterStatus::kHeadingRejected:
      return "heading not finite: rejected";
    case HeadingFilterStatus::kRateRejected:
      return "yaw rate not finite: rejected";
    case HeadingFilterStatus::kPredictedOnly:
      return "no finite measurement: prediction only";
    case HeadingFilterStatus::kInputRejected:
      return "rudder not finite: rejected, estimate unchanged";
    case HeadingFilterStatus::kNotConfigured:
      return "heading filter not configured";
  }
  return "unknown";
}

struct HeadingEstimate {
  Scalar heading_rad = 0;     // compass [0, 2 pi)
  Scalar yaw_rate_radps = 0;  // + = turning to starboard
  Scalar disturbance_radps = 0;
  Scalar heading_sigma_rad = 0;  // posterior 1 sigma
  Scalar rate_sigma_radps = 0;
  Scalar heading_innovation_rad = 0;  // this tick's (0 when not used)
  Scalar rate_innovation_radps = 0;
  bool valid = false;  // the estimate may be used (initialised, not predicting too long)
  HeadingFilterStatus status = HeadingFilterStatus::kNotConfigured;
};

// Counters only grow.
struct HeadingFilterDiagnostics {
  std::uint32_t ticks = 0;
  std::uint32_t initialisations = 0;
  std::uint32_t reinitialisations = 0;  // gate restarts
  std::uint32_t heading_rejected = 0;
  std::uint32_t rate_rejected = 0;
  std::uint32_t input_rejected = 0;
  std::uint32_t predict_only_ticks = 0;
  std::uint32_t expired = 0;            // estimate dropped after max_predict_only_ticks
  std::uint32_t covariance_resets = 0;  // covariance lost symmetry/positivity (should not happen)
};

// The one place a heading innovation is formed: measured minus predicted, wrapped to
// (-pi, pi] so 359 deg vs 1 deg is -2 deg, not 358.
template <typename S>
[[nodiscard]] S wrap_heading_innovation(S measured_rad, S predicted_rad) noexcept {
  return wrap_pi(measured_rad - predicted_rad);
}

namespace detail {
// exp(M) by scaling and squaring with a degree-12 Taylor series, in double. For the small
// matrices here (|M| ~ Ts / T < 1) the truncation error is far below rounding. Cost
// O(16 N^3); no heap.
template <int N>
Eigen::Matrix<double, N, N> expm_taylor(const Eigen::Matrix<double, N, N>& M) noexcept {
  using Mat = Eigen::Matrix<double, N, N>;
  const double norm = M.cwiseAbs().rowwise().sum().maxCoeff();
  int squarings = 0;
  double scale = 1.0;
  while (norm * scale > 0.5 && squarings < 30) {
    scale *= 0.5;
    ++squarings;
  }
  const Mat A = M * scale;
  Mat term = Mat::Identity();
  Mat sum = Mat::Identity();
  for (int k = 1; k <= 12; ++k) {
    term = (term * A) / static_cast<double>(k);
    sum += term;
  }
  for (int i = 0; i < squarings; ++i) sum = (sum * sum).eval();
  return sum;
}
}  // namespace detail

class HeadingFilter {
 public:
  using Mat3 = Eigen::Matrix<Scalar, 3, 3>;
  using Vec3 = Eigen::Matrix<Scalar, 3, 1>;

  // Validates the parameters and precomputes Ad, Bd, Qd (one 4x4 and one 6x6 matrix
  // exponential, ~10k flops, no heap). On failure the previous configuration is kept.
  // Success also resets the estimate (the next sample initialises it).
  [[nodiscard]] HeadingFilterConfigStatus configure(const HeadingFilterParams& p) noexcept {
    const auto pos = [](Scalar v) { return std::isfinite(v) && v > Scalar(0); };
    const auto nonneg = [](Scalar v) { return std::isfinite(v) && v >= Scalar(0); };
    if (!pos(p.K_per_s) || !pos(p.T_s) || !pos(p.Ts_s) || p.Ts_s > Scalar(1))
      return HeadingFilterConfigStatus::kModelInvalid;
    if (!pos(p.heading_sigma_rad) || !pos(p.rate_sigma_radps) ||
        !nonneg(p.rate_walk_radps_per_rt_s) || !nonneg(p.disturbance_sigma_radps) ||
        !pos(p.disturbance_tau_s))
      return HeadingFilterConfigStatus::kNoiseInvalid;
    if (!pos(p.heading_gate_rad) || !pos(p.rate_gate_radps) || p.max_predict_only_ticks < 0)
      return HeadingFilterConfigStatus::kGateInvalid;

    const double K = static_cast<double>(p.K_per_s), T = static_cast<double>(p.T_s);
    const double Ts = static_cast<double>(p.Ts_s), tau = static_cast<double>(p.disturbance_tau_s);
    Eigen::Matrix<double, 3, 3> A;
    A << 0, 1, 0, 0, -1 / T, 1 / T, 0, 0, -1 / tau;
    Eigen::Matrix<double, 3, 1> B(0, K / T, 0);
    // Zero-order hold of the rudder: exp([A B; 0 0] Ts) = [Ad Bd; 0 1].
    Eigen::Matrix<double, 4, 4> aug = Eigen::Matrix<double, 4, 4>::Zero();
    aug.topLeftCorner<3, 3>() = A * Ts;
    aug.topRightCorner<3, 1>() = B * Ts;
    const Eigen::Matrix<double, 4, 4> E = detail::expm_taylor<4>(aug);
    // Van Loan: exp([-A Qc; 0 A'] Ts) = [. E12; 0 E22], Ad = E22', Qd = Ad E12.
    const double sb = static_cast<double>(p.disturbance_sigma_radps);
    const double qr = static_cast<double>(p.rate_walk_radps_per_rt_s);
    Eigen::Matrix<double, 3, 3> Qc = Eigen::Matrix<double, 3, 3>::Zero();
    Qc(1, 1) = qr * qr;
    Qc(2, 2) = 2.0 * sb * sb / tau;  // stationary variance sigma_b^2
    Eigen::Matrix<double, 6, 6> vl = Eigen::Matrix<double, 6, 6>::Zero();
    vl.topLeftCorner<3, 3>() = -A * Ts;
    vl.topRightCorner<3, 3>() = Qc * Ts;
    vl.bottomRightCorner<3, 3>() = A.transpose() * Ts;
    const Eigen::Matrix<double, 6, 6> V = detail::expm_taylor<6>(vl);
    const Eigen::Matrix<double, 3, 3> Ad = V.bottomRightCorner<3, 3>().transpose();
    Eigen::Matrix<double, 3, 3> Qd = Ad * V.topRightCorner<3, 3>();
    Qd = (0.5 * (Qd + Qd.transpose())).eval();
    if (!Ad.allFinite() || !Qd.allFinite() || !E.allFinite())
      return HeadingFilterConfigStatus::kModelInvalid;

    params_ = p;
    Ad_ = Ad.cast<Scalar>();
    Bd_ = E.topRightCorner<3, 1>().cast<Scalar>();
    Qd_ = Qd.cast<Scalar>();
    P0_.setZero();
    P0_(0, 0) = p.heading_sigma_rad * p.heading_sigma_rad;
    P0_(1, 1) = p.rate_sigma_radps * p.rate_sigma_radps;
    // A disturbance sigma of zero still needs a little room for the first samples.
    const Scalar sb0 =
        p.disturbance_sigma_radps > Scalar(0) ? p.disturbance_sigma_radps : p.rate_sigma_radps;
    P0_(2, 2) = sb0 * sb0;
    configured_ = true;
    reset();
    return HeadingFilterConfigStatus::kOk;
  }

  // Forgets the estimate; the next usable sample initialises it. O(1).
  void reset() noexcept {
    initialised_ = false;
    predict_only_ = 0;
    x_.setZero();
    P_ = P0_;
  }

  // One tick: predict over Ts with the rudder commanded during it (the one sent last tick),
  // then correct with each finite measurement. Cost: ~250 flops and two fmod. Never
  // allocates. A non-finite rudder is rejected (estimate unchanged, reported), a
  // non-finite measurement is rejected (not used, reported); nothing non-finite enters the
  // state. Returns out.status.
  HeadingFilterStatus step(Scalar rudder_cmd_rad, Scalar heading_meas_rad, Scalar rate_meas_radps,
                           HeadingEstimate& out) noexcept {
    ++diag_.ticks;
    if (!configured_) {
      out = HeadingEstimate{};
      return out.status = HeadingFilterStatus::kNotConfigured;
    }
    const bool h_ok = std::isfinite(heading_meas_rad);
    const bool r_ok = std::isfinite(rate_meas_radps);
    if (!std::isfinite(rudder_cmd_rad)) {
      ++diag_.input_rejected;
      fill(out, 0, 0);
      return out.status = HeadingFilterStatus::kInputRejected;
    }
    if (!initialised_) {
      // Initialise from the heading (the rate alone cannot place the state).
      if (!h_ok) {
        if (!r_ok) ++diag_.rate_rejected;
        ++diag_.heading_rejected;
        fill(out, 0, 0);  // valid = false: nothing to offer yet
        return out.status = HeadingFilterStatus::kHeadingRejected;
      }
      initialise(heading_meas_rad, rate_meas_radps, r_ok);
      ++diag_.initialisations;
      fill(out, 0, 0);
      return out.status = HeadingFilterStatus::kInitialised;
    }

    // Prediction.
    Vec3 xp;
    xp.noalias() = Ad_ * x_;
    xp += Bd_ * rudder_cmd_rad;
    x_ = xp;
    x_(0) = wrap_two_pi(x_(0));
    Mat3 AP;
    AP.noalias() = Ad_ * P_;
    P_.noalias() = AP * Ad_.transpose();
    P_ += Qd_;

    // Corrections, heading first. A gate breach restarts from the measurements.
    Scalar nu_h = 0, nu_r = 0;
    if (h_ok) {
      nu_h = wrap_heading_innovation(heading_meas_rad, x_(0));
      if (std::abs(nu_h) > params_.heading_gate_rad)
        return restart(heading_meas_rad, rate_meas_radps, r_ok, out);
    }
    if (r_ok) {
      nu_r = rate_meas_radps - x_(1);
      if (std::abs(nu_r) > params_.rate_gate_radps)
        return h_ok ? restart(heading_meas_rad, rate_meas_radps, r_ok, out)
                    : restart_rate_only(rate_meas_radps, out);
    }
    if (h_ok) scalar_update(0, nu_h, params_.heading_sigma_rad * params_.heading_sigma_rad);
    if (r_ok) {
      // The rate innovation after the heading update (sequential updates).
      nu_r = rate_meas_radps - x_(1);
      scalar_update(1, nu_r, params_.rate_sigma_radps * params_.rate_sigma_radps);
    }
    x_(0) = wrap_two_pi(x_(0));
    P_ = (Scalar(0.5) * (P_ + P_.transpose())).eval();
    if (!x_.allFinite() || !P_.allFinite() || P_(0, 0) <= Scalar(0) || P_(1, 1) <= Scalar(0) ||
        P_(2, 2) < Scalar(0)) {
      // Cannot happen with valid parameters and finite inputs; never let it reach a command.
      ++diag_.covariance_resets;
      reset();
      if (h_ok) {
        initialise(heading_meas_rad, rate_meas_radps, r_ok);
        fill(out, 0, 0);
        return out.status = HeadingFilterStatus::kReinitialised;
      }
      ++diag_.heading_rejected;
      fill(out, 0, 0);  // valid = false until a heading arrives
      return out.status = HeadingFilterStatus::kHeadingRejected;
    }

    HeadingFilterStatus st = HeadingFilterStatus::kOk;
    if (!h_ok && !r_ok) {
      st = HeadingFilterStatus::kPredictedOnly;
      ++diag_.heading_rejected;
      ++diag_.rate_rejected;
      ++diag_.predict_only_ticks;
      if (++predict_only_ > params_.max_predict_only_ticks) {
        ++diag_.expired;
        reset();
      }
    } else {
      predict_only_ = 0;
      if (!h_ok) {
        st = HeadingFilterStatus::kHeadingRejected;
        ++diag_.heading_rejected;
      } else if (!r_ok) {
        st = HeadingFilterStatus::kRateRejected;
        ++diag_.rate_rejected;
      }
    }
    fill(out, nu_h, nu_r);
    return out.status = st;
  }

  [[nodiscard]] bool configured() const noexcept { return configured_; }
  [[nodiscard]] bool initialised() const noexcept { return initialised_; }
  [[nodiscard]] const HeadingFilterParams& params() const noexcept { return params_; }
  [[nodiscard]] const HeadingFilterDiagnostics& diagnostics() const noexcept { return diag_; }
  // The discrete model and noise: x+ = Ad x + Bd delta + w, cov(w) = Qd.
  [[nodiscard]] const Mat3& Ad() const noexcept { return Ad_; }
  [[nodiscard]] const Vec3& Bd() const noexcept { return Bd_; }
  [[nodiscard]] const Mat3& Qd() const noexcept { return Qd_; }
  [[nodiscard]] const Vec3& state() const noexcept { return x_; }
  [[nodiscard]] const Mat3& covariance() const noexcept { return P_; }

 private:
  void initialise(Scalar heading, Scalar rate, bool rate_ok) noexcept {
    x_.setZero();
    x_(0) = wrap_two_pi(heading);
    P_ = P0_;
    if (rate_ok) {
      x_(1) = rate;
    } else {
      P_(1, 1) = params_.rate_gate_radps * params_.rate_gate_radps;  // unknown: wide
    }
    initialised_ = true;
    predict_only_ = 0;
  }
  HeadingFilterStatus restart(Scalar heading, Scalar rate, bool rate_ok,
                              HeadingEstimate& out) noexcept {
    ++diag_.reinitialisations;
    initialise(heading, rate, rate_ok);
    if (!rate_ok) ++diag_.rate_rejected;
    fill(out, 0, 0);
    return out.status = HeadingFilterStatus::kReinitialised;
  }
  // No heading this tick and a rate jump: keep the predicted heading, restart the rate.
  HeadingFilterStatus restart_rate_only(Scalar rate, HeadingEstimate& out) noexcept {
    ++diag_.reinitialisations;
    ++diag_.heading_rejected;
    x_(1) = rate;
    x_(2) = 0;
    P_(0, 1) = P_(1, 0) = P_(0, 2) = P_(2, 0) = P_(1, 2) = P_(2, 1) = 0;
    P_(1, 1) = P0_(1, 1);
    P_(2, 2) = P0_(2, 2);
    predict_only_ = 0;
    fill(out, 0, 0);
    return out.status = HeadingFilterStatus::kReinitialised;
  }
  // Scalar measurement of state i with variance r: K = P e_i / (P_ii + r).
  void scalar_update(int i, Scalar nu, Scalar r) noexcept {
    const Vec3 Pc = P_.col(i);
    const Scalar s = Pc(i) + r;
    const Vec3 k = Pc / s;
    x_ += k * nu;
    P_.noalias() -= k * Pc.transpose();
  }
  void fill(HeadingEstimate& out, Scalar nu_h, Scalar nu_r) const noexcept {
    out.heading_rad = x_(0);
    out.yaw_rate_radps = x_(1);
    out.disturbance_radps = x_(2);
    out.heading_sigma_rad = std::sqrt(P_(0, 0) > Scalar(0) ? P_(0, 0) : Scalar(0));
    out.rate_sigma_radps = std::sqrt(P_(1, 1) > Scalar(0) ? P_(1, 1) : Scalar(0));
    out.heading_innovation_rad = nu_h;
    out.rate_innovation_radps = nu_r;
    out.valid = initialised_;
  }

  bool configured_ = false;
  bool initialised_ = false;
  int predict_only_ = 0;
  HeadingFilterParams params_{};
  HeadingFilterDiagnostics diag_{};
  Mat3 Ad_ = Mat3::Identity();
  Vec3 Bd_ = Vec3::Zero();
  Mat3 Qd_ = Mat3::Zero();
  Mat3 P0_ = Mat3::Zero();
  Vec3 x_ = Vec3::Zero();
  Mat3 P_ = Mat3::Zero();
};

// PositionFilter: the position fix (local east/north, metres) filtered on the kinematics
// the heading filter already knows, per axis
//   p' = w h(psi) + v          h = sin psi (east) or cos psi (north), w = surge speed
//   v' = w_v                   v: the velocity the kinematics miss (current, leeway), m/s,
//                              a random walk
// with white noise on p' for the heading/speed error. Both axes have the same model and
// noise, so they share one 2x2 covariance. Discrete by exact integration over the tick
// (psi and w held). A fix more than the gate away from the prediction (the first fix after
// a dropout, a jump of the source) restarts the filter from it.
struct PositionFilterParams {
  Scalar Ts_s = 0;                        // tick (0, 1]
  Scalar position_sigma_m = 0;            // fix noise, 1 sigma per axis (> 0)
  Scalar velocity_walk_mps_per_rt_s = 0;  // sqrt PSD of w_v (>= 0)
  Scalar position_walk_m_per_rt_s = 0;    // sqrt PSD of the noise on p' (>= 0)
  Scalar gate_m = Scalar(10);             // (> 0)
  Scalar max_velocity_mps = Scalar(3);    // |v| is clamped here (> 0): currents beyond are faults
};

enum class PositionFilterStatus : std::uint8_t {
  kOk = 0,
  kInitialised,    // first fix (after configure / reset)
  kReinitialised,  // fix beyond the gate: restarted from it
  kInputRejected,  // a non-finite fix, heading or speed: nothing changed, estimate held
  kNotConfigured,
};

struct PositionEstimate {
  Scalar x_m = 0, y_m = 0;
  Scalar vx_mps = 0, vy_mps = 0;  // the unmodelled velocity (current, leeway)
  Scalar position_sigma_m = 0;    // posterior 1 sigma per axis
  bool valid = false;
  PositionFilterStatus status = PositionFilterStatus::kNotConfigured;
};

struct PositionFilterDiagnostics {
  std::uint32_t ticks = 0;
  std::uint32_t initialisations = 0;
  std::uint32_t reinitialisations = 0;
  std::uint32_t input_rejected = 0;
};

class PositionFilter {
 public:
  using Mat2 = Eigen::Matrix<Scalar, 2, 2>;

  // Validates and precomputes the discrete model (a few flops). On failure the previous
  // configuration is kept and false is returned. Success resets the estimate.
  [[nodiscard]] bool configure(const PositionFilterParams& p) noexcept {
    const auto pos = [](Scalar v) { return std::isfinite(v) && v > Scalar(0); };
    const auto nonneg = [](Scalar v) { return std::isfinite(v) && v >= Scalar(0); };
    if (!pos(p.Ts_s) || p.Ts_s > Scalar(1) || !pos(p.position_sigma_m) ||
        !nonneg(p.velocity_walk_mps_per_rt_s) || !nonneg(p.position_walk_m_per_rt_s) ||
        !pos(p.gate_m) || !pos(p.max_velocity_mps))
      return false;
    const double Ts = static_cast<double>(p.Ts_s);
    const double qv = static_cast<double>(p.velocity_walk_mps_per_rt_s) *
                      static_cast<double>(p.velocity_walk_mps_per_rt_s);
    const double qp = static_cast<double>(p.position_walk_m_per_rt_s) *
                      static_cast<double>(p.position_walk_m_per_rt_s);
    // [p v]' = [0 1; 0 0] [p v] + noise: Ad = [1 Ts; 0 1], Qd exact (constant velocity).
    Ad_ << Scalar(1), static_cast<Scalar>(Ts), Scalar(0), Scalar(1);
    Qd_ << static_cast<Scalar>(qp * Ts + qv * Ts * Ts * Ts / 3.0),
        static_cast<Scalar>(qv * Ts * Ts / 2.0), static_cast<Scalar>(qv * Ts * Ts / 2.0),
        static_cast<Scalar>(qv * Ts);
    params_ = p;
    configured_ = true;
    reset();
    return true;
  }

  void reset() noexcept {
    initialised_ = false;
    x_.setZero();
    P_.setZero();
  }

  // One tick: predict over Ts along heading_rad at speed_mps (held over the tick: the
  // values of the tick that starts the interval), then correct with the fix. Cost ~60
  // flops, one sin/cos pair. Never allocates; non-finite input is rejected, not propagated.
  PositionFilterStatus step(Scalar x_meas_m, Scalar y_meas_m, Scalar heading_rad, Scalar speed_mps,
                            PositionEstimate& out) noexcept {
    ++diag_.ticks;
    if (!configured_) {
      out = PositionEstimate{};
      return out.status = PositionFilterStatus::kNotConfigured;
    }
    if (!std::isfinite(x_meas_m) || !std::isfinite(y_meas_m) || !std::isfinite(heading_rad) ||
        !std::isfinite(speed_mps)) {
      ++diag_.input_rejected;
      fill(out);
      return out.status = PositionFilterStatus::kInputRejected;
    }
    const Scalar r2 = params_.position_sigma_m * params_.position_sigma_m;
    if (!initialised_) {
      initialise(x_meas_m, y_meas_m);
      prev_heading_ = heading_rad;
      prev_speed_ = speed_mps;
      ++diag_.initialisations;
      fill(out);
      return out.status = PositionFilterStatus::kInitialised;
    }
    // Prediction (the heading and speed of the previous tick drove the last interval).
    const Scalar Ts = params_.Ts_s;
    const Scalar ve = prev_speed_ * east_component(prev_heading_);
    const Scalar vn = prev_speed_ * north_component(prev_heading_);
    x_(0, 0) += Ts * (ve + x_(1, 0));
    x_(0, 1) += Ts * (vn + x_(1, 1));
    Mat2 AP;
    AP.noalias() = Ad_ * P_;
    P_.noalias() = AP * Ad_.transpose();
    P_ += Qd_;
    prev_heading_ = heading_rad;
    prev_speed_ = speed_mps;
    const Scalar nx = x_meas_m - x_(0, 0), ny = y_meas_m - x_(0, 1);
    if (std::abs(nx) > params_.gate_m || std::abs(ny) > params_.gate_m) {
      ++diag_.reinitialisations;
      initialise(x_meas_m, y_meas_m);
      fill(out);
      return out.status = PositionFilterStatus::kReinitialised;
    }
    // Same gain for both axes: K = P e_0 / (P_00 + r).
    const Scalar s = P_(0, 0) + r2;
    const Scalar k0 = P_(0, 0) / s, k1 = P_(1, 0) / s;
    x_(0, 0) += k0 * nx;
    x_(1, 0) += k1 * nx;
    x_(0, 1) += k0 * ny;
    x_(1, 1) += k1 * ny;
    const Scalar p00 = P_(0, 0), p01 = P_(0, 1), p11 = P_(1, 1);
    P_(0, 0) = p00 - k0 * p00;
    P_(0, 1) = P_(1, 0) = p01 - k0 * p01;
    P_(1, 1) = p11 - k1 * p01;
    const Scalar vmax = params_.max_velocity_mps;
    for (int a = 0; a < 2; ++a) {
      if (x_(1, a) > vmax) x_(1, a) = vmax;
      if (x_(1, a) < -vmax) x_(1, a) = -vmax;
    }
    fill(out);
    return out.status = PositionFilterStatus::kOk;
  }

  [[nodiscard]] bool configured() const noexcept { return configured_; }
  [[nodiscard]] const PositionFilterDiagnostics& diagnostics() const noexcept { return diag_; }
  [[nodiscard]] const Mat2& covariance() const noexcept { return P_; }
  [[nodiscard]] const Mat2& Qd() const noexcept { return Qd_; }

 private:
  void initialise(Scalar x, Scalar y) noexcept {
    x_.setZero();
    x_(0, 0) = x;
    x_(0, 1) = y;
    const Scalar r2 = params_.position_sigma_m * params_.position_sigma_m;
    const Scalar v0 = params_.max_velocity_mps * Scalar(0.5);
    P_ << r2, Scalar(0), Scalar(0), v0 * v0;
    initialised_ = true;
  }
  void fill(PositionEstimate& out) const noexcept {
    out.x_m = x_(0, 0);
    out.y_m = x_(0, 1);
    out.vx_mps = x_(1, 0);
    out.vy_mps = x_(1, 1);
    out.position_sigma_m = std::sqrt(P_(0, 0) > Scalar(0) ? P_(0, 0) : Scalar(0));
    out.valid = initialised_;
  }

  bool configured_ = false;
  bool initialised_ = false;
  PositionFilterParams params_{};
  PositionFilterDiagnostics diag_{};
  Mat2 Ad_ = Mat2::Identity();
  Mat2 Qd_ = Mat2::Zero();
  Eigen::Matrix<Scalar, 2, 2> x_ = Eigen::Matrix<Scalar, 2, 2>::Zero();  // rows p, v; cols e, n
  Mat2 P_ = Mat2::Zero();
  Scalar prev_heading_ = 0, prev_speed_ = 0;
};

// The firmware's tuning (no board keys yet; measured with usv-sim on sensor-noise, see
// docs). Heading: a sensor of 1 deg and a gyro of 0.5 deg/s 1 sigma (the simulator's
// sensor-noise figures, on the conservative side of a marine satellite compass), the yaw
// disturbance 1.5 deg/s RMS with a 3 s correlation and a rate walk of 0.3 deg/s per sqrt(s)
// for the K/T error. Position: a fix of 0.2 m per axis, the unmodelled velocity a random
// walk of 0.01 m/s per sqrt(s), 0.01 m per sqrt(s) on the kinematics. Trusting the model
// this much is what removes the chatter: the MPC's gain is ~0.7 rad of rudder per metre of
// cross-track error and ~3.4 per rad of heading error at 2 m/s, so centimetres and tenths
// of a degree of estimate noise are already a degree of rudder.
[[nodiscard]] inline HeadingFilterParams default_heading_filter_params(Scalar K_per_s, Scalar T_s,
                                                                       Scalar Ts_s) noexcept {
  HeadingFilterParams p;
  p.K_per_s = K_per_s;
  p.T_s = T_s;
  p.Ts_s = Ts_s;
  p.heading_sigma_rad = deg_to_rad(Scalar(1.0));
  p.rate_sigma_radps = deg_to_rad(Scalar(0.5));
  p.rate_walk_radps_per_rt_s = deg_to_rad(Scalar(0.3));
  p.disturbance_sigma_radps = deg_to_rad(Scalar(1.5));
  p.disturbance_tau_s = Scalar(3.0);
  return p;
}
[[nodiscard]] inline PositionFilterParams default_position_filter_params(Scalar Ts_s) noexcept {
  PositionFilterParams p;
  p.Ts_s = Ts_s;
  p.position_sigma_m = Scalar(0.2);
  p.velocity_walk_mps_per_rt_s = Scalar(0.01);
  p.position_walk_m_per_rt_s = Scalar(0.01);
  return p;
}

}  // namespace usv::control
