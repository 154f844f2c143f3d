#include <gtest/gtest.h>

#include <Eigen/QR>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <random>

#include "manip/control/gain.hpp"
#include "manip/control/pseudo_inverse.hpp"
#include "manip/control/state.hpp"
#include "manip/error.hpp"
#include "test_support.hpp"

namespace manip::control {
namespace {

TEST(PseudoInverse, UndampedEqualsMoorePenroseWideAndTall) {
  std::mt19937 rng(1);
  for (auto [m, n] : {std::pair{3, 4}, std::pair{3, 7}, std::pair{21, 7}, std::pair{6, 6}}) {
    const Eigen::MatrixXd j = Eigen::MatrixXd::Random(m, n);
    PseudoInverse p(m, n);
    p.compute(j, {Damping::Rule::None});
    EXPECT_LT((p.matrix() - test::reference_pinv(j)).cwiseAbs().maxCoeff(), 1e-8) << m << "x" << n;
    EXPECT_EQ(p.damping(), 0.0);
  }
}

TEST(PseudoInverse, ConstantDampingIsDampedLeastSquares) {
  const Eigen::MatrixXd j = Eigen::MatrixXd::Random(3, 5);
  PseudoInverse p(3, 5);
  p.compute(j, {Damping::Rule::Constant, 0.3});
  const Eigen::MatrixXd expected =
      j.transpose() * (j * j.transpose() + 0.09 * Eigen::MatrixXd::Identity(3, 3)).inverse();
  EXPECT_LT((p.matrix() - expected).cwiseAbs().maxCoeff(), 1e-10);
}

TEST(PseudoInverse, AdaptiveDampingActsOnlyNearSingularity) {
  Eigen::MatrixXd j = Eigen::MatrixXd::Zero(2, 3);
  j(0, 0) = 2.0;
  j(1, 1) = 0.5;
  PseudoInverse p(2, 3);
  const Damping rule{Damping::Rule::Adaptive, 0.1, 0.2};
  p.compute(j, rule);
  EXPECT_EQ(p.damping(), 0.0);
  EXPECT_LT((p.matrix() - test::reference_pinv(j)).cwiseAbs().maxCoeff(), 1e-12);
  j(1, 1) = 0.1;  // sigma_min = 0.1 < 0.2: lambda^2 = 0.01 (1 - 0.25)
  p.compute(j, rule);
  EXPECT_NEAR(p.damping(), std::sqrt(0.0075), 1e-12);
  EXPECT_NEAR(p.matrix()(1, 1), 0.1 / (0.01 + 0.0075), 1e-10);
  j(1, 1) = 0.0;  // exactly singular: finite, the missing direction dropped
  p.compute(j, rule);
  EXPECT_TRUE(p.matrix().allFinite());
  EXPECT_NEAR(p.matrix()(1, 1), 0.0, 1e-12);
}

// solve(b) = J^+ b without forming J^+, on the Cholesky fast path (far from singular) and on the
// eigendecomposition path (damped near a singularity, or exactly singular), wide and tall.
TEST(PseudoInverse, SolveEqualsTheMatrixTimesTheRightHandSide) {
  for (auto [m, n] : {std::pair{2, 4}, std::pair{3, 7}, std::pair{21, 7}}) {
    Eigen::MatrixXd j = Eigen::MatrixXd::Random(m, n);
    for (int variant = 0; variant < 3; ++variant) {
      if (variant == 1) {  // nearly singular: the Adaptive damping acts
        const Eigen::JacobiSVD<Eigen::MatrixXd> svd(j, Eigen::ComputeThinU | Eigen::ComputeThinV);
        Eigen::VectorXd sv = svd.singularValues();
        sv(sv.size() - 1) = 0.01;
        j = svd.matrixU() * sv.asDiagonal() * svd.matrixV().transpose();
      } else if (variant == 2) {  // exactly singular: one direction dropped
        j.col(0).setZero();
        if (m > n) j.row(0).setZero();
        j.row(m - 1).setZero();
      }
      const Eigen::VectorXd b = Eigen::VectorXd::Random(m);
      PseudoInverse p(m, n);
      const Damping rule{Damping::Rule::Adaptive, 0.1, 0.05};
      p.compute(j, rule);
      const double lambda = p.damping();
      Eigen::VectorXd x(n);
      p.solve(j, rule, b, x);
      EXPECT_LT((x - p.matrix() * b).norm(), 1e-10 * (1.0 + x.norm())) << m << "x" << n << " " << variant;
      EXPECT_EQ(p.damping(), lambda);
      EXPECT_EQ(lambda > 0.0, variant > 0) << m << "x" << n << " " << variant;
    }
  }
}

// The Cholesky fast path and the eigendecomposition give the same J^+: a rule whose threshold lies just
// above or just below sigma_min switches between them (lambda stays ~0 at the threshold).
TEST(PseudoInverse, FastPathAgreesWithTheEigendecompositionAtTheThreshold) {
  const Eigen::MatrixXd j = Eigen::MatrixXd::Random(3, 6);
  const double sigma_min = Eigen::JacobiSVD<Eigen::MatrixXd>(j).singularValues()(2);
  PseudoInverse above(3, 6), below(3, 6);
  above.compute(j, {Damping::Rule::Adaptive, 0.1, sigma_min * (1.0 - 1e-9)});  // fast path, lambda = 0
  below.compute(j, {Damping::Rule::Adaptive, 0.1, sigma_min * (1.0 + 1e-9)});  // eigen path, tiny lambda
  EXPECT_EQ(above.damping(), 0.0);
  EXPECT_GT(below.damping(), 0.0);
  EXPECT_LT(below.damping(), 1e-4);
  EXPECT_LT((above.matrix() - below.matrix()).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_LT((above.matrix() - test::reference_pinv(j)).cwiseAbs().maxCoeff(), 1e-10);
}

// A rank bound k: the min(m, n) - k smallest singular values are structural zeros; the Adaptive rule
// judges the k-th largest, so a rank-deficient matrix far from a further singularity is not damped.
TEST(PseudoInverse, RankBoundTreatsTheSmallestSingularValuesAsZeros) {
  const Eigen::MatrixXd a = Eigen::MatrixXd::Random(3, 2), b = Eigen::MatrixXd::Random(2, 5);
  const Eigen::MatrixXd j = a * b;  // 3 x 5 of rank 2
  const Damping rule{Damping::Rule::Adaptive, 0.1, 0.05};
  PseudoInverse bounded(3, 5, 2), plain(3, 5);
  bounded.compute(j, rule);
  plain.compute(j, rule);
  EXPECT_EQ(bounded.damping(), 0.0);
  EXPECT_NEAR(plain.damping(), 0.1, 1e-6);  // sigma_min = 0: full damping
  EXPECT_LT((bounded.matrix() - test::reference_pinv(j)).cwiseAbs().maxCoeff(), 1e-8);
  PseudoInverse zero(3, 5, 0);
  zero.compute(j, rule);
  EXPECT_EQ(zero.matrix().cwiseAbs().maxCoeff(), 0.0);
  EXPECT_THROW(PseudoInverse(3, 5, 4), InvalidInput);
}

// Structural zeros: a column (tall) or row (wide) that is zero up to rounding, as the Panda's last joint
// column of Jm, is exactly zero in J^+; the rest is the damped pseudo-inverse of A (J without it) with the
// rule's lambda for sigma_min = 0, or, under a rank bound that excludes the zero, for A's own sigma_min.
// A small column that is not zero up to rounding keeps J's own damped inverse.
TEST(PseudoInverse, StructuralZerosGiveZerosAndTheDampedInverseOfTheRest) {
  const auto damped = [](const Eigen::MatrixXd& a, double lambda) {  // full column rank a
    const Eigen::Index n = a.cols();
    return ((a.transpose() * a + lambda * lambda * Eigen::MatrixXd::Identity(n, n)).inverse() * a.transpose())
        .eval();
  };
  const Eigen::MatrixXd a = Eigen::MatrixXd::Random(21, 6);
  Eigen::MatrixXd j(21, 7);
  j << a.leftCols(3), 1e-17 * Eigen::VectorXd::Random(21), a.rightCols(3);
  const Eigen::VectorXd b = Eigen::VectorXd::Random(21);
  for (const Damping rule : {Damping{Damping::Rule::None}, Damping{Damping::Rule::Constant, 0.3},
                             Damping{Damping::Rule::Adaptive, 0.1, 0.05}}) {
    const double lambda = rule.rule == Damping::Rule::None ? 0.0 : rule.lambda;
    PseudoInverse p(21, 7);
    p.compute(j, rule);
    EXPECT_EQ(p.damping(), lambda);
    EXPECT_EQ(p.matrix().row(3).cwiseAbs().maxCoeff(), 0.0);
    Eigen::MatrixXd rest(6, 21);
    rest << p.matrix().topRows(3), p.matrix().bottomRows(3);
    EXPECT_LT((rest - damped(a, lambda)).cwiseAbs().maxCoeff(), 1e-10) << lambda;
    Eigen::VectorXd x(7);
    p.solve(j, rule, b, x);
    EXPECT_EQ(x(3), 0.0);
    EXPECT_LT((x - p.matrix() * b).norm(), 1e-12 * x.norm());
  }
  const Damping adaptive{Damping::Rule::Adaptive, 0.1, 0.05};
  PseudoInverse bounded(21, 7, 6);  // the zero is excluded: A is far from singular, no damping
  bounded.compute(j, adaptive);
  EXPECT_EQ(bounded.damping(), 0.0);
  EXPECT_LT((bounded.matrix() - test::reference_pinv(j, 6)).cwiseAbs().maxCoeff(), 1e-10);
  const Eigen::MatrixXd wide = j.transpose();  // a zero row: a zero column of J^+
  PseudoInverse p(7, 21);
  p.compute(wide, adaptive);
  EXPECT_EQ(p.damping(), 0.1);
  EXPECT_EQ(p.matrix().col(3).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_LT((p.matrix() - damped(j, 0.1).transpose()).cwiseAbs().maxCoeff(), 1e-10);
  j.col(3) *= 1e11;  // ~1e-6 relative: a small singular value (resolved by the Gram matrix to ~1e-3)
  PseudoInverse small(21, 7);
  small.compute(j, adaptive);
  EXPECT_NEAR(small.damping(), 0.1, 1e-9);
  EXPECT_LT((small.matrix() - damped(j, small.damping())).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_GT(small.matrix().row(3).cwiseAbs().maxCoeff(), 0.0);
}

// A matrix with the given singular values and random singular vectors (m x n, values.size() = min(m, n)).
Eigen::MatrixXd with_singular_values(int m, int n, const Eigen::VectorXd& values, std::mt19937& rng) {
  std::normal_distribution<double> g;
  const auto orthonormal = [&](int size) {
    const Eigen::MatrixXd a = Eigen::MatrixXd::NullaryExpr(size, size, [&] { return g(rng); });
    return Eigen::HouseholderQR<Eigen::MatrixXd>(a).householderQ() * Eigen::MatrixXd::Identity(size, size);
  };
  const Eigen::Index k = values.size();
  return orthonormal(m).leftCols(k) * values.asDiagonal() * orthonormal(n).leftCols(k).transpose();
}

// Relative: scaling J by c changes nothing in the decision and scales lambda by c, so (c J)^+ = J^+ / c;
// the Adaptive rule's decision depends on c. lambda follows the law of the file comment.
TEST(PseudoInverse, RelativeDampingIsScaleInvariant) {
  std::mt19937 rng(3);
  const Damping rule = Damping::relative();
  for (auto [m, n] : {std::pair{3, 5}, std::pair{6, 7}, std::pair{21, 7}}) {
    const int k = std::min(m, n);
    for (const double r : {0.002, 0.02}) {  // sigma_min / sigma_max below and above the threshold 0.01
      Eigen::VectorXd values = Eigen::VectorXd::LinSpaced(k, 2.0, 0.5);
      values(k - 1) = 2.0 * r;
      const Eigen::MatrixXd j = with_singular_values(m, n, values, rng);
      PseudoInverse unit(m, n);
      unit.compute(j, rule);
      const double expected =
          r < rule.threshold ? rule.lambda * 2.0 * std::sqrt(1.0 - std::pow(r / rule.threshold, 2)) : 0.0;
      EXPECT_NEAR(unit.damping(), expected, 1e-9) << m << "x" << n << " r " << r;
      for (const double c : {1e-4, 1e-2, 1e3}) {
        PseudoInverse scaled(m, n), absolute(m, n);
        scaled.compute(c * j, rule);
        EXPECT_NEAR(scaled.damping(), c * unit.damping(), 1e-9 * c) << m << "x" << n << " c " << c;
        EXPECT_LT((c * scaled.matrix() - unit.matrix()).norm(), 1e-8 * unit.matrix().norm()) << c;
        // The absolute rule damps the same matrix at c = 1e-2 (sigma_min < 0.05) but not at c = 1e3.
        absolute.compute(c * j, {Damping::Rule::Adaptive, 0.05, 0.05});
        EXPECT_EQ(absolute.damping() > 0.0, c * 2.0 * r < 0.05) << c;
      }
    }
  }
}

// Relative excludes structural zeros from its decision: a zero column (tall) or row (wide), as the Panda's
// last joint for an ellipsoid on its axis, and the zeros beyond a rank bound. A well-conditioned rest is
// not damped, where Adaptive takes sigma_min = 0 and damps fully.
TEST(PseudoInverse, RelativeDampingExcludesStructuralZeros) {
  std::srand(11);  // Eigen's Random draws from std::rand: the same matrices whatever ran before
  const Eigen::MatrixXd a = Eigen::MatrixXd::Random(21, 6);
  Eigen::MatrixXd j(21, 7);
  j << a.leftCols(3), Eigen::VectorXd::Zero(21), a.rightCols(3);
  PseudoInverse relative(21, 7), adaptive(21, 7);
  relative.compute(j, Damping::relative());
  adaptive.compute(j, {Damping::Rule::Adaptive, 0.1, 0.05});
  EXPECT_EQ(relative.damping(), 0.0);
  EXPECT_EQ(adaptive.damping(), 0.1);
  EXPECT_LT((relative.matrix() - test::reference_pinv(j)).cwiseAbs().maxCoeff(), 1e-10);
  EXPECT_EQ(relative.matrix().row(3).cwiseAbs().maxCoeff(), 0.0);
  const Eigen::MatrixXd wide = j.transpose();
  PseudoInverse relative_wide(7, 21);
  relative_wide.compute(wide, Damping::relative());
  EXPECT_EQ(relative_wide.damping(), 0.0);
  EXPECT_LT((relative_wide.matrix() - test::reference_pinv(wide)).cwiseAbs().maxCoeff(), 1e-10);
  // A 6 x 16 matrix moving 4 joints (a thumb's ellipsoid): rank 4, two zeros beyond the bound.
  Eigen::MatrixXd thumb = Eigen::MatrixXd::Zero(6, 16);
  thumb.middleCols(4, 4) = Eigen::MatrixXd::Random(6, 4);
  PseudoInverse bounded(6, 16, 4);
  bounded.compute(thumb, Damping::relative());
  EXPECT_EQ(bounded.damping(), 0.0);
  EXPECT_LT((bounded.matrix() - test::reference_pinv(thumb, 4)).cwiseAbs().maxCoeff(), 1e-8);
  // A small singular value of the rest is still judged: column 0 within 1e-4 of column 1. (Not
  // col 1 + 1e-4 col 2, an exact dependence: its singular value is rounding, which the rule may judge a
  // structural zero or not with the random draw.)
  j.col(0) = j.col(1) + 1e-4 * j.col(0);
  relative.compute(j, Damping::relative());
  EXPECT_GT(relative.damping(), 0.0);
}

TEST(PseudoInverse, RejectsBadInput) {
  PseudoInverse p(2, 3);
  EXPECT_THROW(p.compute(Eigen::MatrixXd::Zero(3, 2), {}), InvalidInput);
  Eigen::MatrixXd j = Eigen::MatrixXd::Ones(2, 3);
  j(0, 0) = std::nan("");
  EXPECT_THROW(p.compute(j, {}), InvalidInput);
  j(0, 0) = std::numeric_limits<double>::infinity();  // the tiny path and the general one (size 4)
  EXPECT_THROW(p.compute(j, {}), InvalidInput);
  PseudoInverse wide(4, 5);
  Eigen::MatrixXd j4 = Eigen::MatrixXd::Ones(4, 5);
  j4(3, 4) = -std::numeric_limits<double>::infinity();
  EXPECT_THROW(wide.compute(j4, {}), InvalidInput);
  PseudoInverse none(2, 3, 0);  // rank bound 0: J^+ = 0, but the entries are still checked
  EXPECT_THROW(none.compute(j, {}), InvalidInput);
  // Finite entries whose squares overflow: not the caller's NaN, a computation that cannot be done.
  EXPECT_THROW(p.compute(Eigen::MatrixXd::Constant(2, 3, 1e200), {}), ComputationError);
  EXPECT_THROW(wide.compute(Eigen::MatrixXd::Constant(4, 5, 1e200), {}), ComputationError);
  EXPECT_THROW(PseudoInverse(22, 22), InvalidInput);
  Eigen::VectorXd x(2);
  EXPECT_THROW(p.solve(Eigen::MatrixXd::Ones(2, 3), {}, Eigen::VectorXd::Ones(2), x), InvalidInput);
  EXPECT_THROW(validate(Damping{Damping::Rule::Adaptive, 0.1, 0.0}), InvalidInput);
}

TEST(Gain, PrecisionIsScaledInverseCovariance) {
  Eigen::MatrixXd a = Eigen::MatrixXd::Random(3, 3);
  const Eigen::MatrixXd cov = a * a.transpose() + 0.5 * Eigen::MatrixXd::Identity(3, 3);
  const Eigen::VectorXd e = Eigen::VectorXd::Random(3);
  Eigen::VectorXd out(3);
  Gain::precision(cov, 2.0, false).apply(e, out);
  EXPECT_LT((out - 2.0 * cov.inverse() * e).cwiseAbs().maxCoeff(), 1e-10);
  const Gain diag = Gain::precision(cov, 2.0, true);
  EXPECT_EQ(diag.kind(), Gain::Kind::Diagonal);
  diag.apply(e, out);
  EXPECT_LT((out - (2.0 * cov.inverse().diagonal()).cwiseProduct(e)).cwiseAbs().maxCoeff(), 1e-10);
  EXPECT_NEAR(Gain::full(cov).min_eigenvalue(),
              Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(cov).eigenvalues()(0), 1e-12);
  EXPECT_THROW(Gain::precision(-cov, 1.0, false), InvalidInput);
  EXPECT_THROW(Gain::scalar(0.0), InvalidInput);
  Eigen::VectorXd wrong(4);
  EXPECT_THROW(diag.apply(Eigen::VectorXd::Ones(4), wrong), InvalidInput);
}

TEST(Limits, VelocityScaledUniformlyThenPositionsClamped) {
  JointLimits limits;
  limits.velocity = Eigen::Vector3d(1.0, 1.0, 1.0);
  Eigen::VectorXd qdot = Eigen::Vector3d(4.0, -2.0, 1.0);
  EXPECT_TRUE(enforce_limits(limits, Eigen::Vector3d::Zero(), 0.1, qdot));
  EXPECT_LT((qdot - Eigen::Vector3d(1.0, -0.5, 0.25)).norm(), 1e-15);  // direction kept
  limits.lower = Eigen::Vector3d(-1.0, -1.0, -1.0);
  limits.upper = Eigen::Vector3d(1.0, 1.0, 1.0);
  const Eigen::Vector3d q(0.95, -0.99, 1.5);  // joint 2 already outside: may only move back
  qdot = Eigen::Vector3d(1.0, -1.0, 0.5);
  EXPECT_TRUE(enforce_limits(limits, q, 0.1, qdot));
  const Eigen::VectorXd next = q + 0.1 * qdot;
  EXPECT_LE(next(0), 1.0 + 1e-15);
  EXPECT_GE(next(1), -1.0 - 1e-15);
  EXPECT_LE(qdot(2), 0.0);
  Eigen::VectorXd free = Eigen::Vector3d(0.1, 0.1, -0.1);
  EXPECT_FALSE(enforce_limits(limits, Eigen::Vector3d::Zero(), 0.1, free));
  limits.upper(0) = -2.0;
  EXPECT_THROW(validate(limits, 3), InvalidInput);
}

}  // namespace
}  // namespace manip::control
