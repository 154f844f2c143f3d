#include "kinematics_test_models.hpp"

#include <Eigen/SVD>

namespace manip::test {

Eigen::VectorXd nonsingular_configuration(const Robot& robot, const std::vector<std::string>& tips,
                                          std::mt19937& rng, const std::vector<int>& rows) {
  Data data(robot);
  Jacobian jac;
  for (int attempt = 0; attempt < 1000; ++attempt) {
    const Eigen::VectorXd q = random_configuration(robot, rng);
    forward_kinematics(robot, data, q);
    bool ok = true;
    for (const std::string& tip : tips) {
      tip_jacobian(robot, data, robot.body_index(tip), jac);
      Eigen::MatrixXd sub = jac;
      if (!rows.empty()) {
        sub.resize(static_cast<Eigen::Index>(rows.size()), jac.cols());
        for (std::size_t r = 0; r < rows.size(); ++r)
          sub.row(static_cast<Eigen::Index>(r)) = jac.row(rows[r]);
      }
      const Eigen::VectorXd s = Eigen::JacobiSVD<Eigen::MatrixXd>(sub).singularValues();
      const Eigen::Index rank = std::min(sub.rows(), sub.cols());
      // Joints that do not move the tip give zero singular values only when cols < rows; require the
      // leading min(rows, moving joints) values to be clear of zero.
      int moving = 0;
      for (Eigen::Index c = 0; c < jac.cols(); ++c) moving += sub.col(c).norm() > 0.0 ? 1 : 0;
      const Eigen::Index needed = std::min<Eigen::Index>(rank, moving);
      if (needed > 0 && s(needed - 1) < 1e-2) ok = false;
    }
    if (ok) return q;
  }
  return random_configuration(robot, rng);
}

}  // namespace manip::test
