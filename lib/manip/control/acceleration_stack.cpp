#include "manip/control/acceleration_stack.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <string>
#include <utility>

#include "manip/control/tasks.hpp"
#include "manip/error.hpp"

namespace manip::control {

AccelerationStack::AccelerationStack(const Robot& robot, AccelerationStackSettings settings)
    : robot_(&robot), settings_(std::move(settings)), state_(robot) {
  validate(settings_.damping);
  validate(settings_.limits, robot.num_joints());
  if (!std::isfinite(settings_.dt) || !(settings_.dt > 0.0))
    throw InvalidInput("acceleration stack: expected a control period dt > 0 s");
  if (!std::isfinite(settings_.nullspace_damping) || settings_.nullspace_damping < 0.0)
    throw InvalidInput("acceleration stack: expected a finite nullspace damping >= 0");
}

void AccelerationStack::add(std::unique_ptr<Task> task, int priority, Gain damping) {
  if (!task) throw InvalidInput("acceleration stack: no task");
  const std::string what = "acceleration stack: task '" + task->name() + "'";
  if (task->joints() != robot_->num_joints())
    throw InvalidInput(what + " has " + std::to_string(task->joints()) + " joints, the robot " +
                       std::to_string(robot_->num_joints()));
  for (const Entry& e : tasks_)
    if (e.task->name() == task->name()) throw InvalidInput(what + " is there twice");
  if (priority < 0) throw InvalidInput(what + ": priority must be >= 0");
  if (damping.size() != 0 && damping.size() != task->rows())
    throw InvalidInput(what + ": a damping gain of size " + std::to_string(damping.size()) + " for " +
                       std::to_string(task->rows()) + " rows");
  const Eigen::VectorXd rows = Eigen::VectorXd::Zero(task->rows());
  tasks_.push_back({std::move(task), priority, std::move(damping), 0, 0, rows, rows});
  levels_.reset();
}

// ---------------------------------------------------------------------------------------------------------

AccelerationLevels::Level::Level(int rows, int n, int rank, int rank_jn)
    : jacobian(Eigen::MatrixXd::Zero(rows, n)),
      jn(jacobian),
      command(Eigen::VectorXd::Zero(rows)),
      residual(command),
      pinv(rows, n, rank),
      pinv_jn(rows, n, rank_jn) {}

AccelerationLevels::AccelerationLevels(int joints, const std::vector<int>& rows) {
  if (rows.empty()) throw InvalidInput("acceleration levels: no level");
  levels_.reserve(rows.size());
  int rows_above = 0;
  for (const int m : rows) {
    if (m < 1) throw InvalidInput("acceleration levels: a level without rows");
    const int rank = std::min(m, joints);
    levels_.emplace_back(m, joints, rank, std::clamp(joints - rows_above, 0, rank));
    rows_above += m;
  }
  null_ = Eigen::MatrixXd::Identity(joints, joints);
  update_ = Eigen::MatrixXd::Zero(joints, joints);
  w_ = Eigen::VectorXd::Zero(joints);
  z_ = Eigen::VectorXd::Zero(joints);
}

AccelerationLevels::Level& AccelerationLevels::at(int l) {
  if (l < 0 || l >= num_levels()) throw InvalidInput("acceleration levels: no level " + std::to_string(l));
  return levels_[static_cast<std::size_t>(l)];
}

void AccelerationLevels::solve(NullspaceLaw law, double nullspace_damping,
                               const Eigen::Ref<const Eigen::VectorXd>& qdot, Metric* metric,
                               Eigen::Ref<Eigen::VectorXd> qddot) {
  const std::size_t last = levels_.size() - 1;
  for (std::size_t l = 0; l < levels_.size(); ++l) {
    Level& level = levels_[l];
    const Damping& damping = level.damping;
    if (l == 0) {
      if (last == 0) {
        level.pinv.solve(level.jacobian, damping, level.command, qddot);
        break;
      }
      level.pinv.compute(level.jacobian, damping);
      qddot.noalias() = level.pinv.matrix() * level.command;
      null_.setIdentity();
      null_.noalias() -= level.pinv.matrix() * level.jacobian;
      continue;
    }
    if (law == NullspaceLaw::Projected) {
      level.pinv.solve(level.jacobian, damping, level.command, w_);
      if (l == last) {
        w_ -= nullspace_damping * qdot;
        qddot.noalias() += null_ * w_;
        break;
      }
      qddot.noalias() += null_ * w_;
      level.jn.noalias() = level.jacobian * null_;
      level.pinv_jn.compute(level.jn, damping);
    } else {
      level.jn.noalias() = level.jacobian * null_;
      level.residual = level.command;
      level.residual.noalias() -= level.jacobian * qddot;
      if (metric != nullptr) metric->weigh(static_cast<int>(l), level.jn, level.residual);
      if (l == last) {
        level.pinv_jn.solve(level.jn, damping, level.residual, z_);
        z_ -= nullspace_damping * qdot;
        qddot.noalias() += null_ * z_;
        break;
      }
      level.pinv_jn.compute(level.jn, damping);
      z_.noalias() = level.pinv_jn.matrix() * level.residual;
      qddot.noalias() += null_ * z_;
    }
    update_.noalias() = level.pinv_jn.matrix() * level.jn;
    null_ -= update_;
  }
}

// ---------------------------------------------------------------------------------------------------------

void AccelerationStack::build_levels() {
  if (tasks_.empty()) throw InvalidInput("acceleration stack: no tasks");
  std::set<int> priorities;
  for (const Entry& e : tasks_) priorities.insert(e.priority);
  std::vector<int> rows;
  std::vector<std::vector<int>> members;
  for (const int p : priorities) {
    rows.push_back(0);
    members.emplace_back();
    for (std::size_t i = 0; i < tasks_.size(); ++i) {
      if (tasks_[i].priority != p) continue;
      members.back().push_back(static_cast<int>(i));
      tasks_[i].level = static_cast<int>(rows.size()) - 1;
      tasks_[i].offset = rows.back();
      rows.back() += tasks_[i].task->rows();
    }
  }
  levels_ = std::make_unique<AccelerationLevels>(robot_->num_joints(), rows);
  for (std::size_t l = 0; l < rows.size(); ++l) {
    Damping& damping = levels_->damping(static_cast<int>(l));
    damping = settings_.damping;
    if (settings_.damping.rule == Damping::Rule::ByLevel) {  // as the velocity stack
      const std::vector<int>& level = members[l];
      const TaskUnit unit = tasks_[static_cast<std::size_t>(level.front())].task->unit();
      const bool one_unit = std::all_of(level.begin(), level.end(), [&](int i) {
        return tasks_[static_cast<std::size_t>(i)].task->unit() == unit;
      });
      damping = one_unit ? Damping::relative() : Damping{};
    }
  }
}

void AccelerationStack::measure(const Eigen::Ref<const Eigen::VectorXd>& q,
                                const Eigen::Ref<const Eigen::VectorXd>& qdot) {
  state_.update(q, qdot);
  for (Entry& entry : tasks_) entry.task->measure_rates(state_);  // measure() too
}

void AccelerationStack::require_targets(const std::vector<AccelerationTarget>& targets) const {
  if (targets.size() != tasks_.size())
    throw InvalidInput("acceleration stack: expected " + std::to_string(tasks_.size()) + " targets, got " +
                       std::to_string(targets.size()));
}

void AccelerationStack::compare(const std::vector<AccelerationTarget>& targets) {
  for (std::size_t i = 0; i < tasks_.size(); ++i) tasks_[i].task->compare(targets[i].task);
}

void AccelerationStack::evaluate(const Eigen::Ref<const Eigen::VectorXd>& q,
                                 const Eigen::Ref<const Eigen::VectorXd>& qdot,
                                 const std::vector<AccelerationTarget>& targets) {
  require_targets(targets);
  measure(q, qdot);
  compare(targets);
}

void AccelerationStack::assemble(const std::vector<AccelerationTarget>& targets) {
  for (std::size_t i = 0; i < tasks_.size(); ++i) {
    Entry& entry = tasks_[i];
    const Task& task = *entry.task;
    const AccelerationTarget& target = targets[i];
    const int m = task.rows();
    levels_->jacobian(entry.level).middleRows(entry.offset, m) = task.jacobian();
    auto a = levels_->command(entry.level).segment(entry.offset, m);
    const auto require = [&](const Eigen::VectorXd& v, const char* what) {
      if (v.size() != m || !v.allFinite())
        throw InvalidInput("task '" + task.name() + "': expected a finite target " + what + " of size " +
                           std::to_string(m));
    };
    // a = K_p e + K_d (ydot_hat - J qdot) + yddot_hat - Jdot qdot
    (target.task.gain != nullptr ? *target.task.gain : task.gain()).apply(task.error(), a);
    entry.scratch = -task.task_velocity();
    if (target.task.velocity.size() > 0) {
      require(target.task.velocity, "velocity");
      entry.scratch += target.task.velocity;
    }
    (target.damping != nullptr ? *target.damping : entry.damping).apply(entry.scratch, entry.kd);
    a += entry.kd;
    if (target.acceleration.size() > 0) {
      require(target.acceleration, "acceleration");
      a += target.acceleration;
    }
    a -= task.drift();
  }
}

void AccelerationStack::TaskMetric::weigh(int level, Eigen::Ref<Eigen::MatrixXd> jn,
                                          Eigen::Ref<Eigen::VectorXd> residual) {
  for (Entry& entry : *tasks_) {
    if (entry.level != level) continue;
    const int m = entry.task->rows();
    entry.task->weigh(jn.middleRows(entry.offset, m));
    entry.task->weigh(residual.segment(entry.offset, m));
  }
}

Eigen::Ref<const Eigen::VectorXd> AccelerationStack::command(int i) const {
  if (i < 0 || i >= num_tasks() || !levels_)
    throw InvalidInput("acceleration stack: no command of task " + std::to_string(i));
  const Entry& entry = tasks_[static_cast<std::size_t>(i)];
  const AccelerationLevels& levels = *levels_;
  return levels.command(entry.level).segment(entry.offset, entry.task->rows());
}

void AccelerationStack::solve(const Eigen::Ref<const Eigen::VectorXd>& q,
                              const Eigen::Ref<const Eigen::VectorXd>& qdot,
                              const std::vector<AccelerationTarget>& targets,
                              Eigen::Ref<Eigen::VectorXd> qddot) {
  if (!levels_) build_levels();
  require_command(qddot);
  evaluate(q, qdot, targets);
  finish(targets, qddot);
}

void AccelerationStack::solve_measured(const std::vector<AccelerationTarget>& targets,
                                       Eigen::Ref<Eigen::VectorXd> qddot) {
  if (!levels_) build_levels();
  require_command(qddot);
  require_targets(targets);
  compare(targets);
  finish(targets, qddot);
}

void AccelerationStack::require_command(const Eigen::Ref<const Eigen::VectorXd>& qddot) const {
  if (qddot.size() != robot_->num_joints())
    throw InvalidInput("acceleration stack: expected a command of size " +
                       std::to_string(robot_->num_joints()));
}

void AccelerationStack::finish(const std::vector<AccelerationTarget>& targets,
                               Eigen::Ref<Eigen::VectorXd> qddot) {
  assemble(targets);
  TaskMetric metric(tasks_);
  levels_->solve(settings_.law, settings_.nullspace_damping, state_.qdot_previous,
                 settings_.task_metric ? &metric : nullptr, qddot);
  if (!qddot.allFinite()) throw ComputationError("acceleration stack: the joint acceleration is not finite");
}

// ---------------------------------------------------------------------------------------------------------

StackTrajectory simulate(AccelerationStack& stack, const std::vector<AccelerationReference>& references,
                         const Eigen::Ref<const Eigen::VectorXd>& q0, int steps,
                         const Eigen::Ref<const Eigen::VectorXd>& qdot0) {
  const int n = stack.robot().num_joints(), count = stack.num_tasks();
  const AccelerationStackSettings& settings = stack.settings();
  const double dt = settings.dt;
  std::vector<const Task*> tasks;
  for (int i = 0; i < count; ++i) tasks.push_back(&stack.task(i));
  TrajectoryRecorder recorder(n, std::move(tasks), steps, q0, references.size(), dt);
  StackTrajectory& out = recorder.trajectory();
  if (qdot0.size() != 0 && (qdot0.size() != n || !qdot0.allFinite()))
    throw InvalidInput("simulation: expected an initial velocity of " + std::to_string(n) +
                       " finite entries");
  Eigen::VectorXd q = q0, qdot = qdot0.size() == 0 ? Eigen::VectorXd::Zero(n) : Eigen::VectorXd(qdot0);

  // Targets of step 0; a task without a reference holds its value at q0.
  std::vector<AccelerationTarget> targets(static_cast<std::size_t>(count));
  stack.state().update(q0, qdot);
  for (int i = 0; i < count; ++i) {
    const auto k = static_cast<std::size_t>(i);
    if (!references[k].samples.empty()) {
      targets[k] = references[k].samples.front();
    } else {
      stack.task(i).measure(stack.state());
      targets[k].task = stack.task(i).hold();
    }
  }

  const bool limits = settings.limits.lower.size() > 0 || settings.limits.velocity.size() > 0;
  Eigen::VectorXd qddot = Eigen::VectorXd::Zero(n), next = Eigen::VectorXd::Zero(n);
  for (int t = 0; t <= steps; ++t) {
    try {
      for (int i = 0; i < count; ++i) {
        const AccelerationReference& reference = references[static_cast<std::size_t>(i)];
        AccelerationTarget& target = targets[static_cast<std::size_t>(i)];
        const auto at = [t](const auto& samples) {
          return std::min<std::size_t>(static_cast<std::size_t>(t), samples.size() - 1);
        };
        if (!reference.samples.empty()) target = reference.samples[at(reference.samples)];
        if (!reference.stiffness.empty()) target.task.gain = &reference.stiffness[at(reference.stiffness)];
      }
      const bool last = t == steps;
      if (last)
        stack.evaluate(q, qdot, targets);
      else
        stack.solve(q, qdot, targets, qddot);
      recorder.record(t, q, qdot);
      if (!std::isfinite(out.joint_speed(t)))
        throw ComputationError(
            "non-finite joint speed |qdot| (it overflowed: a gain too high, or a diverging law)");
      if (last) break;
      next = qdot + dt * qddot;
      if (limits) out.limited(t + 1) = enforce_limits(settings.limits, q, dt, next);
      qdot = next;
      q += dt * qdot;
      if (!q.allFinite()) throw ComputationError("the configuration is not finite");
    } catch (const ComputationError& e) {
      throw ComputationError("simulation step " + std::to_string(t) + ": " + e.what());
    }
  }
  return std::move(out);
}

}  // namespace manip::control
