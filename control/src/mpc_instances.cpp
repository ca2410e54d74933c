// Explicit instantiations of the compiled horizon pairs (horizons.hpp). The status
// strings live in mpc_strings.cpp so a test that instantiates Mpc itself (with
// EIGEN_RUNTIME_NO_MALLOC) does not pull these objects in.
#include "usv/control/horizons.hpp"
#include "usv/control/mpc.hpp"

namespace usv::control {

#define USV_CONTROL_INSTANTIATE_MPC(NP, NC) \
  template class MpcPrediction<NP, NC>;     \
  template class MpcCache<NP, NC>;          \
  template class MpcWorkspace<NP, NC>;      \
  template class Mpc<NP, NC>;
USV_CONTROL_INSTANTIATE_MPC(10, 10)
USV_CONTROL_INSTANTIATE_MPC(20, 20)
USV_CONTROL_INSTANTIATE_MPC(60, 10)
USV_CONTROL_INSTANTIATE_MPC(80, 10)
#undef USV_CONTROL_INSTANTIATE_MPC

}  // namespace usv::control
