// The Jacobian of GMR's residual (gmr_jacobian.hpp) against central finite differences of the same map
// written with the spd module's Log, Exp and transport (GUIDE section 5).

#include <gtest/gtest.h>

#include <random>

#include "manip/learning/gmr_jacobian.hpp"
#include "manip/spd/geometry.hpp"
#include "manip/spd/mandel.hpp"
#include "random_spd.hpp"

namespace manip::learning {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

// vec(Log_{e^W}(Y) + Gamma_{Y -> e^W}(c)).
VectorXd whitened_update(const MatrixXd& w, const MatrixXd& y, const MatrixXd& c) {
  const MatrixXd p = spd::sym_exp(w);
  return mandel::vec(spd::log(p, y) + spd::transport(y, p, c));
}

TEST(GmrJacobian, MatchesCentralFiniteDifferences) {
  std::mt19937 rng(5);
  for (int d : {2, 3, 4}) {
    for (const double condition : {1.0, 10.0, 1e4, 1e6}) {
      for (const bool repeated : {false, true}) {
        const MatrixXd y = testing::random_spd(rng, d, condition, repeated);
        const MatrixXd c = testing::random_symmetric(rng, d, 0.3) * y.norm();  // a tangent vector at Y
        const int n = mandel::size(d);
        MandelMatrix jacobian = MandelMatrix::Zero(n, n);
        add_update_jacobian(spd::sym_pow(y, -0.5), c, 0.7, jacobian);
        // Rounding in the Log of Y grows with its condition: a longer step keeps it below the truncation.
        const double h = condition > 1e3 ? 1e-4 : 1e-6;
        MatrixXd numeric(n, n);
        for (int r = 0; r < n; ++r) {
          const MatrixXd e = mandel::mat(VectorXd::Unit(n, r));
          numeric.col(r) = 0.7 * (whitened_update(h * e, y, c) - whitened_update(-h * e, y, c)) / (2.0 * h);
        }
        EXPECT_LT((MatrixXd(jacobian) - numeric).norm(), 1e-6 * numeric.norm())
            << "D = " << d << ", condition " << condition << (repeated ? ", repeated" : "") << "\n"
            << MatrixXd(jacobian) << "\n\n"
            << numeric;
      }
    }
  }
}

// Every component at the estimate (Y = I): the derivative of Log_{e^W}(I) + Gamma_{I -> e^W}(c) is
// -dW + (dW c + c dW) / 2, and adding accumulates.
TEST(GmrJacobian, AtTheEstimateIsMinusIdentityPlusTheTransportsSymmetricProduct) {
  std::mt19937 rng(2);
  const MatrixXd c = testing::random_symmetric(rng, 3);
  MandelMatrix jacobian = MandelMatrix::Identity(6, 6);
  add_update_jacobian(SymMatrix::Identity(3, 3), c, 2.0, jacobian);
  const MandelMatrix expected =
      MandelMatrix::Identity(6, 6) +
      2.0 * mandel::matrix_of(3, [&](const SymMatrix& u) -> SymMatrix { return -u + 0.5 * (u * c + c * u); });
  EXPECT_LT((jacobian - expected).norm(), 1e-14 * expected.norm());
}

}  // namespace
}  // namespace manip::learning
