#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>
#include <random>

#include "learning_data.hpp"
#include "manip/error.hpp"
#include "manip/learning/cholesky_baseline.hpp"
#include "manip/learning/gmm.hpp"
#include "manip/learning/gmr.hpp"
#include "manip/spd/geometry.hpp"
#include "manip/spd/mandel.hpp"
#include "random_spd.hpp"

namespace manip::learning {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using spd::Factor;
using spd::ProductManifold;

VectorXd scalar(double t) { return VectorXd::Constant(1, t); }

MatrixXd matrix_of(const VectorXd& flat) {
  const int d = static_cast<int>(std::lround(std::sqrt(static_cast<double>(flat.size()))));
  return flat.reshaped(d, d);
}

bool is_psd(const MatrixXd& c, double tol) {
  if ((c - c.transpose()).norm() > tol) return false;
  return Eigen::SelfAdjointEigenSolver<MatrixXd>(c).eigenvalues().minCoeff() > -tol;
}

// The demonstration of Fig. LearningComp: an ellipsoid rotating by 90 degrees along a geodesic.
struct GeodesicDemo {
  MatrixXd a = testing::rotating_ellipsoid(2, 0.0, 4.0);
  MatrixXd b = testing::rotating_ellipsoid(2, 1.2, 4.0);
  ProductManifold manifold{{Factor::euclidean(1), Factor::spd(2)}};
  MatrixXd points = testing::geodesic_demo(a, b, 50);
};

TEST(Gmr, OneStateModelFollowsTheGeodesicWhenExtrapolated) {
  const GeodesicDemo demo;
  GmmFitOptions options;
  options.components = 1;
  const GmmFitResult fit = fit_gmm(demo.manifold, demo.points, options);
  // The component's mean is the midpoint of the geodesic.
  EXPECT_LT(spd::distance(matrix_of(fit.model.means[0].tail(4)), spd::geodesic(demo.a, demo.b, 0.5)), 1e-9);
  Gmr gmr(fit.model, {0});
  for (double t : {-1.0, -0.5, 0.0, 0.3, 1.0, 1.5, 2.0}) {
    const GmrPrediction& p = gmr.regress(scalar(t));
    EXPECT_TRUE(p.converged);
    const MatrixXd m = matrix_of(p.mean);
    ASSERT_TRUE(spd::is_spd(m));
    EXPECT_LT(spd::distance(m, spd::geodesic(demo.a, demo.b, t)), 1e-6) << "t = " << t;
    // Data on one geodesic: no conditional variance beyond the regularisation.
    EXPECT_LT(p.covariance.cwiseAbs().maxCoeff(), 1e-6);
    EXPECT_TRUE(is_psd(p.covariance, 1e-12));
  }
}

TEST(Gmr, CholeskyBaselineDoesNotFollowTheGeodesic) {
  const GeodesicDemo demo;
  GmmFitOptions options;
  options.components = 1;
  const GmmFitResult fit = fit_cholesky_gmm(demo.manifold, demo.points, options);
  CholeskyGmr gmr(demo.manifold, fit.model, {0});
  // Near the demonstration the baseline is a good approximation...
  EXPECT_LT(spd::distance(matrix_of(gmr.regress(scalar(0.5)).tail(4)), spd::geodesic(demo.a, demo.b, 0.5)),
            0.1);
  // ...but extrapolated it leaves the geodesic.
  for (double t : {1.5, 2.0}) {
    const MatrixXd m = matrix_of(gmr.regress(scalar(t)).tail(4));
    ASSERT_TRUE(spd::is_spd(m));
    EXPECT_GT(spd::distance(m, spd::geodesic(demo.a, demo.b, t)), 0.3) << "t = " << t;
  }
}

TEST(Gmr, EuclideanBaselineOnMatrixEntriesLeavesTheSpdCone) {
  const GeodesicDemo demo;
  GmmFitOptions options;
  options.components = 1;
  options.regularization = 1e-6;  // the entries are linearly dependent (m12 = m21)
  const ProductManifold entries({Factor::euclidean(1), Factor::euclidean(4)});
  const GmmFitResult fit = fit_gmm(entries, demo.points, options);
  Gmr gmr(fit.model, {0});
  EXPECT_TRUE(spd::is_spd(matrix_of(gmr.regress(scalar(0.5)).mean)));
  EXPECT_FALSE(spd::is_spd(matrix_of(gmr.regress(scalar(2.5)).mean)));
}

// Three components far apart in their input: at a component's input mean h_k = 1 and the output is its mean.
TEST(Gmr, ComponentMeanInputGivesComponentOutputMean) {
  std::mt19937 rng(4);
  for (const bool spd_input : {false, true}) {
    const ProductManifold m = spd_input ? ProductManifold({Factor::spd(2), Factor::spd(2)})
                                        : ProductManifold({Factor::euclidean(1), Factor::spd(2)});
    Gmm g{m, VectorXd::Constant(3, 1.0 / 3.0), {}, {}};
    for (int k = 0; k < 3; ++k) {
      VectorXd mean(m.point_size());
      if (spd_input) {
        m.set_spd_part(mean, 0, std::exp(3.0 * k) * MatrixXd::Identity(2, 2));
      } else {
        mean(0) = k;
      }
      m.set_spd_part(mean, 1, testing::random_spd(rng, 2, 5.0));
      g.means.push_back(mean);
      const MatrixXd l = MatrixXd::NullaryExpr(m.tangent_size(), m.tangent_size(), [&] {
        return std::normal_distribution<double>(0.0, 0.03)(rng);
      });
      g.covariances.push_back(l * l.transpose() +
                              1e-3 * MatrixXd::Identity(m.tangent_size(), m.tangent_size()));
    }
    Gmr gmr(g, {0});
    for (int k = 0; k < 3; ++k) {
      const GmrPrediction& p = gmr.regress(g.means[k].head(m.factors()[0].point_size()));
      EXPECT_NEAR(p.responsibilities(k), 1.0, 1e-12);
      EXPECT_LT(spd::distance(matrix_of(p.mean), matrix_of(g.means[k].tail(4))), 1e-9);
      // Eq:SPD_GMRcov with h_k = 1 and Delta_k = 0: the conditional covariance of component k.
      const MatrixXd& s = g.covariances[k];
      const int di = m.factors()[0].tangent_size();
      const MatrixXd cond = s.bottomRightCorner(3, 3) - s.bottomLeftCorner(3, di) *
                                                            s.topLeftCorner(di, di).inverse() *
                                                            s.topRightCorner(di, 3);
      EXPECT_LT((p.covariance - cond).norm(), 1e-9 * cond.norm());
    }
  }
}

// With Euclidean factors only, GMR is the classical mixture of linear-Gaussian conditionals.
TEST(Gmr, EuclideanGmrIsClassicalGmr) {
  std::mt19937 rng(8);
  const ProductManifold m({Factor::euclidean(2), Factor::euclidean(2)});
  Gmm g{m, VectorXd(2), {}, {}};
  g.priors << 0.3, 0.7;
  for (int k = 0; k < 2; ++k) {
    g.means.push_back(VectorXd::NullaryExpr(4, [&] { return std::normal_distribution<double>()(rng); }));
    g.covariances.push_back(testing::random_spd(rng, 4, 20.0));
  }
  Gmr gmr(g, {0});
  const VectorXd x = VectorXd::NullaryExpr(2, [&] { return std::normal_distribution<double>()(rng); });
  VectorXd h(2), mu[2];
  MatrixXd cond[2];
  for (int k = 0; k < 2; ++k) {
    const MatrixXd& s = g.covariances[k];
    const MatrixXd sii = s.topLeftCorner(2, 2);
    const VectorXd dx = x - g.means[k].head(2);
    h(k) = g.priors(k) * std::exp(-0.5 * dx.dot(sii.inverse() * dx)) / std::sqrt(sii.determinant());
    mu[k] = g.means[k].tail(2) + s.bottomLeftCorner(2, 2) * sii.inverse() * dx;
    cond[k] = s.bottomRightCorner(2, 2) - s.bottomLeftCorner(2, 2) * sii.inverse() * s.topRightCorner(2, 2);
  }
  h /= h.sum();
  const VectorXd mean = h(0) * mu[0] + h(1) * mu[1];
  MatrixXd cov = -mean * mean.transpose();
  for (int k = 0; k < 2; ++k) cov += h(k) * (cond[k] + mu[k] * mu[k].transpose());
  const GmrPrediction& p = gmr.regress(x);
  EXPECT_LT((p.responsibilities - h).norm(), 1e-12);
  EXPECT_LT((p.mean - mean).norm(), 1e-12);
  EXPECT_LT((p.covariance - cov).norm(), 1e-10);
}

// SPD input and output: the implementation's form of Eq:SPD_GMRmeanParam equals the paper's literal one,
// with every covariance transported to X^ = (X_II, Xi^_OO) by Eq:SPD_GMRpt.
TEST(Gmr, SpdInputMatchesThePapersTransportedFormulation) {
  std::mt19937 rng(12);
  const ProductManifold m({Factor::spd(2), Factor::spd(2)});
  Gmm g{m, VectorXd(2), {}, {}};
  g.priors << 0.4, 0.6;
  for (int k = 0; k < 2; ++k) {
    VectorXd mean(8);
    m.set_spd_part(mean, 0, testing::random_spd(rng, 2, 4.0));
    m.set_spd_part(mean, 1, testing::random_spd(rng, 2, 4.0));
    g.means.push_back(mean);
    g.covariances.push_back(0.3 * testing::random_spd(rng, 6, 10.0).normalized());
  }
  const MatrixXd x_in = 0.5 * (matrix_of(g.means[0].head(4)) + matrix_of(g.means[1].head(4)));
  Gmr gmr(g, {0});
  const GmrPrediction& p = gmr.regress(x_in.reshaped());
  ASSERT_TRUE(p.converged);

  // Literal Eq:SPD_h, Eq:SPD_GMRmeanParam, Eq:SPD_GMRmean, Eq:SPD_GMRpt, Eq:SPD_GMRcov.
  VectorXd h(2);
  for (int k = 0; k < 2; ++k) {
    const VectorXd u = mandel::vec(spd::log(matrix_of(g.means[k].head(4)), x_in));
    const MatrixXd sii = g.covariances[k].topLeftCorner(3, 3);
    h(k) = g.priors(k) * std::exp(-0.5 * u.dot(sii.inverse() * u)) / std::sqrt(sii.determinant());
  }
  h /= h.sum();
  MatrixXd xo = matrix_of(g.means[1].tail(4));
  VectorXd delta[2];
  MatrixXd tilde[2];
  VectorXd step(3);
  for (int it = 0; it < 100; ++it) {
    step.setZero();
    for (int k = 0; k < 2; ++k) {
      const MatrixXd xi_in = matrix_of(g.means[k].head(4)), xi_out = matrix_of(g.means[k].tail(4));
      MatrixXd t = MatrixXd::Zero(6, 6);
      t.topLeftCorner(3, 3) = spd::transport_mandel(xi_in, x_in);
      t.bottomRightCorner(3, 3) = spd::transport_mandel(xi_out, xo);
      tilde[k] = t * g.covariances[k] * t.transpose();
      delta[k] = mandel::vec(spd::log(xo, xi_out)) - tilde[k].bottomLeftCorner(3, 3) *
                                                         tilde[k].topLeftCorner(3, 3).inverse() *
                                                         mandel::vec(spd::log(x_in, xi_in));
      step += h(k) * delta[k];
    }
    if (step.norm() < 1e-13) break;
    xo = spd::exp(xo, mandel::mat(step));
  }
  MatrixXd cov = -step * step.transpose();
  for (int k = 0; k < 2; ++k) {
    const MatrixXd& s = tilde[k];
    cov += h(k) * (s.bottomRightCorner(3, 3) -
                   s.bottomLeftCorner(3, 3) * s.topLeftCorner(3, 3).inverse() * s.topRightCorner(3, 3) +
                   delta[k] * delta[k].transpose());
  }
  EXPECT_LT((p.responsibilities - h).norm(), 1e-12);
  EXPECT_LT(spd::distance(matrix_of(p.mean), xo), 1e-9);
  EXPECT_LT((p.covariance - cov).norm(), 1e-8 * cov.norm());
}

TEST(Gmr, OutputsOfAFittedModelAreAlwaysSpd) {
  std::mt19937 rng(6);
  for (int d : {2, 3}) {
    const ProductManifold m({Factor::euclidean(1), Factor::spd(d)});
    const GmmFitResult fit = fit_gmm(m, testing::ellipsoid_demos(4, 100, d, rng));
    Gmr gmr(fit.model, {0});
    for (double t = -1.0; t <= 2.0; t += 0.01) {
      const GmrPrediction& p = gmr.regress(scalar(t));
      ASSERT_TRUE(spd::is_spd(matrix_of(p.mean))) << "t = " << t;
      ASSERT_TRUE(is_psd(p.covariance, 1e-10)) << "t = " << t;
      EXPECT_NEAR(p.responsibilities.sum(), 1.0, 1e-12);
    }
  }
}

// GMR is equivariant under scaling the SPD output (Log_{sX}(sY) = s Log_X(Y)): on a model whose ellipsoids
// are scaled by s it converges as on the original, to s times its result.
TEST(Gmr, ConvergesForEllipsoidsOfAnyScale) {
  std::mt19937 rng(8);
  const ProductManifold m({Factor::euclidean(1), Factor::spd(3)});
  const Gmm model = fit_gmm(m, testing::ellipsoid_demos(4, 100, 3, rng)).model;
  Gmr unit(model, {0});
  for (double s : {1e-3, 1e5, 1e8}) {
    Gmm scaled = model;
    VectorXd scaling = VectorXd::Constant(7, s);  // tangent coordinates: time, then 6 Mandel
    scaling(0) = 1.0;
    for (int k = 0; k < model.components(); ++k) {
      scaled.means[k].tail(9) *= s;
      scaled.covariances[k] = scaling.asDiagonal() * model.covariances[k] * scaling.asDiagonal();
    }
    Gmr gmr(scaled, {0});
    for (double t : {0.0, 0.3, 0.77, 1.0, 1.4}) {
      const GmrPrediction& a = unit.regress(scalar(t));
      const GmrPrediction& b = gmr.regress(scalar(t));
      EXPECT_TRUE(b.converged) << "s = " << s << ", t = " << t;
      EXPECT_LT((b.mean - s * a.mean).norm(), 1e-9 * s * a.mean.norm()) << "s = " << s << ", t = " << t;
      EXPECT_LE(b.iterations, a.iterations + 1) << "s = " << s << ", t = " << t;
    }
  }
}

// Ellipsoids stretching to condition 1e4 leave one slow linear mode in the iterated mean (successive
// steps aligned, each 0.3 to 0.8 times the last): without extrapolating along it, a third of these queries
// ran into the cap of 50 iterations (now 100: the default EM's model needs up to about 70 at 6 inputs).
TEST(Gmr, ConvergesOnNearlySingularEllipsoids) {
  std::mt19937 rng(1);
  const ProductManifold m({Factor::euclidean(1), Factor::spd(2)});
  GmmFitOptions options;
  options.components = 5;
  Gmr gmr(fit_gmm(m, testing::ellipsoid_demos(4, 100, 2, rng, 1e4), options).model, {0});
  int total = 0;
  for (int i = 0; i < 100; ++i) {
    const GmrPrediction& p = gmr.regress(scalar(i / 99.0));
    EXPECT_TRUE(p.converged) << "t = " << i / 99.0 << " after " << p.iterations << " iterations";
    EXPECT_TRUE(spd::is_spd(Eigen::Map<const MatrixXd>(p.mean.data(), 2, 2))) << "t = " << i / 99.0;
    total += p.iterations;
  }
  EXPECT_LT(total, 20 * 100);
}

// Two components of equal weight whose outputs do not depend on the input (S_OI = 0): the conditional
// mean is their Karcher mean, the midpoint of the geodesic between them. Ellipsoids of condition up to 1e8
// turned by 1.2 rad: from condition 1e6 the undamped iteration threw ComputationError ("diverged").
TEST(Gmr, MidpointOfIllConditionedRotatedEllipsoids) {
  const ProductManifold m({Factor::euclidean(1), Factor::spd(2)});
  for (const double condition : {1e2, 1e4, 1e6, 1e7, 1e8}) {
    const MatrixXd a = testing::rotating_ellipsoid(2, 0.0, condition) / std::sqrt(condition);
    const MatrixXd b = testing::rotating_ellipsoid(2, 1.2, condition) / std::sqrt(condition);
    Gmm g{m, VectorXd::Constant(2, 0.5), {}, {}};
    for (const MatrixXd* x : {&a, &b}) {
      VectorXd mean(m.point_size());
      mean(0) = x == &a ? 0.0 : 1.0;
      m.set_spd_part(mean, 1, *x);
      g.means.push_back(mean);
      g.covariances.push_back(0.01 * MatrixXd::Identity(4, 4));
    }
    Gmr gmr(g, {0});
    const GmrPrediction& p = gmr.regress(scalar(0.5));
    ASSERT_NEAR(p.responsibilities(0), 0.5, 1e-12);
    EXPECT_TRUE(p.converged) << condition << " after " << p.iterations << " iterations";
    const MatrixXd midpoint = spd::geodesic(a, b, 0.5);
    EXPECT_LT(spd::distance(matrix_of(p.mean), midpoint), 1e-6) << condition;
  }
}

// Fitted models of ellipsoids stretching to condition 1e6 .. 1e8 regress everywhere to SPD means, without
// an exception. The damped fixed-point iteration alone converged on 99 / 81 / 100 of these queries within
// 1000 iterations; with Newton steps and the continuation from the Karcher mean all but one do (below).
Gmr ill_conditioned_gmr(double stretch, int max_iterations) {
  const ProductManifold m({Factor::euclidean(1), Factor::spd(2)});
  std::mt19937 rng(1);
  GmmFitOptions options;
  options.components = 5;
  GmrOptions gmr_options;
  gmr_options.max_iterations = max_iterations;
  return Gmr(fit_gmm(m, testing::ellipsoid_demos(4, 100, 2, rng, stretch), options).model, {0}, gmr_options);
}

TEST(Gmr, RegressesFittedModelsOfConditionUpTo1e8) {
  for (const double stretch : {1e6, 1e7, 1e8}) {
    Gmr gmr = ill_conditioned_gmr(stretch, 1000);
    for (int i = 0; i < 100; ++i) {
      const GmrPrediction& p = gmr.regress(scalar(i / 99.0));
      EXPECT_TRUE(spd::is_spd(Eigen::Map<const MatrixXd>(p.mean.data(), 2, 2))) << "t = " << i / 99.0;
      if (stretch == 1e7 && i == 99) continue;  // Gmr.OneQueryOfCondition1e7DoesNotConverge
      EXPECT_TRUE(p.converged) << "stretch " << stretch << ", t = " << i / 99.0 << " after " << p.iterations
                               << " iterations";
    }
  }
}

// The converged mean satisfies the fixed-point equation sum_k h_k Delta_k = 0 of Eq:SPD_GMRmeanParam and
// Eq:SPD_GMRmean: the residual, evaluated from the model with the spd module's Log and transport (not
// the iteration's charts), is at most the tolerance or its rounding floor, 16 eps times the largest
// condition of the estimate and the components' output means (the independent evaluation rounds alike,
// hence the factor 10).
TEST(Gmr, ConvergedMeanSatisfiesTheFixedPointEquation) {
  const ProductManifold m({Factor::euclidean(1), Factor::spd(2)});
  for (const double stretch : {3.0, 1e4, 1e7}) {
    std::mt19937 rng(1);
    GmmFitOptions options;
    options.components = 5;
    const Gmm model = fit_gmm(m, testing::ellipsoid_demos(4, 100, 2, rng, stretch), options).model;
    GmrOptions gmr_options;
    gmr_options.max_iterations = 1000;  // the continuation needs up to 163 on the condition-1e7 model
    Gmr gmr(model, {0}, gmr_options);
    auto cond = [](const MatrixXd& x) {
      const VectorXd l = Eigen::SelfAdjointEigenSolver<MatrixXd>(x).eigenvalues();
      return l.maxCoeff() / l.minCoeff();
    };
    for (int i = 0; i < 99; ++i) {  // t = 1 of stretch 1e7: Gmr.OneQueryOfCondition1e7DoesNotConverge
      const double t = i / 99.0;
      const GmrPrediction& p = gmr.regress(scalar(t));
      ASSERT_TRUE(p.converged) << "stretch " << stretch << ", t = " << t;
      const MatrixXd mean = matrix_of(p.mean);
      MatrixXd r = MatrixXd::Zero(2, 2);
      double floor = cond(mean);
      for (int k = 0; k < model.components(); ++k) {
        if (p.responsibilities(k) < 1e-14) continue;
        const MatrixXd& s = model.covariances[k];
        const MatrixXd xi = matrix_of(model.means[k].tail(4));
        const MatrixXd b = mandel::mat(s.bottomLeftCorner(3, 1) / s(0, 0) * (t - model.means[k](0)));
        r += p.responsibilities(k) * (spd::log(mean, xi) + spd::transport(xi, mean, b));
        floor = std::max(floor, cond(xi));
      }
      floor *= 16.0 * std::numeric_limits<double>::epsilon();
      EXPECT_LE(spd::norm(mean, r), 10.0 * std::max(1e-12, floor)) << "stretch " << stretch << ", t = " << t;
    }
  }
}

// The one query of those models that does not converge: t = 1 on the condition-1e7 model. From the most
// responsible component's mean the merit |r| descends to a local minimum (|r| about 1e-3, the Jacobian
// nearly singular); the continuation from the Karcher mean slows near a fold of its path (the increment
// of s halves down to 1/128 and Newton converges only linearly there) and runs into the cap. The flag
// says so, and the mean it reports is the estimate of the first descent, SPD.
TEST(Gmr, OneQueryOfCondition1e7DoesNotConverge) {
  Gmr gmr = ill_conditioned_gmr(1e7, 1000);
  const GmrPrediction& p = gmr.regress(scalar(1.0));
  EXPECT_FALSE(p.converged);
  EXPECT_EQ(p.iterations, 1000);
  EXPECT_TRUE(spd::is_spd(matrix_of(p.mean)));
}

TEST(Gmr, BadQueriesAndFactorsAreInvalid) {
  const GeodesicDemo demo;
  GmmFitOptions options;
  options.components = 2;
  const Gmm model = fit_gmm(demo.manifold, demo.points, options).model;
  EXPECT_THROW(Gmr(model, {}), InvalidInput);
  EXPECT_THROW(Gmr(model, {0, 1}), InvalidInput);
  EXPECT_THROW(Gmr(model, {2}), InvalidInput);
  Gmr gmr(model, {0});
  EXPECT_THROW(gmr.regress(VectorXd::Zero(2)), InvalidInput);
  EXPECT_THROW(gmr.regress(scalar(std::nan(""))), InvalidInput);
  Gmr inverse(model, {1});  // SPD input, time output
  EXPECT_THROW(inverse.regress((VectorXd(4) << 1.0, 2.0, 2.0, 1.0).finished()), InvalidInput);
  EXPECT_NEAR(inverse.regress(spd::geodesic(demo.a, demo.b, 0.25).reshaped()).mean(0), 0.25, 1e-3);
}

}  // namespace
}  // namespace manip::learning
