#pragma once
// Seeded random SPD matrices for property tests: random rotations with chosen eigenvalue spreads,
// including ill-conditioned and repeated-eigenvalue cases.

#include <Eigen/Dense>
#include <cmath>
#include <random>

namespace manip::testing {

/// A random orthogonal D x D matrix (QR of a Gaussian matrix).
inline Eigen::MatrixXd random_rotation(std::mt19937& rng, int d) {
  std::normal_distribution<double> n01;
  const Eigen::MatrixXd g = Eigen::MatrixXd::NullaryExpr(d, d, [&] { return n01(rng); });
  return Eigen::HouseholderQR<Eigen::MatrixXd>(g).householderQ();
}

/// Eigenvalues spread log-uniformly over [scale, scale * condition]; `repeated` makes the upper half equal.
inline Eigen::VectorXd spread(std::mt19937& rng, int d, double condition, bool repeated) {
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const double scale = std::exp(std::uniform_real_distribution<double>(-2.0, 2.0)(rng));
  Eigen::VectorXd l(d);
  for (int i = 0; i < d; ++i) {
    const double s = d == 1 ? 0.0 : (i == 0 ? 0.0 : (i == d - 1 ? 1.0 : u01(rng)));
    l(i) = scale * std::pow(condition, s);
  }
  if (repeated) l.tail(d / 2).setConstant(l(d - 1));
  return l;
}

/// A random SPD matrix with the given condition number (eigenvalues repeated if asked).
inline Eigen::MatrixXd random_spd(std::mt19937& rng, int d, double condition = 10.0, bool repeated = false) {
  const Eigen::MatrixXd q = random_rotation(rng, d);
  Eigen::MatrixXd s = q * spread(rng, d, condition, repeated).asDiagonal() * q.transpose();
  return 0.5 * (s + s.transpose());
}

/// A random symmetric matrix with standard normal entries, scaled.
inline Eigen::MatrixXd random_symmetric(std::mt19937& rng, int d, double scale = 1.0) {
  std::normal_distribution<double> n01;
  const Eigen::MatrixXd g = Eigen::MatrixXd::NullaryExpr(d, d, [&] { return n01(rng); });
  return scale * 0.5 * (g + g.transpose());
}

}  // namespace manip::testing
