#pragma once
// Seeded data sets for the learning tests and benchmarks: samples of a known mixture on a product
// manifold (and one such mixture), a single geodesic demonstration, and time-driven demonstrations of
// rotating ellipsoids (also stretched to high condition numbers).

#include <Eigen/Dense>
#include <cmath>
#include <numbers>
#include <random>

#include "manip/learning/gmm.hpp"
#include "manip/spd/geometry.hpp"
#include "random_spd.hpp"

namespace manip::testing {

/// n points from each component k of truth: Exp_{Xi_k}(u), u ~ N(0, S_k) in tangent coordinates.
inline Eigen::MatrixXd sample_mixture(const learning::Gmm& truth, int n, std::mt19937& rng) {
  std::normal_distribution<double> n01;
  const spd::ProductManifold& m = truth.manifold;
  Eigen::MatrixXd points(m.point_size(), n * truth.components());
  Eigen::VectorXd z(m.tangent_size());
  for (int k = 0; k < truth.components(); ++k) {
    const Eigen::MatrixXd l = truth.covariances[k].llt().matrixL();
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < z.size(); ++j) z(j) = n01(rng);
      const Eigen::VectorXd u = l * z;
      m.exp(truth.means[k], u, points.col(k * n + i));
    }
  }
  return points;
}

/// The demonstration of Fig. LearningComp: n points (t, geodesic(a, b, t)), t uniform in [0, 1].
inline Eigen::MatrixXd geodesic_demo(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, int n) {
  const int d = static_cast<int>(a.rows());
  Eigen::MatrixXd points(1 + d * d, n);
  for (int i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) / (n - 1);
    points(0, i) = t;
    points.col(i).tail(d * d) = spd::geodesic(a, b, t).reshaped();
  }
  return points;
}

/// A D x D ellipsoid rotating in its first plane: R(angle) diag(scale, ...) R^T.
inline Eigen::MatrixXd rotating_ellipsoid(int d, double angle, double stretch) {
  Eigen::MatrixXd r = Eigen::MatrixXd::Identity(d, d);
  r(0, 0) = std::cos(angle), r(0, 1) = -std::sin(angle), r(1, 0) = std::sin(angle), r(1, 1) = std::cos(angle);
  Eigen::VectorXd l = Eigen::VectorXd::LinSpaced(d, 0.5, 1.5);
  l(0) = stretch;
  return r * l.asDiagonal() * r.transpose();
}

/// `demos` time-driven demonstrations of `steps` points (t, M_t), t in [0, 1], D x D ellipsoids rotating
/// by pi and stretching from 1 to 1 + stretch along their first axis, each demonstration perturbed in
/// phase and size.
inline Eigen::MatrixXd ellipsoid_demos(int demos, int steps, int d, std::mt19937& rng, double stretch = 3.0) {
  std::normal_distribution<double> n01;
  Eigen::MatrixXd points(1 + d * d, demos * steps);
  for (int j = 0; j < demos; ++j) {
    const double phase = 0.1 * n01(rng), size = std::exp(0.1 * n01(rng));
    for (int i = 0; i < steps; ++i) {
      const double t = static_cast<double>(i) / (steps - 1);
      points(0, j * steps + i) = t;
      points.col(j * steps + i).tail(d * d) =
          (size * rotating_ellipsoid(d, std::numbers::pi * t + phase, 1.0 + stretch * t)).reshaped();
    }
  }
  return points;
}

// A "time x SPD(2)" mixture of three components at t = 0, 1, 2 with correlated time and SPD parts.
inline learning::Gmm known_mixture() {
  std::mt19937 rng(7);
  const spd::ProductManifold m({spd::Factor::euclidean(1), spd::Factor::spd(2)});
  learning::Gmm g{m, Eigen::VectorXd::Constant(3, 1.0 / 3.0), {}, {}};
  for (int k = 0; k < 3; ++k) {
    Eigen::VectorXd mean(5);
    mean(0) = k;
    m.set_spd_part(mean, 1, random_spd(rng, 2, 5.0));
    g.means.push_back(mean);
    std::normal_distribution<double> n01;
    const Eigen::MatrixXd a = Eigen::MatrixXd::NullaryExpr(4, 4, [&] { return n01(rng); });
    Eigen::MatrixXd cov = 0.004 * a * a.transpose() + 0.002 * Eigen::MatrixXd::Identity(4, 4);
    const double time_scale = 0.1 / std::sqrt(cov(0, 0));  // time standard deviation 0.1
    cov.row(0) *= time_scale;
    cov.col(0) *= time_scale;
    g.covariances.push_back(cov);
  }
  return g;
}

// Demonstrations of ellipsoid_demos with first eigenvalue 1 + stretch t, all ellipsoids times scale.
inline Eigen::MatrixXd stretched_demos(int d, double stretch, double scale) {
  std::mt19937 rng(1);
  Eigen::MatrixXd x = ellipsoid_demos(4, 100, d, rng, stretch);
  x.bottomRows(d * d) *= scale;
  return x;
}

}  // namespace manip::testing
