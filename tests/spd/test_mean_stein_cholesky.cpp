#include <gtest/gtest.h>

#include <vector>

#include "manip/error.hpp"
#include "manip/spd/cholesky.hpp"
#include "manip/spd/geometry.hpp"
#include "manip/spd/mean.hpp"
#include "manip/spd/stein.hpp"
#include "random_spd.hpp"

namespace manip::spd {
namespace {

using manip::testing::random_spd;
using manip::testing::random_symmetric;

TEST(SpdMean, MeanOfTwoIsGeodesicMidpoint) {
  std::mt19937 rng(17);
  for (int d : {2, 3, 6}) {
    for (double cond : {10.0, 1e8}) {
      const Eigen::MatrixXd a = random_spd(rng, d, cond);
      const Eigen::MatrixXd root = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(a).operatorSqrt();
      const Eigen::MatrixXd b = root * random_spd(rng, d, 100.0) * root;  // moderate condition relative to a
      const std::vector<SymMatrix> pts = {a, 0.5 * (b + b.transpose())};
      const double tol = 1e-10 + 1e-14 * cond;  // rounding grows like eps * condition
      const MeanResult r = mean(pts, {}, MeanOptions{tol, 100});
      ASSERT_TRUE(r.converged) << "D=" << d;
      EXPECT_LT(distance(r.mean, geodesic(pts[0], pts[1], 0.5)), 100 * tol) << "D=" << d << " cond=" << cond;
    }
  }
}

TEST(SpdMean, WeightedMeanZeroesTheWeightedLogSum) {
  std::mt19937 rng(19);
  std::vector<SymMatrix> pts;
  for (int i = 0; i < 6; ++i) pts.push_back(random_spd(rng, 3, 100.0));
  const std::vector<double> w = {0.1, 2.0, 0.5, 0.0, 1.0, 3.0};
  const MeanResult r = mean(pts, w);
  ASSERT_TRUE(r.converged);
  SymMatrix sum = SymMatrix::Zero(3, 3);
  for (std::size_t i = 0; i < pts.size(); ++i) sum += w[i] * spd::log(r.mean, pts[i]);
  EXPECT_LT(norm(r.mean, sum), 1e-9);
  // Two-point weighted mean lies at the weighted fraction along the geodesic.
  const std::vector<SymMatrix> two = {pts[0], pts[1]};
  const std::vector<double> w2 = {1.0, 3.0};
  EXPECT_LT(distance(mean(two, w2).mean, geodesic(pts[0], pts[1], 0.75)), 1e-8);
}

TEST(SpdMean, IterationCapIsReported) {
  std::mt19937 rng(23);
  std::vector<SymMatrix> pts;
  for (int i = 0; i < 5; ++i) pts.push_back(random_spd(rng, 3, 1e4));
  const MeanResult r = mean(pts, {}, MeanOptions{1e-300, 2});
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.iterations, 2);
}

TEST(SpdMean, BadInputIsAnError) {
  std::mt19937 rng(29);
  const std::vector<SymMatrix> pts = {random_spd(rng, 2), random_spd(rng, 2)};
  const std::vector<double> negative = {1.0, -1.0}, zero = {0.0, 0.0}, short_w = {1.0};
  EXPECT_THROW(mean(std::vector<SymMatrix>{}), InvalidInput);
  EXPECT_THROW(mean(pts, negative), InvalidInput);
  EXPECT_THROW(mean(pts, zero), InvalidInput);
  EXPECT_THROW(mean(pts, short_w), InvalidInput);
  const std::vector<SymMatrix> mixed = {random_spd(rng, 2), random_spd(rng, 3)};
  EXPECT_THROW(mean(mixed), InvalidInput);
}

TEST(Stein, DivergenceProperties) {
  std::mt19937 rng(31);
  for (int d : {2, 3, 6}) {
    const Eigen::MatrixXd a = random_spd(rng, d, 100.0), b = random_spd(rng, d, 100.0);
    EXPECT_NEAR(stein_divergence(a, a), 0.0, 1e-12);
    EXPECT_GT(stein_divergence(a, b), 0.0);
    EXPECT_NEAR(stein_divergence(a, b), stein_divergence(b, a), 1e-10);
    const Eigen::MatrixXd c = random_spd(rng, d, 10.0);  // congruence invariance
    EXPECT_NEAR(stein_divergence(c * a * c, c * b * c), stein_divergence(a, b), 1e-8);
  }
}

TEST(Stein, GradientMatchesFiniteDifferences) {
  std::mt19937 rng(37);
  const Eigen::MatrixXd a = random_spd(rng, 3, 10.0), b = random_spd(rng, 3, 10.0);
  const SymMatrix g = stein_gradient(a, b);
  for (int k = 0; k < 5; ++k) {
    const Eigen::MatrixXd dir = random_symmetric(rng, 3);
    const double h = 1e-6;
    const double fd = (stein_divergence(a + h * dir, b) - stein_divergence(a - h * dir, b)) / (2 * h);
    EXPECT_NEAR((g.array() * dir.array()).sum(), fd, 1e-7);
  }
}

TEST(Cholesky, FactorVecAndDerivative) {
  std::mt19937 rng(41);
  for (int d : {2, 3, 6}) {
    const Eigen::MatrixXd s = random_spd(rng, d, 100.0);
    const SymMatrix l = cholesky(s);
    EXPECT_LT((l * l.transpose() - s).norm(), 1e-12 * s.norm());
    EXPECT_LT((cholesky_unvec(cholesky_vec(l)) - l).norm(), 1e-15 * l.norm());
    const Eigen::MatrixXd ds = random_symmetric(rng, d);
    const SymMatrix dl = cholesky_derivative(l, ds);
    const double h = 1e-6;
    const Eigen::MatrixXd fd =
        (Eigen::MatrixXd(cholesky(s + h * ds)) - Eigen::MatrixXd(cholesky(s - h * ds))) / (2 * h);
    EXPECT_LT((dl - fd).norm(), 1e-6 * (1 + fd.norm())) << "D=" << d;
    EXPECT_LT((dl * l.transpose() + l * dl.transpose() - ds).norm(), 1e-10 * (1 + ds.norm()));
  }
  EXPECT_THROW(cholesky(-Eigen::Matrix2d::Identity()), InvalidInput);
}

}  // namespace
}  // namespace manip::spd
