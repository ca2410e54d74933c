#pragma once
// The reference method: plain Hildreth coordinate ascent on the dual (the paper's [40]),
// selectable (SolverMethod::kHildreth) and slow; kept to compare against.
// (Included by usv/control/mpc.hpp; do not include directly.)

namespace usv::control {

template <int Np, int Nc>
bool MpcWorkspace<Np, Nc>::solve_hildreth(const VecNc& u_unc, VecNc& x, int& iterations) noexcept {
  const int m = num_constraints();
  const Scalar tol = kScalarIsFloat ? Scalar(1e-7) : Scalar(1e-14);
  VecM w0 = VecM::Zero();
  for (int j = 0; j < m; ++j) w0(j) = cb(j) - cdot(j, u_unc);
  lambda_.setZero();
  if (warm_ok_) lambda_ = prev_lambda_;
  for (int j = m; j < kM; ++j) lambda_(j) = Scalar(0);
  bool converged = false;
  iterations = 0;
  for (int sweep = 0; sweep < c_->settings_.hildreth_max_sweeps; ++sweep) {
    ++iterations;
    Scalar max_change = Scalar(0), max_l = Scalar(0);
    for (int i = 0; i < m; ++i) {
      Scalar pl = Scalar(0);
      for (int j = 0; j < m; ++j) pl += c_->dual_entry(i, j) * lambda_(j);
      const Scalar wi = lambda_(i) + (w0(i) - pl) / c_->dual_entry(i, i);
      const Scalar nl = std::max(Scalar(0), wi);
      max_change = std::max(max_change, std::abs(nl - lambda_(i)));
      lambda_(i) = nl;
      max_l = std::max(max_l, nl);
    }
    if (max_change <= tol * (Scalar(1) + max_l)) {
      converged = true;
      break;
    }
  }
  VecNc nl = VecNc::Zero();
  for (int j = 0; j < m; ++j)
    if (lambda_(j) != Scalar(0)) caxpy(j, lambda_(j), nl);
  x = u_unc;
  x.noalias() += c_->Hinv_ * nl;
  return converged;
}

}  // namespace usv::control
