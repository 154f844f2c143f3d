#include <gtest/gtest.h>

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <random>

#include "learning_data.hpp"
#include "manip/error.hpp"
#include "manip/learning/gaussian.hpp"
#include "manip/learning/gmm.hpp"
#include "manip/learning/gmr.hpp"
#include "manip/learning/overrelaxation.hpp"
#include "manip/spd/geometry.hpp"

namespace manip::learning {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using spd::Factor;
using spd::ProductManifold;

// Indices of the fitted components sorted by their time mean.
std::vector<int> by_time(const Gmm& g) {
  std::vector<int> order(g.components());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&g](int a, int b) { return g.means[a](0) < g.means[b](0); });
  return order;
}

// The M-step's Q_k from the weighted scatter equals the weighted sum of log densities over the points.
TEST(TangentGaussian, ExpectedLogDensityFromScatterIsTheWeightedSum) {
  std::mt19937 rng(3);
  std::normal_distribution<double> n01;
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int d : {1, 4, 7}) {
    MatrixXd a(d, d), u(d, 50);
    for (double& v : a.reshaped()) v = n01(rng);
    for (double& v : u.reshaped()) v = 3.0 * n01(rng);
    VectorXd w(u.cols());
    for (double& v : w) v = unit(rng);
    const TangentGaussian g(a * a.transpose() + 0.1 * MatrixXd::Identity(d, d), "test");
    VectorXd l(u.cols());
    g.log_densities(u, l);
    const MatrixXd scatter = u * w.asDiagonal() * u.transpose();
    EXPECT_NEAR(g.expected_log_density(scatter, w.sum()), w.dot(l), 1e-10 * w.dot(l.cwiseAbs())) << d;
  }
}

// factorize refuses a matrix that is not positive definite in floating point and keeps the last factor.
TEST(TangentGaussian, FactorizeRefusesWhatCholeskyCannotFactor) {
  TangentGaussian g(MatrixXd::Identity(2, 2), "test");
  MatrixXd cov(2, 2);  // positive semi-definite, singular
  cov << 1.0, 1.0, 1.0, 1.0;
  EXPECT_FALSE(g.factorize(cov));
  EXPECT_EQ(g.lower(), MatrixXd::Identity(2, 2));
  cov(1, 1) += 1e-12;
  EXPECT_TRUE(g.factorize(cov));
  EXPECT_NEAR(g.lower()(1, 1), 1e-6, 1e-9);
}

TEST(FitGmm, RecoversKnownSpdMixture) {
  const Gmm truth = testing::known_mixture();
  std::mt19937 rng(11);
  const int n = 2000;  // per component
  const MatrixXd points = testing::sample_mixture(truth, n, rng);
  for (GmmInit init : {GmmInit::TimeBins, GmmInit::KMeansPlusPlus}) {
    GmmFitOptions options;
    options.components = 3;
    options.init = init;
    options.seed = 3;
    const GmmFitResult fit = fit_gmm(truth.manifold, points, options);
    EXPECT_TRUE(fit.converged);
    EXPECT_FALSE(fit.regularization_dominated);
    const std::vector<int> order = by_time(fit.model);
    for (int k = 0; k < 3; ++k) {
      const int j = order[k];
      const MatrixXd& s = truth.covariances[k];
      // Prior: binomial standard deviation sqrt(p (1 - p) / 3n) ~ 0.006.
      EXPECT_NEAR(fit.model.priors(j), 1.0 / 3.0, 0.03);
      // Mean: E||Log_truth(mean^)||^2 = tr(S) / n; allow 4 standard deviations of its norm.
      VectorXd err(4);
      truth.manifold.log(truth.means[k], fit.model.means[j], err);
      EXPECT_LT(err.norm(), 4.0 * std::sqrt(s.trace() / n)) << "component " << k;
      // Covariance: E||S^ - S||_F^2 = (tr(S)^2 + ||S||_F^2) / n for Gaussian samples.
      const double cov_tol = 4.0 * std::sqrt((s.trace() * s.trace() + s.squaredNorm()) / n);
      EXPECT_LT((fit.model.covariances[j] - s).norm(), cov_tol) << "component " << k;
    }
  }
}

// overrelax(from, to, eta) follows the line of overrelaxation.hpp: geodesic means, Cholesky factors moving
// linearly, log-priors moving linearly.
TEST(Overrelax, WalksTheLineFromOneMixtureToTheOther) {
  const Gmm from = testing::known_mixture();
  Gmm to = from;
  std::mt19937 rng(3);
  std::normal_distribution<double> n01;
  for (int k = 0; k < 3; ++k) {
    const VectorXd u = 0.2 * VectorXd::NullaryExpr(4, [&] { return n01(rng); });
    from.manifold.exp(from.means[k], u, to.means[k]);
    to.covariances[k] = (0.5 + k) * from.covariances[k] + 1e-3 * MatrixXd::Identity(4, 4);
  }
  to.priors << 0.5, 0.3, 0.2;
  const auto lower = [](const MatrixXd& c) { return MatrixXd(Eigen::LLT<MatrixXd>(c).matrixL()); };
  for (double eta : {0.0, 1.0, 2.0, 5.0}) {
    const Gmm out = overrelax(from, to, eta);
    EXPECT_NO_THROW(validate(out)) << "eta " << eta;
    const VectorXd priors = from.priors.array() * (to.priors.array() / from.priors.array()).pow(eta);
    EXPECT_LT((out.priors - priors / priors.sum()).norm(), 1e-12) << "eta " << eta;
    for (int k = 0; k < 3; ++k) {
      VectorXd step(4), expected(4);
      from.manifold.log(from.means[k], to.means[k], expected);
      from.manifold.log(from.means[k], out.means[k], step);
      EXPECT_LT((step - eta * expected).norm(), 1e-10) << "eta " << eta << ", component " << k;
      const MatrixXd l =
          lower(from.covariances[k]) + eta * (lower(to.covariances[k]) - lower(from.covariances[k]));
      EXPECT_LT((out.covariances[k] - l * l.transpose()).norm(), 1e-12 * (1.0 + eta * eta))
          << "eta " << eta << ", component " << k;
    }
  }
  EXPECT_LT((overrelax(from, to, 1.0).covariances[2] - to.covariances[2]).norm(), 1e-12);
  EXPECT_LT((overrelax(from, to, 0.0).means[1] - from.means[1]).norm(), 1e-12);
}

// EM stops at the first iteration whose LL change is within tolerance max(|LL|, N), also where the data's
// units put LL near zero (ellipsoids scaled by 2.8: LL about 7 for 400 points).
TEST(FitGmm, StopsAtTheDocumentedLogLikelihoodChange) {
  for (double scale : {1.0, 2.8}) {
    std::mt19937 rng(1);
    MatrixXd x = testing::ellipsoid_demos(4, 100, 2, rng);
    x.bottomRows(4) *= scale;
    GmmFitOptions options;
    options.tolerance = 1e-6;
    const GmmFitResult fit = fit_gmm(ProductManifold({Factor::euclidean(1), Factor::spd(2)}), x, options);
    ASSERT_TRUE(fit.converged);
    const std::vector<double>& ll = fit.log_likelihood;
    const auto first_within = [&](int from) {  // the first iteration from `from` on within tolerance
      while (std::abs(ll[from + 1] - ll[from]) > 1e-6 * std::max(std::abs(ll[from]), 400.0)) ++from;
      return from + 1;
    };
    EXPECT_EQ(fit.paper_iterations, first_within(0)) << "scale " << scale;  // the paper's EM, then
    EXPECT_EQ(fit.iterations, first_within(fit.paper_iterations)) << "scale " << scale;  // the second phase
  }
}

// From condition about 1e12 a whitened point can lose positive definiteness in double precision (here at
// 1e16, where eps times the condition reaches 1): the fit then names the component and the cause (Log at
// an initial mean), not the SPD module's bare message.
TEST(FitGmm, BeyondDoublePrecisionNamesTheComponent) {
  const ProductManifold m({Factor::euclidean(1), Factor::spd(2)});
  try {
    const GmmFitResult fit = fit_gmm(m, testing::stretched_demos(2, 1e16, 1.0));
    FAIL() << "expected ComputationError; LL " << fit.log_likelihood.back();
  } catch (const ComputationError& e) {
    EXPECT_NE(std::string(e.what()).find("fit_gmm: component "), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("condition number"), std::string::npos) << e.what();
  }
}

TEST(FitGmm, SingleEuclideanComponentIsSampleMeanAndCovariance) {
  const ProductManifold m({Factor::euclidean(2), Factor::euclidean(1)});
  const MatrixXd x = MatrixXd::Random(3, 50);
  GmmFitOptions options;
  options.components = 1;
  options.regularization = 1e-3;
  const GmmFitResult fit = fit_gmm(m, x, options);
  const VectorXd mean = x.rowwise().mean();
  const MatrixXd centered = x.colwise() - mean;
  const MatrixXd cov = centered * centered.transpose() / 50.0 + 1e-3 * MatrixXd::Identity(3, 3);
  EXPECT_LT((fit.model.means[0] - mean).norm(), 1e-12);
  EXPECT_LT((fit.model.covariances[0] - cov).norm(), 1e-12);
  EXPECT_DOUBLE_EQ(fit.model.priors(0), 1.0);
}

TEST(FitGmm, KMeansPlusPlusIsSeeded) {
  std::mt19937 rng(2);
  const MatrixXd x = testing::sample_mixture(testing::known_mixture(), 100, rng);
  GmmFitOptions options;
  options.components = 4;
  options.init = GmmInit::KMeansPlusPlus;
  options.seed = 42;
  const GmmFitResult a = fit_gmm(testing::known_mixture().manifold, x, options);
  const GmmFitResult b = fit_gmm(testing::known_mixture().manifold, x, options);
  ASSERT_EQ(a.log_likelihood.size(), b.log_likelihood.size());
  for (int k = 0; k < 4; ++k) EXPECT_EQ(a.model.means[k], b.model.means[k]);
}

TEST(FitGmm, BicChoosesTheTrueNumberOfComponents) {
  std::mt19937 rng(9);
  const Gmm truth = testing::known_mixture();
  const MatrixXd x = testing::sample_mixture(truth, 300, rng);
  const GmmSelection sel = fit_gmm_bic(truth.manifold, x, 1, 5);
  ASSERT_EQ(sel.components, (std::vector<int>{1, 2, 3, 4, 5}));
  EXPECT_EQ(sel.best.model.components(), 3);
  EXPECT_DOUBLE_EQ(sel.bic[2], *std::min_element(sel.bic.begin(), sel.bic.end()));
  EXPECT_DOUBLE_EQ(sel.bic[2], bic(sel.best.model, sel.best.log_likelihood.back(), 900));
}

TEST(FitGmm, FewerPointsThanComponentsIsInvalid) {
  const ProductManifold m({Factor::euclidean(1), Factor::spd(2)});
  const MatrixXd x = testing::geodesic_demo(MatrixXd::Identity(2, 2), 2.0 * MatrixXd::Identity(2, 2), 2);
  GmmFitOptions options;
  options.components = 3;
  try {
    fit_gmm(m, x, options);
    FAIL() << "expected InvalidInput";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("2 points for 3 components"), std::string::npos) << e.what();
  }
}

TEST(FitGmm, IdenticalPointsAreKeptValidByRegularizationAndReported) {
  const ProductManifold m({Factor::euclidean(1), Factor::spd(2)});
  VectorXd p(5);
  p << 0.5, 2.0, 0.3, 0.3, 1.0;
  const MatrixXd x = p.replicate(1, 20);
  for (GmmInit init : {GmmInit::TimeBins, GmmInit::KMeansPlusPlus}) {
    GmmFitOptions options;
    options.components = 2;
    options.init = init;
    const GmmFitResult fit = fit_gmm(m, x, options);
    EXPECT_TRUE(fit.regularization_dominated);
    EXPECT_FALSE(fit.warnings.empty());
    EXPECT_NO_THROW(validate(fit.model));
    Gmr gmr(fit.model, {0});
    VectorXd t(1);
    t(0) = 0.5;
    EXPECT_LT((gmr.regress(t).mean - p.tail(4)).norm(), 1e-9);
    options.regularization = 0.0;
    EXPECT_THROW(fit_gmm(m, x, options), ComputationError);
  }
}

TEST(FitGmm, SpreadDataIsNotReportedAsDominated) {
  std::mt19937 rng(1);
  const MatrixXd x = testing::ellipsoid_demos(2, 50, 2, rng);
  const GmmFitResult fit = fit_gmm(ProductManifold({Factor::euclidean(1), Factor::spd(2)}), x);
  EXPECT_FALSE(fit.regularization_dominated);
  EXPECT_TRUE(fit.warnings.empty());
}

TEST(FitGmm, BadInputIsInvalid) {
  const ProductManifold m({Factor::euclidean(1), Factor::spd(2)});
  std::mt19937 rng(3);
  MatrixXd x = testing::ellipsoid_demos(1, 20, 2, rng);
  EXPECT_THROW(fit_gmm(ProductManifold({Factor::euclidean(1), Factor::spd(3)}), x), InvalidInput);
  MatrixXd bad = x;
  bad(2, 4) = std::nan("");
  EXPECT_THROW(fit_gmm(m, bad, {}), InvalidInput);
  bad = x;
  bad.col(3).tail(4) << 1.0, 2.0, 2.0, 1.0;  // symmetric, indefinite
  EXPECT_THROW(fit_gmm(m, bad, {}), InvalidInput);
  GmmFitOptions options;
  options.regularization = -1.0;
  EXPECT_THROW(fit_gmm(m, x, options), InvalidInput);
  MatrixXd spd_first(5, 20);
  for (int i = 0; i < 20; ++i) spd_first.col(i) << x.col(i).tail(4), x(0, i);
  EXPECT_THROW(fit_gmm(ProductManifold({Factor::spd(2), Factor::euclidean(1)}), spd_first, {}), InvalidInput);
  options = {};
  options.init = GmmInit::KMeansPlusPlus;
  EXPECT_NO_THROW(fit_gmm(ProductManifold({Factor::spd(2), Factor::euclidean(1)}), spd_first, options));
}

TEST(Gmm, ValidateRejectsInconsistentModels) {
  Gmm g = testing::known_mixture();
  EXPECT_NO_THROW(validate(g));
  Gmm bad = g;
  bad.priors(0) = 0.5;
  EXPECT_THROW(validate(bad), InvalidInput);
  bad = g;
  bad.covariances[1] = MatrixXd::Identity(3, 3);
  EXPECT_THROW(validate(bad), InvalidInput);
  bad = g;
  bad.covariances[1](0, 0) = -1.0;
  EXPECT_THROW(validate(bad), InvalidInput);
  bad = g;
  bad.means[2].tail(4) << 1.0, 2.0, 2.0, 1.0;
  EXPECT_THROW(validate(bad), InvalidInput);
  bad = g;
  bad.means.pop_back();
  EXPECT_THROW(validate(bad), InvalidInput);
}

}  // namespace
}  // namespace manip::learning
