#include "manip/control/stack.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <string>
#include <utility>

#include "manip/error.hpp"

namespace manip::control {

Stack::Stack(const Robot& robot, StackSettings settings)
    : robot_(&robot), settings_(std::move(settings)), state_(robot) {
  state_.sharing = true;  // the tasks live as long as the stack
  validate(settings_.damping);
  for (const auto& level : settings_.level_damping) {
    if (level.second.rule == Damping::Rule::ByLevel)
      throw InvalidInput("stack: a level's own damping names a rule, not by-level");
    validate(level.second);
  }
  validate(settings_.limits, robot.num_joints());
  if (!std::isfinite(settings_.dt) || !(settings_.dt > 0.0))
    throw InvalidInput("stack: expected a control period dt > 0 s");
}

void Stack::add(std::unique_ptr<Task> task, int priority, std::vector<int> joints) {
  if (!task) throw InvalidInput("stack: no task");
  if (task->joints() != robot_->num_joints())
    throw InvalidInput("stack: task '" + task->name() + "' has " + std::to_string(task->joints()) +
                       " joints, the robot " + std::to_string(robot_->num_joints()));
  for (const Entry& e : tasks_)
    if (e.task->name() == task->name()) throw InvalidInput("stack: two tasks named '" + task->name() + "'");
  if (priority < 0) throw InvalidInput("stack: task '" + task->name() + "': priority must be >= 0");
  std::vector<int> frozen;
  if (!joints.empty()) {
    std::vector<bool> moves(static_cast<std::size_t>(robot_->num_joints()), false);
    for (const int j : joints) {
      if (j < 0 || j >= robot_->num_joints())
        throw InvalidInput("stack: task '" + task->name() + "': joint index " + std::to_string(j) +
                           " out of range");
      moves[static_cast<std::size_t>(j)] = true;
    }
    for (int j = 0; j < robot_->num_joints(); ++j)
      if (!moves[static_cast<std::size_t>(j)]) frozen.push_back(j);
  }
  tasks_.push_back({std::move(task), priority, std::move(frozen)});
  built_ = false;
}

Stack::Level::Level(std::vector<int> members, int rows, int n, int rank, int rank_jn)
    : tasks(std::move(members)),
      full(Eigen::MatrixXd::Zero(rows, n)),
      jacobian(full),
      jn(full),
      command(Eigen::VectorXd::Zero(rows)),
      residual(command),
      pinv(rows, n, rank),
      pinv_jn(rows, n, rank_jn) {}

void Stack::build_levels() {
  if (tasks_.empty()) throw InvalidInput("stack: no tasks");
  std::set<int> priorities;
  for (const Entry& e : tasks_) priorities.insert(e.priority);
  const int n = robot_->num_joints();
  levels_.clear();
  levels_.reserve(priorities.size());
  int rows_above = 0;
  for (const int p : priorities) {
    std::vector<int> members;
    int rows = 0;
    std::vector<bool> moved(static_cast<std::size_t>(n), false);
    for (std::size_t i = 0; i < tasks_.size(); ++i) {
      if (tasks_[i].priority != p) continue;
      members.push_back(static_cast<int>(i));
      rows += tasks_[i].task->rows();
      std::vector<bool> frozen(static_cast<std::size_t>(n), false);
      for (const int j : tasks_[i].frozen) frozen[static_cast<std::size_t>(j)] = true;
      for (std::size_t j = 0; j < moved.size(); ++j) moved[j] = moved[j] || !frozen[j];
    }
    // J_l has rank at most the number of joints its tasks move, and J_l N_{l-1} at most n - (rows above)
    // too (structural zeros of the pseudo-inverses beyond them: a thumb's 4 joints tracking a 3-D
    // ellipsoid's 6 Mandel rows).
    const int movable = static_cast<int>(std::count(moved.begin(), moved.end(), true));
    const int rank = std::min(movable, std::min(rows, n));
    Level& level = levels_.emplace_back(members, rows, n, rank, std::clamp(n - rows_above, 0, rank));
    level.frozen = std::any_of(level.tasks.begin(), level.tasks.end(),
                               [&](int i) { return !tasks_[static_cast<std::size_t>(i)].frozen.empty(); });
    level.damping = settings_.damping;
    if (settings_.damping.rule == Damping::Rule::ByLevel) {
      const TaskUnit unit = tasks_[static_cast<std::size_t>(members.front())].task->unit();
      const bool one_unit = std::all_of(members.begin(), members.end(), [&](int i) {
        return tasks_[static_cast<std::size_t>(i)].task->unit() == unit;
      });
      level.damping = one_unit ? Damping::relative() : Damping{};
    }
    for (const auto& [priority, damping] : settings_.level_damping)
      if (priority == p) level.damping = damping;
    rows_above += rows;
  }
  null_ = Eigen::MatrixXd::Identity(n, n);
  update_ = Eigen::MatrixXd::Zero(n, n);
  w_ = Eigen::VectorXd::Zero(n);
  z_ = Eigen::VectorXd::Zero(n);
  built_ = true;
}

const Damping& Stack::level_damping(int l) {
  if (!built_) build_levels();
  if (l < 0 || l >= num_levels()) throw InvalidInput("stack: no level " + std::to_string(l));
  return levels_[static_cast<std::size_t>(l)].damping;
}

void Stack::measure(const Eigen::Ref<const Eigen::VectorXd>& q,
                    const Eigen::Ref<const Eigen::VectorXd>& qdot_previous) {
  state_.update(q, qdot_previous);
  // The tasks that offer rows of a tip Jacobian first, so that a task on the same tip takes them.
  for (Entry& e : tasks_)
    if (e.task->shares_jacobian()) e.task->measure(state_);
  for (Entry& e : tasks_)
    if (!e.task->shares_jacobian()) e.task->measure(state_);
}

void Stack::compare(const std::vector<TaskTarget>& targets) {
  if (targets.size() != tasks_.size())
    throw InvalidInput("stack: expected " + std::to_string(tasks_.size()) + " targets, got " +
                       std::to_string(targets.size()));
  for (std::size_t i = 0; i < tasks_.size(); ++i) tasks_[i].task->compare(targets[i]);
}

void Stack::evaluate(const Eigen::Ref<const Eigen::VectorXd>& q,
                     const Eigen::Ref<const Eigen::VectorXd>& qdot_previous,
                     const std::vector<TaskTarget>& targets) {
  if (targets.size() != tasks_.size())
    throw InvalidInput("stack: expected " + std::to_string(tasks_.size()) + " targets, got " +
                       std::to_string(targets.size()));
  measure(q, qdot_previous);
  compare(targets);
}

void Stack::assemble(Level& level, const std::vector<TaskTarget>& targets) {
  if (level.tasks.size() == 1 && !level.frozen) {
    const int i = level.tasks.front();
    const Task& task = *tasks_[static_cast<std::size_t>(i)].task;
    level.moved = level.whole = &task.jacobian();
    task.command(state_, targets[static_cast<std::size_t>(i)], level.command);
    return;
  }
  Eigen::Index offset = 0;
  for (const int i : level.tasks) {
    const Entry& entry = tasks_[static_cast<std::size_t>(i)];
    const Task& task = *entry.task;
    level.jacobian.middleRows(offset, task.rows()) = task.jacobian();
    if (level.frozen) level.full.middleRows(offset, task.rows()) = task.jacobian();
    for (const int j : entry.frozen) level.jacobian.col(j).segment(offset, task.rows()).setZero();
    task.command(state_, targets[static_cast<std::size_t>(i)], level.command.segment(offset, task.rows()));
    offset += task.rows();
  }
  level.moved = &level.jacobian;
  level.whole = level.frozen ? &level.full : &level.jacobian;
}

bool Stack::solve(const Eigen::Ref<const Eigen::VectorXd>& q,
                  const Eigen::Ref<const Eigen::VectorXd>& qdot_previous,
                  const std::vector<TaskTarget>& targets, Eigen::Ref<Eigen::VectorXd> qdot) {
  if (!built_) build_levels();
  if (qdot.size() != robot_->num_joints())
    throw InvalidInput("stack: expected a command of size " + std::to_string(robot_->num_joints()));
  evaluate(q, qdot_previous, targets);
  return solve_compared(targets, qdot);
}

bool Stack::solve_measured(const std::vector<TaskTarget>& targets, Eigen::Ref<Eigen::VectorXd> qdot) {
  if (!built_) build_levels();
  if (qdot.size() != robot_->num_joints())
    throw InvalidInput("stack: expected a command of size " + std::to_string(robot_->num_joints()));
  compare(targets);
  return solve_compared(targets, qdot);
}

bool Stack::solve_compared(const std::vector<TaskTarget>& targets, Eigen::Ref<Eigen::VectorXd> qdot) {
  const Eigen::VectorXd& q = state_.q;
  for (Level& level : levels_) assemble(level, targets);
  const std::size_t last = levels_.size() - 1;
  if (last == 1 && settings_.law == NullspaceLaw::Projected) {
    // The common two-level case: J_0^+ v_0 + N_0 w = w + J_0^+ (v_0 - J_0 w), w = J_1^+ v_1: two solves,
    // neither J_0^+ nor N_0 formed.
    Level& top = levels_[0];
    Level& below = levels_[1];
    below.pinv.solve(*below.moved, below.damping, below.command, w_);
    top.residual = top.command;
    top.residual.noalias() -= top.moved->lazyProduct(w_);
    top.pinv.solve(*top.moved, top.damping, top.residual, qdot);
    qdot += w_;
  } else {
    for (std::size_t l = 0; l < levels_.size(); ++l) {
      Level& level = levels_[l];
      const Damping& damping = level.damping;
      const Eigen::MatrixXd& jacobian = *level.moved;
      if (l == 0) {
        if (last == 0) {
          level.pinv.solve(jacobian, damping, level.command, qdot);
          break;
        }
        level.pinv.compute(jacobian, damping);
        qdot.noalias() = level.pinv.matrix() * level.command;
        null_.setIdentity();
        null_.noalias() -= level.pinv.matrix() * jacobian;
        continue;
      }
      if (settings_.law == NullspaceLaw::Projected) {
        level.pinv.solve(jacobian, damping, level.command, w_);
        qdot.noalias() += null_ * w_;
        if (l == last) break;  // J_l N_{l-1} only shapes the projector of the levels below
        level.jn.noalias() = jacobian * null_;
        level.pinv_jn.compute(level.jn, damping);
      } else if (settings_.law == NullspaceLaw::ProjectedJacobian) {
        level.jn.noalias() = jacobian * null_;
        if (l == last) {
          level.pinv_jn.solve(level.jn, damping, level.command, z_);
        } else {
          level.pinv_jn.compute(level.jn, damping);
          z_.noalias() = level.pinv_jn.matrix() * level.command;
        }
        qdot.noalias() += null_ * z_;
      } else {
        level.jn.noalias() = jacobian * null_;
        level.residual = level.command;
        level.residual.noalias() -= *level.whole * qdot;
        level.pinv_jn.compute(level.jn, damping);
        z_.noalias() = level.pinv_jn.matrix() * level.residual;
        qdot.noalias() += null_ * z_;
      }
      if (l < last) {
        update_.noalias() = level.pinv_jn.matrix() * level.jn;
        null_ -= update_;
      }
    }
  }
  bool limited = false;
  if (settings_.limits.lower.size() > 0 || settings_.limits.velocity.size() > 0)
    limited = enforce_limits(settings_.limits, q, settings_.dt, qdot);
  if (!qdot.allFinite()) throw ComputationError("stack: the joint velocity is not finite");
  return limited;
}

}  // namespace manip::control
