#include "manip/control/stack_simulation.hpp"

#include <algorithm>
#include <string>

#include "manip/control/tasks.hpp"
#include "manip/error.hpp"

namespace manip::control {

StackTrajectory simulate(Stack& stack, const std::vector<TaskReference>& references,
                         const Eigen::Ref<const Eigen::VectorXd>& q0, int steps) {
  const int n = stack.robot().num_joints(), count = stack.num_tasks();
  const double dt = stack.settings().dt;
  if (steps < 0) throw InvalidInput("simulation: expected steps >= 0");
  if (q0.size() != n || !q0.allFinite())
    throw InvalidInput("simulation: expected an initial configuration of " + std::to_string(n) +
                       " finite entries");
  if (static_cast<int>(references.size()) != count)
    throw InvalidInput("simulation: expected " + std::to_string(count) + " task references, got " +
                       std::to_string(references.size()));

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

  StackTrajectory out;
  out.t.resize(steps + 1);
  out.q.resize(n, steps + 1);
  out.qdot.resize(n, steps + 1);
  out.joint_speed.resize(steps + 1);
  out.step_change.resize(steps + 1);
  out.limited = Eigen::Matrix<bool, Eigen::Dynamic, 1>::Constant(steps + 1, false);
  std::vector<const ManipulabilityTask*> manipulability(static_cast<std::size_t>(count), nullptr);
  for (int i = 0; i < count; ++i) {
    out.value.emplace_back(stack.task(i).value().size(), steps + 1);
    out.error.emplace_back(steps + 1);
    manipulability[static_cast<std::size_t>(i)] = dynamic_cast<const ManipulabilityTask*>(&stack.task(i));
    out.M.emplace_back();
    if (manipulability[static_cast<std::size_t>(i)] != nullptr)
      out.M.back().reserve(static_cast<std::size_t>(steps) + 1);
  }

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
      out.t(t) = t * dt;
      out.q.col(t) = q;
      out.qdot.col(t) = qdot;
      out.joint_speed(t) = qdot.norm();
      out.step_change(t) = t == 0 ? 0.0 : (out.q.col(t) - out.q.col(t - 1)).cwiseAbs().maxCoeff();
      for (int i = 0; i < count; ++i) {
        const auto k = static_cast<std::size_t>(i);
        out.value[k].col(t) = stack.task(i).value();
        out.error[k](t) = stack.task(i).error_norm();
        if (manipulability[k] != nullptr) out.M[k].push_back(manipulability[k]->manipulability());
      }
      if (last) break;
      qdot = command;
      q += dt * qdot;
      if (!q.allFinite()) throw ComputationError("the configuration is not finite");
    } catch (const ComputationError& e) {
      throw ComputationError("simulation step " + std::to_string(t) + ": " + e.what());
    }
  }
  return out;
}

}  // namespace manip::control
