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

PseudoInverse::PseudoInverse(int rows, int cols, int rank)
    : rows_(rows),
      cols_(cols),
      rank_(rank < 0 ? gram_size(rows, cols) : rank),
      gram_(Gram::Identity(gram_size(rows, cols), gram_size(rows, cols))),
      shifted_(gram_),
      weighted_(gram_),
      factor_(GramVector::Zero(gram_.rows())),
      y_(factor_),
      z_(factor_),
      llt_(gram_),  // factorised so that copies never read an uninitialised info field
      eigen_(static_cast<Eigen::Index>(gram_.rows())),
      pinv_(Eigen::MatrixXd::Zero(cols, rows)) {
  if (rank_ > gram_.rows())
    throw InvalidInput("pseudo-inverse: rank bound " + std::to_string(rank) +
                       " exceeds min(rows, cols) = " + std::to_string(gram_.rows()));
}

bool PseudoInverse::factorize(const Eigen::Ref<const Eigen::MatrixXd>& j, const Damping& damping) {
  if (j.rows() != rows_ || j.cols() != cols_)
    throw InvalidInput("pseudo-inverse: expected a " + std::to_string(rows_) + " x " + std::to_string(cols_) +
                       " matrix, got " + std::to_string(j.rows()) + " x " + std::to_string(j.cols()));
  if (!j.allFinite()) throw InvalidInput("pseudo-inverse: the matrix has non-finite entries");
  lambda_ = 0.0;
  if (rows_ == 0 || cols_ == 0 || rank_ == 0) return false;
  if (rows_ <= cols_)
    gram_.noalias() = j * j.transpose();
  else
    gram_.noalias() = j.transpose() * j;
  const Eigen::Index g = gram_.rows();
  fast_ = false;
  if (rank_ == g) {
    // sigma_max^2 <= trace: sigma_min > rank_tolerance sqrt(trace) rules out a dropped direction.
    double floor = damping.rank_tolerance * std::sqrt(gram_.trace());
    if (damping.rule == Damping::Rule::Adaptive) floor = std::max(floor, damping.threshold);
    shifted_ = gram_;
    shifted_.diagonal().array() -= floor * floor;
    llt_.compute(shifted_);
    if (llt_.info() == Eigen::Success) {
      lambda_ = damping.rule == Damping::Rule::Constant ? damping.lambda : 0.0;
      shifted_ = gram_;
      shifted_.diagonal().array() += lambda_ * lambda_;
      llt_.compute(shifted_);
      fast_ = llt_.info() == Eigen::Success;
    }
  }
  if (fast_) return true;
  eigen_.compute(gram_);
  if (eigen_.info() != Eigen::Success) throw ComputationError("pseudo-inverse: eigendecomposition failed");
  const auto& values = eigen_.eigenvalues();  // ascending: sigma_i^2
  const Eigen::Index dropped = g - rank_;     // structural zeros of a rank-bounded matrix
  const double sigma_max = std::sqrt(std::max(values(g - 1), 0.0));
  const double sigma_min = std::sqrt(std::max(values(dropped), 0.0));
  switch (damping.rule) {
    case Damping::Rule::None:
      lambda_ = 0.0;
      break;
    case Damping::Rule::Constant:
      lambda_ = damping.lambda;
      break;
    case Damping::Rule::Adaptive: {
      const double ratio = sigma_min / damping.threshold;
      lambda_ = ratio < 1.0 ? damping.lambda * std::sqrt(1.0 - ratio * ratio) : 0.0;
      break;
    }
  }
  const double cutoff = damping.rank_tolerance * sigma_max;
  const double lambda2 = lambda_ * lambda_;
  for (Eigen::Index i = 0; i < g; ++i) {
    const double s2 = std::max(values(i), 0.0);
    factor_(i) = (i >= dropped && sigma_max > 0.0 && std::sqrt(s2) > cutoff) ? 1.0 / (s2 + lambda2) : 0.0;
  }
  return true;
}

void PseudoInverse::apply_gram_inverse(GramVector& y) {
  if (fast_) {
    llt_.solveInPlace(y);
  } else {
    z_.noalias() = eigen_.eigenvectors().transpose() * y;
    z_.array() *= factor_.array();
    y.noalias() = eigen_.eigenvectors() * z_;
  }
}

void PseudoInverse::compute(const Eigen::Ref<const Eigen::MatrixXd>& j, const Damping& damping) {
  if (!factorize(j, damping)) {
    pinv_.setZero();
    return;
  }
  // Gram = U S^2 U^T; wide: J^+ = J^T W, tall: J^+ = W J^T, W = (Gram + lambda^2 I)^-1 = U f(S) U^T.
  if (fast_) {
    weighted_.setIdentity();
    llt_.solveInPlace(weighted_);
  } else {
    weighted_.noalias() = eigen_.eigenvectors() * factor_.asDiagonal() * eigen_.eigenvectors().transpose();
  }
  if (rows_ <= cols_)
    pinv_.noalias() = j.transpose() * weighted_;
  else
    pinv_.noalias() = weighted_ * j.transpose();
  if (!pinv_.allFinite()) throw ComputationError("pseudo-inverse: non-finite result");
}

void PseudoInverse::solve(const Eigen::Ref<const Eigen::MatrixXd>& j, const Damping& damping,
                          const Eigen::Ref<const Eigen::VectorXd>& b, Eigen::Ref<Eigen::VectorXd> x) {
  if (b.size() != rows_ || x.size() != cols_)
    throw InvalidInput("pseudo-inverse: expected a right-hand side of size " + std::to_string(rows_) +
                       " and a solution of size " + std::to_string(cols_));
  if (!factorize(j, damping)) {
    x.setZero();
    return;
  }
  if (rows_ <= cols_) {
    y_ = b;
    apply_gram_inverse(y_);
    x.noalias() = j.transpose() * y_;
  } else {
    y_.noalias() = j.transpose() * b;
    apply_gram_inverse(y_);
    x = y_;
  }
  if (!x.allFinite()) throw ComputationError("pseudo-inverse: non-finite result");
}

void project_nullspace(const Eigen::Ref<const Eigen::MatrixXd>& j, const PseudoInverse& pinv,
                       Eigen::Ref<Eigen::VectorXd> v, Eigen::Ref<Eigen::VectorXd> scratch) {
  scratch.noalias() = j * v;
  v.noalias() -= pinv.matrix() * scratch;
}

}  // namespace manip::control
