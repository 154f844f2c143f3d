#pragma once
// Shared by the control tests: models, seeded configurations, and the independent reference formulas the
// controllers are checked against.

#include <Eigen/Core>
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
/// test_support.cpp: the decompositions are compiled once, not in every test file.
Eigen::MatrixXd reference_pinv(const Eigen::MatrixXd& j);

/// Moore-Penrose pseudo-inverse of a matrix of known rank: the largest `rank` singular values inverted, the
/// others taken as zeros (by SVD; for J N, whose structural zeros are rounding-level, not exact).
Eigen::MatrixXd reference_pinv(const Eigen::MatrixXd& j, int rank);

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
