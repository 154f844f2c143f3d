#pragma once
// Internal to the spd module: the congruence by a Cholesky factor of a base point, and eigen-functions of
// symmetric matrices. For base S = A A^T, Log_S(X) = A log(A^-1 X A^-T) A^T (affine invariance), so every
// map needs one Cholesky of the base and one symmetric eigendecomposition.

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "manip/spd/types.hpp"

namespace manip::spd::detail {

/// Checks shape (square, 1..6), finiteness and symmetry; throws InvalidInput naming `what`.
void check_symmetric(MatrixRef m, const char* what);

/// Cholesky factor A of a base point; whiten(X) = A^-1 X A^-T, unwhiten(Y) = A Y A^T.
class Whitener {
 public:
  /// Throws InvalidInput naming `what` if base is not SPD.
  Whitener(MatrixRef base, const char* what);
  int dim() const { return static_cast<int>(llt_.rows()); }
  SymMatrix whiten(MatrixRef x) const;
  SymMatrix unwhiten(MatrixRef y) const;
  const Eigen::LLT<SymMatrix>& llt() const { return llt_; }

 private:
  Eigen::LLT<SymMatrix> llt_;
};

/// Eigendecomposition of a symmetric matrix (closed form for 2x2).
struct EigenDecomposition {
  Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxSpdDim, 1> values;
  SymMatrix vectors;
};
EigenDecomposition eigen(const SymMatrix& y);

/// V f(Lambda) V^T for y = V Lambda V^T; f maps an eigenvalue to a value.
template <class F>
SymMatrix apply(const EigenDecomposition& e, F&& f) {
  auto fv = e.values.unaryExpr(f).eval();
  return e.vectors * fv.asDiagonal() * e.vectors.transpose();
}

/// Throws InvalidInput naming `what` unless every eigenvalue is positive.
void require_positive(const EigenDecomposition& e, const char* what);

}  // namespace manip::spd::detail
