#pragma once
// The random state sets of the solver benches (bench_mpc, solve_states), defined once so
// that every per-state figure refers to the same 1000 states: set 0 "saturated" (spread
// 3: nearly every bound active), set 1 "mix" (spread 1, every fourth state near the path).
#include <vector>

#include "mpc_reference.hpp"
#include "usv/control/mpc.hpp"

namespace usv::control::benchsets {

enum Set { kSaturated = 0, kMix = 1, kClosedLoop = 2 };

template <int Np>
std::vector<MpcInput<Np>> random_set(int set, double umax_rad, int n = 1000) {
  testref::StateSampler s(1000 + static_cast<unsigned>(set));
  std::vector<MpcInput<Np>> inputs;
  inputs.reserve(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i)
    inputs.push_back(
        s.template sample<Np>(set == kSaturated ? 3.0 : (i % 4 == 0 ? 0.05 : 1.0), umax_rad, true));
  return inputs;
}

}  // namespace usv::control::benchsets
