// Explicit instantiations of the compiled horizon pairs (horizons.hpp). The status
// strings live in mpc_strings.cpp so a test that instantiates Mpc itself (with
// EIGEN_RUNTIME_NO_MALLOC) does not pull these objects in.
#include "usv/control/horizons.hpp"
#include "usv/control/mpc.hpp"

namespace usv::control {

template class Mpc<10, 10>;
template class Mpc<20, 20>;
template class Mpc<60, 10>;
template class Mpc<80, 10>;

}  // namespace usv::control
