#include "manip/spd/cholesky.hpp"

#include <string>

#include "manip/error.hpp"
#include "manip/spd/mandel.hpp"
#include "manip/spd/whitening.hpp"

namespace manip::spd {

namespace {

void require_lower_factor(MatrixRef l, const char* what) {
  if (l.rows() != l.cols() || l.rows() < 1 || l.rows() > kMaxSpdDim) {
    throw InvalidInput(std::string(what) + ": expected a square matrix of size 1..6");
  }
  if (!l.allFinite()) throw InvalidInput(std::string(what) + ": has a non-finite entry");
  if (!(l.diagonal().array() > 0.0).all()) throw InvalidInput(std::string(what) + ": diagonal not positive");
}

}  // namespace

SymMatrix cholesky(MatrixRef s) {
  const detail::Whitener<> w(s, "spd::cholesky");
  return w.llt().matrixL();
}

MandelVector cholesky_vec(MatrixRef l) {
  const int d = static_cast<int>(l.rows());
  if (d != l.cols() || d < 1 || d > kMaxSpdDim) {
    throw InvalidInput("spd::cholesky_vec: expected a square matrix of size 1..6");
  }
  MandelVector v(mandel::size(d));
  int k = 0;
  for (int j = 0; j < d; ++j) {
    for (int i = j; i < d; ++i) v(k++) = l(i, j);
  }
  return v;
}

SymMatrix cholesky_unvec(VectorRef v) {
  const int d = mandel::dim(static_cast<int>(v.size()));
  SymMatrix l = SymMatrix::Zero(d, d);
  int k = 0;
  for (int j = 0; j < d; ++j) {
    for (int i = j; i < d; ++i) l(i, j) = v(k++);
  }
  return l;
}

SymMatrix cholesky_derivative(MatrixRef l, MatrixRef ds) {
  require_lower_factor(l, "spd::cholesky_derivative: factor");
  detail::check_symmetric(ds, "spd::cholesky_derivative: derivative");
  if (ds.rows() != l.rows()) throw InvalidInput("spd::cholesky_derivative: matrices of different sizes");
  const auto lower = l.triangularView<Eigen::Lower>();
  SymMatrix x = lower.solve(ds);
  x = lower.solve(x.transpose()).eval();  // L^-1 ds L^-T
  SymMatrix phi = x.triangularView<Eigen::StrictlyLower>();
  phi.diagonal() = 0.5 * x.diagonal();
  return lower * phi;
}

}  // namespace manip::spd
