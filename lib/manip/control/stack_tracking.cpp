#include "manip/control/stack_tracking.hpp"

#include <algorithm>
#include <string>
#include <utility>

#include "manip/control/robot_state.hpp"
#include "manip/control/tasks.hpp"
#include "manip/error.hpp"

namespace manip::control {

StackTracking::StackTracking(std::unique_ptr<Stack> stack, std::vector<Role> roles,
                             const ManipulabilitySpec& spec, Eigen::VectorXd posture)
    : stack_(std::move(stack)), roles_(std::move(roles)), posture_(std::move(posture)) {
  if (!stack_) throw InvalidInput("stack tracking: no stack");
  const Robot& robot = stack_->robot();
  const RobotStateProvider probe(robot, spec);  // one tip, no grasp matrix
  dims_ = probe.dimensions();
  if (static_cast<int>(roles_.size()) != stack_->num_tasks())
    throw InvalidInput("stack tracking: expected " + std::to_string(stack_->num_tasks()) + " roles, got " +
                       std::to_string(roles_.size()));
  body_ = robot.body_index(spec.tips.front());
  for (const int i : probe.position_rows()) position_rows_.push_back(spec.rows[static_cast<std::size_t>(i)]);
  targets_.resize(roles_.size());
  // The words of the controllers the flag path ran for a command that overflowed where they formed it
  // without a pseudo-inverse solve (the position controller, the gradient baselines, a posture); the
  // manipulability controllers' solve named itself, as the stack's does.
  const bool joint_space = std::any_of(roles_.begin(), roles_.end(),
                                       [](Role r) { return r == Role::Gradient || r == Role::Posture; });
  if (roles_.size() == 1 && roles_.front() == Role::Position)
    overflow_ = "position tracking: the command is not finite";
  else if (joint_space)
    overflow_ = "controller: the command is not finite";
  for (std::size_t i = 0; i < roles_.size(); ++i) {
    const Task& task = stack_->task(static_cast<int>(i));
    if (roles_[i] == Role::Posture) {
      if (posture_.size() != task.rows())
        throw InvalidInput("stack tracking: a posture task needs a posture of its " +
                           std::to_string(task.rows()) + " rows");
      targets_[i].value = posture_;
    }
    if (roles_[i] == Role::Position) targets_[i].value = Eigen::VectorXd::Zero(task.rows());
    if (manipulability_ != nullptr) continue;
    if (const auto* m = dynamic_cast<const ManipulabilityTask*>(&task))
      manipulability_ = &m->manipulability();
    if (const auto* g = dynamic_cast<const GradientTask*>(&task)) manipulability_ = &g->manipulability();
  }
  if (manipulability_ == nullptr) ellipsoid_ = std::make_unique<ManipulabilityWorkspace>(robot, spec);
  stack_->level_damping(0);  // forms the levels now, not in the first (timed) step
}

void StackTracking::Provider::update(const Eigen::Ref<const Eigen::VectorXd>& q,
                                     const Eigen::Ref<const Eigen::VectorXd>& qdot, bool derivatives,
                                     TrackingState& state) {
  StackTracking& o = owner_;
  if (derivatives) throw InvalidInput("stack tracking: a velocity-level stack has no time derivatives");
  Stack& stack = *o.stack_;
  stack.measure(q, qdot);
  Data& data = stack.state().data;
  if (o.ellipsoid_) o.ellipsoid_->compute(data);
  state.q = q;
  state.qdot = qdot;
  state.M = o.manipulability_ != nullptr ? *o.manipulability_ : o.ellipsoid_->manipulability();
  const Eigen::Vector3d& p = data.pose[static_cast<std::size_t>(o.body_)].translation();
  for (std::size_t r = 0; r < o.position_rows_.size(); ++r)
    state.x(static_cast<Eigen::Index>(r)) = p(o.position_rows_[r]);
}

void StackTracking::Law::compute(const TrackingState& /*state*/, const Target& target,
                                 Eigen::Ref<Eigen::VectorXd> command) {
  StackTracking& o = owner_;
  for (std::size_t i = 0; i < o.roles_.size(); ++i) {
    TaskTarget& t = o.targets_[i];
    switch (o.roles_[i]) {
      case Role::Position:
        if (target.x.size() != t.value.size())
          throw InvalidInput("target: expected a desired task position of size " +
                             std::to_string(t.value.size()));
        if (!target.x.allFinite()) throw InvalidInput("target: non-finite desired task position");
        t.value = target.x;
        if (target.x_dot.size() > 0)
          t.velocity = target.x_dot;
        else
          t.velocity.resize(0);
        break;
      case Role::Manipulability:
        t.M = target.M;
        t.gain = target.gain_M;
        break;
      case Role::Gradient:
        t.M = target.M;
        t.direction = target.direction;
        break;
      case Role::Posture:
        break;
    }
  }
  try {
    o.stack_->solve_measured(o.targets_, command);
  } catch (const ComputationError& e) {
    const std::string what = e.what();
    const bool overflow =
        what.find("non-finite") != std::string::npos || what.find("not finite") != std::string::npos;
    if (overflow && o.overflow_ != nullptr) throw ComputationError(o.overflow_);
    throw;
  }
}

}  // namespace manip::control
