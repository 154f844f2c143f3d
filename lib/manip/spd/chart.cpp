#include "manip/spd/chart.hpp"

#include <cmath>
#include <numbers>
#include <string>

#include "manip/error.hpp"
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

// log_mandel_at<N> (N = 2 or 3) of the kBlock columns of points (N*N x M, one matrix per column) from
// column `first`, lane by lane in arrays that Eigen vectorises, logarithm included: Y = A^-1 X A^-T as
// detail::whiten, then cyclic Jacobi rotations (that of detail::eigen<2>, on every pair (p, q), V
// accumulating them) until every off-diagonal entry is negligible relative to its diagonal pair
// (y_pq^2 <= 1e-31 |y_pp y_qq| in every lane: relative accuracy for the small eigenvalues of an
// ill-conditioned Y) or for at most kMaxSweeps sweeps (2x2: one rotation), and Log = A V log(Lambda) V^T A^T.
constexpr int kBlock = 8;
constexpr int kMaxSweeps = 10;
using Lanes = Eigen::Array<double, kBlock, 1>;

template <int N>
void log_mandel_block(const Square<N>& f, MatrixRef points, Eigen::Index first,
                      Eigen::Ref<Eigen::MatrixXd> out) {
  Lanes z[N][N], y[N][N], v[N][N];
  const Eigen::Matrix<double, N, 1> inverse = f.diagonal().cwiseInverse();
  for (int j = 0; j < N; ++j) {  // Z = A^-1 X (X symmetrised), then Y = Z A^-T
    for (int i = 0; i < N; ++i) {
      Lanes sum = 0.5 * (points.row(i + N * j).segment(first, kBlock).transpose().array() +
                         points.row(j + N * i).segment(first, kBlock).transpose().array());
      for (int k = 0; k < i; ++k) sum -= f(i, k) * z[k][j];
      z[i][j] = sum * inverse(i);
    }
  }
  for (int r = 0; r < N; ++r) {
    for (int i = 0; i < N; ++i) {
      Lanes sum = z[r][i];
      for (int k = 0; k < i; ++k) sum -= f(i, k) * y[r][k];
      y[r][i] = sum * inverse(i);
    }
  }
  for (int i = 0; i < N; ++i) {
    for (int j = 0; j < i; ++j) y[i][j] = y[j][i] = 0.5 * (y[i][j] + y[j][i]);
    for (int j = 0; j < N; ++j) v[i][j] = Lanes::Constant(i == j ? 1.0 : 0.0);
  }
  for (int sweep = 0; sweep < kMaxSweeps; ++sweep) {
    bool converged = true;
    for (int p = 0; p < N; ++p)
      for (int q = p + 1; q < N; ++q)
        converged = converged && (y[p][q].square() <= 1e-31 * (y[p][p] * y[q][q]).abs()).all();
    if (converged) break;
    for (int p = 0; p < N; ++p) {
      for (int q = p + 1; q < N; ++q) {
        const Lanes apq = y[p][q], theta = 0.5 * (y[q][q] - y[p][p]) / apq;
        const Lanes sign = (theta >= 0.0).select(Lanes::Ones(), -Lanes::Ones());
        const Lanes t =
            (apq == 0.0).select(Lanes::Zero(), sign / (theta.abs() + (theta.square() + 1.0).sqrt()));
        const Lanes c = 1.0 / (t.square() + 1.0).sqrt(), s = t * c;
        y[p][p] -= t * apq;
        y[q][q] += t * apq;
        y[p][q] = y[q][p] = Lanes::Zero();
        for (int r = 0; r < N; ++r) {
          if (r == p || r == q) continue;
          const Lanes arp = y[r][p], arq = y[r][q];
          y[r][p] = y[p][r] = c * arp - s * arq;
          y[r][q] = y[q][r] = s * arp + c * arq;
        }
        for (auto& row : v) {
          const Lanes vp = row[p], vq = row[q];
          row[p] = c * vp - s * vq;
          row[q] = s * vp + c * vq;
        }
      }
    }
  }
  Lanes logs[N];
  for (int i = 0; i < N; ++i) {
    if (!(y[i][i] > 0.0).all())
      throw InvalidInput("spd::Chart::log_mandel: point: not symmetric positive definite");
    logs[i] = y[i][i].log();
  }
  Lanes g[N][N], h[N][N];  // G = V log(Lambda) V^T, H = A G, Log = H A^T
  for (int i = 0; i < N; ++i) {
    for (int j = 0; j < N; ++j) {
      g[i][j] = Lanes::Zero();
      for (int k = 0; k < N; ++k) g[i][j] += v[i][k] * logs[k] * v[j][k];
    }
  }
  for (int i = 0; i < N; ++i) {
    for (int j = 0; j < N; ++j) {
      h[i][j] = Lanes::Zero();
      for (int k = 0; k <= i; ++k) h[i][j] += f(i, k) * g[k][j];
    }
  }
  const auto log_entry = [&](int i, int j) {
    Lanes sum = Lanes::Zero();
    for (int k = 0; k <= j; ++k) sum += h[i][k] * f(j, k);
    return sum;
  };
  int m = 0;  // mandel.hpp ordering: the diagonal, then the off-diagonals by distance from it
  for (int i = 0; i < N; ++i) out.row(m++).segment(first, kBlock) = log_entry(i, i).matrix().transpose();
  for (int offset = 1; offset < N; ++offset) {
    for (int i = 0; i + offset < N; ++i) {
      const Lanes value = std::numbers::sqrt2 * 0.5 * (log_entry(i, i + offset) + log_entry(i + offset, i));
      out.row(m++).segment(first, kBlock) = value.matrix().transpose();
    }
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

void Chart::exp_mandel(VectorRef v, Eigen::Ref<Eigen::MatrixXd> out) const {
  with_size(dim(), [&]<int N>(Size<N>) {
    const Square<N> a = detail::view<N>(factor_);
    const Square<N> u = detail::from_mandel<N>(v.data(), dim());
    out = detail::unwhiten<N>(a, detail::function_of<N>(detail::whiten<N>(a, u), detail::Exp{}, nullptr));
  });
}

void Chart::log_and_transport(MatrixRef x, VectorRef u, Eigen::Ref<Eigen::VectorXd> out,
                              SymMatrix& factor) const {
  with_size(dim(), [&]<int N>(Size<N>) {
    const Square<N> a = detail::view<N>(factor_);
    const auto e = detail::eigen<N>(detail::whiten<N>(a, x));
    detail::require_positive(e, "spd::Chart::log_and_transport: point");
    const Square<N> root_inverse = detail::apply(e, [](double l) { return 1.0 / std::sqrt(l); });
    const Square<N> v = detail::whiten<N>(a, detail::from_mandel<N>(u.data(), dim()));
    const Square<N> sum = detail::apply(e, detail::Log{}) + root_inverse * v * root_inverse;
    detail::to_mandel<N>(detail::unwhiten<N>(a, sum), out.data());
    const Square<N> a_root = a * root_inverse;
    // E = A Y^-1/2 A^-1 = (A^-T (A Y^-1/2)^T)^T
    factor = a.template triangularView<Eigen::Lower>().transpose().solve(a_root.transpose()).transpose();
  });
}

}  // namespace manip::spd
