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
// chol_rows and chol_solve_rows for a size N known at compile time, fully unrolled:
// the same multiply-adds, each dot product summed in one chain instead of four partial
// sums (so the rounding differs in the last bits, well inside every test's tolerance;
// the change counts on the bench sets are identical). At the primal methods' sizes (the
// block iterations' at most Nc/2, the chain method's one row per free chain, mostly under
// 6) the loop control of the general kernels costs more than the multiply-adds
// (docs/control.md, "Small factors"). Cost N^3/6 + N^2 multiply-adds; false if a pivot is
// not positive.
template <int N, int Ld>
inline bool chol_fixed(Scalar* L, Scalar* dinv) noexcept {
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
  return true;
}
template <int N, int Ld>
inline bool solve_fixed(const Scalar* L, const Scalar* dinv, Scalar* b) noexcept {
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
inline bool chol_table(int m, Scalar* L, Scalar* dinv,
                       std::index_sequence<I...> /*sizes*/) noexcept {
  using Fn = bool (*)(Scalar*, Scalar*) noexcept;
  static constexpr Fn kTable[] = {&chol_fixed<static_cast<int>(I) + 1, Ld>...};
  return kTable[m - 1](L, dinv);
}
template <int Ld, std::size_t... I>
inline bool solve_table(int m, const Scalar* L, const Scalar* dinv, Scalar* b,
                        std::index_sequence<I...> /*sizes*/) noexcept {
  using Fn = bool (*)(const Scalar*, const Scalar*, Scalar*) noexcept;
  static constexpr Fn kTable[] = {&solve_fixed<static_cast<int>(I) + 1, Ld>...};
  return kTable[m - 1](L, dinv, b);
}
// Largest size with an unrolled kernel: covers the block iterations at Nc = 20 (at most
// 10) and nearly every chain system. The kernels take code: 22.6 kB for the sizes of row
// stride 10, 40.5 kB for those of 20 (x86-64, -O3), of which one solve touches a few.
// Float builds, whose kAuto does not use the primal methods, keep the loops only.
constexpr int kUnrolledMax = kScalarIsFloat ? 0 : 12;
// Factors the m x m matrix in L (lower triangle, row stride Ld, as chol_rows): the
// unrolled kernel for m <= kUnrolledMax, else chol_rows. Cost m^3/6 multiply-adds; false
// if not positive definite.
template <int Ld>
inline bool chol_factor(Scalar* L, int m, Scalar* dinv) noexcept {
  constexpr int kTop = kUnrolledMax < Ld ? kUnrolledMax : Ld;
  if (m <= 0) return true;
  if constexpr (kTop > 0) {
    if (m <= kTop)
      return chol_table<Ld>(m, L, dinv, std::make_index_sequence<static_cast<std::size_t>(kTop)>{});
  }
  return chol_rows(L, Ld, m, dinv);
}
// Solves L L' y = b in place for a factor from chol_factor (so one factor can serve more
// than one right-hand side). Cost m^2 multiply-adds.
template <int Ld>
inline void chol_solve(const Scalar* L, int m, const Scalar* dinv, Scalar* b) noexcept {
  constexpr int kTop = kUnrolledMax < Ld ? kUnrolledMax : Ld;
  if (m <= 0) return;
  if constexpr (kTop > 0) {
    if (m <= kTop) {
      (void)solve_table<Ld>(m, L, dinv, b,
                            std::make_index_sequence<static_cast<std::size_t>(kTop)>{});
      return;
    }
  }
  chol_solve_rows(L, Ld, m, dinv, b);
}
// chol_factor then chol_solve. Cost m^3/6 + m^2 multiply-adds; false if not positive
// definite.
template <int Ld>
inline bool chol_and_solve(Scalar* L, int m, Scalar* dinv, Scalar* b) noexcept {
  if (!chol_factor<Ld>(L, m, dinv)) return false;
  chol_solve<Ld>(L, m, dinv, b);
  return true;
}
// y = A x for a fixed-size column-major A, inline: the columns scaled and added in order
// with Eigen's own packet multiply-add, so each y_i = ((A_i0 x_0 + A_i1 x_1) + A_i2 x_2)
// + ..., which is the order and rounding of Eigen's kernels for these products (its
// general matrix-vector kernel, from a zero sum, where rows + cols + 1 >= 20; its
// coefficient-wise product, from the first term, below): the same bits. Eigen's general
// kernel is an out-of-line call with run-time sizes and tail loops, which at these sizes
// (at most 20 rows) costs about as much as the multiply-adds; here the sums stay in
// registers. Cost rows x cols multiply-adds.
template <typename MatA, typename VecX, typename VecY>
inline void matvec(const MatA& A, const VecX& x, VecY& y) noexcept {
  using Packet = typename Eigen::internal::packet_traits<Scalar>::type;
  constexpr int kRows = MatA::RowsAtCompileTime;
  constexpr int kCols = MatA::ColsAtCompileTime;
  static_assert(kRows > 0 && kCols > 0, "fixed sizes only");
  static_assert(!(MatA::Flags & Eigen::RowMajorBit), "column-major only");
  constexpr int kP = Eigen::internal::packet_traits<Scalar>::size;
  constexpr int kFull = kRows / kP;
  constexpr int kTail = kRows - kFull * kP;
  const Scalar* a = A.data();
  const Eigen::Index ld = A.outerStride();
  Packet acc[static_cast<std::size_t>(kFull > 0 ? kFull : 1)];
  Scalar tail[static_cast<std::size_t>(kTail > 0 ? kTail : 1)];
  int j = 0;
  if constexpr (kRows + kCols + 1 < 20) {
    const Packet x0 = Eigen::internal::pset1<Packet>(x(0));
#pragma GCC unroll 16
    for (int p = 0; p < kFull; ++p)
      acc[p] = Eigen::internal::pmul(Eigen::internal::ploadu<Packet>(a + p * kP), x0);
    for (int t = 0; t < kTail; ++t) tail[t] = a[kFull * kP + t] * x(0);
    j = 1;
  } else {
#pragma GCC unroll 16
    for (int p = 0; p < kFull; ++p) acc[p] = Eigen::internal::pset1<Packet>(Scalar(0));
    for (int t = 0; t < kTail; ++t) tail[t] = Scalar(0);
  }
  for (; j < kCols; ++j) {
    const Scalar* col = a + j * ld;
    const Packet xj = Eigen::internal::pset1<Packet>(x(j));
#pragma GCC unroll 16
    for (int p = 0; p < kFull; ++p)
      acc[p] = Eigen::internal::pmadd(Eigen::internal::ploadu<Packet>(col + p * kP), xj, acc[p]);
    for (int t = 0; t < kTail; ++t) tail[t] += col[kFull * kP + t] * x(j);
  }
#pragma GCC unroll 16
  for (int p = 0; p < kFull; ++p) Eigen::internal::pstoreu(y.data() + p * kP, acc[p]);
  for (int t = 0; t < kTail; ++t) y(kFull * kP + t) = tail[t];
}
// True if every entry is finite. x * 0 is 0 for a finite x and NaN for an infinite or NaN
// one, so the sum is NaN exactly when an entry is not finite: one vectorised pass instead
// of a test and a branch per entry (the risk sequence has Np entries). Cost O(size).
template <typename Derived>
inline bool all_finite(const Eigen::MatrixBase<Derived>& m) noexcept {
  return !std::isnan((m.derived().array() * Scalar(0)).sum());
}
}  // namespace detail

}  // namespace usv::control
