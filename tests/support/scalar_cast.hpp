#pragma once
// The control core's tests write their figures in double and compare in double, whatever
// Scalar the build uses (float in the host-float preset): S() takes a figure to Scalar, D()
// brings a result back.
#include "usv/control/scalar.hpp"

namespace usv::control::test {

[[nodiscard]] inline Scalar S(double v) { return static_cast<Scalar>(v); }
[[nodiscard]] inline double D(Scalar v) { return static_cast<double>(v); }

}  // namespace usv::control::test
