#pragma once
// Internal to the spd module: the congruence by a Cholesky factor of a base point, and eigen-functions of
// symmetric matrices. For base S = A A^T, Log_S(X) = A log(A^-1 X A^-T) A^T (affine invariance), so every
// map needs one Cholesky of the base and one symmetric eigendecomposition.
//
// The machinery is templated on a compile-time size N: the common sizes 2, 3 and 6 run on fixed-size Eigen
// types (unrolled, no size checks in the loops), the others on SymMatrix (N = Eigen::Dynamic). A public
// function dispatches once on D with with_size.

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <numbers>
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

/// Throws InvalidInput naming `what` unless m is finite and symmetric: max |m_ij - m_ji| <= 1e-9 max |m_ij|.
/// One pass over the entries (a NaN or an infinity makes the sum of entry * 0 a NaN).
template <class M>
void check_entries(const Eigen::MatrixBase<M>& m, const char* what) {
  const Eigen::Index d = m.rows();
  double largest = 0.0, asymmetry = 0.0, nan_if_not_finite = 0.0;
  for (Eigen::Index j = 0; j < d; ++j) {
    for (Eigen::Index i = 0; i < d; ++i) {
      const double v = m(i, j);
      nan_if_not_finite += v * 0.0;
      largest = std::max(largest, std::abs(v));
      if (i > j) asymmetry = std::max(asymmetry, std::abs(v - m(j, i)));
    }
  }
  if (!(nan_if_not_finite == 0.0)) throw InvalidInput(std::string(what) + ": has a non-finite entry");
  if (asymmetry > 1e-9 * largest) throw InvalidInput(std::string(what) + ": not symmetric");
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

/// A^-1 x A^-T for a lower-triangular factor a; x must be symmetric and of a's size. Plain forward
/// substitution with the reciprocal diagonal, on the columns (A^-1 x) and then on the rows (y A^-T), which
/// fixed sizes fully unroll.
template <int N>
Square<N> whiten(const Square<N>& a, MatrixRef x) {
  Square<N> y = view<N>(x);
  const Eigen::Index d = y.rows();
  const Column<N> inverse = a.diagonal().cwiseInverse();  // d divisions instead of 2 d^2
  for (Eigen::Index j = 0; j < d; ++j) {
    for (Eigen::Index i = 0; i < d; ++i) {
      double s = y(i, j);
      for (Eigen::Index k = 0; k < i; ++k) s -= a(i, k) * y(k, j);
      y(i, j) = s * inverse(i);
    }
  }
  for (Eigen::Index r = 0; r < d; ++r) {
    for (Eigen::Index i = 0; i < d; ++i) {
      double s = y(r, i);
      for (Eigen::Index k = 0; k < i; ++k) s -= a(i, k) * y(r, k);
      y(r, i) = s * inverse(i);
    }
  }
  return 0.5 * (y + y.transpose());
}

/// A y A^T, symmetrised.
template <int N>
Square<N> unwhiten(const Square<N>& a, const Square<N>& y) {
  const Square<N> x = a * y * a.transpose();
  return 0.5 * (x + x.transpose());
}

/// Writes the Mandel coordinates of a symmetric s (mandel.hpp ordering) to out[0 .. N(N+1)/2).
template <int N>
void to_mandel(const Square<N>& s, double* out) {
  const Eigen::Index d = s.rows();
  int k = 0;
  for (Eigen::Index i = 0; i < d; ++i) out[k++] = s(i, i);
  for (Eigen::Index offset = 1; offset < d; ++offset) {
    for (Eigen::Index i = 0; i + offset < d; ++i)
      out[k++] = std::numbers::sqrt2 * 0.5 * (s(i, i + offset) + s(i + offset, i));
  }
}

/// The symmetric matrix of the Mandel coordinates in[0 .. d(d+1)/2), d = N or `dim` when N is Dynamic.
template <int N>
Square<N> from_mandel(const double* in, Eigen::Index dim) {
  Square<N> s(dim, dim);
  int k = 0;
  for (Eigen::Index i = 0; i < dim; ++i) s(i, i) = in[k++];
  for (Eigen::Index offset = 1; offset < dim; ++offset) {
    for (Eigen::Index i = 0; i + offset < dim; ++i)
      s(i, i + offset) = s(i + offset, i) = in[k++] / std::numbers::sqrt2;
  }
  return s;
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
  /// x must be symmetric and of the base's size.
  Square<N> whiten(MatrixRef x) const { return detail::whiten<N>(a_, x); }
  Square<N> unwhiten(const Square<N>& y) const { return detail::unwhiten<N>(a_, y); }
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

/// The symmetric eigensolver for N = 3, 6 and Dynamic, compiled once in whitening.cpp: Householder
/// tridiagonalisation and implicit symmetric QR steps with the Wilkinson shift (Golub and Van Loan,
/// Algorithms 8.3.1 to 8.3.3), the algorithm of Eigen's SelfAdjointEigenSolver, written as plain loops on the
/// fixed-size types (same accuracy: backward stable, eigenvalues to about eps max|y_ij|): 6x6 Log about 1.5x
/// as fast. Cyclic Jacobi, measured too, is slower at 6x6 (about 85 dependent rotations of 2 square roots
/// and 2 divisions each). Falls back to Eigen's solver if the QR sweeps do not converge (30 n of them).
/// 2x2 is in closed form.
template <int N>
EigenDecomposition<N> eigen(const Square<N>& y);

/// Closed form for 2x2: the Jacobi rotation that zeroes the off-diagonal entry. Unlike the quadratic
/// formula it does not cancel in the small eigenvalue of an ill-conditioned matrix.
template <>
inline EigenDecomposition<2> eigen<2>(const Eigen::Matrix2d& y) {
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

extern template EigenDecomposition<3> eigen<3>(const Eigen::Matrix3d&);
extern template EigenDecomposition<6> eigen<6>(const Square<6>&);
extern template EigenDecomposition<Eigen::Dynamic> eigen<Eigen::Dynamic>(const SymMatrix&);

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

// Scalar functions of eigenvalues, for function_of.
struct Log {
  double operator()(double l) const { return std::log(l); }
};
struct Exp {
  double operator()(double l) const { return std::exp(l); }
};
struct Sqrt {
  double operator()(double l) const { return std::sqrt(l); }
};
struct Power {
  double p;
  double operator()(double l) const { return std::pow(l, p); }
};

/// f(y) = V f(Lambda) V^T of a symmetric y. If spd_what is not null, throws InvalidInput naming it unless
/// y is positive definite.
template <int N, class F>
Square<N> function_of(const Square<N>& y, const F& f, const char* spd_what) {
  const auto e = eigen<N>(y);
  if (spd_what) require_positive(e, spd_what);
  return apply(e, f);
}

}  // namespace manip::spd::detail
