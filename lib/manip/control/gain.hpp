#pragma once
// Controller gains K (K_M in Mandel coordinates, Eq:ManipTrackFirstTask; K_x in task coordinates):
// a positive scalar, a positive diagonal, or a full symmetric positive-definite matrix, and the
// precision gains of Eq:FullGainMat built from a Mandel covariance.

#include <Eigen/Core>

namespace manip::control {

/// A linear gain K applied as K e; immutable, apply() allocates nothing.
class Gain {
 public:
  enum class Kind { Scalar, Diagonal, Full };

  /// K = k I (any size); throws InvalidInput unless k is finite and > 0.
  static Gain scalar(double k);
  /// K = diag(d); throws InvalidInput unless every entry is finite and > 0.
  static Gain diagonal(const Eigen::Ref<const Eigen::VectorXd>& d);
  /// K = k (symmetrised); throws InvalidInput unless it is square, finite and positive definite.
  static Gain full(const Eigen::Ref<const Eigen::MatrixXd>& k);
  /// Precision gain K = scale * S^-1 from a covariance S in Mandel coordinates (Eq:FullGainMat,
  /// K proportional to the matricised precision tensor); diagonal_only keeps the diagonal of S^-1 (the
  /// paper's experiments). Throws InvalidInput unless S is SPD and scale finite and > 0.
  static Gain precision(const Eigen::Ref<const Eigen::MatrixXd>& covariance, double scale,
                        bool diagonal_only);

  Kind kind() const { return kind_; }
  /// Size the gain applies to; 0 for a scalar (any size).
  int size() const;
  /// Smallest eigenvalue of K (the rate constant c_3 / 2 of the stability analysis, Eq:LyapDeriv).
  double min_eigenvalue() const { return min_eigenvalue_; }

  /// out = K e; throws InvalidInput if e's size does not match a diagonal or full gain. out may alias
  /// e only for scalar and diagonal gains.
  void apply(const Eigen::Ref<const Eigen::VectorXd>& e, Eigen::Ref<Eigen::VectorXd> out) const;

 private:
  Gain() = default;
  Kind kind_ = Kind::Scalar;
  double scalar_ = 1.0;
  double min_eigenvalue_ = 1.0;
  Eigen::VectorXd diagonal_;
  Eigen::MatrixXd full_;
};

}  // namespace manip::control
