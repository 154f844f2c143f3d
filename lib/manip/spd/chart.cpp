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

// log_mandel_at<2> of the kBlock columns of points (4 x N, a 2x2 matrix per column) from column `first`,
// lane by lane in arrays that Eigen vectorises, logarithm included. With the factor A = [a 0; b c],
// Y = A^-1 X A^-T = V diag(l) V^T by the Jacobi rotation of detail::eigen<2> (tangent t, cs^2 = 1 / (1 +
// t^2), sn = t cs), log(Y) = sum_i log(l_i) v_i v_i^T and Log = A log(Y) A^T, entry by entry.
constexpr int kBlock = 8;
using Lanes = Eigen::Array<double, kBlock, 1>;

void log_mandel_block_2x2(const Square<2>& f, MatrixRef points, Eigen::Index first,
                          Eigen::Ref<Eigen::MatrixXd> out) {
  const double a = f(0, 0), b = f(1, 0), c = f(1, 1), ia = 1.0 / a, ic = 1.0 / c;
  const auto row = [&](int r) -> Lanes { return points.row(r).segment(first, kBlock).transpose().array(); };
  const Lanes x00 = row(0), x01 = 0.5 * (row(1) + row(2)), x11 = row(3);
  // Z = A^-1 X, then Y = Z A^-T, as detail::whiten.
  const Lanes z00 = x00 * ia, z01 = x01 * ia, z10 = (x01 - b * z00) * ic, z11 = (x11 - b * z01) * ic;
  const Lanes y00 = z00 * ia, y10 = z10 * ia, y11 = (z11 - b * y10) * ic;
  const Lanes y01 = 0.5 * ((z01 - b * y00) * ic + y10);
  const Lanes theta = 0.5 * (y11 - y00) / y01;
  const Lanes sign = (theta >= 0.0).select(Lanes::Ones(), -Lanes::Ones());
  const Lanes t = (y01 == 0.0).select(Lanes::Zero(), sign / (theta.abs() + (theta.square() + 1.0).sqrt()));
  const Lanes la = y00 - t * y01, lb = y11 + t * y01;
  if (!((la > 0.0) && (lb > 0.0)).all()) {
    throw InvalidInput("spd::Chart::log_mandel: point: not symmetric positive definite");
  }
  const Lanes fa = la.log(), fb = lb.log();
  const Lanes c2 = 1.0 / (1.0 + t.square()), s2 = t.square() * c2;
  const Lanes g00 = fa * c2 + fb * s2, g11 = fa * s2 + fb * c2, g01 = (fb - fa) * t * c2;
  out.row(0).segment(first, kBlock) = (a * a * g00).matrix().transpose();
  out.row(1).segment(first, kBlock) = (b * b * g00 + 2.0 * b * c * g01 + c * c * g11).matrix().transpose();
  out.row(2).segment(first, kBlock) = (std::numbers::sqrt2 * a * (b * g00 + c * g01)).matrix().transpose();
}

// The same for 3x3, with the eigendecomposition by cyclic Jacobi rotations (the 2x2 rotation above applied
// to the pairs (0,1), (0,2), (1,2), V accumulating them) until every off-diagonal entry is negligible
// relative to its diagonal pair (y_pq^2 <= 1e-31 y_pp y_qq in every lane: relative accuracy for the small
// eigenvalues of an ill-conditioned Y), or for at most kMaxSweeps sweeps.
constexpr int kMaxSweeps = 10;

void log_mandel_block_3x3(const Square<3>& f, MatrixRef points, Eigen::Index first,
                          Eigen::Ref<Eigen::MatrixXd> out) {
  const auto entry = [&](int i, int j) -> Lanes {
    return 0.5 * (points.row(i + 3 * j).segment(first, kBlock).transpose().array() +
                  points.row(j + 3 * i).segment(first, kBlock).transpose().array());
  };
  Lanes x[3][3], z[3][3], y[3][3], v[3][3];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) x[i][j] = entry(i, j);
  const Eigen::Vector3d inverse = f.diagonal().cwiseInverse();
  for (int j = 0; j < 3; ++j) {  // Z = A^-1 X, then Y = Z A^-T, as detail::whiten
    for (int i = 0; i < 3; ++i) {
      Lanes sum = x[i][j];
      for (int k = 0; k < i; ++k) sum -= f(i, k) * z[k][j];
      z[i][j] = sum * inverse(i);
    }
  }
  for (int r = 0; r < 3; ++r) {
    for (int i = 0; i < 3; ++i) {
      Lanes sum = z[r][i];
      for (int k = 0; k < i; ++k) sum -= f(i, k) * y[r][k];
      y[r][i] = sum * inverse(i);
    }
  }
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < i; ++j) y[i][j] = y[j][i] = 0.5 * (y[i][j] + y[j][i]);
    for (int j = 0; j < 3; ++j) v[i][j] = Lanes::Constant(i == j ? 1.0 : 0.0);
  }
  constexpr int pairs[3][2] = {{0, 1}, {0, 2}, {1, 2}};
  for (int sweep = 0; sweep < kMaxSweeps; ++sweep) {
    bool converged = true;
    for (const auto& [p, q] : pairs) {
      converged = converged && (y[p][q].square() <= 1e-31 * (y[p][p] * y[q][q]).abs()).all();
    }
    if (converged) break;
    for (const auto& [p, q] : pairs) {
      const int r = 3 - p - q;
      const Lanes apq = y[p][q], theta = 0.5 * (y[q][q] - y[p][p]) / apq;
      const Lanes sign = (theta >= 0.0).select(Lanes::Ones(), -Lanes::Ones());
      const Lanes t =
          (apq == 0.0).select(Lanes::Zero(), sign / (theta.abs() + (theta.square() + 1.0).sqrt()));
      const Lanes c = 1.0 / (t.square() + 1.0).sqrt(), s = t * c;
      y[p][p] -= t * apq;
      y[q][q] += t * apq;
      y[p][q] = y[q][p] = Lanes::Zero();
      const Lanes arp = y[r][p], arq = y[r][q];
      y[r][p] = y[p][r] = c * arp - s * arq;
      y[r][q] = y[q][r] = s * arp + c * arq;
      for (auto& row : v) {
        const Lanes vp = row[p], vq = row[q];
        row[p] = c * vp - s * vq;
        row[q] = s * vp + c * vq;
      }
    }
  }
  if (!((y[0][0] > 0.0) && (y[1][1] > 0.0) && (y[2][2] > 0.0)).all()) {
    throw InvalidInput("spd::Chart::log_mandel: point: not symmetric positive definite");
  }
  const Lanes logs[3] = {y[0][0].log(), y[1][1].log(), y[2][2].log()};
  Lanes g[3][3], h[3][3];  // G = V log(Lambda) V^T, H = A G, Log = H A^T
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      g[i][j] = v[i][0] * logs[0] * v[j][0] + v[i][1] * logs[1] * v[j][1] + v[i][2] * logs[2] * v[j][2];
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      h[i][j] = Lanes::Zero();
      for (int k = 0; k <= i; ++k) h[i][j] += f(i, k) * g[k][j];
    }
  }
  const auto log_entry = [&](int i, int j) {
    Lanes sum = Lanes::Zero();
    for (int k = 0; k <= j; ++k) sum += h[i][k] * f(j, k);
    return sum;
  };
  constexpr int order[6][2] = {{0, 0}, {1, 1}, {2, 2}, {0, 1}, {1, 2}, {0, 2}};  // mandel.hpp ordering
  for (int m = 0; m < 6; ++m) {
    const auto [i, j] = order[m];
    const Lanes value =
        i == j ? log_entry(i, i) : std::numbers::sqrt2 * 0.5 * (log_entry(i, j) + log_entry(j, i));
    out.row(m).segment(first, kBlock) = value.matrix().transpose();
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
    if constexpr (N == 2) {
      for (; j + kBlock <= points.cols(); j += kBlock) log_mandel_block_2x2(a, points, j, out);
    } else if constexpr (N == 3) {
      for (; j + kBlock <= points.cols(); j += kBlock) log_mandel_block_3x3(a, points, j, out);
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
