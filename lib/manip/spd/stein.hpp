#pragma once
// The Stein (Jensen-Bregman LogDet) divergence and its gradient, used by the gradient-based tracking
// baseline (Eq:SteinDiv, Eq:GradientFormulation).

#include "manip/spd/types.hpp"

namespace manip::spd {

/// S(a, b) = log det((a + b) / 2) - (1/2) log det(a b) (Eq:SteinDiv).
double stein_divergence(MatrixRef a, MatrixRef b);
/// Gradient of S(a, b) with respect to a: ((a + b)/2)^-1 / 2 - a^-1 / 2 (a symmetric matrix).
SymMatrix stein_gradient(MatrixRef a, MatrixRef b);

}  // namespace manip::spd
