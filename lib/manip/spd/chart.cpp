#include "manip/spd/chart.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <string>

#include "manip/error.hpp"
#include "manip/spd/lanes.hpp"
#include "manip/spd/whitening.hpp"

namespace manip::spd {

using detail::Size;
using detail::Square;
using detail::with_size;

namespace {

void require_size(MatrixRef x, int d, const char* what) {
  if (x.rows() != d || x.cols() != d) {
    throw InvalidInput(std::string(what) + ": expected a " + std::to_string(d) + "x" + std::to_string(d) +
                       " matrix, got " + std::to_string(x.rows()) + "x" + std::to_string(x.cols()));
  }
}

// Mandel coordinates of Log_base(x) = A log(A^-1 x A^-T) A^T into out (Eq:SPDmaps, Eq:MandelVector).
template <int N>
void log_mandel_at(const Square<N>& a, MatrixRef x, double* out) {
  const Square<N> log_y =
      detail::function_of<N>(detail::whiten<N>(a, x), detail::Log{}, "spd::Chart::log_mandel: point");
  detail::to_mandel<N>(detail::unwhiten<N>(a, log_y), out);
}

// e^W of a symmetric W. Within kTaylorRadius of zero (Frobenius norm) the Taylor polynomial of degree 8:
// its remainder, about |W|^9 / 9! <= 3e-17, is below half an ulp of 1, so it is the exponential to
// rounding, without an eigendecomposition. Up to 2^kMaxSquarings times that radius, by scaling and
// squaring, e^W = (e^(W / 2^s))^(2^s) (each squaring doubles the relative rounding error, at most 16 eps
// here). Elsewhere V e^Lambda V^T.
constexpr double kTaylorRadius = 0.06;
constexpr int kMaxSquarings = 4;

template <int N>
Square<N> exp_whitened(const Square<N>& w) {
  const double norm = w.norm();
  int squarings = 0;
  while (norm > std::ldexp(kTaylorRadius, squarings) && squarings <= kMaxSquarings) ++squarings;
  if (squarings > kMaxSquarings) return detail::function_of<N>(w, detail::Exp{}, nullptr);
  // Paterson-Stockmeyer: sum_k V^k / k! = A0 + V^4 A1 with A0, A1 in I, V, V^2, V^3 (and V^4 / 8! in A1),
  // four products, for V = W / 2^s.
  const Square<N> v = std::ldexp(1.0, -squarings) * w;
  const Square<N> identity = Square<N>::Identity(w.rows(), w.cols());
  const Square<N> v2 = v * v, v3 = v2 * v, v4 = v2 * v2;
  const Square<N> a0 = identity + v + v2 / 2.0 + v3 / 6.0;
  const Square<N> a1 = identity / 24.0 + v / 120.0 + v2 / 720.0 + v3 / 5040.0 + v4 / 40320.0;
  Square<N> p = a0 + v4 * a1;
  for (int i = 0; i < squarings; ++i) p = (p * p).eval();
  return 0.5 * (p + p.transpose());
}

// log_mandel_at<N> (N = 2 or 3) of the kBlock columns of points from column `first`, in lanes (lanes.hpp):
// Log = A V log(Lambda) V^T A^T.
constexpr int kBlock = 8;

template <int N>
void log_mandel_block(const Square<N>& f, MatrixRef points, Eigen::Index first,
                      Eigen::Ref<Eigen::MatrixXd> out) {
  using detail::Lanes;
  detail::LaneMatrix<N, kBlock> x, y, v;
  detail::load<N, kBlock>(points, first, kBlock, x);
  detail::whiten_lanes<N, kBlock>(f, x, y);
  detail::jacobi<N, kBlock>(y, v, "spd::Chart::log_mandel: point");
  Lanes<kBlock> logs[N];
  // libm's log lane by lane: Eigen's vectorised log (a rational approximation with a division) took 9 %
  // longer over the whole 2x2 fit, though fewer instructions.
  for (int i = 0; i < N; ++i) logs[i] = y[i][i].unaryExpr([](double e) { return std::log(e); });
  detail::spectral<N, kBlock>(v, logs, x);
  detail::store_unwhitened<N, kBlock>(f, x, first, kBlock, out);
}

// log_and_transport (GMR's update, Eq:SPD_GMRmeanParam) of the columns first .. first + count (count <=
// kTransportBlock) in lanes (lanes.hpp), as the one-point path computes it: Log + transport =
// A (log(Y) + Y^-1/2 (A^-1 U A^-T) Y^-1/2) A^T, and the roots Y^-1/2. 4 lanes: the blocks are bound by
// throughput (8 lanes take twice as long) and a GMR query has about 4 components with weight.
constexpr int kTransportBlock = 4;

template <int N>
void log_and_transport_block(const Square<N>& f, MatrixRef points, MatrixRef tangents, Eigen::Index first,
                             int count, Eigen::Ref<Eigen::MatrixXd> out, SymMatrix* roots) {
  constexpr int W = kTransportBlock;
  using detail::Lanes;
  detail::LaneMatrix<N, W> x, y, v, root, product;
  detail::load<N, W>(points, first, count, x);
  detail::whiten_lanes<N, W>(f, x, y);
  detail::jacobi<N, W>(y, v, "spd::Chart::log_and_transport: point");
  Lanes<W> logs[N], inverse_roots[N];
  for (int i = 0; i < N; ++i) {
    logs[i] = y[i][i].unaryExpr([](double e) { return std::log(e); });  // libm's, as in log_mandel_block
    inverse_roots[i] = 1.0 / y[i][i].sqrt();
  }
  detail::spectral<N, W>(v, inverse_roots, root);  // Y^-1/2
  detail::load_mandel<N, W>(tangents, first, count, x);
  detail::whiten_lanes<N, W>(f, x, y);
  detail::multiply<N, W>(root, y, product, false);
  detail::multiply<N, W>(product, root, y, true);
  detail::spectral<N, W>(v, logs, x);
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < N; ++j) x[i][j] += y[i][j];
  detail::store_unwhitened<N, W>(f, x, first, count, out);
  for (int l = 0; l < count; ++l) {
    SymMatrix& r = roots[first + l];
    r.resize(N, N);
    for (int i = 0; i < N; ++i)
      for (int j = 0; j < N; ++j) r(i, j) = root[i][j](l);
  }
}

}  // namespace

Chart::Chart(MatrixRef base) { reset(base); }

void Chart::reset(MatrixRef base) {
  with_size(base.rows(),
            [&]<int N>(Size<N>) { factor_ = detail::Whitener<N>(base, "spd::Chart: base").factor(); });
}

SymMatrix Chart::log(MatrixRef x) const {
  detail::check_symmetric(x, "spd::Chart::log: point");
  require_size(x, dim(), "spd::Chart::log");
  return with_size(dim(), [&]<int N>(Size<N>) -> SymMatrix {
    const Square<N> a = detail::view<N>(factor_);
    return detail::unwhiten<N>(
        a, detail::function_of<N>(detail::whiten<N>(a, x), detail::Log{}, "spd::Chart::log: point"));
  });
}

SymMatrix Chart::exp(MatrixRef u) const {
  detail::check_symmetric(u, "spd::Chart::exp: tangent vector");
  require_size(u, dim(), "spd::Chart::exp");
  return with_size(dim(), [&]<int N>(Size<N>) -> SymMatrix {
    const Square<N> a = detail::view<N>(factor_);
    return detail::unwhiten<N>(a, detail::function_of<N>(detail::whiten<N>(a, u), detail::Exp{}, nullptr));
  });
}

void Chart::log_mandel(MatrixRef x, Eigen::Ref<Eigen::VectorXd> out) const {
  with_size(dim(), [&]<int N>(Size<N>) { log_mandel_at<N>(detail::view<N>(factor_), x, out.data()); });
}

void Chart::log_mandel_many(MatrixRef points, Eigen::Ref<Eigen::MatrixXd> out) const {
  const int d = dim();
  with_size(d, [&]<int N>(Size<N>) {
    const Square<N> a = detail::view<N>(factor_);
    Eigen::Index j = 0;
    if constexpr (N == 2 || N == 3) {
      for (; j + kBlock <= points.cols(); j += kBlock) log_mandel_block<N>(a, points, j, out);
    }
    for (; j < points.cols(); ++j) {
      log_mandel_at<N>(a, Eigen::Map<const Eigen::MatrixXd>(points.col(j).data(), d, d), out.col(j).data());
    }
  });
}

void Chart::advance(VectorRef v, Eigen::Ref<Eigen::MatrixXd> out) {
  with_size(dim(), [&]<int N>(Size<N>) {
    const Square<N> a = detail::view<N>(factor_);
    const Square<N> w = detail::whiten<N>(a, detail::from_mandel<N>(v.data(), dim()));
    const Square<N> e = exp_whitened<N>(w);
    const Eigen::LLT<Square<N>> llt(e);
    if (llt.info() != Eigen::Success || !e.allFinite()) {
      throw ComputationError("spd::Chart::advance: the exponential of a step of whitened norm " +
                             std::to_string(w.norm()) + " is not a representable SPD matrix");
    }
    out = detail::unwhiten<N>(a, e);
    const Square<N> l = llt.matrixL();
    factor_ = a * l;
  });
}

void Chart::log_and_transport(MatrixRef x, VectorRef u, Eigen::Ref<Eigen::VectorXd> out,
                              SymMatrix& root) const {
  with_size(dim(), [&]<int N>(Size<N>) {
    const Square<N> a = detail::view<N>(factor_);
    const auto e = detail::eigen<N>(detail::whiten<N>(a, x));
    detail::require_positive(e, "spd::Chart::log_and_transport: point");
    const Square<N> root_inverse = detail::apply(e, [](double l) { return 1.0 / std::sqrt(l); });
    const Square<N> v = detail::whiten<N>(a, detail::from_mandel<N>(u.data(), dim()));
    const Square<N> sum = detail::apply(e, detail::Log{}) + root_inverse * v * root_inverse;
    detail::to_mandel<N>(detail::unwhiten<N>(a, sum), out.data());
    root = root_inverse;
  });
}

void Chart::transport_factor(const SymMatrix& root, SymMatrix& factor) const {
  with_size(dim(), [&]<int N>(Size<N>) {
    const Square<N> a = detail::view<N>(factor_);
    const Square<N> a_root = a * detail::view<N>(root);
    // E A = A Y^-1/2, solved row by row by back substitution (A lower triangular).
    const Eigen::Index d = a.rows();
    factor.resize(d, d);
    for (Eigen::Index r = 0; r < d; ++r) {
      for (Eigen::Index i = d - 1; i >= 0; --i) {
        double sum = a_root(r, i);
        for (Eigen::Index k = i + 1; k < d; ++k) sum -= factor(r, k) * a(k, i);
        factor(r, i) = sum / a(i, i);
      }
    }
  });
}

void Chart::log_and_transport_many(MatrixRef points, MatrixRef tangents, Eigen::Ref<Eigen::MatrixXd> out,
                                   SymMatrix* roots) const {
  const int d = dim();
  with_size(d, [&]<int N>(Size<N>) {
    const Square<N> a = detail::view<N>(factor_);
    if constexpr (N == 2 || N == 3) {
      for (Eigen::Index j = 0; j < points.cols(); j += kTransportBlock) {
        const int count = static_cast<int>(std::min<Eigen::Index>(kTransportBlock, points.cols() - j));
        log_and_transport_block<N>(a, points, tangents, j, count, out, roots);
      }
    } else {
      for (Eigen::Index j = 0; j < points.cols(); ++j) {
        log_and_transport(Eigen::Map<const Eigen::MatrixXd>(points.col(j).data(), d, d), tangents.col(j),
                          out.col(j), roots[j]);
      }
    }
  });
}

}  // namespace manip::spd
