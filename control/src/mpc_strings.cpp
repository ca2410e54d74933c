// Status strings of mpc.hpp.
#include "usv/control/mpc.hpp"

namespace usv::control {

const char* to_string(OutputSelection s) noexcept {
  switch (s) {
    case OutputSelection::kTrackOffset:
      return "track_offset";
    case OutputSelection::kPaperRUpsiE:
      return "paper_r_psi_e";
  }
  return "unknown";
}

const char* to_string(MpcStatus s) noexcept {
  switch (s) {
    case MpcStatus::kOk:
      return "ok";
    case MpcStatus::kModelInvalid:
      return "model parameters invalid";
    case MpcStatus::kWeightsInvalid:
      return "weights invalid (negative, non-finite or all zero)";
    case MpcStatus::kLimitsInvalid:
      return "rudder limits invalid";
    case MpcStatus::kSettingsInvalid:
      return "solver settings invalid";
    case MpcStatus::kHessianNotPositiveDefinite:
      return "QP Hessian not positive definite";
    case MpcStatus::kNotConfigured:
      return "MPC not configured";
    case MpcStatus::kSpeedInvalid:
      return "speed not finite (gain kept)";
    case MpcStatus::kSpeedClamped:
      return "speed outside [0.3, 5] m/s, clamped";
  }
  return "unknown";
}

const char* to_string(SolveStatus s) noexcept {
  switch (s) {
    case SolveStatus::kOptimal:
      return "optimal";
    case SolveStatus::kIterationCapFallback:
      return "iteration cap hit, feasible fallback";
    case SolveStatus::kInvalidInput:
      return "invalid input, previous rudder held";
    case SolveStatus::kNotConfigured:
      return "not configured";
  }
  return "unknown";
}

}  // namespace usv::control
