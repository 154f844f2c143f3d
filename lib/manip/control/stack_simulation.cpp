#include "manip/control/stack_simulation.hpp"

#include <algorithm>
#include <string>
#include <utility>

#include "manip/control/tasks.hpp"
#include "manip/error.hpp"

namespace manip::control {

TrajectoryRecorder::TrajectoryRecorder(int joints, std::vector<const Task*> tasks, int steps,
                                       const Eigen::Ref<const Eigen::VectorXd>& q0, std::size_t references,
                                       double dt)
    : tasks_(std::move(tasks)), dt_(dt) {
  const int n = joints, count = static_cast<int>(tasks_.size());
  if (steps < 0) throw InvalidInput("simulation: expected steps >= 0");
  if (q0.size() != n || !q0.allFinite())
    throw InvalidInput("simulation: expected an initial configuration of " + std::to_string(n) +
                       " finite entries");
  if (references != tasks_.size())
    throw InvalidInput("simulation: expected " + std::to_string(count) + " task references, got " +
                       std::to_string(references));
  out_.t.resize(steps + 1);
  out_.q.resize(n, steps + 1);
  out_.qdot.resize(n, steps + 1);
  out_.joint_speed.resize(steps + 1);
  out_.step_change.resize(steps + 1);
  out_.limited = Eigen::Matrix<bool, Eigen::Dynamic, 1>::Constant(steps + 1, false);
  for (const Task* task : tasks_) {
    out_.value.emplace_back(task->value().size(), steps + 1);
    out_.error.emplace_back(steps + 1);
    manipulability_.push_back(dynamic_cast<const ManipulabilityTask*>(task));
    out_.M.emplace_back();
    if (manipulability_.back() != nullptr) out_.M.back().reserve(static_cast<std::size_t>(steps) + 1);
  }
}

void TrajectoryRecorder::record(int t, const Eigen::Ref<const Eigen::VectorXd>& q,
                                const Eigen::Ref<const Eigen::VectorXd>& qdot) {
  out_.t(t) = t * dt_;
  out_.q.col(t) = q;
  out_.qdot.col(t) = qdot;
  out_.joint_speed(t) = qdot.norm();
  out_.step_change(t) = t == 0 ? 0.0 : (out_.q.col(t) - out_.q.col(t - 1)).cwiseAbs().maxCoeff();
  for (std::size_t k = 0; k < tasks_.size(); ++k) {
    out_.value[k].col(t) = tasks_[k]->value();
    out_.error[k](t) = tasks_[k]->error_norm();
    if (manipulability_[k] != nullptr) out_.M[k].push_back(manipulability_[k]->manipulability());
  }
}

StackTrajectory simulate(Stack& stack, const std::vector<TaskReference>& references,
                         const Eigen::Ref<const Eigen::VectorXd>& q0, int steps) {
  const int n = stack.robot().num_joints(), count = stack.num_tasks();
  std::vector<const Task*> tasks;
  for (int i = 0; i < count; ++i) tasks.push_back(&stack.task(i));
  TrajectoryRecorder recorder(n, std::move(tasks), steps, q0, references.size(), stack.settings().dt);
  StackTrajectory& out = recorder.trajectory();

  // Targets of step 0; a task without a reference holds its value at q0.
  std::vector<TaskTarget> targets(static_cast<std::size_t>(count));
  stack.state().update(q0, Eigen::VectorXd::Zero(n));
  for (int i = 0; i < count; ++i) {
    const auto k = static_cast<std::size_t>(i);
    if (!references[k].samples.empty()) {
      targets[k] = references[k].samples.front();
    } else {
      stack.task(i).measure(stack.state());
      targets[k] = stack.task(i).hold();
    }
  }

  const double dt = stack.settings().dt;
  Eigen::VectorXd q = q0, qdot = Eigen::VectorXd::Zero(n), command = Eigen::VectorXd::Zero(n);
  for (int t = 0; t <= steps; ++t) {
    try {
      for (int i = 0; i < count; ++i) {
        const TaskReference& reference = references[static_cast<std::size_t>(i)];
        TaskTarget& target = targets[static_cast<std::size_t>(i)];
        const auto at = [t](const auto& samples) {
          return std::min<std::size_t>(static_cast<std::size_t>(t), samples.size() - 1);
        };
        if (!reference.samples.empty()) target = reference.samples[at(reference.samples)];
        target.gain = reference.gains.empty() ? nullptr : &reference.gains[at(reference.gains)];
      }
      const bool last = t == steps;
      if (last) {
        stack.evaluate(q, qdot, targets);
      } else {
        out.limited(t + 1) = stack.solve(q, qdot, targets, command);
      }
      recorder.record(t, q, qdot);
      if (last) break;
      qdot = command;
      q += dt * qdot;
      if (!q.allFinite()) throw ComputationError("the configuration is not finite");
    } catch (const ComputationError& e) {
      throw ComputationError("simulation step " + std::to_string(t) + ": " + e.what());
    }
  }
  return std::move(out);
}

}  // namespace manip::control
