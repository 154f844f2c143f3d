#pragma once
// The Gaussian of a mixture component in tangent coordinates (Eq:tensorPDFmanifold): the density of a
// tangent vector u = Log_mean(x) under N(0, cov), evaluated through the Cholesky factor of cov; and the
// statistics of tangent vectors its estimation needs (weighted scatter, log-sum-exp).

#include <Eigen/Core>
#include <string>

#include "manip/spd/types.hpp"

namespace manip::learning {

class TangentGaussian {
 public:
  TangentGaussian() = default;
  /// Factorises cov (n x n); throws ComputationError naming `what` unless cov is symmetric positive definite.
  TangentGaussian(const Eigen::MatrixXd& cov, const std::string& what);
  /// Re-factorises with cov (n x n, finite, symmetric); returns false, leaving this Gaussian as it was,
  /// unless cov is positive definite in floating point (its Cholesky factor has a positive diagonal).
  bool factorize(const Eigen::MatrixXd& cov);

  int dim() const { return static_cast<int>(lower_.rows()); }
  /// Lower Cholesky factor L, cov = L L^T.
  const Eigen::MatrixXd& lower() const { return lower_; }
  /// log N(u | 0, cov) of Eq:tensorPDFmanifold; `work` has length dim() and is overwritten (no allocation).
  double log_density(VectorRef u, Eigen::Ref<Eigen::VectorXd> work) const;
  /// log N(u_i | 0, cov) of every column u_i of u (dim() x N) into out (length N).
  void log_densities(const Eigen::MatrixXd& u, Eigen::Ref<Eigen::VectorXd> out) const;
  /// sum_i w_i log N(u_i | 0, cov) from the weighted scatter S = sum_i w_i u_i u_i^T (dim() x dim()) and
  /// W = sum_i w_i: W (log normaliser) - tr(cov^-1 S) / 2, without visiting the points.
  double expected_log_density(const Eigen::MatrixXd& scatter, double weight) const;

 private:
  Eigen::MatrixXd lower_;
  double log_normalizer_ = 0.0;  // -(n log(2 pi) + log det cov) / 2
};

/// out = sum_i w_i u_i u_i^T over the columns u_i of u (n x N), w of length N.
void weighted_scatter(const Eigen::MatrixXd& u, VectorRef w, Eigen::MatrixXd& out);

/// log(sum_i exp(v_i)), stable for large magnitudes; -infinity for an empty or all -infinity vector.
double log_sum_exp(VectorRef v);

}  // namespace manip::learning
