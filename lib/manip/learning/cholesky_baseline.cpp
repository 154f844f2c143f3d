#include "manip/learning/cholesky_baseline.hpp"

#include <string>

#include "manip/error.hpp"
#include "manip/spd/cholesky.hpp"

namespace manip::learning {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using spd::Factor;
using spd::ProductManifold;

ProductManifold cholesky_manifold(const ProductManifold& m) {
  std::vector<Factor> factors;
  for (const Factor& f : m.factors()) {
    factors.push_back(f.kind == Factor::Kind::Spd ? Factor::euclidean(f.tangent_size()) : f);
  }
  return ProductManifold(std::move(factors));
}

MatrixXd to_cholesky_coordinates(const ProductManifold& m, const MatrixXd& points) {
  if (points.rows() != m.point_size()) {
    throw InvalidInput("to_cholesky_coordinates: points have " + std::to_string(points.rows()) +
                       " rows, expected " + std::to_string(m.point_size()));
  }
  const ProductManifold c = cholesky_manifold(m);
  MatrixXd out(c.point_size(), points.cols());
  for (Eigen::Index i = 0; i < points.cols(); ++i) {
    for (std::size_t f = 0; f < m.factors().size(); ++f) {
      const Factor& fac = m.factors()[f];
      const int p = m.point_offset(static_cast<int>(f)), q = c.point_offset(static_cast<int>(f));
      if (fac.kind == Factor::Kind::Euclidean) {
        out.col(i).segment(q, fac.dim) = points.col(i).segment(p, fac.dim);
      } else {
        const Eigen::Map<const MatrixXd> s(points.col(i).data() + p, fac.dim, fac.dim);
        out.col(i).segment(q, fac.tangent_size()) = spd::cholesky_vec(spd::cholesky(s));
      }
    }
  }
  return out;
}

VectorXd from_cholesky_coordinates(const ProductManifold& m, VectorRef point) {
  const ProductManifold c = cholesky_manifold(m);
  if (point.size() != c.point_size()) {
    throw InvalidInput("from_cholesky_coordinates: point has length " + std::to_string(point.size()) +
                       ", expected " + std::to_string(c.point_size()));
  }
  VectorXd out(m.point_size());
  for (std::size_t f = 0; f < m.factors().size(); ++f) {
    const Factor& fac = m.factors()[f];
    const int p = m.point_offset(static_cast<int>(f)), q = c.point_offset(static_cast<int>(f));
    if (fac.kind == Factor::Kind::Euclidean) {
      out.segment(p, fac.dim) = point.segment(q, fac.dim);
    } else {
      const SymMatrix l = spd::cholesky_unvec(point.segment(q, fac.tangent_size()));
      const SymMatrix s = l * l.transpose();
      out.segment(p, fac.point_size()) = s.reshaped();
    }
  }
  return out;
}

GmmFitResult fit_cholesky_gmm(const ProductManifold& m, const MatrixXd& points,
                              const GmmFitOptions& options) {
  return fit_gmm(cholesky_manifold(m), to_cholesky_coordinates(m, points), options);
}

CholeskyGmr::CholeskyGmr(const ProductManifold& m, const Gmm& model, std::vector<int> input_factors,
                         const GmrOptions& options)
    : input_manifold_(sub_manifold(m, input_factors)),
      output_manifold_(sub_manifold(m, output_factors(m, input_factors))),
      gmr_(model, std::move(input_factors), options) {
  if (!(model.manifold.factors() == cholesky_manifold(m).factors())) {
    throw InvalidInput(
        "CholeskyGmr: the model's manifold is not the Cholesky manifold of the given manifold");
  }
}

VectorXd CholeskyGmr::regress(VectorRef input) {
  const GmrPrediction& p = gmr_.regress(to_cholesky_coordinates(input_manifold_, input));
  return from_cholesky_coordinates(output_manifold_, p.mean);
}

}  // namespace manip::learning
