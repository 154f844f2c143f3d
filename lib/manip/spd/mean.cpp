#include "manip/spd/mean.hpp"

#include <cmath>
#include <string>

#include "manip/error.hpp"
#include "manip/spd/whitening.hpp"

namespace manip::spd {

MeanResult mean(std::span<const SymMatrix> points, std::span<const double> weights,
                const MeanOptions& options) {
  if (points.empty()) throw InvalidInput("spd::mean: no points");
  if (!weights.empty() && weights.size() != points.size()) {
    throw InvalidInput("spd::mean: " + std::to_string(weights.size()) + " weights for " +
                       std::to_string(points.size()) + " points");
  }
  if (!(options.tolerance > 0.0) || options.max_iterations < 1) {
    throw InvalidInput("spd::mean: tolerance must be positive and max_iterations at least 1");
  }
  const auto n = static_cast<Eigen::Index>(points.size());
  const Eigen::Index d = points[0].rows();
  double total = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double w = weights.empty() ? 1.0 : weights[i];
    if (!std::isfinite(w) || w < 0.0) {
      throw InvalidInput("spd::mean: weight " + std::to_string(i) + " is negative or not finite");
    }
    if (points[i].rows() != d) {
      throw InvalidInput("spd::mean: point " + std::to_string(i) + " has a different size than point 0");
    }
    total += w;
  }
  if (!(total > 0.0)) throw InvalidInput("spd::mean: weights sum to zero");
  auto weight = [&](Eigen::Index i) { return (weights.empty() ? 1.0 : weights[i]) / total; };

  MeanResult result;
  result.mean = SymMatrix::Zero(d, d);
  for (Eigen::Index i = 0; i < n; ++i) {
    spd::detail::Whitener<>(points[i], ("spd::mean: point " + std::to_string(i)).c_str());
    result.mean += weight(i) * points[i];
  }
  // Fixed point M <- Exp_M(sum_i w_i Log_M(X_i)), evaluated in the coordinates whitened at M.
  const bool converged = detail::with_size(d, [&]<int N>(detail::Size<N>) {
    for (result.iterations = 1; result.iterations <= options.max_iterations; ++result.iterations) {
      const detail::Whitener<N> w(result.mean, "spd::mean: iterate");
      detail::Square<N> step = detail::Square<N>::Zero(d, d);
      for (Eigen::Index i = 0; i < n; ++i) {
        const double wi = weight(i);
        if (wi == 0.0) continue;
        step += wi * detail::function_of<N>(w.whiten(points[i]), detail::Log{}, nullptr);
      }
      result.mean = w.unwhiten(detail::function_of<N>(step, detail::Exp{}, nullptr));
      if (step.norm() < options.tolerance) return true;
    }
    return false;
  });
  if (converged) {
    result.converged = true;
    return result;
  }
  result.iterations = options.max_iterations;
  return result;
}

}  // namespace manip::spd
