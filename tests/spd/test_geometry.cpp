// Property tests of the affine-invariant geometry (GUIDE section 5), seeded, over D = 2, 3, 6 with
// condition numbers up to 1e8 and repeated eigenvalues.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "manip/error.hpp"
#include "manip/spd/geometry.hpp"
#include "manip/spd/mandel.hpp"
#include "random_spd.hpp"

namespace manip::spd {
namespace {

using manip::testing::random_spd;
using manip::testing::random_symmetric;

struct Case {
  int dim;
  double condition;
  bool repeated;
};

class SpdProperty : public ::testing::TestWithParam<Case> {
 protected:
  std::mt19937 rng{20261213u +
                   static_cast<unsigned>(GetParam().dim * 100 + std::log10(GetParam().condition))};
  Eigen::MatrixXd point() {
    return random_spd(rng, GetParam().dim, GetParam().condition, GetParam().repeated);
  }
  // A second point whose condition relative to s is moderate (s^1/2 W s^1/2, cond W <= 100): with two
  // independent points of condition 1e8 the whitened matrix has condition 1e16, beyond double precision.
  Eigen::MatrixXd other(const Eigen::MatrixXd& s) {
    const Eigen::MatrixXd root = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(s).operatorSqrt();
    const Eigen::MatrixXd x = root * random_spd(rng, GetParam().dim, 100.0, GetParam().repeated) * root;
    return 0.5 * (x + x.transpose());
  }
  // Tangent vector of norm about 1 at s: s^1/2 G s^1/2.
  Eigen::MatrixXd tangent(const Eigen::MatrixXd& s) {
    const Eigen::MatrixXd root = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(s).operatorSqrt();
    return root * random_symmetric(rng, GetParam().dim) * root;
  }
  // Rounding in the congruence by an ill-conditioned base grows like eps * condition.
  double tolerance() const { return 1e-9 + 1e-13 * GetParam().condition; }
  static constexpr int kTrials = 25;
};

TEST_P(SpdProperty, ExpOfLogIsIdentity) {
  for (int k = 0; k < kTrials; ++k) {
    const Eigen::MatrixXd s = point(), x = other(s);
    const SymMatrix back = spd::exp(s, spd::log(s, x));
    EXPECT_LT(distance(back, x), tolerance()) << "trial " << k;
  }
}

TEST_P(SpdProperty, DistanceIsNormOfLog) {
  for (int k = 0; k < kTrials; ++k) {
    const Eigen::MatrixXd s = point(), x = other(s);
    const double d = distance(s, x);
    EXPECT_NEAR(norm(s, spd::log(s, x)), d, tolerance() * (1.0 + d)) << "trial " << k;
  }
}

TEST_P(SpdProperty, DistanceInvariantUnderCongruence) {
  for (int k = 0; k < kTrials; ++k) {
    const Eigen::MatrixXd s = point(), x = other(s);
    const Eigen::MatrixXd a =
        random_spd(rng, GetParam().dim, 10.0) * manip::testing::random_rotation(rng, GetParam().dim);
    const double d = distance(s, x);
    EXPECT_NEAR(distance(a * s * a.transpose(), a * x * a.transpose()), d, tolerance() * (1.0 + d))
        << "trial " << k;
  }
}

TEST_P(SpdProperty, TransportPreservesInnerProducts) {
  for (int k = 0; k < kTrials; ++k) {
    const Eigen::MatrixXd s = point(), l = other(s);
    const Eigen::MatrixXd u = tangent(s), v = tangent(s);
    const double before = inner(s, u, v);
    const double scale = norm(s, u) * norm(s, v);
    EXPECT_NEAR(inner(l, transport(s, l, u), transport(s, l, v)), before, tolerance() * scale)
        << "trial " << k;
  }
}

TEST_P(SpdProperty, TransportOfLogIsMinusLogBack) {
  for (int k = 0; k < kTrials; ++k) {
    const Eigen::MatrixXd s = point(), l = other(s);
    const SymMatrix moved = transport(s, l, spd::log(s, l));
    const SymMatrix back = -spd::log(l, s);
    EXPECT_LT(norm(l, moved - back), tolerance() * (1.0 + distance(s, l))) << "trial " << k;
  }
}

TEST_P(SpdProperty, GeodesicMidpointIsHalfway) {
  for (int k = 0; k < kTrials; ++k) {
    const Eigen::MatrixXd a = point(), b = other(a);
    const SymMatrix m = geodesic(a, b, 0.5);
    const double d = distance(a, b);
    EXPECT_NEAR(distance(a, m), 0.5 * d, tolerance() * (1.0 + d));
    EXPECT_NEAR(distance(m, b), 0.5 * d, tolerance() * (1.0 + d));
  }
}

INSTANTIATE_TEST_SUITE_P(Dimensions, SpdProperty,
                         ::testing::Values(Case{2, 10.0, false}, Case{3, 10.0, false}, Case{6, 10.0, false},
                                           Case{2, 1e8, false}, Case{3, 1e8, false}, Case{6, 1e8, false},
                                           Case{3, 1e4, true}, Case{6, 1e8, true}, Case{2, 1.0, true}),
                         [](const auto& param_info) {
                           return "D" + std::to_string(param_info.param.dim) + "_cond1e" +
                                  std::to_string(static_cast<int>(std::log10(param_info.param.condition))) +
                                  (param_info.param.repeated ? "_repeated" : "");
                         });

TEST(SpdGeometry, LogOfItselfIsZeroAndDistanceZero) {
  std::mt19937 rng(1);
  const Eigen::MatrixXd s = random_spd(rng, 3, 100.0);
  EXPECT_LT(spd::log(s, s).norm(), 1e-12);
  EXPECT_LT(distance(s, s), 1e-12);
}

TEST(SpdGeometry, DistanceMatchesScalarCase) {
  // For 1x1 matrices d(a, b) = |log(b / a)|; for commuting diagonals it is the norm of the log-ratios.
  Eigen::Matrix2d a = Eigen::Vector2d(1.0, 4.0).asDiagonal(),
                  b = Eigen::Vector2d(std::exp(1.0), 4.0 * std::exp(-2.0)).asDiagonal();
  EXPECT_NEAR(distance(a, b), std::sqrt(5.0), 1e-12);
}

TEST(SpdGeometry, TransportFactorIsSquareRootOfToFromInverse) {
  std::mt19937 rng(7);
  const Eigen::MatrixXd s = random_spd(rng, 3, 50.0), l = random_spd(rng, 3, 50.0);
  const Eigen::MatrixXd e = transport_factor(s, l);
  EXPECT_LT((e * e - l * s.inverse()).norm(), 1e-9 * (l * s.inverse()).norm());
  EXPECT_GT(e.eigenvalues().real().minCoeff(), 0.0);  // principal root
}

TEST(SpdGeometry, TransportCovarianceMovesOuterProducts) {
  // Transporting C = vec(u) vec(u)^T gives vec(T(u)) vec(T(u))^T (the eigentensor form Eq:PT4thcov).
  std::mt19937 rng(11);
  const Eigen::MatrixXd s = random_spd(rng, 3, 20.0), l = random_spd(rng, 3, 20.0);
  const Eigen::MatrixXd u = random_symmetric(rng, 3);
  const MandelVector vu = mandel::vec(u);
  const MandelVector moved = mandel::vec(transport(s, l, u));
  const MandelMatrix c = transport_covariance(s, l, vu * vu.transpose());
  EXPECT_LT((c - moved * moved.transpose()).norm(), 1e-10 * moved.squaredNorm());
}

TEST(SpdGeometry, BadInputIsAnErrorNotNaN) {
  const Eigen::Matrix2d spd = Eigen::Vector2d(1.0, 2.0).asDiagonal();
  Eigen::Matrix2d indefinite;
  indefinite << 1.0, 2.0, 2.0, 1.0;
  Eigen::Matrix2d asymmetric;
  asymmetric << 1.0, 0.5, 0.0, 1.0;
  Eigen::Matrix2d nan = spd;
  nan(0, 1) = nan(1, 0) = std::numeric_limits<double>::quiet_NaN();
  const Eigen::Matrix3d other = Eigen::Matrix3d::Identity();
  const Eigen::MatrixXd seven = Eigen::MatrixXd::Identity(7, 7);

  EXPECT_THROW(spd::log(indefinite, spd), InvalidInput);
  EXPECT_THROW(spd::log(spd, indefinite), InvalidInput);
  EXPECT_THROW(spd::log(spd, asymmetric), InvalidInput);
  EXPECT_THROW(spd::exp(spd, nan), InvalidInput);
  EXPECT_THROW(distance(spd, other), InvalidInput);
  EXPECT_THROW(distance(seven, seven), InvalidInput);
  EXPECT_THROW(transport(spd, indefinite, spd), InvalidInput);
  EXPECT_THROW(sym_log(indefinite), InvalidInput);
  EXPECT_THROW(geodesic(spd, spd, std::numeric_limits<double>::infinity()), InvalidInput);
  try {
    spd::log(spd, indefinite);
    FAIL() << "no error";
  } catch (const InvalidInput& e) {
    EXPECT_STREQ(e.what(), "spd::log: point: not symmetric positive definite");
  }
  EXPECT_TRUE(is_spd(spd));
  EXPECT_FALSE(is_spd(indefinite));
  EXPECT_FALSE(is_spd(nan));
}

}  // namespace
}  // namespace manip::spd
