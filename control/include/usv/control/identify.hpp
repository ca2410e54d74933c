#pragma once
// Identification of the first-order Nomoto model with a rudder (nozzle) offset,
//   T r' + r = K (delta + delta0),
// from sampled rate of turn r and rudder position delta (both + = to starboard). With the
// rudder held over a sample period h the exact (zero-order-hold) discretisation is
//   r[k+1] = a r[k] + b delta[k] + c,   a = exp(-h/T), b = K (1 - a), c = b delta0,
// linear in theta = (a, b, c), fitted on the stacked rows (r[k], delta[k], 1) -> r[k+1];
// then K = b / (1 - a), T = -h / ln a, delta0 = c / b.
//
// Estimator: plain least squares is biased here. The regressor r[k] carries the same
// measurement noise v[k] as the output of the row before, so the fit shrinks a towards 0
// (errors in variables): with 0.2 deg/s of rate noise on a zig-zag of a slow boat (K 0.4,
// T 2 s, h 0.1 s) it returned T 1.6 s, 20 % short, because 1 - a = h / T is small and a
// 1 % error in a is a 20 % error in T. The estimate is therefore the instrumental-variable
// (IV) solution with the instruments z[k] = (r[k-1], delta[k], 1): r[k-1] is strongly
// correlated with r[k] but not with v[k] or v[k+1], so the IV estimate is consistent for
// white measurement noise (Soderstrom and Stoica, System Identification, ch. 8). The plain
// least-squares solution is kept for comparison (NomotoFit::a_ls).
//
// Numerics: the rows are folded into a 4x4 upper-triangular factor R of [X | y] by Givens
// rotations (a QR update), never into the normal equations X'X. X'X squares the condition
// number, and here it is poor by construction: at a short period a is close to 1 and the
// column r[k] is almost the column r[k+1] being fitted, so the normal equations would lose
// about twice as many digits as the QR. The factor also gives the residual sum of squares
// exactly (R(3,3)^2), and the residual of any other theta (the IV one) as
// |R [theta; -1]|^2. The IV system Z'X theta = Z'y is a 3x3 accumulated sum; it is solved
// after column scaling by a full-pivoting LU, and only after the QR has shown X to be well
// conditioned.
// Everything is double, also in the float build: 10^4 accumulated rows lose too much in
// single precision.
//
// Assumptions (docs/identification.md): the rudder feedback is the rudder's real angle,
// held over each period; speed is steady within the data (K and T depend on it); the rate
// measurement noise is small against the rate's variation (noise on the regressor r[k]
// biases a towards 0, i.e. T short: errors in variables); no disturbance with its own
// dynamics (a steady current or wind moment shows up in the offset).
//
// No heap, no I/O; fixed-size Eigen.
#include <Eigen/Dense>
#include <cmath>
#include <cstdint>
#include <limits>

namespace usv::control {

enum class IdentifyStatus : std::uint8_t {
  kOk,
  kTooFewSamples,    // fewer rows than IdentifySettings::min_samples
  kNotExcited,       // rudder span or rate variation below the limits, or ill-conditioned
  kUnstableFit,      // a >= 1 or a <= 0: no stable first-order model fits the data
  kGainNotPositive,  // b <= 0: K <= 0 (or undefined), an absurd model never to be used
  kPoorFit,          // residual RMS above IdentifySettings::max_residual_rms_degps
  kBadSettings,      // non-positive period or limits
};

[[nodiscard]] constexpr const char* to_string(IdentifyStatus s) noexcept {
  switch (s) {
    case IdentifyStatus::kOk:
      return "ok";
    case IdentifyStatus::kTooFewSamples:
      return "too few samples";
    case IdentifyStatus::kNotExcited:
      return "does not excite the dynamics";
    case IdentifyStatus::kUnstableFit:
      return "no stable first-order fit (a outside (0, 1))";
    case IdentifyStatus::kGainNotPositive:
      return "fitted gain K not positive";
    case IdentifyStatus::kPoorFit:
      return "fit poor (residual above the limit)";
    case IdentifyStatus::kBadSettings:
      return "bad settings";
  }
  return "?";
}

struct IdentifySettings {
  double period_s = 0.1;  // h: the sample period of the rows
  int min_samples = 100;  // rows (transitions k -> k+1)
  // Excitation: the rudder must move over at least this span, and the rate of turn must
  // vary (standard deviation over the rows) by at least this much. Below either, K and T
  // are not separable from the noise and the offset.
  double min_rudder_span_rad = 0.0349066;  // 2 deg
  double min_rate_std_radps = 0.00872665;  // 0.5 deg/s
  double max_condition = 1.0e5;            // of the column-scaled regressor matrix
  double max_residual_rms_degps = 1.0;     // one-step prediction residual
};

struct NomotoFit {
  IdentifyStatus status = IdentifyStatus::kTooFewSamples;
  // Valid when status is kOk, kPoorFit (reported, never used); a, b, c also after
  // kUnstableFit / kGainNotPositive when the solve itself succeeded.
  double K_per_s = 0.0;                       // 1/s: rad/s of steady rate per rad of rudder
  double T_s = 0.0;                           // s
  double rudder_offset_rad = 0.0;             // delta0: the rudder angle of zero rate is -delta0
  double a = 0.0, b = 0.0, c = 0.0;           // the IV estimate of theta
  double a_ls = 0.0, b_ls = 0.0, c_ls = 0.0;  // plain least squares (biased by rate noise)
  double residual_rms_degps = 0.0;
  // Confidence: 1-sigma standard deviations from the IV covariance
  // sigma^2 (Z'X)^-1 Z'Z (X'Z)^-1, propagated to K, T, delta0 to first order. They assume
  // white equation errors. White rate-measurement noise makes the equation error
  // negatively correlated (v[k+1] - a v[k]) and the figures conservative (about 8x in the
  // tests); a slow disturbance (wind gusts, waves) or a filtered sensor makes them
  // optimistic.
  double K_std_per_s = 0.0;
  double T_std_s = 0.0;
  double rudder_offset_std_rad = 0.0;
  // max(K_std / K, T_std / T): the confidence figure. 0.05 = K and T known to about 5 %
  // (1 sigma); above about 0.2 the trial should be repeated with more rudder.
  double rel_std = 0.0;
  double condition = 0.0;  // of the column-scaled regressor matrix (1 = orthogonal)
  // Excitation measured on the rows, stated in every refusal.
  int samples = 0;
  double rudder_min_rad = 0.0;
  double rudder_max_rad = 0.0;
  double rate_std_radps = 0.0;
};

// Accumulates rows incrementally and solves on demand. Cost: add() O(1), 4 Givens
// rotations on a 4-vector and two 3x3 outer products (about 120 flops); solve() a 3x3
// SVD, a 3x3 LU and back substitutions (about 1500 flops). No heap (fixed-size Eigen), no
// exceptions.
class NomotoIdentifier {
 public:
  NomotoIdentifier() noexcept { reset(); }

  void reset() noexcept {
    R_.setZero();
    ZX_.setZero();
    ZZ_.setZero();
    Zy_.setZero();
    n_ = 0;
    rejected_ = 0;
    d_min_ = std::numeric_limits<double>::infinity();
    d_max_ = -std::numeric_limits<double>::infinity();
    r_mean_ = 0.0;
    r_m2_ = 0.0;
  }

  // One transition: rate r_k at sample k, rudder delta_k held over [k, k+1), rate r_next
  // at k+1, and the rate r_prev measured at k-1 (the instrument; rad/s, rad). Three
  // consecutive samples, so a data segment of n samples gives n - 2 rows. Non-finite
  // input is refused (returns false, counted in rejected()); nothing else can fail.
  bool add(double r_prev_radps, double r_k_radps, double delta_k_rad,
           double r_next_radps) noexcept {
    if (!std::isfinite(r_prev_radps) || !std::isfinite(r_k_radps) || !std::isfinite(delta_k_rad) ||
        !std::isfinite(r_next_radps)) {
      ++rejected_;
      return false;
    }
    const Eigen::Vector3d x(r_k_radps, delta_k_rad, 1.0);
    const Eigen::Vector3d z(r_prev_radps, delta_k_rad, 1.0);
    ZX_.noalias() += z * x.transpose();
    ZZ_.noalias() += z * z.transpose();
    Zy_ += z * r_next_radps;
    Eigen::Vector4d row(r_k_radps, delta_k_rad, 1.0, r_next_radps);
    for (int j = 0; j < 4; ++j) {
      const double xj = row(j);
      if (xj == 0.0) continue;
      const double rjj = R_(j, j);
      const double rho = std::hypot(rjj, xj);
      const double cs = rjj / rho;
      const double sn = xj / rho;
      for (int k = j; k < 4; ++k) {
        const double rk = R_(j, k);
        const double xk = row(k);
        R_(j, k) = cs * rk + sn * xk;
        row(k) = -sn * rk + cs * xk;
      }
    }
    ++n_;
    d_min_ = std::fmin(d_min_, delta_k_rad);
    d_max_ = std::fmax(d_max_, delta_k_rad);
    const double dr = r_k_radps - r_mean_;  // Welford: a stable running variance
    r_mean_ += dr / static_cast<double>(n_);
    r_m2_ += dr * (r_k_radps - r_mean_);
    return true;
  }

  [[nodiscard]] int samples() const noexcept { return n_; }
  [[nodiscard]] int rejected() const noexcept { return rejected_; }

  // The fit and its checks, in this order: settings, samples, excitation (span, rate
  // variation, condition), solve, a in (0, 1), b > 0, residual. The first failing check is
  // the status; the excitation figures are filled in every case.
  [[nodiscard]] NomotoFit solve(const IdentifySettings& s) const noexcept {
    NomotoFit f;
    f.samples = n_;
    f.rudder_min_rad = n_ > 0 ? d_min_ : 0.0;
    f.rudder_max_rad = n_ > 0 ? d_max_ : 0.0;
    f.rate_std_radps = n_ > 1 ? std::sqrt(r_m2_ / static_cast<double>(n_ - 1)) : 0.0;
    if (!(s.period_s > 0.0) || !(s.min_rudder_span_rad >= 0.0) || !(s.max_condition > 1.0) ||
        !(s.max_residual_rms_degps > 0.0)) {
      f.status = IdentifyStatus::kBadSettings;
      return f;
    }
    if (n_ < s.min_samples || n_ < 4) {
      f.status = IdentifyStatus::kTooFewSamples;
      return f;
    }
    if (f.rudder_max_rad - f.rudder_min_rad < s.min_rudder_span_rad ||
        f.rate_std_radps < s.min_rate_std_radps) {
      f.status = IdentifyStatus::kNotExcited;
      return f;
    }
    const Eigen::Matrix3d R = R_.topLeftCorner<3, 3>();
    // Column norms of X are the column norms of R (Q is orthogonal).
    Eigen::Vector3d cn = R.colwise().norm().transpose();
    if (cn.minCoeff() <= 0.0) {
      f.status = IdentifyStatus::kNotExcited;
      return f;
    }
    const Eigen::Matrix3d Rs = R * cn.cwiseInverse().asDiagonal();
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(Rs);
    const Eigen::Vector3d& sv = svd.singularValues();
    f.condition = sv(2) > 0.0 ? sv(0) / sv(2) : std::numeric_limits<double>::infinity();
    if (!(f.condition <= s.max_condition)) {
      f.status = IdentifyStatus::kNotExcited;
      return f;
    }
    const Eigen::Vector3d theta_ls = R.triangularView<Eigen::Upper>().solve(R_.block<3, 1>(0, 3));
    f.a_ls = theta_ls(0);
    f.b_ls = theta_ls(1);
    f.c_ls = theta_ls(2);
    // IV: (Z'X) theta = Z'y, scaled by the column norms so the LU sees entries near 1.
    const Eigen::Matrix3d Dinv = cn.cwiseInverse().asDiagonal();
    const Eigen::Matrix3d M = Dinv * ZX_ * Dinv;
    const Eigen::FullPivLU<Eigen::Matrix3d> lu(M);
    if (!lu.isInvertible()) {
      f.status = IdentifyStatus::kNotExcited;
      return f;
    }
    const Eigen::Vector3d theta = Dinv * lu.solve(Dinv * Zy_);
    f.a = theta(0);
    f.b = theta(1);
    f.c = theta(2);
    const Eigen::Vector4d th1(theta(0), theta(1), theta(2), -1.0);
    const double rss = (R_.triangularView<Eigen::Upper>() * th1).squaredNorm();
    const double sigma2 = rss / static_cast<double>(n_ - 3);
    constexpr double kDegPerRad = 57.29577951308232;
    f.residual_rms_degps = std::sqrt(rss / static_cast<double>(n_)) * kDegPerRad;
    if (!(f.a > 0.0 && f.a < 1.0)) {
      f.status = IdentifyStatus::kUnstableFit;
      return f;
    }
    if (!(f.b > 0.0)) {
      f.status = IdentifyStatus::kGainNotPositive;
      return f;
    }
    const double h = s.period_s;
    const double la = std::log(f.a);
    f.K_per_s = f.b / (1.0 - f.a);
    f.T_s = -h / la;
    f.rudder_offset_rad = f.c / f.b;
    // IV covariance sigma^2 (Z'X)^-1 Z'Z (Z'X)^-T, through the scaled inverse.
    const Eigen::Matrix3d Minv = Dinv * lu.inverse() * Dinv;
    const Eigen::Matrix3d cov = sigma2 * Minv * ZZ_ * Minv.transpose();
    const Eigen::Vector3d gK(f.b / ((1.0 - f.a) * (1.0 - f.a)), 1.0 / (1.0 - f.a), 0.0);
    const Eigen::Vector3d gT(h / (f.a * la * la), 0.0, 0.0);
    const Eigen::Vector3d gD(0.0, -f.c / (f.b * f.b), 1.0 / f.b);
    f.K_std_per_s = std::sqrt(gK.dot(cov * gK));
    f.T_std_s = std::sqrt(gT.dot(cov * gT));
    f.rudder_offset_std_rad = std::sqrt(gD.dot(cov * gD));
    f.rel_std = std::fmax(f.K_std_per_s / f.K_per_s, f.T_std_s / f.T_s);
    f.status = f.residual_rms_degps > s.max_residual_rms_degps ? IdentifyStatus::kPoorFit
                                                               : IdentifyStatus::kOk;
    return f;
  }

 private:
  Eigen::Matrix4d R_;
  Eigen::Matrix3d ZX_, ZZ_;
  Eigen::Vector3d Zy_;
  int n_ = 0;
  int rejected_ = 0;
  double d_min_ = 0.0;
  double d_max_ = 0.0;
  double r_mean_ = 0.0;
  double r_m2_ = 0.0;
};

// K and T at another speed by Nomoto's similarity (K' = K L / U and T' = T U / L constant
// over speed for one hull): K ~ U, T ~ 1 / U. The controller itself does not scale K and T
// with speed (its speed table changes only the kinematics, w in A), so the board file
// wants the values at the speed the boat runs at; this gives them for another speed from
// one trial. Cost O(1); returns false (outputs untouched) unless both speeds are > 0.
[[nodiscard]] inline bool nomoto_at_speed(double K_per_s, double T_s, double measured_speed_mps,
                                          double target_speed_mps, double& K_out_per_s,
                                          double& T_out_s) noexcept {
  if (!(measured_speed_mps > 0.0) || !(target_speed_mps > 0.0)) return false;
  const double ratio = target_speed_mps / measured_speed_mps;
  K_out_per_s = K_per_s * ratio;
  T_out_s = T_s / ratio;
  return true;
}

}  // namespace usv::control
