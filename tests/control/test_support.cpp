#include "test_support.hpp"

#include <Eigen/QR>
#include <Eigen/SVD>

namespace manip::test {

Eigen::MatrixXd reference_pinv(const Eigen::MatrixXd& j) {
  return Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd>(j).pseudoInverse();
}

Eigen::MatrixXd reference_pinv(const Eigen::MatrixXd& j, int rank) {
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(j, Eigen::ComputeThinU | Eigen::ComputeThinV);
  Eigen::VectorXd inv = Eigen::VectorXd::Zero(svd.singularValues().size());
  inv.head(rank) = svd.singularValues().head(rank).cwiseInverse();
  return svd.matrixV() * inv.asDiagonal() * svd.matrixU().transpose();
}

}  // namespace manip::test
