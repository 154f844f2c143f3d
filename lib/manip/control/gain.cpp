#include "manip/control/gain.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <string>

#include "manip/error.hpp"

namespace manip::control {

Gain Gain::scalar(double k) {
  if (!std::isfinite(k) || !(k > 0.0)) throw InvalidInput("gain: expected a finite scalar > 0");
  Gain g;
  g.kind_ = Kind::Scalar;
  g.scalar_ = k;
  g.min_eigenvalue_ = k;
  return g;
}

Gain Gain::diagonal(const Eigen::Ref<const Eigen::VectorXd>& d) {
  if (d.size() == 0 || !d.allFinite() || !(d.minCoeff() > 0.0))
    throw InvalidInput("gain: expected a non-empty diagonal of finite entries > 0");
  Gain g;
  g.kind_ = Kind::Diagonal;
  g.diagonal_ = d;
  g.min_eigenvalue_ = d.minCoeff();
  return g;
}

Gain Gain::full(const Eigen::Ref<const Eigen::MatrixXd>& k) {
  if (k.rows() == 0 || k.rows() != k.cols() || !k.allFinite())
    throw InvalidInput("gain: expected a non-empty square finite matrix");
  const Eigen::MatrixXd sym = 0.5 * (k + k.transpose());
  if ((sym - k).cwiseAbs().maxCoeff() > 1e-9 * (1.0 + k.cwiseAbs().maxCoeff()))
    throw InvalidInput("gain: expected a symmetric matrix");
  const double lmin =
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(sym, Eigen::EigenvaluesOnly).eigenvalues()(0);
  if (!(lmin > 0.0)) throw InvalidInput("gain: expected a positive-definite matrix");
  Gain g;
  g.kind_ = Kind::Full;
  g.full_ = sym;
  g.min_eigenvalue_ = lmin;
  return g;
}

Gain Gain::precision(const Eigen::Ref<const Eigen::MatrixXd>& covariance, double scale, bool diagonal_only) {
  if (!std::isfinite(scale) || !(scale > 0.0)) throw InvalidInput("precision gain: expected a scale > 0");
  if (covariance.rows() == 0 || covariance.rows() != covariance.cols() || !covariance.allFinite())
    throw InvalidInput("precision gain: expected a non-empty square finite covariance");
  const Eigen::MatrixXd sym = 0.5 * (covariance + covariance.transpose());
  const Eigen::LLT<Eigen::MatrixXd> llt(sym);
  if (llt.info() != Eigen::Success)
    throw InvalidInput("precision gain: the covariance is not positive definite");
  const Eigen::MatrixXd precision = llt.solve(Eigen::MatrixXd::Identity(sym.rows(), sym.cols()));
  if (diagonal_only) return diagonal(scale * precision.diagonal());
  return full(scale * 0.5 * (precision + precision.transpose()));
}

int Gain::size() const {
  switch (kind_) {
    case Kind::Diagonal:
      return static_cast<int>(diagonal_.size());
    case Kind::Full:
      return static_cast<int>(full_.rows());
    case Kind::Scalar:
      break;
  }
  return 0;
}

void Gain::apply(const Eigen::Ref<const Eigen::VectorXd>& e, Eigen::Ref<Eigen::VectorXd> out) const {
  if (out.size() != e.size()) throw InvalidInput("gain: output size differs from the error size");
  if (kind_ != Kind::Scalar && size() != e.size())
    throw InvalidInput("gain: a gain of size " + std::to_string(size()) + " applied to an error of size " +
                       std::to_string(e.size()));
  switch (kind_) {
    case Kind::Scalar:
      out = scalar_ * e;
      break;
    case Kind::Diagonal:
      out = diagonal_.cwiseProduct(e);
      break;
    case Kind::Full:
      out.noalias() = full_ * e;
      break;
  }
}

}  // namespace manip::control
