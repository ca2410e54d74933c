#pragma once
// The (Np, Nc) pairs compiled into usv_control (explicit instantiations in
// control/src/mpc_instances.cpp) and the firmware default. Other pairs work too (the
// template is header-only); these are the ones tested and benchmarked.
//
// Default Np = 60, Nc = 10 (4.8 s ahead at Ts = 0.08 s): the first prototype of the
// default collided at 4 m/s with Np <= 40 and limit-cycled at Np = 10; docs/control.md gives
// the evidence and the solver figures at this pair.
#include "usv/control/mpc.hpp"

namespace usv::control {

struct HorizonPair {
  int np;
  int nc;
};

inline constexpr HorizonPair kCompiledHorizons[] = {{10, 10}, {20, 20}, {60, 10}, {80, 10}};
inline constexpr int kNumCompiledHorizons = 4;
inline constexpr int kDefaultNp = 60;
inline constexpr int kDefaultNc = 10;

using DefaultMpc = Mpc<kDefaultNp, kDefaultNc>;

// True when (np, nc) is one of kCompiledHorizons.
[[nodiscard]] constexpr bool is_compiled_horizon(int np, int nc) noexcept {
  for (const HorizonPair& h : kCompiledHorizons)
    if (h.np == np && h.nc == nc) return true;
  return false;
}

#define USV_CONTROL_EXTERN_MPC(NP, NC)         \
  extern template class MpcPrediction<NP, NC>; \
  extern template class MpcCache<NP, NC>;      \
  extern template class MpcWorkspace<NP, NC>;  \
  extern template class Mpc<NP, NC>;
USV_CONTROL_EXTERN_MPC(10, 10)
USV_CONTROL_EXTERN_MPC(20, 20)
USV_CONTROL_EXTERN_MPC(60, 10)
USV_CONTROL_EXTERN_MPC(80, 10)
#undef USV_CONTROL_EXTERN_MPC

}  // namespace usv::control
