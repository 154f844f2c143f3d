#include "manip/control/task.hpp"

#include <string>
#include <utility>

#include "manip/error.hpp"

namespace manip::control {

StackState::StackState(const Robot& r)
    : robot(&r),
      q(Eigen::VectorXd::Zero(r.num_joints())),
      qdot_previous(Eigen::VectorXd::Zero(r.num_joints())),
      data(r) {}

void StackState::update(const Eigen::Ref<const Eigen::VectorXd>& q_now,
                        const Eigen::Ref<const Eigen::VectorXd>& qdot_now) {
  if (qdot_now.size() != q.size() || !qdot_now.allFinite())
    throw InvalidInput("stack state: expected a finite previous joint velocity of size " +
                       std::to_string(q.size()));
  num_shared_ = 0;
  forward_kinematics(*robot, data, q_now);  // checks q's size and finiteness
  q = q_now;
  qdot_previous = qdot_now;
}

void StackState::share(int body, const std::vector<int>& rows, const Eigen::MatrixXd& jacobian) {
  if (!sharing || num_shared_ == static_cast<int>(shared_.size())) return;
  shared_[static_cast<std::size_t>(num_shared_++)] = {body, &rows, &jacobian};
}

const StackState::TipRows* StackState::shared(int body) const {
  for (int i = 0; i < num_shared_; ++i)
    if (shared_[static_cast<std::size_t>(i)].body == body) return &shared_[static_cast<std::size_t>(i)];
  return nullptr;
}

Task::Task(std::string name, int rows, int joints, int value_size, Gain gain)
    : value_(Eigen::VectorXd::Zero(value_size)),
      error_(Eigen::VectorXd::Zero(rows)),
      jacobian_(Eigen::MatrixXd::Zero(rows, joints)),
      velocity_(Eigen::VectorXd::Zero(rows)),
      drift_(Eigen::VectorXd::Zero(rows)),
      name_(std::move(name)),
      gain_(std::move(gain)) {
  if (name_.empty()) throw InvalidInput("task: expected a name");
  if (gain_.size() != 0 && gain_.size() != rows)
    throw InvalidInput("task '" + name_ + "': a gain of size " + std::to_string(gain_.size()) + " for " +
                       std::to_string(rows) + " rows");
}

void Task::command(const StackState& /*state*/, const TaskTarget& target,
                   Eigen::Ref<Eigen::VectorXd> command) const {
  (target.gain != nullptr ? *target.gain : gain_).apply(error_, command);
  if (target.velocity.size() == 0) return;
  if (target.velocity.size() != rows() || !target.velocity.allFinite())
    throw InvalidInput("task '" + name_ + "': expected a finite target velocity of size " +
                       std::to_string(rows()));
  command += target.velocity;
}

void Task::measure_rates(StackState& /*state*/) {
  throw InvalidInput("task '" + name_ + "': no acceleration level (its Jacobian's time derivative)");
}

void Task::weigh(Eigen::Ref<Eigen::MatrixXd> /*rows*/) {}

}  // namespace manip::control
