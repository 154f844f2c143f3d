#include "manip/spd/mandel.hpp"

#include <cmath>
#include <numbers>
#include <string>

#include "manip/error.hpp"

namespace manip::mandel {

int dim(int n) {
  for (int d = 1; d <= kMaxSpdDim; ++d) {
    if (size(d) == n) return d;
  }
  throw InvalidInput("Mandel vector of length " + std::to_string(n) +
                     ": expected D(D+1)/2 for some D in 1..6 (1, 3, 6, 10, 15 or 21)");
}

void throw_index_out_of_range(int d) {
  throw InvalidInput("Mandel index out of range for a " + std::to_string(d) + "x" + std::to_string(d) +
                     " matrix");
}

MandelVector vec(MatrixRef s) {
  const int d = static_cast<int>(s.rows());
  if (d != s.cols() || d < 1 || d > kMaxSpdDim) {
    throw InvalidInput("mandel::vec: expected a square matrix of size 1..6, got " + std::to_string(s.rows()) +
                       "x" + std::to_string(s.cols()));
  }
  MandelVector v(size(d));
  int k = 0;
  for (int i = 0; i < d; ++i) v(k++) = s(i, i);
  for (int offset = 1; offset < d; ++offset) {
    for (int i = 0; i + offset < d; ++i)
      v(k++) = std::numbers::sqrt2 * 0.5 * (s(i, i + offset) + s(i + offset, i));
  }
  return v;
}

SymMatrix mat(VectorRef v) {
  const int d = dim(static_cast<int>(v.size()));
  SymMatrix s(d, d);
  int k = 0;
  for (int i = 0; i < d; ++i) s(i, i) = v(k++);
  for (int offset = 1; offset < d; ++offset) {
    for (int i = 0; i + offset < d; ++i) {
      s(i, i + offset) = s(i + offset, i) = v(k++) / std::numbers::sqrt2;
    }
  }
  return s;
}

}  // namespace manip::mandel
