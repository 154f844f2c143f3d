#pragma once
// Damped pseudo-inverse used by every controller of this module (singular configurations).
//
// Rule (documented once, here). With the singular values sigma_i of J (m x n) and a damping lambda >= 0,
//   J^+ = sum_i  f_i v_i u_i^T,   f_i = sigma_i / (sigma_i^2 + lambda^2),
// and f_i = 0 for sigma_i <= rank_tolerance * sigma_max (directions numerically absent are dropped).
// lambda is chosen by Damping::rule:
//   None      lambda = 0: the Moore-Penrose pseudo-inverse of the numerical-rank truncation of J.
//   Constant  lambda = Damping::lambda: damped least squares, min |J qdot - v|^2 + lambda^2 |qdot|^2.
//   Adaptive  lambda^2 = Damping::lambda^2 (1 - (sigma_min / threshold)^2) if sigma_min < threshold, else
//             0 (Nakamura-Hanafusa / Maciejewski-Klein): exact away from singularities, damped near them;
//             sigma_min is the smallest of the min(m, n) singular values.
// The singular values come from the symmetric eigendecomposition of the smaller Gram matrix (J J^T or
// J^T J), so singular values below ~1e-8 sigma_max are not resolved; min(m, n) must be <= 21.

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

namespace manip::control {

/// How the pseudo-inverse is damped near singular configurations (see the file comment).
struct Damping {
  enum class Rule { None, Constant, Adaptive };
  Rule rule = Rule::Adaptive;
  double lambda = 0.05;          ///< Constant: the damping; Adaptive: the largest damping, at sigma_min = 0
  double threshold = 0.05;       ///< Adaptive: damping acts when sigma_min < threshold
  double rank_tolerance = 1e-9;  ///< relative singular value below which a direction is dropped
};

/// Throws InvalidInput unless the damping parameters are finite and non-negative (threshold > 0 when
/// Adaptive).
void validate(const Damping& damping);

/// Preallocated workspace computing the damped pseudo-inverse of m x n matrices; compute() allocates
/// nothing once constructed for that shape.
class PseudoInverse {
 public:
  /// Workspace for m x n matrices (a size 0 gives an empty J^+); throws InvalidInput if min(m, n) > 21
  /// or a size is negative.
  PseudoInverse(int rows, int cols);

  /// Computes J^+ (n x m) of j (rows x cols as constructed) with the damping rule; throws InvalidInput on
  /// a shape mismatch or non-finite entries.
  void compute(const Eigen::Ref<const Eigen::MatrixXd>& j, const Damping& damping);

  const Eigen::MatrixXd& matrix() const { return pinv_; }   ///< J^+, n x m, after compute
  double min_singular_value() const { return sigma_min_; }  ///< smallest of min(m, n) singular values
  double damping() const { return lambda_; }                ///< the lambda used by the last compute

 private:
  using Gram = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 21, 21>;
  using GramVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 21, 1>;
  int rows_, cols_;
  Gram gram_, weighted_;
  GramVector factor_;
  Eigen::SelfAdjointEigenSolver<Gram> eigen_;
  Eigen::MatrixXd pinv_;
  double sigma_min_ = 0.0;
  double lambda_ = 0.0;
};

/// v <- (I - J^+ J) v, the projection onto the nullspace of j with pinv = J^+ computed for j;
/// scratch has j.rows() entries. Allocates nothing.
void project_nullspace(const Eigen::Ref<const Eigen::MatrixXd>& j, const PseudoInverse& pinv,
                       Eigen::Ref<Eigen::VectorXd> v, Eigen::Ref<Eigen::VectorXd> scratch);

}  // namespace manip::control
