// The symmetric eigensolver behind every SPD map (detail::eigen, whitening.hpp) against Eigen's
// SelfAdjointEigenSolver, which it replaced, and against a long-double Jacobi reference: decompositions,
// and the matrix logarithm and exponential to 1e-12 relative, over random, ill-conditioned (1e8),
// repeated and clustered eigenvalues, sizes 1 to 6. At condition 1e8 neither double solver reaches
// 1e-12 (eigenvalues to eps max|s_ij|, so the smallest to about eps * 1e8 relative): measured 1.3e-9
// for the new one, 0.85e-9 for Eigen's; it must stay within 3 times Eigen's there.

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <random>

#include "manip/spd/geometry.hpp"
#include "manip/spd/whitening.hpp"
#include "random_spd.hpp"

namespace manip::spd {
namespace {

using LongMatrix = Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic>;

// f(s) by cyclic Jacobi in long double (64-bit mantissa), to convergence: the reference.
template <class F>
Eigen::MatrixXd reference_function(const Eigen::MatrixXd& s, F f) {
  const Eigen::Index d = s.rows();
  LongMatrix a = s.cast<long double>(), v = LongMatrix::Identity(d, d);
  for (int sweep = 0; sweep < 100; ++sweep) {
    bool rotated = false;
    for (Eigen::Index p = 0; p < d; ++p)
      for (Eigen::Index q = p + 1; q < d; ++q) {
        const long double apq = a(p, q);
        if (apq == 0.0L || std::abs(apq) <= 1e-21L * std::sqrt(std::abs(a(p, p) * a(q, q)))) continue;
        rotated = true;
        const long double theta = 0.5L * (a(q, q) - a(p, p)) / apq;
        const long double t =
            std::copysign(1.0L, theta) / (std::abs(theta) + std::sqrt(theta * theta + 1.0L));
        const long double c = 1.0L / std::sqrt(t * t + 1.0L), sn = t * c;
        for (Eigen::Index r = 0; r < d; ++r) {
          const long double arp = a(r, p), arq = a(r, q);
          a(r, p) = c * arp - sn * arq;
          a(r, q) = sn * arp + c * arq;
        }
        for (Eigen::Index r = 0; r < d; ++r) {
          const long double apr = a(p, r), aqr = a(q, r);
          a(p, r) = c * apr - sn * aqr;
          a(q, r) = sn * apr + c * aqr;
        }
        for (Eigen::Index r = 0; r < d; ++r) {
          const long double vp = v(r, p), vq = v(r, q);
          v(r, p) = c * vp - sn * vq;
          v(r, q) = sn * vp + c * vq;
        }
      }
    if (!rotated) break;
  }
  Eigen::Matrix<long double, Eigen::Dynamic, 1> fv(d);
  for (Eigen::Index i = 0; i < d; ++i) fv(i) = f(a(i, i));
  return (v * fv.asDiagonal() * v.transpose()).cast<double>();
}

// f(s) by Eigen's SelfAdjointEigenSolver (the solver detail::eigen replaced).
template <class F>
Eigen::MatrixXd eigen_function(const Eigen::MatrixXd& s, F f) {
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(s);
  return solver.eigenvectors() * solver.eigenvalues().unaryExpr(f).asDiagonal() *
         solver.eigenvectors().transpose();
}

double relative(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).norm() / std::max(b.norm(), 1e-300);
}

// Eigenvalues log-uniform over [1, condition] around a random rotation, the upper half repeated if
// asked; "clustered" spreads them by 1e-9 around 1 (a whitened matrix close to the identity, as at the
// end of a tracking run).
Eigen::MatrixXd sample(std::mt19937& rng, int d, double condition, bool repeated, bool clustered) {
  if (!clustered) return testing::random_spd(rng, d, condition, repeated);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::VectorXd l(d);
  for (int i = 0; i < d; ++i) l(i) = 1.0 + 1e-9 * u(rng);
  const Eigen::MatrixXd q = testing::random_rotation(rng, d);
  const Eigen::MatrixXd s = q * l.asDiagonal() * q.transpose();
  return 0.5 * (s + s.transpose());
}

struct Case {
  double condition;
  bool repeated, clustered;
};

class SymmetricEigen : public ::testing::TestWithParam<Case> {};

TEST_P(SymmetricEigen, DecomposesAndMatchesTheReferenceLogAndExp) {
  const Case c = GetParam();
  std::mt19937 rng(20261224u + static_cast<unsigned>(std::log10(c.condition)) + (c.repeated ? 100u : 0u) +
                   (c.clustered ? 200u : 0u));
  double worst_log = 0.0, worst_eigen_log = 0.0, worst_old = 0.0, worst_exp = 0.0;
  for (int d = 1; d <= 6; ++d) {
    for (int trial = 0; trial < 40; ++trial) {
      const Eigen::MatrixXd s = sample(rng, d, c.condition, c.repeated, c.clustered);
      const auto e = detail::eigen<Eigen::Dynamic>(s);
      const double eps = std::numeric_limits<double>::epsilon(), scale = s.norm();
      EXPECT_LE((s * e.vectors - e.vectors * e.values.asDiagonal()).norm(), 20 * eps * scale);
      EXPECT_LE((e.vectors.transpose() * e.vectors - Eigen::MatrixXd::Identity(d, d)).norm(), 20 * eps);
      // Through the public maps: the fixed-size paths (2, 3, 6) and the dynamic one (1, 4, 5).
      const Eigen::MatrixXd log = sym_log(s);
      const auto ld_log = [](long double l) { return std::log(l); };
      const auto d_log = [](double l) { return std::log(l); };
      const Eigen::MatrixXd reference = reference_function(s, ld_log), old = eigen_function(s, d_log);
      // The clustered log has norm ~1e-9: its error is judged in absolute terms.
      const double norm = c.clustered ? 1.0 : reference.norm();
      worst_log = std::max(worst_log, (log - reference).norm() / norm);
      worst_eigen_log = std::max(worst_eigen_log, (log - old).norm() / norm);
      worst_old = std::max(worst_old, (old - reference).norm() / norm);
      const Eigen::MatrixXd u = testing::random_symmetric(rng, d, 2.0);  // indefinite
      const auto ld_exp = [](long double l) { return std::exp(l); };
      worst_exp = std::max(worst_exp, relative(sym_exp(u), reference_function(u, ld_exp)));
    }
  }
  if (c.condition <= 1e4) {
    EXPECT_LE(worst_log, 1e-12) << "against the long-double reference";
    EXPECT_LE(worst_eigen_log, 1e-12) << "against Eigen's SelfAdjointEigenSolver";
  } else {
    EXPECT_LE(worst_log, 3.0 * worst_old) << "much less accurate than Eigen's SelfAdjointEigenSolver";
    EXPECT_LE(worst_log, 1e-7);
  }
  EXPECT_LE(worst_exp, 1e-12);
  std::printf("cond %g%s%s: log %.2g (Eigen's %.2g, the two apart %.2g), exp %.2g\n", c.condition,
              c.repeated ? " repeated" : "", c.clustered ? " clustered" : "", worst_log, worst_old,
              worst_eigen_log, worst_exp);
}

// Structured inputs that the shifts of the QR steps meet less often in the random spectra: diagonal and
// already tridiagonal matrices, graded ones (condition 1e12), exact and near-repeated eigenvalues
// (a multiple root of the characteristic polynomial), indefinite and singular ones, and scaled by
// 1e+-150. The 6x6 path: residual and orthonormality to 20 eps, eigenvalues against Eigen's solver.
TEST(SymmetricEigen, DecomposesStructuredSixBySix) {
  std::mt19937 rng(20261225u);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double eps = std::numeric_limits<double>::epsilon();
  for (int trial = 0; trial < 200; ++trial) {
    const int kind = trial % 8;
    Eigen::MatrixXd s;
    if (kind == 0) {  // diagonal
      s = Eigen::VectorXd::NullaryExpr(6, [&] { return u(rng); }).asDiagonal();
    } else if (kind == 1) {  // tridiagonal
      s = Eigen::MatrixXd::Zero(6, 6);
      for (int i = 0; i < 6; ++i) s(i, i) = u(rng);
      for (int i = 0; i + 1 < 6; ++i) s(i, i + 1) = s(i + 1, i) = u(rng);
    } else if (kind == 2) {  // graded tridiagonal, entries 1 down to 1e-12
      s = Eigen::MatrixXd::Zero(6, 6);
      for (int i = 0; i < 6; ++i) s(i, i) = std::pow(1e-12, i / 5.0) * (1.0 + 0.5 * u(rng));
      for (int i = 0; i + 1 < 6; ++i) s(i, i + 1) = s(i + 1, i) = 0.1 * std::pow(1e-12, (i + 0.5) / 5.0);
    } else if (kind == 3) {
      s = testing::random_spd(rng, 6, 1e12);
    } else if (kind == 4) {  // an eigenvalue of multiplicity 4, and two near 1 apart by 1e-13
      Eigen::VectorXd l(6);
      l << 0.5, 0.5, 0.5, 0.5, 1.0, 1.0 + 1e-13;
      const Eigen::MatrixXd q = testing::random_rotation(rng, 6);
      s = q * l.asDiagonal() * q.transpose();
      s = 0.5 * (s + s.transpose());
    } else if (kind == 5) {  // singular, rank 3
      const Eigen::MatrixXd g = Eigen::MatrixXd::NullaryExpr(6, 3, [&] { return u(rng); });
      s = g * g.transpose();
    } else {  // indefinite, scaled by 1e-150 or 1e150
      s = testing::random_symmetric(rng, 6, kind == 6 ? 1e-150 : 1e150);
    }
    const detail::Square<6> y = s;
    const auto e = detail::eigen<6>(y);
    const double scale = s.norm();
    EXPECT_LE((s * e.vectors - e.vectors * e.values.asDiagonal()).norm(), 20 * eps * scale)
        << "kind " << kind;
    EXPECT_LE((e.vectors.transpose() * e.vectors - Eigen::MatrixXd::Identity(6, 6)).norm(), 20 * eps)
        << "kind " << kind;
    Eigen::VectorXd values = e.values,
                    reference = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(s).eigenvalues();
    std::sort(values.data(), values.data() + 6);
    EXPECT_LE((values - reference).cwiseAbs().maxCoeff(), 20 * eps * scale) << "kind " << kind;
  }
}

INSTANTIATE_TEST_SUITE_P(Spectra, SymmetricEigen,
                         ::testing::Values(Case{1.0, false, false}, Case{10.0, false, false},
                                           Case{1e4, false, false}, Case{1e8, false, false},
                                           Case{1e8, true, false}, Case{100.0, true, false},
                                           Case{1.0, false, true}));

}  // namespace
}  // namespace manip::spd
