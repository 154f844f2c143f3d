#include "manip/learning/gmr_jacobian.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <numbers>

#include "manip/spd/mandel.hpp"

namespace manip::learning {

namespace {

// x coth x, 1 + x^2 / 3 near 0 (the series' next term, x^4 / 45, is below rounding there).
double x_coth_x(double x) { return std::abs(x) < 1e-4 ? 1.0 + x * x / 3.0 : x / std::tanh(x); }

template <int N>
void add_jacobian(const SymMatrix& root, const SymMatrix& c, double weight, MandelMatrix& jacobian) {
  constexpr int kMax = N == Eigen::Dynamic ? kMaxSpdDim : N;
  using Square = Eigen::Matrix<double, N, N, 0, kMax, kMax>;
  const int d = static_cast<int>(root.rows()), n = mandel::size(d);
  // Y^-1/2 = V diag(sigma) V^T: lambda = sigma^-2, l = -2 log sigma, 1 / s = sigma.
  const Eigen::SelfAdjointEigenSolver<Square> eigen{Square(root)};
  const Square& v = eigen.eigenvectors();
  const auto& sigma = eigen.eigenvalues();
  Square g(d, d), q(d, d);
  for (int j = 0; j < d; ++j) {
    for (int i = 0; i < d; ++i) {
      const double li = -2.0 * std::log(sigma(i)), lj = -2.0 * std::log(sigma(j));
      g(i, j) = 0.5 * (li + lj) - x_coth_x(0.5 * (li - lj));
      q(i, j) = sigma(j) * sigma(j) / (sigma(i) + sigma(j));  // s_i / (s_j (s_i + s_j))
    }
  }
  const Square cv = v.transpose() * Square(c) * v * sigma.asDiagonal();  // C
  Square dw(d, d), qd(d, d), z(d, d);
  for (int r = 0; r < n; ++r) {
    // D~ = V^T mat(e_r) V: rows a and b of V for the coordinate of (a, b) (Eq:MandelVector).
    const auto [a, b] = mandel::index(d, r);
    if (a == b) {
      dw.noalias() = v.row(a).transpose() * v.row(a);
    } else {
      dw.noalias() = v.row(a).transpose() * v.row(b);
      dw = (dw + dw.transpose()).eval() / std::numbers::sqrt2;
    }
    qd = q.cwiseProduct(dw);
    z.noalias() = qd * cv;
    z = (g.cwiseProduct(dw) + z + z.transpose()).eval();
    z = (v * z * v.transpose()).eval();
    for (int k = 0; k < n; ++k) {
      const auto [i, j] = mandel::index(d, k);
      jacobian(k, r) += weight * (i == j ? z(i, i) : std::numbers::sqrt2 * z(i, j));
    }
  }
}

}  // namespace

void add_update_jacobian(const SymMatrix& root, const SymMatrix& c, double weight, MandelMatrix& jacobian) {
  switch (root.rows()) {
    case 2:
      add_jacobian<2>(root, c, weight, jacobian);
      break;
    case 3:
      add_jacobian<3>(root, c, weight, jacobian);
      break;
    default:
      add_jacobian<Eigen::Dynamic>(root, c, weight, jacobian);
  }
}

}  // namespace manip::learning
