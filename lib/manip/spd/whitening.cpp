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

// Householder tridiagonalisation (Golub and Van Loan, Matrix Computations, 4th ed., Algorithm 8.3.1) of the
// symmetric a, overwritten: a = Q T Q^T with T's diagonal in d and its subdiagonal in e (e(k) = T(k + 1, k),
// e(n - 1) unused) and Q in q. Step k reflects column k below its subdiagonal onto e_1 with
// H = I - beta v v^T and updates the trailing block as H A22 H = A22 - v w^T - w v^T,
// w = p - (beta p.v / 2) v, p = beta A22 v.
template <int N>
void tridiagonalize(Square<N>& a, Column<N>& d, Column<N>& e, Square<N>& q) {
  const Eigen::Index n = a.rows();
  q.setIdentity();
  Column<N> v(n), w(n);
  for (Eigen::Index k = 0; k + 2 < n; ++k) {
    d(k) = a(k, k);
    const double x0 = a(k + 1, k);
    double tail = 0.0;  // |column k below (k + 1, k)|^2
    for (Eigen::Index i = k + 2; i < n; ++i) tail += a(i, k) * a(i, k);
    if (tail == 0.0) {  // already tridiagonal in this column: H = I
      e(k) = x0;
      continue;
    }
    const double norm = std::sqrt(x0 * x0 + tail);
    const double alpha = x0 > 0.0 ? -norm : norm;  // the sign that avoids cancellation in v(k + 1)
    v(k + 1) = x0 - alpha;
    for (Eigen::Index i = k + 2; i < n; ++i) v(i) = a(i, k);
    const double beta = 2.0 / (v(k + 1) * v(k + 1) + tail);
    double pv = 0.0;
    for (Eigen::Index i = k + 1; i < n; ++i) {
      double s = 0.0;
      for (Eigen::Index j = k + 1; j < n; ++j) s += a(i, j) * v(j);
      w(i) = beta * s;
      pv += w(i) * v(i);
    }
    const double half = 0.5 * beta * pv;
    for (Eigen::Index i = k + 1; i < n; ++i) w(i) -= half * v(i);
    for (Eigen::Index i = k + 1; i < n; ++i)
      for (Eigen::Index j = k + 1; j < n; ++j) a(i, j) -= v(i) * w(j) + w(i) * v(j);
    e(k) = alpha;
    for (Eigen::Index r = 0; r < n; ++r) {  // Q <- Q H
      double s = 0.0;
      for (Eigen::Index j = k + 1; j < n; ++j) s += q(r, j) * v(j);
      s *= beta;
      for (Eigen::Index j = k + 1; j < n; ++j) q(r, j) -= s * v(j);
    }
  }
  if (n >= 2) {
    d(n - 2) = a(n - 2, n - 2);
    e(n - 2) = a(n - 1, n - 2);
  }
  d(n - 1) = a(n - 1, n - 1);
}

// q <- q R^T for the rotation R = [c s; -s c] on rows k, k + 1.
template <int N>
void rotate_columns(Square<N>& q, Eigen::Index k, double c, double s) {
  const Column<N> q0 = q.col(k);
  q.col(k) = c * q0 + s * q.col(k + 1);
  q.col(k + 1) = c * q.col(k + 1) - s * q0;
}

// The shift of a sweep on the unreduced block [lo, hi]: Halley's method from the Wilkinson shift on the
// block's characteristic polynomial p(mu) = det(T - mu I), with p' and p'' by the three-term recurrence
// of the leading principal minors (Golub and Van Loan, Section 8.4.1) differentiated. With an eigenvalue
// as the shift, the sweep deflates the last row in one step (exactly so in exact arithmetic) instead of
// the two to five that the Wilkinson shift takes while it is poor. p has real roots only, so
// p'^2 >= p p'' (Laguerre's inequality) and the step 2 p p' / (2 p'^2 - p p'') is finite but where
// p' = 0 (then mu is kept). Up to 3 steps, the last one below 1e-6 |mu| (Halley's convergence is
// cubic: the next would be below eps |mu|).
template <int N>
double halley_shift(const Column<N>& d, const Column<N>& e, Eigen::Index lo, Eigen::Index hi, double mu) {
  for (int step = 0; step < 3; ++step) {
    // p, p', p'' of the leading 1x1 block (p1, ...) and of the 0x0 one (p0, ...)
    double p0 = 1.0, p1 = d(lo) - mu, dp0 = 0.0, dp1 = -1.0, ddp0 = 0.0, ddp1 = 0.0;
    for (Eigen::Index k = lo + 1; k <= hi; ++k) {
      const double ee = e(k - 1) * e(k - 1), dk = d(k) - mu;
      const double p2 = dk * p1 - ee * p0, dp2 = dk * dp1 - p1 - ee * dp0,
                   ddp2 = dk * ddp1 - 2.0 * dp1 - ee * ddp0;
      p0 = p1;
      p1 = p2;
      dp0 = dp1;
      dp1 = dp2;
      ddp0 = ddp1;
      ddp1 = ddp2;
    }
    const double delta = 2.0 * p1 * dp1 / (2.0 * dp1 * dp1 - p1 * ddp1);
    if (!std::isfinite(delta)) break;
    mu -= delta;
    if (std::abs(delta) <= 1e-6 * std::abs(mu)) break;
  }
  return mu;
}

// Implicit symmetric QR steps (Golub and Van Loan, Algorithms 8.3.2 and 8.3.3) with the Wilkinson shift
// refined by halley_shift, on the tridiagonal (d, e) of tridiagonalize: the unreduced block [lo, hi] ending
// at the last undeflated row is swept by Givens rotations that chase the bulge down, each accumulated into
// the columns of q; a 2x2 block is diagonalised by one Jacobi rotation instead. e(k) deflates once
// |e(k)| <= eps (|d(k)| + |d(k + 1)|). On return d holds the eigenvalues. False if they take more than
// 30 n sweeps.
//
// The sweep is a chain of dependent rotations. The updates of T need only c^2, s^2 and c s, which are x^2,
// z^2 and x z over r^2 = x^2 + z^2, and the next rotation's z^2 is s^2 e(k + 1)^2: one division per
// rotation on the chain, while r = sqrt(r^2), c = x / r, s = z / r and the next z = sign(s e(k + 1))
// sqrt(z^2) run beside it (z from z^2 rather than as s e(k + 1), so that c^2 + s^2 = 1 to rounding and Q
// stays as orthonormal as with the textbook rotation). The sweep's rotations are applied to Q after it,
// off the chain.
template <int N>
bool tridiagonal_qr(Column<N>& d, Column<N>& e, Square<N>& q) {
  const Eigen::Index n = d.size();
  constexpr double eps = std::numeric_limits<double>::epsilon();
  const auto negligible = [&](Eigen::Index k) {
    return std::abs(e(k)) <= eps * (std::abs(d(k)) + std::abs(d(k + 1))) ||
           std::abs(e(k)) < std::numeric_limits<double>::min();
  };
  Eigen::Index hi = n - 1;
  int sweeps = 0;
  while (hi > 0) {
    if (negligible(hi - 1)) {
      e(hi - 1) = 0.0;
      --hi;
      continue;
    }
    if (++sweeps > 30 * n) return false;
    Eigen::Index lo = hi - 1;
    while (lo > 0 && !negligible(lo - 1)) --lo;
    const double t = 0.5 * (d(hi - 1) - d(hi)), b = e(hi - 1);
    if (lo == hi - 1) {  // the rotation that zeroes b, as eigen<2>; |theta| <= 1 / (2 eps)
      const double theta = -t / b;
      const double tangent = std::copysign(1.0, theta) / (std::abs(theta) + std::sqrt(theta * theta + 1.0));
      const double c = 1.0 / std::sqrt(tangent * tangent + 1.0), s = tangent * c;
      d(lo) -= tangent * b;
      d(hi) += tangent * b;
      e(lo) = 0.0;
      rotate_columns<N>(q, lo, c, -s);
      continue;
    }
    // The eigenvalue of the trailing 2x2 block nearer d(hi), refined.
    const double mu =
        halley_shift<N>(d, e, lo, hi, d(hi) - b * b / (t + std::copysign(std::sqrt(t * t + b * b), t)));
    double x = d(lo) - mu, z = e(lo), zz = z * z;
    Column<N> cosines(n), sines(n);  // of the sweep's rotations, for Q
    for (Eigen::Index k = lo; k < hi; ++k) {
      // R = [c s; -s c] on rows and columns k, k + 1 takes (x, z) to (r, 0): T <- R T R^T, Q <- Q R^T.
      const double xx = x * x, r2 = xx + zz;
      double cc = 1.0, ss = 0.0, cs = 0.0, c = 1.0, s = 0.0;
      if (r2 != 0.0) {
        const double inverse2 = 1.0 / r2, r = std::sqrt(r2);
        cc = xx * inverse2;
        ss = zz * inverse2;
        cs = x * z * inverse2;
        c = x / r;  // divided, not multiplied by r / r^2: orthonormal Q to a few ulps
        s = z / r;
        if (k > lo) e(k - 1) = r;
      }
      const double dk = d(k), dk1 = d(k + 1), ek = e(k);
      d(k) = cc * dk + 2.0 * cs * ek + ss * dk1;
      d(k + 1) = ss * dk - 2.0 * cs * ek + cc * dk1;
      e(k) = cs * (dk1 - dk) + (cc - ss) * ek;
      if (k + 1 < hi) {
        const double ek1 = e(k + 1);
        x = e(k);
        zz = ss * (ek1 * ek1);
        z = std::copysign(std::sqrt(zz), s * ek1);  // the bulge T(k, k + 2)
        e(k + 1) = c * ek1;
      }
      cosines(k) = c;
      sines(k) = s;
    }
    for (Eigen::Index k = lo; k < hi; ++k) rotate_columns<N>(q, k, cosines(k), sines(k));
  }
  return true;
}

}  // namespace

template <int N>
EigenDecomposition<N> eigen(const Square<N>& y) {
  const Eigen::Index n = y.rows();
  Square<N> a = y.template selfadjointView<Eigen::Lower>();  // the lower triangle, as Eigen's solver reads
  double scale = a.cwiseAbs().maxCoeff();                    // to [-1, 1]: no overflow in the squares
  if (scale == 0.0) scale = 1.0;
  a /= scale;
  Column<N> values(n), sub(n);
  Square<N> vectors(n, n);
  tridiagonalize<N>(a, values, sub, vectors);
  if (!tridiagonal_qr<N>(values, sub, vectors)) return qr_eigen<N>(y);  // not seen in the property tests
  return {values * scale, vectors};
}

template EigenDecomposition<3> eigen<3>(const Eigen::Matrix3d&);
template EigenDecomposition<6> eigen<6>(const Square<6>&);
template EigenDecomposition<Eigen::Dynamic> eigen<Eigen::Dynamic>(const SymMatrix&);

}  // namespace manip::spd::detail
