#pragma once
// Test and benchmark StateProvider: the velocity manipulability M = Jr Jr^T of chosen rows of the tip
// Jacobian, its manipulability Jacobian (Eq:VelocityManipJacobian, Mandel columns) and time derivative,
// computed directly from the kinematics module (the manipulability module's adapter replaces it in the
// tools). update() allocates nothing.

#include <string>
#include <utility>
#include <vector>

#include "manip/control/state.hpp"
#include "manip/kinematics/kinematics.hpp"
#include "manip/kinematics/robot.hpp"
#include "manip/spd/mandel.hpp"

namespace manip::test {

class VelocityEllipsoidProvider final : public control::StateProvider {
 public:
  /// Ellipsoid of tip-Jacobian rows `ellipsoid_rows`; task = tip position rows `task_rows` (subset of 0..2).
  VelocityEllipsoidProvider(const Robot& robot, const std::string& tip, std::vector<int> ellipsoid_rows,
                            std::vector<int> task_rows)
      : robot_(robot),
        data_(robot),
        body_(robot.body_index(tip)),
        erows_(std::move(ellipsoid_rows)),
        trows_(std::move(task_rows)) {
    const int n = robot.num_joints(), d = static_cast<int>(erows_.size());
    jac_.setZero(6, n);
    jac_dot_.setZero(6, n);
    djac_.setZero(6, n * n);
    djac_dot_.setZero(6, n * n);
    jr_.setZero(d, n);
    jr_dot_.setZero(d, n);
    djr_.setZero(d, n);
    djr_dot_.setZero(d, n);
  }

  control::Dimensions dimensions() const override {
    return {robot_.num_joints(), static_cast<int>(erows_.size()), static_cast<int>(trows_.size())};
  }

  void update(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& qdot,
              bool derivatives, control::TrackingState& s) override {
    const int n = robot_.num_joints();
    s.q = q;
    s.qdot = qdot;
    forward_kinematics(robot_, data_, q);
    tip_jacobian(robot_, data_, body_, jac_);
    jacobian_joint_derivative(jac_, djac_);
    select(jac_, 0, jr_);
    s.M.noalias() = jr_ * jr_.transpose();
    if (derivatives) {
      jacobian_time_derivative(djac_, qdot, jac_dot_);
      jacobian_joint_derivative_time_derivative(jac_, jac_dot_, djac_dot_);
      select(jac_dot_, 0, jr_dot_);
    }
    for (int k = 0; k < n; ++k) {
      select(djac_, k * n, djr_);
      dm_.noalias() = djr_ * jr_.transpose();
      sym_ = dm_ + dm_.transpose();
      s.Jm.col(k) = mandel::vec(sym_);
      if (derivatives) {
        select(djac_dot_, k * n, djr_dot_);
        dm_.noalias() = djr_dot_ * jr_.transpose();
        dm_.noalias() += djr_ * jr_dot_.transpose();
        sym_ = dm_ + dm_.transpose();
        s.Jm_dot.col(k) = mandel::vec(sym_);
      }
    }
    const Eigen::Vector3d p = data_.pose[static_cast<std::size_t>(body_)].translation();
    for (std::size_t i = 0; i < trows_.size(); ++i) {
      const auto r = static_cast<Eigen::Index>(i);
      s.x(r) = p(trows_[i]);
      s.Jx.row(r) = jac_.row(trows_[i]);
      if (derivatives) s.Jx_dot.row(r) = jac_dot_.row(trows_[i]);
    }
  }

 private:
  // out = rows erows_ of columns [col0, col0 + n) of m.
  void select(const Eigen::MatrixXd& m, int col0, Eigen::MatrixXd& out) const {
    for (std::size_t i = 0; i < erows_.size(); ++i)
      out.row(static_cast<Eigen::Index>(i)) = m.block(erows_[i], col0, 1, out.cols());
  }
  void select(const Jacobian& m, int col0, Eigen::MatrixXd& out) const {
    for (std::size_t i = 0; i < erows_.size(); ++i)
      out.row(static_cast<Eigen::Index>(i)) = m.block(erows_[i], col0, 1, out.cols());
  }

  const Robot& robot_;
  Data data_;
  int body_;
  std::vector<int> erows_, trows_;
  Jacobian jac_, jac_dot_;
  Eigen::MatrixXd djac_, djac_dot_, jr_, jr_dot_, djr_, djr_dot_;
  SymMatrix dm_, sym_;
};

}  // namespace manip::test
