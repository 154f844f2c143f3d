#include <gtest/gtest.h>

#include <numbers>

#include "manip/error.hpp"
#include "manip/spd/mandel.hpp"
#include "random_spd.hpp"

namespace manip::mandel {
namespace {

TEST(Mandel, OrderIsDiagonalThenSuperdiagonals) {
  Eigen::Matrix3d s;
  s << 1, 4, 6,  //
      4, 2, 5,   //
      6, 5, 3;
  const MandelVector v = vec(s);
  const double r2 = std::numbers::sqrt2;
  Eigen::VectorXd expected(6);
  expected << 1, 2, 3, r2 * 4, r2 * 5, r2 * 6;
  EXPECT_LT((v - expected).norm(), 1e-15);
  Eigen::Matrix2d t;
  t << 7, 9, 9, 8;
  EXPECT_LT((vec(t) - Eigen::Vector3d(7, 8, r2 * 9)).norm(), 1e-15);
  EXPECT_EQ(index(3, 5), std::make_pair(0, 2));
  EXPECT_EQ(index(3, 4), std::make_pair(1, 2));
}

TEST(Mandel, RoundTripAndNormPreservation) {
  std::mt19937 rng(3);
  for (int d : {1, 2, 3, 4, 5, 6}) {
    for (int k = 0; k < 20; ++k) {
      const Eigen::MatrixXd s = manip::testing::random_symmetric(rng, d, 3.0);
      const MandelVector v = vec(s);
      EXPECT_EQ(v.size(), size(d));
      EXPECT_LT((mat(v) - s).norm(), 1e-14 * (1 + s.norm()));
      EXPECT_NEAR(v.norm(), s.norm(), 1e-13 * (1 + s.norm()));
      const Eigen::MatrixXd u = manip::testing::random_symmetric(rng, d);
      EXPECT_NEAR(v.dot(vec(u)), (s.array() * u.array()).sum(), 1e-12 * (1 + s.norm() * u.norm()));
    }
  }
}

TEST(Mandel, MatrixOfLinearMap) {
  std::mt19937 rng(5);
  const Eigen::MatrixXd a = Eigen::MatrixXd::Random(3, 3);
  const MandelMatrix t = matrix_of(3, [&](const SymMatrix& u) -> SymMatrix { return a * u * a.transpose(); });
  for (int k = 0; k < 10; ++k) {
    const Eigen::MatrixXd u = manip::testing::random_symmetric(rng, 3);
    EXPECT_LT((t * vec(u) - vec(a * u * a.transpose())).norm(), 1e-12 * (1 + u.norm()));
  }
}

TEST(Mandel, BadSizesAreErrors) {
  EXPECT_THROW(dim(4), InvalidInput);
  EXPECT_THROW(mat(Eigen::VectorXd::Zero(5)), InvalidInput);
  EXPECT_THROW(vec(Eigen::MatrixXd::Zero(2, 3)), InvalidInput);
  EXPECT_THROW(vec(Eigen::MatrixXd::Zero(7, 7)), InvalidInput);
  EXPECT_EQ(dim(21), 6);
}

}  // namespace
}  // namespace manip::mandel
