#include "manip/control/acceleration_stack_tracking.hpp"

#include <string>
#include <utility>

#include "manip/control/robot_state.hpp"
#include "manip/control/tasks.hpp"
#include "manip/error.hpp"
#include "manip/spd/mandel.hpp"

namespace manip::control {
namespace {

// The stack's own message for a non-finite command (AccelerationStack::solve_measured).
const std::string kStackOverflow = "acceleration stack: the joint acceleration is not finite";

// target (size r, finite) into `into`; empty stays empty. AccelerationTracking's message.
void copy_channel(const Eigen::VectorXd& target, Eigen::Index r, const char* what, Eigen::VectorXd& into) {
  if (target.size() == 0) {
    into.resize(0);
    return;
  }
  if (target.size() != r || !target.allFinite())
    throw InvalidInput(std::string("target: expected a finite desired task ") + what + " of size " +
                       std::to_string(r));
  into = target;
}

}  // namespace

AccelerationStackTracking::AccelerationStackTracking(std::unique_ptr<AccelerationStack> stack,
                                                     std::vector<Role> roles, const ManipulabilitySpec& spec)
    : stack_(std::move(stack)), roles_(std::move(roles)) {
  if (!stack_) throw InvalidInput("acceleration stack tracking: no stack");
  const Robot& robot = stack_->robot();
  const RobotStateProvider probe(robot, spec);  // one tip, no grasp matrix
  dims_ = probe.dimensions();
  if (static_cast<int>(roles_.size()) != stack_->num_tasks())
    throw InvalidInput("acceleration stack tracking: expected " + std::to_string(stack_->num_tasks()) +
                       " roles, got " + std::to_string(roles_.size()));
  body_ = robot.body_index(spec.tips.front());
  for (const int i : probe.position_rows()) position_rows_.push_back(spec.rows[static_cast<std::size_t>(i)]);
  targets_.resize(roles_.size());
  for (std::size_t i = 0; i < roles_.size(); ++i) {
    const Task& task = stack_->task(static_cast<int>(i));
    if (roles_[i] == Role::Position) targets_[i].task.value = Eigen::VectorXd::Zero(task.rows());
    if (roles_[i] == Role::Manipulability) targets_[i].task.velocity = Eigen::VectorXd::Zero(task.rows());
    if (manipulability_ != nullptr) continue;
    if (const auto* m = dynamic_cast<const ManipulabilityTask*>(&task))
      manipulability_ = &m->manipulability();
  }
  if (manipulability_ == nullptr) ellipsoid_ = std::make_unique<ManipulabilityWorkspace>(robot, spec);
  stack_->prepare();  // forms the levels now, not in the first (timed) step
}

void AccelerationStackTracking::Provider::update(const Eigen::Ref<const Eigen::VectorXd>& q,
                                                 const Eigen::Ref<const Eigen::VectorXd>& qdot,
                                                 bool /*derivatives*/, TrackingState& state) {
  AccelerationStackTracking& o = owner_;
  AccelerationStack& stack = *o.stack_;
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

void AccelerationStackTracking::Law::compute(const TrackingState& /*state*/, const Target& target,
                                             Eigen::Ref<Eigen::VectorXd> command) {
  AccelerationStackTracking& o = owner_;
  for (std::size_t i = 0; i < o.roles_.size(); ++i) {
    AccelerationTarget& t = o.targets_[i];
    switch (o.roles_[i]) {
      case Role::Position: {
        const Eigen::Index r = t.task.value.size();
        if (target.x.size() != r || !target.x.allFinite())
          throw InvalidInput("target: expected a finite desired task position of size " + std::to_string(r));
        t.task.value = target.x;
        copy_channel(target.x_dot, r, "velocity", t.task.velocity);
        copy_channel(target.x_ddot, r, "acceleration", t.acceleration);
        break;
      }
      case Role::Manipulability: {
        const int d = o.dims_.dim;
        t.task.M = target.M;
        t.task.gain = target.gain_M;
        if (target.M_dot.size() == 0) {
          t.task.velocity.setZero();  // vec(Mdot_hat) = 0, as an absent one
          break;
        }
        if (target.M_dot.rows() != d || target.M_dot.cols() != d || !target.M_dot.allFinite())
          throw InvalidInput("target: expected a finite desired ellipsoid velocity of size " +
                             std::to_string(d));
        t.task.velocity = mandel::vec(target.M_dot);
        break;
      }
    }
  }
  try {
    o.stack_->solve_measured(o.targets_, command);
  } catch (const ComputationError& e) {
    if (e.what() == kStackOverflow) throw ComputationError("controller: the command is not finite");
    throw;
  }
}

}  // namespace manip::control
