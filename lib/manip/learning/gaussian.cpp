#include "manip/learning/gaussian.hpp"

#include <Eigen/Cholesky>
#include <cmath>
#include <limits>
#include <type_traits>

#include "manip/error.hpp"

namespace manip::learning {

namespace {
constexpr double kLog2Pi = 1.8378770664093454836;
}  // namespace

TangentGaussian::TangentGaussian(const Eigen::MatrixXd& cov, const std::string& what) {
  if (cov.rows() != cov.cols() || cov.rows() == 0 || !cov.allFinite()) {
    throw ComputationError(what + ": covariance is not a finite non-empty square matrix");
  }
  const double scale = std::max(cov.cwiseAbs().maxCoeff(), std::numeric_limits<double>::min());
  if ((cov - cov.transpose()).cwiseAbs().maxCoeff() > 1e-10 * scale) {
    throw ComputationError(what + ": covariance is not symmetric");
  }
  if (!factorize(cov)) {
    throw ComputationError(
        what + ": covariance is not positive definite (collapsed data?); use a positive regularization");
  }
}

bool TangentGaussian::factorize(const Eigen::MatrixXd& cov) {
  const Eigen::LLT<Eigen::MatrixXd> llt(cov);
  if (llt.info() != Eigen::Success || !(llt.matrixLLT().diagonal().array() > 0.0).all()) return false;
  lower_ = llt.matrixL();
  const double log_det = 2.0 * lower_.diagonal().array().log().sum();
  log_normalizer_ = -0.5 * (static_cast<double>(cov.rows()) * kLog2Pi + log_det);
  return true;
}

double TangentGaussian::log_density(VectorRef u, Eigen::Ref<Eigen::VectorXd> work) const {
  work = u;
  lower_.triangularView<Eigen::Lower>().solveInPlace(work);
  return log_normalizer_ - 0.5 * work.squaredNorm();
}

namespace {

// Calls f(Size<D>{}) with D = d for the tangent sizes of the common models (time or a 2D position with
// SPD(2), time with SPD(3): 3, 4, 7), and D = Eigen::Dynamic otherwise.
template <int D>
using Size = std::integral_constant<int, D>;
template <class F>
void with_tangent_size(Eigen::Index d, F&& f) {
  switch (d) {
    case 3:
      return f(Size<3>{});
    case 4:
      return f(Size<4>{});
    case 7:
      return f(Size<7>{});
    default:
      return f(Size<Eigen::Dynamic>{});
  }
}

}  // namespace

// Forward substitution z = L^-1 u for all points at once: on the transposed tangents each step is one
// vectorised operation on a coordinate over all points. (Eigen's triangular solve of a d x N right-hand
// side spent most of its time packing and blocking for small d; point by point, the substitution's chain
// of dependent products made it twice as slow, though it took fewer instructions.)
void TangentGaussian::log_densities(const Eigen::MatrixXd& u, Eigen::Ref<Eigen::VectorXd> out) const {
  Eigen::MatrixXd z(u.cols(), dim());
  out.setConstant(log_normalizer_);
  for (int j = 0; j < dim(); ++j) {
    z.col(j) = u.row(j).transpose();
    for (int k = 0; k < j; ++k) z.col(j) -= lower_(j, k) * z.col(k);
    z.col(j) *= 1.0 / lower_(j, j);
    out.array() -= 0.5 * z.col(j).array().square();
  }
}

// Point by point into a fixed-size accumulator for the common sizes.
void weighted_scatter(const Eigen::MatrixXd& u, VectorRef w, Eigen::MatrixXd& out) {
  with_tangent_size(u.rows(), [&]<int D>(Size<D>) {
    Eigen::Matrix<double, D, D> s = Eigen::Matrix<double, D, D>::Zero(u.rows(), u.rows());
    Eigen::Matrix<double, D, 1> v(u.rows());
    for (Eigen::Index i = 0; i < u.cols(); ++i) {
      v = u.col(i);
      s.noalias() += (w(i) * v) * v.transpose();
    }
    out = s;
  });
}

double TangentGaussian::expected_log_density(const Eigen::MatrixXd& scatter, double weight) const {
  const auto l = lower_.triangularView<Eigen::Lower>();
  const Eigen::MatrixXd half = l.solve(scatter);           // L^-1 S
  const double trace = l.solve(half.transpose()).trace();  // tr(L^-1 S L^-T) = tr(cov^-1 S)
  return weight * log_normalizer_ - 0.5 * trace;
}

double log_sum_exp(VectorRef v) {
  if (v.size() == 0) return -std::numeric_limits<double>::infinity();
  const double m = v.maxCoeff();
  if (!std::isfinite(m)) return m;
  return m + std::log((v.array() - m).exp().sum());
}

}  // namespace manip::learning
