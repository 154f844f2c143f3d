#include "manip/control/robot_state.hpp"

#include "manip/error.hpp"

namespace manip::control {

RobotStateProvider::RobotStateProvider(const Robot& robot, ManipulabilitySpec spec)
    : robot_(&robot), workspace_(robot, std::move(spec)), data_(robot) {
  const ManipulabilitySpec& s = workspace_.spec();
  if (s.tips.size() > 1 || s.grasp.size() > 0)
    throw InvalidInput("robot state: expected one tip (or the centre of mass) and no grasp matrix");
  if (!s.center_of_mass && !s.tips.empty()) body_ = robot.body_index(s.tips.front());
  for (std::size_t i = 0; i < s.rows.size(); ++i)
    if (s.rows[i] < 3) position_rows_.push_back(static_cast<int>(i));
  const int n = robot.num_joints();
  dims_ = {n, workspace_.dim(), static_cast<int>(position_rows_.size())};
  jac_.setZero(6, n);
  jac_dot_.setZero(6, n);
  djac_.setZero(6, n * n);
  djac_dot_.setZero(6, n * n);
}

void RobotStateProvider::update(const Eigen::Ref<const Eigen::VectorXd>& q,
                                const Eigen::Ref<const Eigen::VectorXd>& qdot, bool derivatives,
                                TrackingState& state) {
  if (derivatives)
    workspace_.compute_derivative(q, qdot);
  else
    workspace_.compute(q);
  state.q = q;
  state.qdot = qdot;
  state.M = workspace_.manipulability();
  state.Jm = workspace_.manipulability_jacobian();
  if (derivatives) state.Jm_dot = workspace_.manipulability_jacobian_dot();
  const ManipulabilitySpec& s = workspace_.spec();
  const Data& data = workspace_.data();
  if (derivatives && body_ >= 0 && robot_->has_mimic()) {
    // dJ/dt with the couplings (J = J_motion C): the kinematics' own derivative, on the provider's Data.
    forward_kinematics(*robot_, data_, q);
    frame_jacobian_time_derivatives(*robot_, data_, body_,
                                    data_.pose[static_cast<std::size_t>(body_)].translation(), qdot, jac_,
                                    djac_, jac_dot_, djac_dot_);
  } else if (derivatives && body_ >= 0) {
    tip_jacobian(*robot_, data, body_, jac_);
    jacobian_joint_derivative(jac_, djac_);
    jacobian_time_derivative(djac_, qdot, jac_dot_);
  }
  for (int r = 0; r < dims_.task_rows; ++r) {
    const int i = position_rows_[static_cast<std::size_t>(r)];
    const int row = s.rows[static_cast<std::size_t>(i)];
    state.x(r) = body_ >= 0 ? data.pose[static_cast<std::size_t>(body_)].translation()(row) : data.com(row);
    state.Jx.row(r) = workspace_.task_jacobian().row(i);
    if (derivatives && body_ >= 0) state.Jx_dot.row(r) = jac_dot_.row(row);
    if (derivatives && body_ < 0) state.Jx_dot.row(r) = data.com_jacobian_dot.row(row);
  }
}

}  // namespace manip::control
