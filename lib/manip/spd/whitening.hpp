#pragma once
// Internal to the spd module: the congruence by a Cholesky factor of a base point, and eigen-functions of
// symmetric matrices. For base S = A A^T, Log_S(X) = A log(A^-1 X A^-T) A^T (affine invariance), so every
// map needs one Cholesky of the base and one symmetric eigendecomposition.
//
// The machinery is templated on a compile-time size N: the common sizes 2, 3 and 6 run on fixed-size Eigen
// types (unrolled, no size checks in the loops), the others on SymMatrix (N = Eigen::Dynamic). A public
// function dispatches once on D with with_size.

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <string>
#include <type_traits>

#include "manip/error.hpp"
#include "manip/spd/types.hpp"

namespace manip::spd::detail {

/// N x N matrix, fixed-size unless N is Eigen::Dynamic (then SymMatrix, at most 6x6).
template <int N>
using Square = std::conditional_t<N == Eigen::Dynamic, SymMatrix, Eigen::Matrix<double, N, N>>;
/// Vector of the N eigenvalues.
template <int N>
using Column = Eigen::Matrix<double, N, 1, 0, N == Eigen::Dynamic ? kMaxSpdDim : N, 1>;
template <int N>
using Size = std::integral_constant<int, N>;

/// Calls f(Size<N>{}) with N = d for d in {2, 3, 6} and N = Eigen::Dynamic otherwise (including sizes
/// that are not valid, which the Dynamic code then rejects).
template <class F>
decltype(auto) with_size(Eigen::Index d, F&& f) {
  switch (d) {
    case 2:
      return f(Size<2>{});
    case 3:
      return f(Size<3>{});
    case 6:
      return f(Size<6>{});
    default:
      return f(Size<Eigen::Dynamic>{});
  }
}

/// m seen as an N x N matrix; m must be N x N.
template <int N>
auto view(MatrixRef m) {
  if constexpr (N == Eigen::Dynamic) {
    return m;
  } else {
    return Eigen::Map<const Square<N>, 0, Eigen::OuterStride<>>(m.data(),
                                                                Eigen::OuterStride<>(m.outerStride()));
  }
}

/// Throws InvalidInput naming `what` unless m is finite and symmetric.
template <class M>
void check_entries(const Eigen::MatrixBase<M>& m, const char* what) {
  if (!m.allFinite()) throw InvalidInput(std::string(what) + ": has a non-finite entry");
  if ((m - m.transpose()).cwiseAbs().maxCoeff() > 1e-9 * m.cwiseAbs().maxCoeff()) {
    throw InvalidInput(std::string(what) + ": not symmetric");
  }
}

/// Checks shape (square, 1..6), finiteness and symmetry; throws InvalidInput naming `what`.
void check_symmetric(MatrixRef m, const char* what);

/// check_symmetric, on fixed-size types when m is N x N.
template <int N>
void check_symmetric(MatrixRef m, const char* what) {
  if constexpr (N != Eigen::Dynamic) {
    if (m.rows() == N && m.cols() == N) return check_entries(view<N>(m), what);
  }
  check_symmetric(m, what);
}

/// Cholesky factor A of a base point; whiten(X) = A^-1 X A^-T, unwhiten(Y) = A Y A^T.
template <int N = Eigen::Dynamic>
class Whitener {
 public:
  /// Throws InvalidInput naming `what` if base is not SPD.
  Whitener(MatrixRef base, const char* what) {
    check_symmetric<N>(base, what);
    llt_.compute(view<N>(base));
    if (llt_.info() != Eigen::Success || !(llt_.matrixLLT().diagonal().array() > 0.0).all()) {
      throw InvalidInput(std::string(what) + ": not symmetric positive definite");
    }
    a_ = llt_.matrixL();
  }
  int dim() const { return static_cast<int>(llt_.rows()); }
  // Column by column and with A as a plain matrix, so that fixed sizes take Eigen's unrolled kernels
  // rather than its blocked triangular ones.
  /// x must be symmetric and of the base's size.
  Square<N> whiten(MatrixRef x) const {
    Square<N> y = view<N>(x);
    for (Eigen::Index j = 0; j < y.cols(); ++j) llt_.matrixL().solveInPlace(y.col(j));
    y.transposeInPlace();
    for (Eigen::Index j = 0; j < y.cols(); ++j) llt_.matrixL().solveInPlace(y.col(j));
    return 0.5 * (y + y.transpose());
  }
  Square<N> unwhiten(const Square<N>& y) const {
    const Square<N> x = a_ * y * a_.transpose();
    return 0.5 * (x + x.transpose());
  }
  /// The factor A, zero above the diagonal.
  const Square<N>& factor() const { return a_; }
  const Eigen::LLT<Square<N>>& llt() const { return llt_; }

 private:
  Eigen::LLT<Square<N>> llt_;
  Square<N> a_;
};

/// Eigendecomposition y = V diag(values) V^T of a symmetric matrix (eigenvalues in no particular order).
template <int N>
struct EigenDecomposition {
  Column<N> values;
  Square<N> vectors;
};

/// Closed form for 2x2: the Jacobi rotation that zeroes the off-diagonal entry. Unlike the quadratic
/// formula it does not cancel in the small eigenvalue of an ill-conditioned matrix.
inline EigenDecomposition<2> eigen_2x2(const Eigen::Matrix2d& y) {
  const double a = y(0, 0), b = y(1, 0), c = y(1, 1);
  double t = 0.0;  // tangent of the rotation angle, |angle| <= pi/4
  if (b != 0.0) {
    const double theta = 0.5 * (c - a) / b;
    t = std::copysign(1.0, theta) / (std::abs(theta) + std::sqrt(theta * theta + 1.0));
  }
  const double cs = 1.0 / std::sqrt(t * t + 1.0), sn = t * cs;
  EigenDecomposition<2> e;
  e.values << a - t * b, c + t * b;
  e.vectors << cs, sn, -sn, cs;
  return e;
}

template <int N>
EigenDecomposition<N> eigen(const Square<N>& y) {
  if constexpr (N == 2) {
    return eigen_2x2(y);
  } else {
    const Eigen::SelfAdjointEigenSolver<Square<N>> solver(y);
    return {solver.eigenvalues(), solver.eigenvectors()};
  }
}

/// V f(Lambda) V^T for y = V Lambda V^T; f maps an eigenvalue to a value.
template <int N, class F>
Square<N> apply(const EigenDecomposition<N>& e, F&& f) {
  const Column<N> fv = e.values.unaryExpr(f);
  return e.vectors * fv.asDiagonal() * e.vectors.transpose();
}

/// Throws InvalidInput naming `what` unless every eigenvalue is positive.
template <int N>
void require_positive(const EigenDecomposition<N>& e, const char* what) {
  if (!(e.values.array() > 0.0).all()) {
    throw InvalidInput(std::string(what) + ": not symmetric positive definite");
  }
}

}  // namespace manip::spd::detail
