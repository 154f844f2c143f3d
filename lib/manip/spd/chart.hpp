#pragma once
// The tangent space at one base point, for many Log/Exp maps at that base (the E-step and the iterated
// means of a GMM, the conditional mean of GMR). The base is validated and factorised (S = A A^T) once;
// each map then costs one whitening and one symmetric eigendecomposition, computed exactly as spd::log and
// spd::exp do (Eq:SPDmaps, through the Cholesky factor; geometry.hpp), so the results are the same.

#include <Eigen/Core>

#include "manip/spd/types.hpp"

namespace manip::spd {

class Chart {
 public:
  /// An empty chart (dim() == 0); reset() it before use.
  Chart() = default;
  /// Throws InvalidInput unless base is SPD (square, D <= 6, finite, symmetric, positive definite).
  explicit Chart(MatrixRef base);
  /// Re-bases the chart (no allocation); throws InvalidInput as the constructor does.
  void reset(MatrixRef base);

  int dim() const { return static_cast<int>(factor_.rows()); }
  /// Lower Cholesky factor A of the base, base = A A^T.
  const SymMatrix& factor() const { return factor_; }

  /// Log_base(x) (Eq:SPDmaps); throws InvalidInput unless x is SPD of the base's size.
  SymMatrix log(MatrixRef x) const;
  /// Exp_base(u) (Eq:SPDmaps); throws InvalidInput unless u is symmetric of the base's size.
  SymMatrix exp(MatrixRef u) const;
  /// Mandel coordinates (Eq:MandelVector) of Log_base(x) into out (length D(D+1)/2). For points already
  /// validated (finite, symmetric, of the base's size): only positive definiteness is checked again, as a
  /// by-product of the eigendecomposition (InvalidInput). Allocates nothing.
  void log_mandel(MatrixRef x, Eigen::Ref<Eigen::VectorXd> out) const;
  /// log_mandel of every column of points (D*D x N, each column a D x D matrix stored column-major) into
  /// the columns of out (D(D+1)/2 x N), dispatching on D once for all columns. Allocates nothing.
  void log_mandel_many(MatrixRef points, Eigen::Ref<Eigen::MatrixXd> out) const;
  /// Exp_base(mat(v)) for Mandel coordinates v (length D(D+1)/2, finite) into out (D x D), and re-bases the
  /// chart there, its factor A chol(e^W) for W = A^-1 mat(v) A^-T (lower triangular, so the Cholesky
  /// factor of the new base) without validating or factorising out again. Near the base (|W|_F <= 0.96)
  /// e^W is the Taylor polynomial of degree 8, with scaling and squaring beyond 0.06. Throws
  /// ComputationError if e^W is not finite or not numerically positive definite (condition beyond 1e16).
  /// Allocates nothing.
  void advance(VectorRef v, Eigen::Ref<Eigen::MatrixXd> out);
  /// Log_base(x) + Gamma_{x -> base}(u) in Mandel coordinates into out, for u in Mandel coordinates at x
  /// (length D(D+1)/2), from one eigendecomposition of Y = A^-1 x A^-T: in those coordinates the base is I,
  /// Log is log(Y) and the transport from Y to I is V -> Y^-1/2 V Y^-1/2. Y^-1/2 goes into root (D x D), from
  /// which transport_factor gives the transport's factor E. This is GMR's conditional-mean update
  /// (Eq:SPD_GMRmeanParam). For x already validated, as log_mandel. Relative accuracy of the order of
  /// machine epsilon times the base's condition number. Allocates nothing.
  void log_and_transport(MatrixRef x, VectorRef u, Eigen::Ref<Eigen::VectorXd> out, SymMatrix& root) const;
  /// log_and_transport of every column: points (D*D x N, as log_mandel_many), tangents (D(D+1)/2 x N) into
  /// out (D(D+1)/2 x N) and root j into roots[j] (an array of N). 2x2 and 3x3
  /// points go in vectorised blocks, eigendecomposed by Jacobi rotations as in log_mandel_many (the
  /// one-point path uses Eigen's solver: both agree to the conditioning). Allocates nothing.
  void log_and_transport_many(MatrixRef points, MatrixRef tangents, Eigen::Ref<Eigen::MatrixXd> out,
                              SymMatrix* roots) const;
  /// The factor E = A root A^-1 = (base x^-1)^(1/2) of spd::transport_factor(x, base), for the root
  /// Y^-1/2 of x that log_and_transport gave at this base, into factor (D x D). Allocates nothing.
  void transport_factor(const SymMatrix& root, SymMatrix& factor) const;

 private:
  SymMatrix factor_;
};

}  // namespace manip::spd
