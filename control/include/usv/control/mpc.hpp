#pragma once
// Risk-augmented MPC (paper eqs. 15-26, corrected as in docs/control.md).
//
// Prediction over Np steps, Nc free moves (the last one held to the end of the horizon):
//   Y = F x0 + Phi U + T P + g d           (Y: outputs y(1..Np), 3 per step)
//   J = Y' Q Y + U' R U (+ P' H P, constant: P is not a decision variable)
//     = 1/2 U' Hs U + f' U + const,  Hs = 2 (Phi' Q Phi + R I),  f = 2 Phi' Q (F x0 + T P + g d)
// subject to, for every move k = 0..Nc-1,
//   -umax <= u_k <= umax                                  (rudder amplitude)
//   -rate Ts <= u_k - u_(k-1) <= rate Ts, u_(-1) = u_prev  (rudder rate; optional)
//
// The QP is solved exactly by one of two active-set methods on the same KKT system, both
// with every speed-dependent matrix precomputed: a primal active set on chains of
// rate-linked moves (the working set's null space is one indicator vector per free chain,
// so a mostly saturated plan leaves a tiny reduced problem), and Goldfarb-Idnani's dual
// active set (multipliers >= 0, the paper's eqs. 24-26) from the unconstrained optimum.
// kAuto picks per solve; both are finite, capped, certified, warm-started from the
// previous tick. Plain Hildreth (the paper's reference [40]) is kept as a selectable
// reference method. Everything that does not change between ticks is computed in
// configure(). solve(), predict() and explicit_control() never allocate.
//
// The state is split by lifetime (as TinyMPC splits settings / cache / workspace /
// solution), so a table of gains for many speeds stores only what a solve reads:
//   MpcCache<Np, Nc>       per configuration (per speed): the model, the Hessian, its
//                          inverse and factor, the linear-term maps, the explicit gain and
//                          the dual matrix. Read-only after configure(); what solve() reads.
//   MpcPrediction<Np, Nc>  the prediction matrices F, Phi, T, g and Q and the explicit gain
//                          row: filled by configure(), read by nothing on the tick's path
//                          (cost(), tests and usv-mpc). One per builder, not per speed.
//   MpcWorkspace<Np, Nc>   one solve's scratch (factors, active set) and the warm-start
//                          memory of the previous solve: one per controller.
//   Mpc<Np, Nc>            one of each: a controller at one speed (tests, benches, usv-mpc).
// TrackController keeps one MpcCache per speed of its table, one MpcWorkspace and one
// MpcPrediction (the builder's scratch).
//
// Storage (scalars, m = 4 Nc - 2 bounds): MpcCache O(m^2 / 4 + Nc (Np + m)), about 14 KB for
// <60,10> in double; MpcPrediction O(3 Np (Nc + 8)), about 25 KB; MpcWorkspace O(Nc^2 + m),
// about 4 KB. Keep them static or as members, not on small stacks.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <utility>

#include "usv/control/model.hpp"
#include "usv/control/mpc/kernels.hpp"
#include "usv/control/mpc_types.hpp"
#include "usv/control/scalar.hpp"

namespace usv::control {

template <int Np, int Nc>
class MpcCache;
template <int Np, int Nc>
class MpcPrediction;
template <int Np, int Nc>
class MpcWorkspace;
template <int Np, int Nc>
class Mpc;

namespace detail {
// Sizes and matrix types shared by the parts of the MPC (no storage).
template <int Np, int Nc>
struct MpcTypes {
  static_assert(Nc >= 1 && Np >= 1, "horizons must be positive");
  static_assert(Nc <= Np, "the control horizon cannot exceed the prediction horizon");

  static constexpr int kNp = Np;
  static constexpr int kNc = Nc;
  static constexpr int kNY = kNy * Np;
  static constexpr int kM = mpc_num_constraints(Nc);
  static constexpr std::size_t kNcU = static_cast<std::size_t>(Nc);
  static constexpr std::size_t kMU = static_cast<std::size_t>(kM);

  using VecNc = Eigen::Matrix<Scalar, Nc, 1>;
  using VecNp = Eigen::Matrix<Scalar, Np, 1>;
  using MatNc = Eigen::Matrix<Scalar, Nc, Nc>;
  using MatF = Eigen::Matrix<Scalar, kNY, kNx>;
  using MatPhi = Eigen::Matrix<Scalar, kNY, Nc>;
  using VecNY = Eigen::Matrix<Scalar, kNY, 1>;
  using RowNY = Eigen::Matrix<Scalar, 1, kNY>;
  using RowNp = Eigen::Matrix<Scalar, 1, Np>;
  using MatSp = Eigen::Matrix<Scalar, Nc, Np>;
  using MatSx = Eigen::Matrix<Scalar, Nc, kNx>;
  using MatM = Eigen::Matrix<Scalar, kM, kM>;
  using VecM = Eigen::Matrix<Scalar, kM, 1>;
  using StatePred = Eigen::Matrix<Scalar, kNx, Np>;
  using Markov = Eigen::Matrix<Scalar, kNy, Np>;
  using OutputMatrix = Eigen::Matrix<Scalar, kNy, kNx>;

  // Constraint j (see MpcSolution::multipliers for the order) applied to v: n_j' v, and
  // v += a n_j. Cost O(1). The one definition of the constraint rows: configure() calls
  // these, the workspace's cdot/caxpy forward to them (inlined alike, so the solvers'
  // instruction counts are unchanged).
  static Scalar constraint_dot(int j, const VecNc& v) noexcept {
    if (j < 2 * Nc) {
      const int k = j >> 1;
      return (j & 1) ? -v(k) : v(k);
    }
    const int k = ((j - 2 * Nc) >> 1) + 1;
    const Scalar dv = v(k) - v(k - 1);
    return (j & 1) ? -dv : dv;
  }
  static void constraint_axpy(int j, Scalar a, VecNc& v) noexcept {
    if (j < 2 * Nc) {
      const int k = j >> 1;
      v(k) += (j & 1) ? -a : a;
      return;
    }
    const int k = ((j - 2 * Nc) >> 1) + 1;
    const Scalar s = (j & 1) ? -a : a;
    v(k) += s;
    v(k - 1) -= s;
  }
};

}  // namespace detail

// The prediction matrices of one configuration: Y = F x0 + Phi U + T P + g d, the output
// weights Q and the explicit gain row. configure() fills them on the way to the cache;
// nothing on the tick's path reads them, so a table of caches shares one of these (the
// builder's scratch) and the tests and usv-mpc read them from an Mpc. Default: zeros.
template <int Np, int Nc>
class MpcPrediction : public detail::MpcTypes<Np, Nc> {
  using Base = detail::MpcTypes<Np, Nc>;

 public:
  using Base::kNY;
  using typename Base::Markov;
  using typename Base::MatF;
  using typename Base::MatPhi;
  using typename Base::RowNY;
  using typename Base::VecNc;
  using typename Base::VecNY;

  [[nodiscard]] const MatF& F() const noexcept { return F_; }
  [[nodiscard]] const MatPhi& Phi() const noexcept { return Phi_; }
  // T is block Toeplitz (3 Np x Np); stored as its Markov parameters C Ad^m Dd.
  [[nodiscard]] const Markov& T_markov() const noexcept { return cd_; }
  [[nodiscard]] Scalar T_entry(int row, int col) const noexcept {
    const int i = row / kNy;  // output step i+1
    return (col <= i) ? cd_(row % kNy, i - col) : Scalar(0);
  }
  // Writes T into any Eigen matrix of size 3 Np x Np (e.g. a MatrixXd in tests).
  template <typename Derived>
  void fill_T(Eigen::MatrixBase<Derived>& out) const noexcept {
    for (int r = 0; r < kNY; ++r)
      for (int c = 0; c < Np; ++c) out(r, c) = T_entry(r, c);
  }
  [[nodiscard]] const VecNY& drift_column() const noexcept { return g_; }
  [[nodiscard]] const VecNY& q_diagonal() const noexcept { return qdiag_; }
  // First row of (Phi'Q Phi + R)^-1 Phi'Q: u0 = -gain_row (F x0 + T P + g d).
  [[nodiscard]] const RowNY& gain_row() const noexcept { return gain_row_; }
  // Cost J (without the constant P'HP term) of moves U for an input. Cost O(Np (Nc + 4)).
  [[nodiscard]] Scalar cost(const MpcInput<Np>& in, const VecNc& U) const noexcept;

 private:
  friend class MpcCache<Np, Nc>;  // configure() fills them

  MatF F_ = MatF::Zero();
  MatPhi Phi_ = MatPhi::Zero();
  Markov cd_ = Markov::Zero();  // C Ad^m D_risk, m = 0..Np-1
  VecNY g_ = VecNY::Zero();
  VecNY qdiag_ = VecNY::Zero();
  RowNY gain_row_ = RowNY::Zero();
  Scalar r_weight_ = Scalar(0);  // MpcWeights::R, for cost()
};

// Everything solve(), predict() and explicit_control() read for one configuration (one
// speed): read-only after configure(), so any number of workspaces may solve with it.
template <int Np, int Nc>
class MpcCache : public detail::MpcTypes<Np, Nc> {
  using Base = detail::MpcTypes<Np, Nc>;

 public:
  using Base::kM;
  using Base::kNY;
  using typename Base::Markov;
  using typename Base::MatM;
  using typename Base::MatNc;
  using typename Base::MatSp;
  using typename Base::MatSx;
  using typename Base::OutputMatrix;
  using typename Base::RowNp;
  using typename Base::StatePred;
  using typename Base::VecNc;
  using typename Base::VecNp;
  using typename Base::VecNY;

  MpcCache() noexcept = default;

  // Precomputes the discrete model, the Hessian Hs, its Cholesky factor and inverse, the
  // linear-term maps, the explicit gain and the Hildreth dual matrix into this cache, and
  // F, Phi, T (as its Markov parameters), g, Q and the explicit gain row into `report`
  // (which only a caller reading them needs to keep). Cost: O(Np^2 Nc + Np Nc^2 + Nc^3 +
  // (4 Nc)^2 Nc) flops, e.g. ~0.3 Mflop for <80,10> (well under a millisecond); no heap.
  // On failure the previous configuration (if any) is kept, the status says why and
  // `report` may hold part of the refused configuration.
  [[nodiscard]] MpcStatus configure(const ModelParams& params, const MpcWeights& weights,
                                    const MpcLimits& limits, OutputSelection selection,
                                    const MpcSettings& settings,
                                    MpcPrediction<Np, Nc>& report) noexcept;

  // The unconstrained first move (eq. 20, first row): one dot product of length Np + 5.
  // Not clamped. Returns 0 when not configured; NaN in gives NaN out.
  [[nodiscard]] Scalar explicit_control(const MpcInput<Np>& in) const noexcept;

  // States x(1..Np) of the discrete model for moves U (held after Nc), risk and drift.
  // Cost: O(16 Np). No failure modes (garbage in, garbage out; zeros when not configured).
  void predict(const StateVec& x0, const VecNc& U, const VecNp& risk, Scalar drift_mps,
               StatePred& x_pred) const noexcept;

  // Linear term f and the unconstrained optimum for an input. Cost O(Nc (Np + Nc)); the
  // risk product (Nc x Np, the largest part at long horizons) is skipped when the risk
  // sequence is zero, as it is with no obstacle in range.
  void linear_term(const MpcInput<Np>& in, VecNc& f) const noexcept {
    detail::matvec(Sx_, in.x0, f);
    // Any nonzero (or NaN) entry: a sum of magnitudes is zero only if every one is (it
    // cannot round to zero), and one vectorised sum is cheaper than a test per entry.
    if (in.risk.cwiseAbs().sum() != Scalar(0)) {
      VecNc fp;
      detail::matvec(Sp_, in.risk, fp);
      f += fp;
    }
    f += Sd_ * in.drift_mps;
  }

  [[nodiscard]] bool configured() const noexcept { return configured_; }
  [[nodiscard]] Scalar configured_speed_mps() const noexcept { return params_.speed_mps; }
  [[nodiscard]] const ModelParams& model_params() const noexcept { return params_; }
  [[nodiscard]] ModelStatus model_status() const noexcept { return model_status_; }
  [[nodiscard]] const MpcWeights& weights() const noexcept { return weights_; }
  [[nodiscard]] const MpcLimits& limits() const noexcept { return limits_; }
  [[nodiscard]] const MpcSettings& settings() const noexcept { return settings_; }
  [[nodiscard]] OutputSelection output_selection() const noexcept { return selection_; }
  [[nodiscard]] int iteration_cap() const noexcept { return cap_; }

  [[nodiscard]] const DiscreteModel& discrete_model() const noexcept { return model_; }
  [[nodiscard]] const OutputMatrix& output_matrix() const noexcept { return C_; }
  [[nodiscard]] const MatNc& hessian() const noexcept { return H_; }
  [[nodiscard]] const MatNc& hessian_inverse() const noexcept { return Hinv_; }
  [[nodiscard]] const Row4& gain_x() const noexcept { return gain_x_; }
  [[nodiscard]] const RowNp& gain_risk() const noexcept { return gain_p_; }
  [[nodiscard]] Scalar gain_drift() const noexcept { return gain_d_; }
  // f = Sx x0 + Sp P + Sd d.
  [[nodiscard]] const MatSx& linear_x() const noexcept { return Sx_; }
  [[nodiscard]] const MatSp& linear_risk() const noexcept { return Sp_; }
  [[nodiscard]] const VecNc& linear_drift() const noexcept { return Sd_; }

 private:
  friend class MpcWorkspace<Np, Nc>;  // solve() reads the matrices directly

  bool configured_ = false;
  ModelParams params_{};
  ModelStatus model_status_ = ModelStatus::kOk;
  MpcWeights weights_{};
  MpcLimits limits_{};
  MpcSettings settings_{};
  OutputSelection selection_ = OutputSelection::kTrackOffset;
  int cap_ = kDefaultIterationCap(Nc);

  DiscreteModel model_{};
  OutputMatrix C_ = OutputMatrix::Zero();
  MatNc H_ = MatNc::Zero();
  MatNc Hinv_ = MatNc::Zero();
  MatNc J0_ = MatNc::Zero();  // L^-T, Hs = L L'
  Row4 gain_x_ = Row4::Zero();
  RowNp gain_p_ = RowNp::Zero();
  Scalar gain_d_ = Scalar(0);
  MatSx Sx_ = MatSx::Zero();
  MatSp Sp_ = MatSp::Zero();
  VecNc Sd_ = VecNc::Zero();
  // The dual matrix n_i' Hs^-1 n_j and the columns Hs^-1 n_j, stored for the even
  // constraints only: each odd one is the other side of the same bound (n_(2g+1) =
  // -n_(2g)), so its rows and columns are exact negations. A quarter of the dual matrix's
  // storage per speed, and the same bits as storing it whole.
  static constexpr int kHalfM = kM / 2;
  Eigen::Matrix<Scalar, kHalfM, kHalfM> P_half_ = Eigen::Matrix<Scalar, kHalfM, kHalfM>::Zero();
  Eigen::Matrix<Scalar, Nc, kHalfM> HN_half_ = Eigen::Matrix<Scalar, Nc, kHalfM>::Zero();
  // n_i' Hs^-1 n_j for any two constraints. Cost O(1).
  Scalar dual_entry(int i, int j) const noexcept {
    const Scalar v = P_half_(i >> 1, j >> 1);
    return ((i ^ j) & 1) ? -v : v;
  }
  // a Hs^-1 n_j is signed_for(j, a) times this column. Cost O(1).
  auto hn_column(int j) const noexcept { return HN_half_.col(j >> 1); }
  static Scalar signed_for(int j, Scalar a) noexcept { return (j & 1) ? -a : a; }
  // Column prefix sums of Hs (column j+1 = sum of columns 0..j): a chain's Hs Z column in
  // one subtraction.
  Eigen::Matrix<Scalar, Nc, Nc + 1> Hcum_ = Eigen::Matrix<Scalar, Nc, Nc + 1>::Zero();
  Scalar h_scale_ = Scalar(1);
};

// One solve's scratch (the active set, its factors and multipliers) and the warm-start
// memory (the previous solve's active set and plan): one per controller, whatever number
// of caches it solves with. The warm start is from the previous solve: after solving with
// another cache (another speed), or a mode change, call reset_warm_start() first (the
// solve stays exact either way; a stale start only costs changes). A solve whose state
// jumped since the previous one (kJumpHeadingRad, kJumpOffsetM) starts cold by itself.
template <int Np, int Nc>
class MpcWorkspace : public detail::MpcTypes<Np, Nc> {
  using Base = detail::MpcTypes<Np, Nc>;

 public:
  using Base::kM;
  using Base::kMU;
  using Base::kNcU;
  using typename Base::MatNc;
  using typename Base::VecM;
  using typename Base::VecNc;

  MpcWorkspace() noexcept = default;

  // Solves the constrained QP of `cache`. Cost: O(Nc (Np + Nc)) for the linear term,
  // O(Nc^2) for the start point, then per active-set change O(Nc^2 + m^3/6) (primal, m free
  // chains; a block iteration, amplitude bounds only, O(Nc^2 + min(m, Nc-m)^3/6)) or
  // O(q^2 + Nc q) (dual range-space form, q active bounds); at most max_iterations changes
  // in the chosen method and as many again in the QR rescue (kAuto). Never allocates.
  // Failure modes: see SolveStatus (kNotConfigured: `cache` never configured); u0_rad is
  // always finite and within both bounds. Not reentrant (the warm-start memory lives in
  // the workspace); `cache` is read only.
  [[nodiscard]] SolveStatus solve(const MpcCache<Np, Nc>& cache, const MpcInput<Np>& in,
                                  MpcSolution<Nc>& out) noexcept;

  // Forgets the warm-start active set (e.g. after a mode change or a change of cache).
  void reset_warm_start() noexcept {
    prev_q_ = 0;
    prev_u_valid_ = false;
  }

  // Solve counters; with an Mpc also its configure and speed events.
  [[nodiscard]] const MpcDiagnostics& diagnostics() const noexcept { return diag_; }

 private:
  friend class Mpc<Np, Nc>;  // counts its configure() and update_speed() events in diag_

  // --- constraints, j in [0, m): see MpcSolution::multipliers for the order ---
  Scalar cdot(int j, const VecNc& v) const noexcept { return Base::constraint_dot(j, v); }
  Scalar cb(int j) const noexcept {
    if (j < 2 * Nc) {
      const int k = j >> 1;
      if (k == 0) return (j & 1) ? -ub0_ : lb0_;
      return -umax_;
    }
    return -dmax_;
  }
  void caxpy(int j, Scalar a, VecNc& v) const noexcept { Base::constraint_axpy(j, a, v); }
  // d = J' n_j
  void jtn(int j, const MatNc& J, VecNc& d) const noexcept {
    if (j < 2 * Nc) {
      const int k = j >> 1;
      if (j & 1)
        d = -J.row(k).transpose();
      else
        d = J.row(k).transpose();
      return;
    }
    const int k = ((j - 2 * Nc) >> 1) + 1;
    if (j & 1)
      d = (J.row(k - 1) - J.row(k)).transpose();
    else
      d = (J.row(k) - J.row(k - 1)).transpose();
  }
  int num_constraints() const noexcept { return rate_on_ ? kM : 2 * Nc; }
  // Amplitude box of move k; the first move's also holds its rate bound around u_prev.
  Scalar amp_lo(int k) const noexcept { return k == 0 ? lb0_ : -umax_; }
  Scalar amp_hi(int k) const noexcept { return k == 0 ? ub0_ : umax_; }
  Scalar primal_violation(const VecNc& U) const noexcept;
  void make_feasible(VecNc& U) const noexcept;

  bool solve_dual_active_set(const VecNc& u_unc, VecNc& x, int& iterations, const int* guess,
                             int guess_count) noexcept;
  bool solve_dual_range(const VecNc& u_unc, VecNc& x, int& iterations, const int* guess,
                        int guess_count) noexcept;
  // Appends constraint p to the range-space factor (l = Lc^-1 P(A, p), delta its pivot^2).
  void range_append(int p, const Scalar* l, Scalar delta) noexcept;
  void range_drop(int i) noexcept;
  void range_forward(Scalar* v) const noexcept;
  void range_backward(Scalar* v) const noexcept;
  bool solve_hildreth(const VecNc& u_unc, VecNc& x, int& iterations) noexcept;
  void primal_start(const VecNc& target, VecNc& x) noexcept;
  // x_clamped: x and the working set already hold primal_start(u_unc).
  void primal_cold_start(const VecNc& f, const VecNc& u_unc, VecNc& x, const VecNc* shifted,
                         bool x_clamped) noexcept;
  bool primal_pick(const VecNc& f, const VecNc& u_unc, VecNc& x) noexcept;
  // Amplitude bounds only: block active-set iterations from the primal start. True: x is
  // optimal and active_, u_, q_ are set; false: x is feasible on the working set, for
  // solve_primal_chains to finish.
  bool primal_block(const VecNc& f, const VecNc& u_unc, VecNc& x, int& iterations,
                    int max_iterations) noexcept;
  bool solve_primal_chains(const VecNc& f, VecNc& x, int& iterations) noexcept;
  void add_constraint(int j, VecNc& d) noexcept;  // d = J' n_j on entry
  void drop_constraint(int l) noexcept;
  void shifted_guess(int& count, int* ids) const noexcept;

  const MpcCache<Np, Nc>* c_ = nullptr;  // the cache of the solve in progress
  MpcDiagnostics diag_{};

  // --- per-solve state ---
  bool rate_on_ = false;
  Scalar umax_ = Scalar(0), dmax_ = Scalar(0), lb0_ = Scalar(0), ub0_ = Scalar(0);
  MatNc J_ = MatNc::Zero();
  MatNc R_ = MatNc::Zero();
  // Range-space factor: P(A, A) = Lc Lc' for the active set (first q_ rows / columns).
  // Row-major: both triangular solves then walk contiguous rows.
  Eigen::Matrix<Scalar, Nc, Nc, (Nc > 1 ? Eigen::RowMajor : Eigen::ColMajor)> Lc_ =
      Eigen::Matrix<Scalar, Nc, Nc, (Nc > 1 ? Eigen::RowMajor : Eigen::ColMajor)>::Zero();
  int q_ = 0;
  int active_[kNcU] = {};
  Scalar u_[kNcU + 1] = {};
  VecM lambda_ = VecM::Zero();
  // primal chains: working set per move (-1 lower, +1 upper, 0 off), Hs Z and the reduced
  // Hessian Z' Hs Z by slot (one slot per free chain; kept across changes)
  std::int8_t amp_[kNcU] = {};
  std::int8_t rt_[kNcU] = {};
  MatNc HZ_ = MatNc::Zero();
  MatNc Hr_ = MatNc::Zero();
  // Hs x of the primal start point, when primal_cold_start computed it for the start's
  // cost (solve_primal_chains then starts its gradient from it instead of a product).
  VecNc hx_ = VecNc::Zero();
  bool hx_valid_ = false;
  // Hs x + f of the returned point, when the chain method ended on it with a fresh
  // gradient (the certificate then starts from it instead of the same product again).
  VecNc grad_ = VecNc::Zero();
  bool grad_valid_ = false;
  // --- warm-start memory (the previous solve's active set and plan) ---
  int prev_q_ = 0;
  int prev_active_[kNcU] = {};
  VecM prev_lambda_ = VecM::Zero();
  VecNc prev_U_ = VecNc::Zero();
  // The last solve's state, and whether this solve may start from the last one's plan
  // (warm start on, and the state has not jumped since: solve()).
  StateVec prev_x0_ = StateVec::Zero();
  bool warm_ok_ = false;
  // A jump: the heading error or the cross-track error moved further in one tick than a
  // boat does (at the 0.08 s tick about 1 deg at a 13.5 deg/s turn-rate limit, 0.4 m at
  // 5 m/s; sensor noise is a fraction of that). A tick far longer than 0.08 s could take a
  // fast boat past the offset threshold: it is then solved cold, which costs changes but
  // never exactness.
  static constexpr Scalar kJumpHeadingRad = Scalar(0.15);
  static constexpr Scalar kJumpOffsetM = Scalar(2);
  bool prev_u_valid_ = false;
};

// A controller at one speed: one cache (whose accessors it inherits), its prediction
// matrices and one workspace. For tests, benches, usv-mpc and single-speed use; a gain
// table (TrackController) keeps caches per speed and one workspace instead.
template <int Np, int Nc>
class Mpc : public MpcCache<Np, Nc> {
  using Cache = MpcCache<Np, Nc>;

 public:
  using typename Cache::Markov;
  using typename Cache::StatePred;
  using typename Cache::VecNc;
  using typename Cache::VecNp;
  using MatF = typename MpcPrediction<Np, Nc>::MatF;
  using MatPhi = typename MpcPrediction<Np, Nc>::MatPhi;
  using VecNY = typename MpcPrediction<Np, Nc>::VecNY;
  using RowNY = typename MpcPrediction<Np, Nc>::RowNY;

  Mpc() noexcept = default;

  // MpcCache::configure into this object's cache and prediction matrices, and forgets
  // the warm start. The first form keeps the settings in use (the defaults at first).
  // Cost and failure modes: MpcCache::configure (a failure is also counted).
  [[nodiscard]] MpcStatus configure(
      const ModelParams& params, const MpcWeights& weights, const MpcLimits& limits,
      OutputSelection selection = OutputSelection::kTrackOffset) noexcept;
  [[nodiscard]] MpcStatus configure(const ModelParams& params, const MpcWeights& weights,
                                    const MpcLimits& limits, OutputSelection selection,
                                    const MpcSettings& settings) noexcept;

  // Follows the surge speed: when |speed - configured_speed| > settings.speed_step_mps the
  // whole cache is recomputed for the new speed (cost of configure()). Speeds outside
  // [0.3, 5] m/s are clamped to the range and reported (kSpeedClamped); a non-finite
  // speed keeps the configuration and returns kSpeedInvalid. The gain in use is always
  // the one for configured_speed_mps(); never another speed silently.
  [[nodiscard]] MpcStatus update_speed(Scalar speed_mps, bool& recomputed) noexcept;

  // MpcWorkspace::solve with this object's cache and workspace (same cost and failure
  // modes; not reentrant).
  [[nodiscard]] SolveStatus solve(const MpcInput<Np>& in, MpcSolution<Nc>& out) noexcept {
    return ws_.solve(*this, in, out);
  }
  void reset_warm_start() noexcept { ws_.reset_warm_start(); }
  [[nodiscard]] const MpcDiagnostics& diagnostics() const noexcept { return ws_.diagnostics(); }

  [[nodiscard]] const Cache& cache() const noexcept { return *this; }
  [[nodiscard]] const MpcPrediction<Np, Nc>& prediction() const noexcept { return pred_; }
  [[nodiscard]] const MpcWorkspace<Np, Nc>& workspace() const noexcept { return ws_; }

  // The prediction matrices of the configuration (see MpcPrediction).
  [[nodiscard]] const MatF& F() const noexcept { return pred_.F(); }
  [[nodiscard]] const MatPhi& Phi() const noexcept { return pred_.Phi(); }
  [[nodiscard]] const Markov& T_markov() const noexcept { return pred_.T_markov(); }
  [[nodiscard]] Scalar T_entry(int row, int col) const noexcept { return pred_.T_entry(row, col); }
  template <typename Derived>
  void fill_T(Eigen::MatrixBase<Derived>& out) const noexcept {
    pred_.fill_T(out);
  }
  [[nodiscard]] const VecNY& drift_column() const noexcept { return pred_.drift_column(); }
  [[nodiscard]] const VecNY& q_diagonal() const noexcept { return pred_.q_diagonal(); }
  [[nodiscard]] const RowNY& gain_row() const noexcept { return pred_.gain_row(); }
  [[nodiscard]] Scalar cost(const MpcInput<Np>& in, const VecNc& U) const noexcept {
    return pred_.cost(in, U);
  }

 private:
  MpcPrediction<Np, Nc> pred_{};
  MpcWorkspace<Np, Nc> ws_{};
};

}  // namespace usv::control

#include "usv/control/mpc/dual_qr.hpp"
#include "usv/control/mpc/dual_range.hpp"
#include "usv/control/mpc/hildreth.hpp"
#include "usv/control/mpc/precompute.hpp"
#include "usv/control/mpc/primal.hpp"
#include "usv/control/mpc/solve.hpp"
