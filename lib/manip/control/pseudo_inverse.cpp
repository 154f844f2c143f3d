#include "manip/control/pseudo_inverse.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "manip/error.hpp"

namespace manip::control {

void validate(const Damping& damping) {
  const bool finite = std::isfinite(damping.lambda) && std::isfinite(damping.threshold) &&
                      std::isfinite(damping.rank_tolerance);
  if (!finite || damping.lambda < 0.0 || damping.rank_tolerance < 0.0 ||
      (damping.rule == Damping::Rule::Adaptive && !(damping.threshold > 0.0)))
    throw InvalidInput("damping: expected finite lambda >= 0, rank_tolerance >= 0 and threshold > 0");
}

namespace {

// The Gram matrix size min(rows, cols), validated.
int gram_size(int rows, int cols) {
  if (rows < 0 || cols < 0 || std::min(rows, cols) > 21)
    throw InvalidInput("pseudo-inverse: expected sizes >= 0 with min(rows, cols) <= 21, got " +
                       std::to_string(rows) + " x " + std::to_string(cols));
  return std::min(rows, cols);
}

}  // namespace

PseudoInverse::PseudoInverse(int rows, int cols)
    : rows_(rows),
      cols_(cols),
      gram_(Gram::Zero(gram_size(rows, cols), gram_size(rows, cols))),
      weighted_(gram_),
      factor_(GramVector::Zero(gram_.rows())),
      eigen_(static_cast<Eigen::Index>(gram_.rows())),
      pinv_(Eigen::MatrixXd::Zero(cols, rows)) {}

void PseudoInverse::compute(const Eigen::Ref<const Eigen::MatrixXd>& j, const Damping& damping) {
  if (j.rows() != rows_ || j.cols() != cols_)
    throw InvalidInput("pseudo-inverse: expected a " + std::to_string(rows_) + " x " + std::to_string(cols_) +
                       " matrix, got " + std::to_string(j.rows()) + " x " + std::to_string(j.cols()));
  if (!j.allFinite()) throw InvalidInput("pseudo-inverse: the matrix has non-finite entries");
  if (rows_ == 0 || cols_ == 0) {
    sigma_min_ = lambda_ = 0.0;
    return;
  }
  const bool wide = rows_ <= cols_;
  if (wide)
    gram_.noalias() = j * j.transpose();
  else
    gram_.noalias() = j.transpose() * j;
  eigen_.compute(gram_);
  if (eigen_.info() != Eigen::Success) throw ComputationError("pseudo-inverse: eigendecomposition failed");
  const auto& values = eigen_.eigenvalues();  // ascending: sigma_i^2
  const double sigma_max = std::sqrt(std::max(values(values.size() - 1), 0.0));
  sigma_min_ = std::sqrt(std::max(values(0), 0.0));
  switch (damping.rule) {
    case Damping::Rule::None:
      lambda_ = 0.0;
      break;
    case Damping::Rule::Constant:
      lambda_ = damping.lambda;
      break;
    case Damping::Rule::Adaptive: {
      const double ratio = sigma_min_ / damping.threshold;
      lambda_ = ratio < 1.0 ? damping.lambda * std::sqrt(1.0 - ratio * ratio) : 0.0;
      break;
    }
  }
  const double cutoff = damping.rank_tolerance * sigma_max;
  const double lambda2 = lambda_ * lambda_;
  for (Eigen::Index i = 0; i < values.size(); ++i) {
    const double s2 = std::max(values(i), 0.0);
    factor_(i) = (sigma_max > 0.0 && std::sqrt(s2) > cutoff) ? 1.0 / (s2 + lambda2) : 0.0;
  }
  // Gram = U S^2 U^T; wide: J^+ = J^T U f(S) U^T, tall: J^+ = U f(S) U^T J^T.
  weighted_.noalias() = eigen_.eigenvectors() * factor_.asDiagonal() * eigen_.eigenvectors().transpose();
  if (wide)
    pinv_.noalias() = j.transpose() * weighted_;
  else
    pinv_.noalias() = weighted_ * j.transpose();
  if (!pinv_.allFinite()) throw ComputationError("pseudo-inverse: non-finite result");
}

void project_nullspace(const Eigen::Ref<const Eigen::MatrixXd>& j, const PseudoInverse& pinv,
                       Eigen::Ref<Eigen::VectorXd> v, Eigen::Ref<Eigen::VectorXd> scratch) {
  scratch.noalias() = j * v;
  v.noalias() -= pinv.matrix() * scratch;
}

}  // namespace manip::control
