#pragma once
// Weighted Frechet (Karcher) mean on the SPD manifold, by the fixed-point iteration
// M <- Exp_M(sum_i w_i Log_M(X_i)) used in the M-step of Eq:SPD_GMM.

#include <span>

#include "manip/spd/types.hpp"

namespace manip::spd {

struct MeanOptions {
  double tolerance = 1e-10;  ///< stop when the update's norm in the metric at M falls below this
  int max_iterations = 100;  ///< iteration cap
};

struct MeanResult {
  SymMatrix mean;
  int iterations = 0;
  bool converged = false;
};

/// Weighted mean of SPD points; weights are non-negative with a positive sum (normalised here).
/// An empty weight span means equal weights. Starts from the weighted Euclidean mean.
MeanResult mean(std::span<const SymMatrix> points, std::span<const double> weights = {},
                const MeanOptions& options = {});

}  // namespace manip::spd
