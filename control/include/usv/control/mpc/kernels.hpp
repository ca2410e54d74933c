#pragma once
// Small dense kernels of the MPC's solvers: the blocked dot product, the row-major
// Cholesky factorisation and solve, and their unrolled fixed-size forms.
// Free functions on raw arrays, no state; included by the solver files.
#include <cmath>
#include <cstddef>
#include <utility>

#include "usv/control/scalar.hpp"

namespace usv::control {

namespace detail {
// Dot product with four partial sums: breaks the add latency chain of the triangular
// solves (the order of the sums changes rounding only).
inline Scalar dot_n(const Scalar* a, const Scalar* b, int n) noexcept {
  Scalar s0 = Scalar(0), s1 = Scalar(0), s2 = Scalar(0), s3 = Scalar(0);
  int k = 0;
  for (; k + 4 <= n; k += 4) {
    s0 += a[k] * b[k];
    s1 += a[k + 1] * b[k + 1];
    s2 += a[k + 2] * b[k + 2];
    s3 += a[k + 3] * b[k + 3];
  }
  for (; k < n; ++k) s0 += a[k] * b[k];
  return (s0 + s1) + (s2 + s3);
}
// Small dense Cholesky for the primal methods: the m x m matrix's lower triangle is stored
// row-major in L with row stride ld (entry (i, j) at L[i * ld + j], j <= i) and is
// overwritten by the factor; dinv gets the reciprocal pivots (multiplications replace the
// divisions, whose latency, not the flops, bounds a factorisation this small). Cost
// m^3/6 multiply-adds. False if a pivot is not positive (not positive definite).
inline bool chol_rows(Scalar* L, int ld, int m, Scalar* dinv) noexcept {
  for (int i = 0; i < m; ++i) {
    Scalar* li = L + i * ld;
    for (int j = 0; j < i; ++j) li[j] = (li[j] - dot_n(li, L + j * ld, j)) * dinv[j];
    const Scalar s = li[i] - dot_n(li, li, i);
    if (!(s > Scalar(0))) return false;
    dinv[i] = Scalar(1) / std::sqrt(s);
  }
  return true;
}
// Solves L L' y = b in place for a factor from chol_rows. Both substitutions read L along
// rows (the backward one as column updates), so the loads are contiguous. Cost m^2.
inline void chol_solve_rows(const Scalar* L, int ld, int m, const Scalar* dinv,
                            Scalar* b) noexcept {
  for (int i = 0; i < m; ++i) b[i] = (b[i] - dot_n(L + i * ld, b, i)) * dinv[i];
  for (int i = m - 1; i >= 0; --i) {
    const Scalar bi = b[i] * dinv[i];
    b[i] = bi;
    const Scalar* li = L + i * ld;
    for (int j = 0; j < i; ++j) b[j] -= li[j] * bi;
  }
}
// chol_rows then chol_solve_rows for a size N known at compile time, fully unrolled:
// the same multiply-adds, each dot product summed in one chain instead of four partial
// sums (so the rounding differs in the last bits, well inside every test's tolerance;
// the change counts on the bench sets are identical). At the primal methods' sizes (the
// block iterations' at most Nc/2, the chain method's one row per free chain, mostly under
// 6) the loop control of the general kernels costs more than the multiply-adds
// (docs/control.md, "Small factors"). Cost N^3/6 + N^2 multiply-adds; false if a pivot is
// not positive.
template <int N, int Ld>
inline bool chol_solve_fixed(Scalar* L, Scalar* dinv, Scalar* b) noexcept {
#pragma GCC unroll 16
  for (int i = 0; i < N; ++i) {
    Scalar* li = L + i * Ld;
#pragma GCC unroll 16
    for (int j = 0; j < i; ++j) {
      const Scalar* lj = L + j * Ld;
      Scalar s = li[j];
#pragma GCC unroll 16
      for (int c = 0; c < j; ++c) s -= li[c] * lj[c];
      li[j] = s * dinv[j];
    }
    Scalar s = li[i];
#pragma GCC unroll 16
    for (int c = 0; c < i; ++c) s -= li[c] * li[c];
    if (!(s > Scalar(0))) return false;
    dinv[i] = Scalar(1) / std::sqrt(s);
  }
#pragma GCC unroll 16
  for (int i = 0; i < N; ++i) {
    const Scalar* li = L + i * Ld;
    Scalar s = b[i];
#pragma GCC unroll 16
    for (int c = 0; c < i; ++c) s -= li[c] * b[c];
    b[i] = s * dinv[i];
  }
#pragma GCC unroll 16
  for (int i = N - 1; i >= 0; --i) {
    const Scalar bi = b[i] * dinv[i];
    b[i] = bi;
    const Scalar* li = L + i * Ld;
#pragma GCC unroll 16
    for (int j = 0; j < i; ++j) b[j] -= li[j] * bi;
  }
  return true;
}
template <int Ld, std::size_t... I>
inline bool chol_solve_table(int m, Scalar* L, Scalar* dinv, Scalar* b,
                             std::index_sequence<I...> /*sizes*/) noexcept {
  using Fn = bool (*)(Scalar*, Scalar*, Scalar*) noexcept;
  static constexpr Fn kTable[] = {&chol_solve_fixed<static_cast<int>(I) + 1, Ld>...};
  return kTable[m - 1](L, dinv, b);
}
// Largest size with an unrolled kernel: covers the block iterations at Nc = 20 (at most
// 10) and nearly every chain system. The kernels take code: 22.6 kB for the sizes of row
// stride 10, 40.5 kB for those of 20 (x86-64, -O3), of which one solve touches a few.
// Float builds, whose kAuto does not use the primal methods, keep the loops only.
constexpr int kUnrolledMax = kScalarIsFloat ? 0 : 12;
// Factors the m x m matrix in L (lower triangle, row stride Ld, as chol_rows) and solves
// L L' y = b in place: the unrolled kernel for m <= kUnrolledMax, else chol_rows and
// chol_solve_rows. Cost m^3/6 + m^2 multiply-adds; false if not positive definite.
template <int Ld>
inline bool chol_and_solve(Scalar* L, int m, Scalar* dinv, Scalar* b) noexcept {
  constexpr int kTop = kUnrolledMax < Ld ? kUnrolledMax : Ld;
  if (m <= 0) return true;
  if constexpr (kTop > 0) {
    if (m <= kTop)
      return chol_solve_table<Ld>(m, L, dinv, b,
                                  std::make_index_sequence<static_cast<std::size_t>(kTop)>{});
  }
  if (!chol_rows(L, Ld, m, dinv)) return false;
  chol_solve_rows(L, Ld, m, dinv, b);
  return true;
}
template <typename Derived>
inline bool all_finite(const Eigen::MatrixBase<Derived>& m) noexcept {
  for (Eigen::Index i = 0; i < m.size(); ++i)
    if (!std::isfinite(m.derived().coeff(i))) return false;
  return true;
}
}  // namespace detail

}  // namespace usv::control
