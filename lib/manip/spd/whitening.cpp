#include "manip/spd/whitening.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>

namespace manip::spd::detail {

void check_symmetric(MatrixRef m, const char* what) {
  if (m.rows() != m.cols() || m.rows() < 1 || m.rows() > kMaxSpdDim) {
    throw InvalidInput(std::string(what) + ": expected a square matrix of size 1..6, got " +
                       std::to_string(m.rows()) + "x" + std::to_string(m.cols()));
  }
  check_entries(m, what);
}

namespace {

// Eigen's tridiagonalisation and QR: the fallback of eigen<N>.
template <int N>
[[gnu::noinline]] EigenDecomposition<N> qr_eigen(const Square<N>& y) {
  Eigen::SelfAdjointEigenSolver<Square<N>> solver(y.rows());
  solver.compute(y);
  return {solver.eigenvalues(), solver.eigenvectors()};
}

// sqrt(f^2 + g^2) without underflow (the squares of entries below ~1e-154 would vanish).
double pythag(double f, double g) {
  const double r = std::sqrt(f * f + g * g);
  if (r > 1e-150 || (f == 0.0 && g == 0.0)) return r;
  const double af = std::abs(f), ag = std::abs(g), big = std::max(af, ag), small = std::min(af, ag) / big;
  return big * std::sqrt(1.0 + small * small);
}

// Householder reduction of the symmetric a (lower triangle read, scaled to max |a_ij| = 1 by the caller) to
// tridiagonal form, Q accumulated in a: on return a = Q, d the diagonal and e(i) the entry (i, i - 1),
// e(0) = 0 (Numerical Recipes' tred2).
template <int N>
void tridiagonalize(Square<N>& a, Column<N>& d, Column<N>& e) {
  const Eigen::Index n = a.rows();
  for (Eigen::Index i = n - 1; i > 0; --i) {
    const Eigen::Index l = i - 1;
    double h = 0.0;
    if (l > 0) {
      double scale = 0.0;
      for (Eigen::Index k = 0; k < i; ++k) scale += std::abs(a(i, k));
      if (scale == 0.0) {
        e(i) = a(i, l);
      } else {
        for (Eigen::Index k = 0; k < i; ++k) {
          a(i, k) /= scale;
          h += a(i, k) * a(i, k);
        }
        double f = a(i, l);
        double g = f >= 0.0 ? -std::sqrt(h) : std::sqrt(h);
        e(i) = scale * g;
        h -= f * g;
        a(i, l) = f - g;
        f = 0.0;
        const double inverse_h = 1.0 / h;
        for (Eigen::Index j = 0; j < i; ++j) {
          a(j, i) = a(i, j) * inverse_h;
          g = 0.0;
          for (Eigen::Index k = 0; k <= j; ++k) g += a(j, k) * a(i, k);
          for (Eigen::Index k = j + 1; k < i; ++k) g += a(k, j) * a(i, k);
          e(j) = g * inverse_h;
          f += e(j) * a(i, j);
        }
        const double hh = f / (h + h);
        for (Eigen::Index j = 0; j < i; ++j) {
          f = a(i, j);
          e(j) = g = e(j) - hh * f;
          for (Eigen::Index k = 0; k <= j; ++k) a(j, k) -= f * e(k) + g * a(i, k);
        }
      }
    } else {
      e(i) = a(i, l);
    }
    d(i) = h;
  }
  d(0) = 0.0;
  e(0) = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    if (d(i) != 0.0) {
      for (Eigen::Index j = 0; j < i; ++j) {
        double g = 0.0;
        for (Eigen::Index k = 0; k < i; ++k) g += a(i, k) * a(k, j);
        for (Eigen::Index k = 0; k < i; ++k) a(k, j) -= g * a(k, i);
      }
    }
    d(i) = a(i, i);
    a(i, i) = 1.0;
    for (Eigen::Index j = 0; j < i; ++j) a(j, i) = a(i, j) = 0.0;
  }
}

// Implicit QL with Wilkinson-like shifts on the tridiagonal (d, e) of tridiagonalize, rotations
// accumulated in z (Numerical Recipes' tqli). False if an eigenvalue needs more than 30 iterations.
template <int N>
bool tridiagonal_ql(Column<N>& d, Column<N>& e, Square<N>& z) {
  const Eigen::Index n = d.size();
  constexpr double eps = std::numeric_limits<double>::epsilon();
  for (Eigen::Index i = 1; i < n; ++i) e(i - 1) = e(i);
  e(n - 1) = 0.0;
  for (Eigen::Index l = 0; l < n; ++l) {
    int iter = 0;
    Eigen::Index m;
    do {
      for (m = l; m < n - 1; ++m)
        if (std::abs(e(m)) <= eps * (std::abs(d(m)) + std::abs(d(m + 1)))) break;
      if (m == l) break;
      if (iter++ == 30) return false;
      double g = (d(l + 1) - d(l)) / (2.0 * e(l));
      double r = pythag(g, 1.0);
      g = d(m) - d(l) + e(l) / (g + std::copysign(r, g));
      double s = 1.0, c = 1.0, p = 0.0;
      Eigen::Index i = m - 1;
      bool underflow = false;
      for (; i >= l; --i) {
        const double f = s * e(i), b = c * e(i);
        e(i + 1) = r = pythag(f, g);
        if (r == 0.0) {
          d(i + 1) -= p;
          e(m) = 0.0;
          underflow = true;
          break;
        }
        s = f / r;
        c = g / r;
        g = d(i + 1) - p;
        r = (d(i) - g) * s + 2.0 * c * b;
        d(i + 1) = g + (p = s * r);
        g = c * r - b;
        for (Eigen::Index k = 0; k < n; ++k) {
          const double zk = z(k, i + 1);
          z(k, i + 1) = s * z(k, i) + c * zk;
          z(k, i) = c * z(k, i) - s * zk;
        }
      }
      if (underflow) continue;
      d(l) -= p;
      e(l) = g;
      e(m) = 0.0;
    } while (m != l);
  }
  return true;
}

}  // namespace

template <int N>
EigenDecomposition<N> eigen(const Square<N>& y) {
  const Eigen::Index d = y.rows();
  Square<N> a = y;                         // tridiagonalize reads the lower triangle, as Eigen's solver does
  double scale = a.cwiseAbs().maxCoeff();  // to [-1, 1]: no overflow in the squares
  if (scale == 0.0) scale = 1.0;
  a /= scale;
  Column<N> values(d), sub(d);
  tridiagonalize<N>(a, values, sub);
  if (!tridiagonal_ql<N>(values, sub, a)) return qr_eigen<N>(y);  // not seen in the property tests
  return {values * scale, a};
}

template EigenDecomposition<3> eigen<3>(const Eigen::Matrix3d&);
template EigenDecomposition<6> eigen<6>(const Square<6>&);
template EigenDecomposition<Eigen::Dynamic> eigen<Eigen::Dynamic>(const SymMatrix&);

}  // namespace manip::spd::detail
