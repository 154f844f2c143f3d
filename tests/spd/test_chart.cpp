#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <numbers>
#include <random>

#include "manip/error.hpp"
#include "manip/spd/chart.hpp"
#include "manip/spd/geometry.hpp"
#include "manip/spd/mandel.hpp"
#include "manip/spd/product.hpp"
#include "random_spd.hpp"

namespace manip::spd {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

// Chart maps at one base equal the one-shot maps, for every size and for ill-conditioned points.
TEST(SpdChart, MapsEqualSpdLogExpAndTransport) {
  std::mt19937 rng(21);
  for (int d = 1; d <= 6; ++d) {
    for (double condition : {10.0, 1e8}) {
      const MatrixXd base = testing::random_spd(rng, d, condition);
      const Chart chart(base);
      ASSERT_EQ(chart.dim(), d);
      for (int trial = 0; trial < 3; ++trial) {
        const MatrixXd x = testing::random_spd(rng, d, condition);
        const MatrixXd u = testing::random_symmetric(rng, d);
        const MatrixXd log_ref = spd::log(base, x), exp_ref = spd::exp(base, u);
        const double scale = log_ref.norm() + 1.0;
        EXPECT_LT((chart.log(x) - log_ref).norm(), 1e-12 * scale) << "D = " << d;
        VectorXd v(mandel::size(d));
        chart.log_mandel(x, v);
        EXPECT_LT((v - mandel::vec(log_ref)).norm(), 1e-12 * scale) << "D = " << d;
        EXPECT_LT((chart.exp(u) - exp_ref).norm(), 1e-12 * exp_ref.norm()) << "D = " << d;
        // GMR's case, a point near the base; both ways of evaluating the transport (whitened at the start
        // here, at the end in the reference) lose accuracy in proportion to the condition number.
        const MatrixXd near = spd::exp(base, spd::transport(MatrixXd::Identity(d, d), base, 0.3 * u));
        const MatrixXd t_ref = spd::transport_factor(near, base);
        const MatrixXd sum_ref = spd::log(base, near) + spd::transport(near, base, u);
        SymMatrix root, factor;
        chart.log_and_transport(near, mandel::vec(u), v, root);
        chart.transport_factor(root, factor);
        const double tol = 1e-15 * condition;
        EXPECT_LT((factor - t_ref).norm(), tol * t_ref.norm()) << "D = " << d;
        EXPECT_LT((v - mandel::vec(sum_ref)).norm(), tol * (sum_ref.norm() + 1.0)) << "D = " << d;
      }
    }
  }
}

// Chart::advance equals spd::exp and leaves the chart at the new base, for steps on both sides of the
// Taylor polynomial's radius (|A^-1 U A^-T|_F = 0.06) and of the scaling and squaring's (0.96).
TEST(SpdChart, AdvanceMovesTheChartToExp) {
  const auto sym_exp = [](const MatrixXd& w) {
    const Eigen::SelfAdjointEigenSolver<MatrixXd> e(w);
    return MatrixXd(e.eigenvectors() * e.eigenvalues().array().exp().matrix().asDiagonal() *
                    e.eigenvectors().transpose());
  };
  std::mt19937 rng(23);
  for (int d = 1; d <= 6; ++d) {
    for (double condition : {10.0, 1e8}) {
      const MatrixXd base = testing::random_spd(rng, d, condition);
      const MatrixXd a = base.llt().matrixL();
      for (double size : {1e-9, 1e-3, 0.059, 0.061, 0.5, 0.95, 0.97, 2.0}) {
        MatrixXd w = testing::random_symmetric(rng, d);
        w *= size / w.norm();
        // Exp_base(A W A^T) = A e^W A^T; the whitening of u = A W A^T loses accuracy with the condition.
        const MatrixXd u = a * w * a.transpose(), next = a * sym_exp(w) * a.transpose();
        const double tol = 1e-15 * condition * next.norm();
        Chart chart(base);
        MatrixXd out(d, d);
        chart.advance(mandel::vec(u), out);
        EXPECT_LT((out - next).norm(), tol) << "D = " << d << ", |W| = " << size;
        if (condition < 100.0) {
          EXPECT_LT((out - spd::exp(base, u)).norm(), tol) << "D = " << d;
        }
        const MatrixXd factor = chart.factor();
        EXPECT_TRUE(factor.isLowerTriangular(0.0)) << "D = " << d;
        EXPECT_LT((factor * factor.transpose() - next).norm(), tol) << "D = " << d;
        const MatrixXd x = testing::random_spd(rng, d, 10.0), log_ref = spd::log(next, x);
        // Both logs whiten by a factor of condition ~1e8: over 200 seeds the two differ by up to 9.8e-15 cond
        // (|log| + 1), and by 14.2e-15 with Eigen's SelfAdjointEigenSolver in place of detail::eigen.
        EXPECT_LT((chart.log(x) - log_ref).norm(), 3e-14 * condition * (log_ref.norm() + 1.0)) << "D = " << d;
      }
    }
  }
  Chart chart(MatrixXd::Identity(2, 2));
  MatrixXd out(2, 2);
  EXPECT_THROW(chart.advance(Eigen::Vector3d(1e3, 0.0, 0.0), out), ComputationError);
  // e^W = [cosh 40, sinh 40; sinh 40, cosh 40]: positive definite, but singular in double precision
  EXPECT_THROW(chart.advance(Eigen::Vector3d(0.0, 0.0, 40.0 * std::numbers::sqrt2), out), ComputationError);
}

// log_mandel_many's vectorised blocks against Log evaluated in long double.
TEST(SpdChart, LogManyBlocksAreAccurateForIllConditionedPoints) {
  using Long = Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic>;
  const auto sym_function = [](const Long& s, long double (*f)(long double)) {
    const Eigen::SelfAdjointEigenSolver<Long> e(s);
    return Long(e.eigenvectors() * e.eigenvalues().unaryExpr(f).asDiagonal() * e.eigenvectors().transpose());
  };
  std::mt19937 rng(23);
  for (int d : {2, 3}) {
    const MatrixXd base = testing::random_spd(rng, d, 1e4);
    MatrixXd points(d * d, 16);
    for (Eigen::Index j = 0; j < points.cols(); ++j)
      points.col(j) = testing::random_spd(rng, d, 1e4).reshaped();
    MatrixXd many(mandel::size(d), points.cols());
    Chart(base).log_mandel_many(points, many);
    const Long root = sym_function(base.cast<long double>(), [](long double l) { return std::sqrt(l); });
    const Long inverse_root = root.inverse();
    for (Eigen::Index j = 0; j < points.cols(); ++j) {
      const Long y = inverse_root * points.col(j).reshaped(d, d).cast<long double>() * inverse_root;
      const Long log_y = sym_function(0.5L * (y + y.transpose()), [](long double l) { return std::log(l); });
      const VectorXd exact = mandel::vec(MatrixXd((root * log_y * root).cast<double>()));
      EXPECT_LT((many.col(j) - exact).norm(), 1e-10 * exact.norm()) << "D = " << d << ", column " << j;
    }
  }
}

// log_and_transport_many (vectorised blocks for 2x2 and 3x3, with a partly filled block) against the
// one-point path, for points near the base (GMR's case) and ill-conditioned ones (condition 1e8 relative to
// the base): Jacobi rotations and Eigen's solver agree to the conditioning.
TEST(SpdChart, LogAndTransportManyEqualsOnePointPath) {
  std::mt19937 rng(24);
  for (int d = 1; d <= 6; ++d) {
    for (double condition : {10.0, 1e8}) {
      const MatrixXd base = testing::random_spd(rng, d, 100.0);
      const Chart chart(base);
      const MatrixXd l = base.llt().matrixL();
      const int n = 6, m = mandel::size(d);
      MatrixXd points(d * d, n), tangents(m, n);
      for (int j = 0; j < n; ++j) {
        const MatrixXd u = testing::random_symmetric(rng, d);
        const MatrixXd x = j % 2 == 0 ? MatrixXd(spd::exp(base, 0.3 * u))
                                      : MatrixXd(l * testing::random_spd(rng, d, condition) * l.transpose());
        points.col(j) = x.reshaped();
        tangents.col(j) = mandel::vec(testing::random_symmetric(rng, d));
      }
      MatrixXd out(m, n);
      SymMatrix roots[n];
      chart.log_and_transport_many(points, tangents, out, roots);
      for (int j = 0; j < n; ++j) {
        VectorXd one(m);
        SymMatrix root;
        chart.log_and_transport(points.col(j).reshaped(d, d), tangents.col(j), one, root);
        const double tol = 1e-12 + 2e-15 * condition;  // observed: 1e-13, and 3e-8 at condition 1e8
        EXPECT_LT((out.col(j) - one).norm(), tol * (one.norm() + 1.0)) << "D = " << d << ", column " << j;
        EXPECT_LT((roots[j] - root).norm(), tol * root.norm()) << "D = " << d << ", column " << j;
      }
    }
  }
}

TEST(SpdChart, BadInputIsAnError) {
  MatrixXd not_spd = MatrixXd::Identity(2, 2);
  not_spd(1, 1) = -1.0;
  EXPECT_THROW(Chart{not_spd}, InvalidInput);
  const Chart chart(MatrixXd::Identity(2, 2));
  EXPECT_THROW(chart.log(not_spd), InvalidInput);
  VectorXd v(3);
  EXPECT_THROW(chart.log_mandel(not_spd, v), InvalidInput);
  EXPECT_THROW(chart.log(MatrixXd::Identity(3, 3)), InvalidInput);
  SymMatrix root;
  EXPECT_THROW(chart.log_and_transport(not_spd, VectorXd::Zero(3), v, root), InvalidInput);
  MatrixXd many = MatrixXd::Identity(2, 2).reshaped().replicate(1, 8);  // one vectorised block
  MatrixXd many_out(3, 8);
  chart.log_mandel_many(many, many_out);
  EXPECT_LT(many_out.norm(), 1e-15);
  many.col(5) = not_spd.reshaped();
  EXPECT_THROW(chart.log_mandel_many(many, many_out), InvalidInput);
  for (int d : {2, 3, 4}) {  // a partly filled block of 2x2 and 3x3 points, and one point at a time
    MatrixXd points = MatrixXd::Identity(d, d).reshaped().replicate(1, 3);
    MatrixXd minus = MatrixXd::Identity(d, d);
    minus(d - 1, d - 1) = -1.0;
    points.col(1) = minus.reshaped();
    MatrixXd out(mandel::size(d), 3);
    SymMatrix roots[3];
    EXPECT_THROW(Chart(MatrixXd::Identity(d, d))
                     .log_and_transport_many(points, MatrixXd::Zero(mandel::size(d), 3), out, roots),
                 InvalidInput)
        << "D = " << d;
  }
}

TEST(ProductManifold, LogManyEqualsLogColumnByColumn) {
  std::mt19937 rng(22);
  for (int d : {2, 3, 4}) {
    const ProductManifold m({Factor::euclidean(2), Factor::spd(d), Factor::spd(2)});
    VectorXd base(m.point_size());
    MatrixXd points(m.point_size(), 21);  // 2x2 factors: two blocks of 8 columns and a remainder
    for (int j = -1; j < points.cols(); ++j) {
      VectorXd p(m.point_size());
      p.head(2) = VectorXd::Random(2);
      m.set_spd_part(p, 1, testing::random_spd(rng, d, 1e4));
      m.set_spd_part(p, 2, testing::random_spd(rng, 2));
      if (j < 0) {
        base = p;
      } else {
        points.col(j) = p;
      }
    }
    MatrixXd many(m.tangent_size(), points.cols());
    m.log_many(base, points, many);
    VectorXd one(m.tangent_size());
    for (int j = 0; j < points.cols(); ++j) {
      m.log(base, points.col(j), one);
      // Blocks of 2x2 and 3x3 points use Jacobi rotations, single points Eigen's QR iteration: with base and
      // points of condition 1e4 (whitened up to 1e8) they agree to the conditioning, not to rounding.
      EXPECT_LT((many.col(j) - one).norm(), 1e-9 * (one.norm() + 1.0)) << "D = " << d << ", column " << j;
    }
    MatrixXd wrong(m.tangent_size(), points.cols() - 1);
    EXPECT_THROW(m.log_many(base, points, wrong), InvalidInput);
  }
}

}  // namespace
}  // namespace manip::spd
