#pragma once
// Shared by the control tests: models, seeded configurations, and the independent reference formulas the
// controllers are checked against.

#include <Eigen/QR>
#include <Eigen/SVD>
#include <random>
#include <string>

#include "kinematic_provider.hpp"
#include "manip/control/state.hpp"
#include "manip/kinematics/robot.hpp"

namespace manip::test {

inline std::string control_robot_path(const std::string& file) {
  return std::string(MANIP_SOURCE_DIR) + "/data/robots/" + file;
}

/// Moore-Penrose pseudo-inverse by complete orthogonal decomposition (independent of PseudoInverse).
inline Eigen::MatrixXd reference_pinv(const Eigen::MatrixXd& j) {
  return Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd>(j).pseudoInverse();
}

/// Moore-Penrose pseudo-inverse of a matrix of known rank: the largest `rank` singular values inverted, the
/// others taken as zeros (by SVD; for J N, whose structural zeros are rounding-level, not exact).
inline Eigen::MatrixXd reference_pinv(const Eigen::MatrixXd& j, int rank) {
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(j, Eigen::ComputeThinU | Eigen::ComputeThinV);
  Eigen::VectorXd inv = Eigen::VectorXd::Zero(svd.singularValues().size());
  inv.head(rank) = svd.singularValues().head(rank).cwiseInverse();
  return svd.matrixV() * inv.asDiagonal() * svd.matrixU().transpose();
}

/// Random configuration in [-pi, pi]^n.
inline Eigen::VectorXd random_q(int n, std::mt19937& rng, double range = 3.14159) {
  std::uniform_real_distribution<double> u(-range, range);
  Eigen::VectorXd q(n);
  for (int i = 0; i < n; ++i) q(i) = u(rng);
  return q;
}

/// State of the provider at q (qdot = 0 unless given).
inline control::TrackingState state_at(control::StateProvider& p, const Eigen::VectorXd& q,
                                       const Eigen::VectorXd& qdot = Eigen::VectorXd()) {
  control::TrackingState s(p.dimensions());
  p.update(q, qdot.size() ? qdot : Eigen::VectorXd::Zero(q.size()).eval(), true, s);
  return s;
}

}  // namespace manip::test
