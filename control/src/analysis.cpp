// Poles, zeros and closed-loop eigenvalues (see analysis.hpp).
#include "usv/control/analysis.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>

namespace usv::control {

const char* to_string(AnalysisStatus s) noexcept {
  switch (s) {
    case AnalysisStatus::kOk:
      return "ok";
    case AnalysisStatus::kModelInvalid:
      return "model parameters invalid";
    case AnalysisStatus::kNotConfigured:
      return "MPC not configured";
    case AnalysisStatus::kUnstable:
      return "closed loop not stable";
    case AnalysisStatus::kEigenFailed:
      return "eigenvalue computation failed";
    case AnalysisStatus::kZeroOutput:
      return "output row gives a zero transfer function";
  }
  return "unknown";
}

namespace {
// Every eigenvalue problem here is at most 4 x 4, and all of them go through this one
// type: each Eigen::EigenSolver instantiation costs more compile time than the rest of
// control/ together (three of them made this the slowest file of every build).
using SmallMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 4, 4>;

// The eigenvalues of M (n x n, n <= 4) in out[0..n); false when the QR iteration fails.
bool small_eigenvalues(const SmallMat& M, std::complex<double>* out) noexcept {
  Eigen::EigenSolver<SmallMat> es(M, false);
  if (es.info() != Eigen::Success) return false;
  for (Eigen::Index i = 0; i < M.rows(); ++i) out[i] = es.eigenvalues()(i);
  return true;
}

// Roots of a polynomial (highest degree first, leading coefficient non-zero) of degree
// <= 4 as the eigenvalues of its companion matrix.
bool poly_roots(const double* c, int degree, std::complex<double>* roots) noexcept {
  if (degree <= 0) return true;
  SmallMat M = SmallMat::Zero(degree, degree);
  for (int i = 0; i < degree; ++i) M(0, i) = -c[i + 1] / c[0];
  for (int i = 1; i < degree; ++i) M(i, i - 1) = 1.0;
  return small_eigenvalues(M, roots);
}
}  // namespace

AnalysisStatus poles_zeros(const ModelParams& params, const Row4& C, PolesZeros& out) noexcept {
  ContinuousModel cm;
  if (continuous_model(params, cm) != ModelStatus::kOk) return AnalysisStatus::kModelInvalid;
  const Eigen::Matrix4d A = cm.A.cast<double>();
  const Eigen::Vector4d B = cm.B.cast<double>();
  const Eigen::RowVector4d& c = C.cast<double>();  // C itself in double, a copy in float
  // Faddeev-LeVerrier: det(sI - A) = sum den[k] s^(4-k), adj(sI - A) = sum M_k s^(4-k).
  PolesZeros r;
  r.den_coeffs[0] = 1.0;
  Eigen::Matrix4d Mk = Eigen::Matrix4d::Zero();
  double num[kNx] = {};
  for (int k = 1; k <= kNx; ++k) {
    const Eigen::Matrix4d next = A * Mk + r.den_coeffs[k - 1] * Eigen::Matrix4d::Identity();
    Mk = next;
    num[k - 1] = c * Mk * B;  // coefficient of s^(4-k)
    r.den_coeffs[k] = -(A * Mk).trace() / static_cast<double>(k);
  }
  double nmax = 0.0;
  for (double v : num) nmax = std::max(nmax, std::abs(v));
  if (nmax == 0.0) return AnalysisStatus::kZeroOutput;
  int lead = 0;
  while (lead < kNx && std::abs(num[lead]) <= 1e-12 * nmax) ++lead;
  // Zeros at the origin (trailing zero coefficients) cancel the integrators of the
  // unreduced det(sI - A) = s^3 (s + 1/T): e.g. C = [1 1 1 0] does not see U_sum, so its
  // minimal transfer function is K/(Ts+1) (s^2 + s + w)/s^2, not .../s^3 with a zero at 0.
  int trail = kNx - 1;
  int at_origin = 0;
  while (trail > lead && std::abs(num[trail]) <= 1e-12 * nmax) {
    --trail;
    ++at_origin;
  }
  // A is lower triangular (model.hpp), so its eigenvalues are its diagonal, exactly:
  // -1/T and three integrators.
  int n_origin_poles = 0;
  for (int i = 0; i < kNx; ++i)
    if (A(i, i) == 0.0) ++n_origin_poles;
  const int cancel = std::min(at_origin, n_origin_poles);
  const int degree = trail - lead;
  for (int i = 0; i <= degree; ++i) r.num_coeffs[i] = num[lead + i];
  r.gain = r.num_coeffs[0];
  r.num_zeros = degree + (at_origin - cancel);
  if (!poly_roots(r.num_coeffs, degree, r.zeros)) return AnalysisStatus::kEigenFailed;
  for (int i = degree; i < r.num_zeros; ++i) r.zeros[i] = 0.0;
  int np = 0, skipped = 0;
  for (int i = 0; i < kNx; ++i) {
    if (A(i, i) == 0.0 && skipped < cancel) {
      ++skipped;
      continue;
    }
    r.poles[np++] = A(i, i);
  }
  r.num_poles = np;
  r.cancelled = cancel;
  out = r;
  return AnalysisStatus::kOk;
}

AnalysisStatus closed_loop_eigenvalues(const DiscreteModel& m, const Row4& Kx,
                                       std::complex<double> (&eig)[kNx]) noexcept {
  const Eigen::Matrix4d Acl = m.A.cast<double>() - m.B.cast<double>() * Kx.cast<double>();
  if (!Acl.allFinite()) return AnalysisStatus::kEigenFailed;
  if (!small_eigenvalues(SmallMat(Acl), eig)) return AnalysisStatus::kEigenFailed;
  return AnalysisStatus::kOk;
}

AnalysisStatus check_closed_loop_stable(const DiscreteModel& m, const Row4& Kx,
                                        OutputSelection selection, ClosedLoopReport& report,
                                        double max_radius) noexcept {
  report = ClosedLoopReport{};
  report.max_radius = max_radius;
  if (closed_loop_eigenvalues(m, Kx, report.eigenvalues) != AnalysisStatus::kOk) {
    report.reason = "closed-loop eigenvalues could not be computed (non-finite gain?)";
    return AnalysisStatus::kEigenFailed;
  }
  // With the paper's outputs U_sum is neither observed nor fed back (Kx(3) = 0, column 4
  // of Ad is e4): its eigenvalue 1 belongs to an integrator nothing reads, so only the
  // (r, psi_bar, e) block is checked.
  const bool exclude =
      selection == OutputSelection::kPaperRUpsiE && std::abs(static_cast<double>(Kx(3))) <= 1e-12 &&
      std::abs(static_cast<double>(m.A(0, 3))) + std::abs(static_cast<double>(m.A(1, 3))) +
              std::abs(static_cast<double>(m.A(2, 3))) ==
          0.0;
  double rho = 0.0;
  if (exclude) {
    report.risk_mode_excluded = true;
    const Eigen::Matrix3d Acl =
        (m.A.cast<double>() - m.B.cast<double>() * Kx.cast<double>()).topLeftCorner<3, 3>();
    std::complex<double> eig3[3];
    if (!small_eigenvalues(SmallMat(Acl), eig3)) {
      report.reason = "closed-loop eigenvalues could not be computed";
      return AnalysisStatus::kEigenFailed;
    }
    for (const auto& e : eig3) rho = std::max(rho, std::abs(e));
  } else {
    for (const auto& e : report.eigenvalues) rho = std::max(rho, std::abs(e));
  }
  report.spectral_radius = rho;
  if (!(rho < max_radius)) {
    report.reason = exclude
                        ? "unconstrained closed loop unstable: an (r, psi_bar, e) mode is on or "
                          "outside the allowed radius; raise R or lower the output weights"
                        : "unconstrained closed loop unstable: a mode is on or outside the "
                          "allowed radius (xi = 0 leaves the risk state marginal; otherwise "
                          "raise R or lower the output weights)";
    return AnalysisStatus::kUnstable;
  }
  report.reason = "stable";
  return AnalysisStatus::kOk;
}

}  // namespace usv::control
