#pragma once
// Classic fourth-order Runge-Kutta step over a fixed-size state. The input (rudder,
// disturbances) is held constant over the step (zero-order hold), as a servo and a
// sampled disturbance are between two integration steps.
#include <array>
#include <cstddef>

namespace usv::sim {

template <std::size_t N>
using StateVec = std::array<double, N>;

template <std::size_t N>
[[nodiscard]] StateVec<N> axpy(const StateVec<N>& x, double a, const StateVec<N>& d) noexcept {
  StateVec<N> out{};
  for (std::size_t i = 0; i < N; ++i) out[i] = x[i] + a * d[i];
  return out;
}

// One RK4 step of x' = f(x). Cost: four evaluations of f. Cannot fail; a non-finite f
// gives a non-finite state (the caller checks).
template <std::size_t N, typename F>
[[nodiscard]] StateVec<N> rk4_step(const StateVec<N>& x, double dt_s, F&& f) {
  const StateVec<N> k1 = f(x);
  const StateVec<N> k2 = f(axpy(x, 0.5 * dt_s, k1));
  const StateVec<N> k3 = f(axpy(x, 0.5 * dt_s, k2));
  const StateVec<N> k4 = f(axpy(x, dt_s, k3));
  StateVec<N> out{};
  for (std::size_t i = 0; i < N; ++i) {
    out[i] = x[i] + dt_s / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
  }
  return out;
}

}  // namespace usv::sim
