// fit_gmm's plain EM against the paper's EM written here from the paper alone (Eq:tensorPDFmanifold,
// Eq:SPD_GMM, Eq:SPD_Estep), plainly, with dynamic Eigen and nothing of lib but the starting model: the
// E-step's responsibilities, then per component the mean's Gauss-Newton iteration Xi <- Exp_Xi(sum_i
// p(k|X_i) Log_Xi(X_i) / N_k) a fixed number of times, the covariance at that mean plus the regularization,
// and the prior N_k / N. And the default (overrelaxed) EM never ending below it.

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <vector>

#include "learning_data.hpp"
#include "manip/learning/gmm.hpp"

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

// A function of a symmetric matrix through its eigendecomposition.
template <class F>
MatrixXd sym_fun(const MatrixXd& s, F f) {
  Eigen::SelfAdjointEigenSolver<MatrixXd> es(s);
  return es.eigenvectors() * es.eigenvalues().unaryExpr(f).asDiagonal() * es.eigenvectors().transpose();
}

// Log_S(X) = S^1/2 logm(S^-1/2 X S^-1/2) S^1/2 and Exp_S(U) = S^1/2 expm(S^-1/2 U S^-1/2) S^1/2.
MatrixXd spd_log(const MatrixXd& s, const MatrixXd& x) {
  const MatrixXd r = sym_fun(s, [](double v) { return std::sqrt(v); });
  const MatrixXd ri = sym_fun(s, [](double v) { return 1.0 / std::sqrt(v); });
  return r * sym_fun(ri * x * ri, [](double v) { return std::log(v); }) * r;
}
MatrixXd spd_exp(const MatrixXd& s, const MatrixXd& u) {
  const MatrixXd r = sym_fun(s, [](double v) { return std::sqrt(v); });
  const MatrixXd ri = sym_fun(s, [](double v) { return 1.0 / std::sqrt(v); });
  return r * sym_fun(ri * u * ri, [](double v) { return std::exp(v); }) * r;
}

// Mandel vector: the diagonal, then sqrt(2) times the superdiagonals one after the other.
VectorXd mandel(const MatrixXd& u) {
  const int d = static_cast<int>(u.rows());
  VectorXd v(d * (d + 1) / 2);
  int i = 0;
  for (int off = 0; off < d; ++off)
    for (int r = 0; r + off < d; ++r) v(i++) = (off == 0 ? 1.0 : std::numbers::sqrt2) * u(r, r + off);
  return v;
}
MatrixXd unmandel(const VectorXd& v, int d) {
  MatrixXd u(d, d);
  int i = 0;
  for (int off = 0; off < d; ++off)
    for (int r = 0; r + off < d; ++r)
      u(r, r + off) = u(r + off, r) = v(i++) / (off == 0 ? 1.0 : std::numbers::sqrt2);
  return u;
}

// A component on time x SPD(d): the time mean, the SPD mean, the covariance in tangent coordinates.
struct Component {
  double t;
  MatrixXd xi;
  MatrixXd cov;
  double prior;
};

struct Data {
  VectorXd t;
  std::vector<MatrixXd> m;
};

// (t_i - t_k, mandel(Log_Xi_k(M_i))) of every point, one column per point.
MatrixXd tangents(const Component& c, const Data& x) {
  const int d = static_cast<int>(c.xi.rows());
  MatrixXd u(1 + d * (d + 1) / 2, x.t.size());
  for (int i = 0; i < x.t.size(); ++i) {
    u(0, i) = x.t(i) - c.t;
    u.col(i).tail(u.rows() - 1) = mandel(spd_log(c.xi, x.m[i]));
  }
  return u;
}

// log(pi_k N(u | 0, S_k)) for every point and component (N x K), Eq:tensorPDFmanifold.
MatrixXd log_joint(const std::vector<Component>& model, const Data& x) {
  MatrixXd lp(x.t.size(), model.size());
  for (std::size_t k = 0; k < model.size(); ++k) {
    const MatrixXd u = tangents(model[k], x);
    const Eigen::LDLT<MatrixXd> ldlt(model[k].cov);
    const double log_det = ldlt.vectorD().array().log().sum();
    for (int i = 0; i < x.t.size(); ++i) {
      const double maha = u.col(i).dot(ldlt.solve(u.col(i)));
      lp(i, k) =
          std::log(model[k].prior) - 0.5 * (u.rows() * std::log(2.0 * std::numbers::pi) + log_det + maha);
    }
  }
  return lp;
}

double log_likelihood(const std::vector<Component>& model, const Data& x, MatrixXd* resp = nullptr) {
  const MatrixXd lp = log_joint(model, x);
  double ll = 0.0;
  if (resp) resp->resize(lp.rows(), lp.cols());
  for (int i = 0; i < lp.rows(); ++i) {
    const double top = lp.row(i).maxCoeff();
    const double sum = (lp.row(i).array() - top).exp().sum();
    ll += top + std::log(sum);
    if (resp) resp->row(i) = (lp.row(i).array() - top).exp() / sum;
  }
  return ll;
}

// One EM iteration of the paper: E-step, then the M-step with `mean_steps` Gauss-Newton steps of the mean.
void paper_em_iteration(std::vector<Component>& model, const Data& x, int mean_steps, double regularization) {
  MatrixXd resp;
  log_likelihood(model, x, &resp);
  const int d = static_cast<int>(model[0].xi.rows());
  for (std::size_t k = 0; k < model.size(); ++k) {
    Component& c = model[k];
    const VectorXd w = resp.col(static_cast<Eigen::Index>(k));
    const double nk = w.sum();
    MatrixXd u = tangents(c, x);
    for (int it = 0; it < mean_steps; ++it) {
      const VectorXd step = u * w / nk;
      c.t += step(0);
      c.xi = spd_exp(c.xi, unmandel(step.tail(step.size() - 1), d));
      u = tangents(c, x);
    }
    c.cov = u * w.asDiagonal() * u.transpose() / nk;
    c.cov.diagonal().array() += regularization;
    c.prior = nk / static_cast<double>(x.t.size());
  }
}

// The lib's flat points (t, M column-major) as Data, and a lib model as components.
Data to_data(const MatrixXd& points, int d) {
  Data x{points.row(0).transpose(), {}};
  for (Eigen::Index i = 0; i < points.cols(); ++i) x.m.push_back(points.col(i).tail(d * d).reshaped(d, d));
  return x;
}
std::vector<Component> to_components(const manip::learning::Gmm& g, int d) {
  std::vector<Component> out;
  for (int k = 0; k < g.components(); ++k)
    out.push_back({g.means[k](0), g.means[k].tail(d * d).reshaped(d, d), g.covariances[k], g.priors(k)});
  return out;
}

manip::spd::ProductManifold time_spd(int d) {
  return manip::spd::ProductManifold(
      {{manip::spd::Factor::Kind::Euclidean, 1}, {manip::spd::Factor::Kind::Spd, d}});
}

// The authors' example's settings: K = 5, time bins, regularization 1e-4, 10 mean steps per M-step.
manip::learning::GmmFitOptions paper_settings(int iterations) {
  manip::learning::GmmFitOptions o;
  o.components = 5;
  o.regularization = 1e-4;
  o.mean_max_iterations = 10;
  o.max_iterations = iterations;
  o.tolerance = 0.0;
  o.overrelaxation = false;
  return o;
}

TEST(PaperEm, PlainEmIsThePapersEmIterationByIteration) {
  for (int d : {2, 3}) {
    std::mt19937 rng(11 + d);
    const MatrixXd points = manip::testing::ellipsoid_demos(4, 50, d, rng);
    const Data x = to_data(points, d);
    const auto m = time_spd(d);
    const int iterations = 60;
    const auto fit = manip::learning::fit_gmm(m, points, paper_settings(iterations));
    ASSERT_EQ(fit.iterations, iterations);
    EXPECT_FALSE(fit.converged) << "tolerance 0 never holds";
    auto start = paper_settings(0);
    std::vector<Component> ours = to_components(manip::learning::fit_gmm(m, points, start).model, d);
    EXPECT_NEAR(log_likelihood(ours, x), fit.log_likelihood[0], 1e-9 * std::abs(fit.log_likelihood[0]));
    for (int it = 1; it <= iterations; ++it) {
      paper_em_iteration(ours, x, 10, 1e-4);
      const double ll = log_likelihood(ours, x);
      ASSERT_NEAR(ll, fit.log_likelihood[it], 1e-7 * std::abs(ll)) << "D = " << d << ", iteration " << it;
    }
    const auto theirs = to_components(fit.model, d);
    for (std::size_t k = 0; k < ours.size(); ++k) {
      EXPECT_NEAR(ours[k].t, theirs[k].t, 1e-7);
      EXPECT_LT((ours[k].xi - theirs[k].xi).norm(), 1e-7 * ours[k].xi.norm()) << "D = " << d << ", k " << k;
      EXPECT_LT((ours[k].cov - theirs[k].cov).norm(), 1e-6 * ours[k].cov.norm())
          << "D = " << d << ", k " << k;
      EXPECT_NEAR(ours[k].prior, theirs[k].prior, 1e-8);
    }
  }
}

// The default EM against the paper's on several data sets (2x2 and 3x3, two sizes of variability, the
// authors' regularization and the default one), both run to the same tolerance.
TEST(PaperEm, DefaultEmNeverEndsBelowThePapersEm) {
  int sets = 0, lowered = 0;
  for (int d : {2, 3}) {
    for (double stretch : {1.0, 3.0}) {
      for (double regularization : {1e-4, 1e-8}) {
        for (std::uint32_t seed = 1; seed <= 3; ++seed) {
          std::mt19937 rng(seed + 100 * d);
          const MatrixXd points = manip::testing::ellipsoid_demos(4, 50, d, rng, stretch);
          auto o = paper_settings(400);
          o.regularization = regularization;
          o.tolerance = 1e-9;
          const auto plain = manip::learning::fit_gmm(time_spd(d), points, o);
          o.overrelaxation = true;
          const auto fast = manip::learning::fit_gmm(time_spd(d), points, o);
          EXPECT_GE(fast.log_likelihood.back(),
                    plain.log_likelihood.back() - 1e-6 * std::abs(plain.log_likelihood.back()))
              << "D = " << d << ", stretch " << stretch << ", regularization " << regularization << ", seed "
              << seed << ": " << fast.iterations << " / " << plain.iterations << " iterations";
          ++sets;
          for (std::size_t i = 1; i < plain.log_likelihood.size(); ++i)
            if (plain.log_likelihood[i] <
                plain.log_likelihood[i - 1] - 1e-9 * std::abs(plain.log_likelihood[i])) {
              ++lowered;
              break;
            }
        }
      }
    }
  }
  EXPECT_EQ(sets, 24);
  // The paper's EM is not monotone: its weighted Karcher mean is not the mean maximising the likelihood
  // of an anisotropic tangent Gaussian, and some of its iterations lower the log-likelihood.
  EXPECT_GT(lowered, 0) << "of " << sets;
  std::printf("the paper's EM lowered the log-likelihood in some iteration on %d of %d data sets\n", lowered,
              sets);
}

}  // namespace
