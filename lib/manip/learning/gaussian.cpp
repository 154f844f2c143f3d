#include "manip/learning/gaussian.hpp"

#include <Eigen/Cholesky>
#include <cmath>
#include <limits>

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

// Forward substitution z = L^-1 u for all points at once: on the transposed tangents each step is one
// operation on the contiguous column of a coordinate over all points (Eigen's triangular solve of a d x N
// right-hand side spent most of its time packing and blocking for small d).
void TangentGaussian::log_densities(const Eigen::MatrixXd& u, Eigen::Ref<Eigen::VectorXd> out) const {
  Eigen::MatrixXd z(u.cols(), dim());
  out.setConstant(log_normalizer_);
  for (int j = 0; j < dim(); ++j) {
    z.col(j) = u.row(j).transpose();
    for (int k = 0; k < j; ++k) z.col(j) -= lower_(j, k) * z.col(k);
    z.col(j) /= lower_(j, j);
    out.array() -= 0.5 * z.col(j).array().square();
  }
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
