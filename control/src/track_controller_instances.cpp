// Explicit instantiations of TrackController for the compiled horizon pairs (horizons.hpp;
// the matching extern declarations end track_controller.hpp).
#include "usv/control/horizons.hpp"
#include "usv/control/track_controller.hpp"

namespace usv::control {

template class TrackController<10, 10>;
template class TrackController<20, 20>;
template class TrackController<60, 10>;
template class TrackController<80, 10>;

}  // namespace usv::control
