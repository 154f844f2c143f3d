#pragma once
// Internal to the spd module: W symmetric N x N matrices (N = 2 or 3) held entry by entry in arrays of W
// lanes that Eigen vectorises, for the Chart's block maps (Log, and Log with the transport of GMR). The
// steps are those of whitening.hpp, lane by lane: Y = A^-1 X A^-T, an eigendecomposition Y = V Lambda V^T
// by cyclic Jacobi rotations (that of detail::eigen<2>, on every pair (p, q), V accumulating them), functions
// V f(Lambda) V^T, and A G A^T written in Mandel coordinates (Eq:MandelVector).

#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include "manip/error.hpp"
#include "manip/spd/whitening.hpp"

namespace manip::spd::detail {

template <int W>
using Lanes = Eigen::Array<double, W, 1>;
/// Entry (i, j) of W matrices: m[i][j], lane l holding matrix l.
template <int N, int W>
using LaneMatrix = Lanes<W>[N][N];

/// x[i][j] lane l = the symmetrised (i, j) entry of column first + l of points (N*N x M, one column-major
/// matrix per column) for l < count, and the identity in the other lanes.
template <int N, int W>
void load(MatrixRef points, Eigen::Index first, int count, LaneMatrix<N, W>& x) {
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < N; ++j) x[i][j] = Lanes<W>::Constant(i == j ? 1.0 : 0.0);
  for (int l = 0; l < count; ++l) {
    const double* p = points.col(first + l).data();
    for (int i = 0; i < N; ++i)
      for (int j = 0; j < N; ++j) x[i][j](l) = 0.5 * (p[i + N * j] + p[j + N * i]);
  }
}

/// load for Mandel coordinates (N(N+1)/2 x M, mandel.hpp ordering), zero in the lanes from count on.
template <int N, int W>
void load_mandel(MatrixRef coords, Eigen::Index first, int count, LaneMatrix<N, W>& x) {
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < N; ++j) x[i][j] = Lanes<W>::Zero();
  for (int l = 0; l < count; ++l) {
    const double* c = coords.col(first + l).data();
    int m = 0;
    for (int i = 0; i < N; ++i) x[i][i](l) = c[m++];
    for (int offset = 1; offset < N; ++offset) {
      for (int i = 0; i + offset < N; ++i)
        x[i][i + offset](l) = x[i + offset][i](l) = c[m++] / std::numbers::sqrt2;
    }
  }
}

/// y = A^-1 x A^-T for symmetric x and lower-triangular f = A, symmetrised (whiten, lane by lane).
template <int N, int W>
void whiten_lanes(const Square<N>& f, const LaneMatrix<N, W>& x, LaneMatrix<N, W>& y) {
  LaneMatrix<N, W> z;
  const Eigen::Matrix<double, N, 1> inverse = f.diagonal().cwiseInverse();
  for (int j = 0; j < N; ++j) {  // Z = A^-1 X, then Y = Z A^-T
    for (int i = 0; i < N; ++i) {
      Lanes<W> sum = x[i][j];
      for (int k = 0; k < i; ++k) sum -= f(i, k) * z[k][j];
      z[i][j] = sum * inverse(i);
    }
  }
  for (int r = 0; r < N; ++r) {
    for (int i = 0; i < N; ++i) {
      Lanes<W> sum = z[r][i];
      for (int k = 0; k < i; ++k) sum -= f(i, k) * y[r][k];
      y[r][i] = sum * inverse(i);
    }
  }
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < i; ++j) y[i][j] = y[j][i] = 0.5 * (y[i][j] + y[j][i]);
}

/// Diagonalises y in place by cyclic Jacobi rotations accumulated in v, each off-diagonal entry until it is
/// negligible relative to its diagonal pair (y_pq^2 <= 1e-31 |y_pp y_qq| in every lane: relative accuracy
/// for the small eigenvalues of an ill-conditioned y), for at most 10 sweeps (2x2: one rotation). Throws
/// InvalidInput naming `what` unless every eigenvalue y[i][i] is positive.
template <int N, int W>
void jacobi(LaneMatrix<N, W>& y, LaneMatrix<N, W>& v, const char* what) {
  using L = Lanes<W>;
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < N; ++j) v[i][j] = L::Constant(i == j ? 1.0 : 0.0);
  // A pair already negligible in every lane is skipped; a sweep that skips every pair ends the iteration.
  // 2x2: the one rotation diagonalises exactly, so there is nothing to test.
  for (int sweep = 0; sweep < (N == 2 ? 1 : 10); ++sweep) {
    bool rotated = false;
    for (int p = 0; p < N; ++p) {
      for (int q = p + 1; q < N; ++q) {
        if (N > 2 && (y[p][q].square() <= 1e-31 * (y[p][p] * y[q][q]).abs()).all()) continue;
        rotated = true;
        // t = tan of the rotation angle, |angle| <= pi/4: sgn(theta) / (|theta| + sqrt(theta^2 + 1)) for
        // theta = d / (2 apq), d = y_qq - y_pp, written as 2 sgn(d) apq / (|d| + sqrt(d^2 + 4 apq^2)), which
        // is 0 where apq is (the smallest normal double keeps d = apq = 0 from dividing 0 by 0). Without a
        // division by apq it needs no select, which Eigen evaluates entry by entry.
        const L apq = y[p][q], d = y[q][q] - y[p][p];
        L twice_sign;
        for (int l = 0; l < W; ++l) twice_sign(l) = std::copysign(2.0, d(l));
        const L t = twice_sign * apq /
                    (d.abs() + (d.square() + 4.0 * apq.square()).sqrt() + std::numeric_limits<double>::min());
        const L c = 1.0 / (t.square() + 1.0).sqrt(), s = t * c;
        y[p][p] -= t * apq;
        y[q][q] += t * apq;
        y[p][q] = y[q][p] = L::Zero();
        for (int r = 0; r < N; ++r) {
          if (r == p || r == q) continue;
          const L arp = y[r][p], arq = y[r][q];
          y[r][p] = y[p][r] = c * arp - s * arq;
          y[r][q] = y[q][r] = s * arp + c * arq;
        }
        for (auto& row : v) {
          const L vp = row[p], vq = row[q];
          row[p] = c * vp - s * vq;
          row[q] = s * vp + c * vq;
        }
      }
    }
    if (!rotated) break;
  }
  for (int i = 0; i < N; ++i) {
    if (!(y[i][i] > 0.0).all()) throw InvalidInput(std::string(what) + ": not symmetric positive definite");
  }
}

/// g = V diag(values) V^T (symmetric: the lower triangle is computed and mirrored).
template <int N, int W>
void spectral(const LaneMatrix<N, W>& v, const Lanes<W> (&values)[N], LaneMatrix<N, W>& g) {
  for (int i = 0; i < N; ++i) {
    for (int j = 0; j <= i; ++j) {
      g[i][j] = Lanes<W>::Zero();
      for (int k = 0; k < N; ++k) g[i][j] += v[i][k] * values[k] * v[j][k];
      g[j][i] = g[i][j];
    }
  }
}

/// c = a b, or its lower triangle mirrored if `symmetric` (a b known to be symmetric).
template <int N, int W>
void multiply(const LaneMatrix<N, W>& a, const LaneMatrix<N, W>& b, LaneMatrix<N, W>& c, bool symmetric) {
  for (int i = 0; i < N; ++i) {
    for (int j = 0; j < (symmetric ? i + 1 : N); ++j) {
      c[i][j] = Lanes<W>::Zero();
      for (int k = 0; k < N; ++k) c[i][j] += a[i][k] * b[k][j];
      if (symmetric) c[j][i] = c[i][j];
    }
  }
}

/// h = A g for lower-triangular f = A.
template <int N, int W>
void left_factor(const Square<N>& f, const LaneMatrix<N, W>& g, LaneMatrix<N, W>& h) {
  for (int i = 0; i < N; ++i) {
    for (int j = 0; j < N; ++j) {
      h[i][j] = Lanes<W>::Zero();
      for (int k = 0; k <= i; ++k) h[i][j] += f(i, k) * g[k][j];
    }
  }
}

/// Mandel coordinates (mandel.hpp ordering) of A g A^T, lane l into column first + l of out for l < count.
template <int N, int W>
void store_unwhitened(const Square<N>& f, const LaneMatrix<N, W>& g, Eigen::Index first, int count,
                      Eigen::Ref<Eigen::MatrixXd> out) {
  LaneMatrix<N, W> h;
  left_factor<N, W>(f, g, h);
  const auto entry = [&](int i, int j) {  // (H A^T)_ij
    Lanes<W> sum = Lanes<W>::Zero();
    for (int k = 0; k <= j; ++k) sum += h[i][k] * f(j, k);
    return sum;
  };
  int m = 0;
  for (int i = 0; i < N; ++i, ++m)
    out.row(m).segment(first, count) = entry(i, i).head(count).matrix().transpose();
  for (int offset = 1; offset < N; ++offset) {
    for (int i = 0; i + offset < N; ++i, ++m) {
      const Lanes<W> value = std::numbers::sqrt2 * 0.5 * (entry(i, i + offset) + entry(i + offset, i));
      out.row(m).segment(first, count) = value.head(count).matrix().transpose();
    }
  }
}

}  // namespace manip::spd::detail
