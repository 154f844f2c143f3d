#pragma once
// The Euclidean baseline of "Importance of geometry-awareness / Learning": GMM/GMR on the entries of the
// Cholesky factors L (S = L L^T) instead of on the SPD manifold. Every SPD factor of size D becomes a
// Euclidean factor of D(D+1)/2 entries (spd::cholesky_vec); Euclidean factors are unchanged. Regression
// outputs are mapped back as L^ L^^T, positive semi-definite by construction.

#include <Eigen/Core>
#include <vector>

#include "manip/learning/gmm.hpp"
#include "manip/learning/gmr.hpp"
#include "manip/spd/product.hpp"

namespace manip::learning {

/// The all-Euclidean manifold of Cholesky coordinates of m (each SPD factor D -> Euclidean D(D+1)/2).
spd::ProductManifold cholesky_manifold(const spd::ProductManifold& m);

/// Points of m (point_size x N) in Cholesky coordinates: every SPD block S replaced by cholesky_vec(L).
/// Throws InvalidInput for a wrong row count or a non-SPD block.
Eigen::MatrixXd to_cholesky_coordinates(const spd::ProductManifold& m, const Eigen::MatrixXd& points);

/// One point of cholesky_manifold(m) mapped back to m: every Cholesky block v replaced by L L^T,
/// L = cholesky_unvec(v).
Eigen::VectorXd from_cholesky_coordinates(const spd::ProductManifold& m, VectorRef point);

/// Euclidean GMM on the Cholesky coordinates of points of m (fit_gmm on cholesky_manifold(m)).
GmmFitResult fit_cholesky_gmm(const spd::ProductManifold& m, const Eigen::MatrixXd& points,
                              const GmmFitOptions& options = {});

/// Euclidean GMR on a model fitted by fit_cholesky_gmm, queried and answered in the coordinates of m.
class CholeskyGmr {
 public:
  /// m: the original manifold; model: fitted on cholesky_manifold(m); input_factors as for Gmr.
  CholeskyGmr(const spd::ProductManifold& m, const Gmm& model, std::vector<int> input_factors,
              const GmrOptions& options = {});

  /// The output point of m (SPD factors as L^ L^^T) for an input point of the input factors of m.
  /// prediction() then holds the Euclidean GMR result in Cholesky coordinates.
  Eigen::VectorXd regress(VectorRef input);
  const GmrPrediction& prediction() const { return gmr_.prediction(); }

 private:
  spd::ProductManifold input_manifold_, output_manifold_;  // of m
  Gmr gmr_;
};

}  // namespace manip::learning
