#include "manip/learning/overrelaxation.hpp"

#include <cmath>
#include <string>

#include "manip/learning/gaussian.hpp"

namespace manip::learning {

Gmm overrelax(const Gmm& from, const Gmm& to, double eta) {
  const spd::ProductManifold& m = from.manifold;
  Gmm out = to;
  Eigen::VectorXd u(m.tangent_size());
  for (int k = 0; k < to.components(); ++k) {
    const std::string what = "overrelax: component " + std::to_string(k);
    m.log(from.means[k], to.means[k], u);
    m.exp(from.means[k], eta * u, out.means[k]);
    const Eigen::MatrixXd l_from = TangentGaussian(from.covariances[k], what).lower();
    const Eigen::MatrixXd l = l_from + eta * (TangentGaussian(to.covariances[k], what).lower() - l_from);
    out.covariances[k] = l * l.transpose();
    if (from.priors(k) > 0.0 && to.priors(k) > 0.0)
      out.priors(k) = from.priors(k) * std::pow(to.priors(k) / from.priors(k), eta);
  }
  out.priors /= out.priors.sum();
  return out;
}

}  // namespace manip::learning
