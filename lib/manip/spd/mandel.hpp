#pragma once
// Mandel coordinates of symmetric matrices (Eq:MandelVector, GUIDE section 4): the diagonal first, then
// the sqrt(2)-scaled off-diagonals superdiagonal by superdiagonal,
//   2x2: [m11, m22, sqrt2 m12];  3x3: [m11, m22, m33, sqrt2 m12, sqrt2 m23, sqrt2 m13].
// The map is an isometry: the Frobenius norm of S equals the 2-norm of vec(S).

#include <utility>

#include "manip/spd/types.hpp"

namespace manip::mandel {

/// Length D(D+1)/2 of the Mandel vector of a D x D symmetric matrix.
constexpr int size(int dim) { return dim * (dim + 1) / 2; }

/// Throws InvalidInput: a Mandel index out of range for a dim x dim matrix.
[[noreturn]] void throw_index_out_of_range(int dim);

/// D such that size(D) == n; throws InvalidInput if n is not a triangular number <= 21.
int dim(int n);

/// Row/column (i, j), i <= j, of the k-th Mandel coordinate of a D x D matrix; throws InvalidInput for k
/// out of range. constexpr, so that fixed-size code can tabulate it at compile time.
constexpr std::pair<int, int> index(int dim, int k) {
  if (k < dim) return {k, k};
  k -= dim;
  for (int offset = 1; offset < dim; ++offset) {
    const int count = dim - offset;  // entries on this superdiagonal
    if (k < count) return {k, k + offset};
    k -= count;
  }
  throw_index_out_of_range(dim);
}

/// Mandel vector of the symmetric part (s + s^T)/2 of s (D <= 6); throws InvalidInput if s is not square.
MandelVector vec(MatrixRef s);

/// Symmetric matrix of the Mandel vector v; throws InvalidInput if its length is not D(D+1)/2.
SymMatrix mat(VectorRef v);

/// Mandel matrix T of a linear map f on D x D symmetric matrices: vec(f(U)) = T vec(U).
/// f is called with a SymMatrix and must return something assignable to a SymMatrix.
template <class LinearMap>
MandelMatrix matrix_of(int dim, LinearMap&& f) {
  const int n = size(dim);
  MandelMatrix t(n, n);
  MandelVector e = MandelVector::Zero(n);
  for (int k = 0; k < n; ++k) {
    e.setZero();
    e(k) = 1.0;
    const SymMatrix image = f(mat(e));
    t.col(k) = vec(image);
  }
  return t;
}

}  // namespace manip::mandel
