#include "manip/formats/validation.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>

namespace manip::formats {

bool is_symmetric(const Eigen::MatrixXd& a) {
  if (a.rows() != a.cols()) return false;
  if (a.size() == 0) return true;
  const double scale = std::max(1.0, a.cwiseAbs().maxCoeff());
  return (a - a.transpose()).cwiseAbs().maxCoeff() <= 1e-9 * scale;
}

bool is_covariance(const Eigen::MatrixXd& a) {
  if (!a.allFinite() || !is_symmetric(a)) return false;
  const Eigen::VectorXd eig =
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(a, Eigen::EigenvaluesOnly).eigenvalues();
  return eig.minCoeff() >= -1e-9 * std::max(1.0, eig.cwiseAbs().maxCoeff());
}

bool is_positive_definite(const Eigen::MatrixXd& a) {
  return a.allFinite() && is_symmetric(a) && a.size() > 0 &&
         Eigen::LLT<Eigen::MatrixXd>(a).info() == Eigen::Success;
}

}  // namespace manip::formats
