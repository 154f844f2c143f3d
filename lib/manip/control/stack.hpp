#pragma once
// A stack of tasks solved by priority for a joint velocity (velocity-based control, "Geometry-aware
// manipulability tracking formulation"). Tasks of the same priority form one level: their rows are stacked
// (J_l, v_l). Level 1 gives qdot_1 = J_1^+ v_1 (Eq:ManipTrackFirstTask for a manipulability task). Each
// further level l enters in the nullspace N_{l-1} of the levels above it by the chosen law:
//   Projected     qdot_l = qdot_{l-1} + N_{l-1} J_l^+ v_l, the paper's law (Eq:ManipTrackSecTask, and
//                 Eq:ManipTrackNullspace with a posture task, J = I);
//   TaskPriority  qdot_l = qdot_{l-1} + N_{l-1} (J_l N_{l-1})^+ (v_l - J_l qdot_{l-1}), the least squares of
//                 J_l qdot = v_l among the velocities that leave the levels above unchanged (Siciliano and
//                 Slotine 1991);
//   ProjectedJacobian  qdot_l = qdot_{l-1} + N_{l-1} (J_l N_{l-1})^+ v_l, the pseudo-inverse of the projected
//                 Jacobian applied to the whole v_l, without TaskPriority's subtraction (the one-tip
//                 velocity controller's `--nullspace-law task-priority`, velocity.hpp).
// A task may be restricted to some joints (Stack::add): it moves only those (the columns of the others are
// zero in J_l, J_l N_{l-1} and the projectors), but the residual v_l - J_l qdot_{l-1} takes its full
// Jacobian, so that a follower compensates what the levels above do (leader-follower: one arm tracks an
// ellipsoid, the other keeps its position relative to the first and sees it move).
// N_1 = I - J_1^+ J_1 and N_l = N_{l-1} - (J_l N_{l-1})^+ J_l N_{l-1}. A floating base (Robot with
// virtual joints, Eq:JacobianBalancing, Eq:CoMtracking) needs nothing else: the stack solves for all q,
// virtual joints included, and the actuated command is qdot without the six virtual entries.
// A level's J_l has rank at most the number of joints its tasks move, and J_l N_{l-1} at most n - (rows of
// the levels above): the pseudo-inverses treat the singular values beyond as structural zeros.
// Pseudo-inverses are damped by StackSettings::damping (pseudo_inverse.hpp); with Damping::ByLevel each
// level by the Relative rule if its tasks share one unit (Task::unit), else by the Adaptive rule. Where the
// damping acts, the projectors are approximate and a lower level can disturb a higher one by the damping's
// residual.
// Joint limits (JointLimits, state.hpp) are honoured after the levels: enforce_limits.

#include <Eigen/Core>
#include <memory>
#include <utility>
#include <vector>

#include "manip/control/pseudo_inverse.hpp"
#include "manip/control/state.hpp"
#include "manip/control/task.hpp"
#include "manip/control/velocity.hpp"

namespace manip::control {

struct StackSettings {
  NullspaceLaw law = NullspaceLaw::Projected;  ///< how levels below the first enter
  Damping damping;                             ///< of every pseudo-inverse (ByLevel: per level)
  /// (priority, damping): the damping of that level instead of `damping` (e.g. Rule::None for a
  /// joint-space level whose Jacobian is the identity, which the one-tip controllers never damp).
  std::vector<std::pair<int, Damping>> level_damping;
  JointLimits limits;  ///< honoured by every step; empty = none
  double dt = 0.01;    ///< s, > 0: the period over which position limits hold
};

/// Tasks by priority and the preallocated solver (see the file comment). solve() allocates nothing.
class Stack {
 public:
  /// An empty stack for `robot` (which must outlive it); throws InvalidInput on bad settings.
  Stack(const Robot& robot, StackSettings settings);

  /// Adds a task at `priority` (0 is the highest; levels are the distinct priorities in increasing order),
  /// moving only the joints `joints` (q indices; empty = all): the other columns of its Jacobian are zero
  /// in the solve (e.g. one arm of a dual-arm system tracks, the other keeps a relative position).
  /// Throws InvalidInput for a task of another joint count, a name already in the stack or a bad joint.
  void add(std::unique_ptr<Task> task, int priority, std::vector<int> joints = {});
  /// The damping of level l (0 is the highest), StackSettings::damping resolved (ByLevel); the levels are
  /// formed at the first solve() after an add, or here.
  const Damping& level_damping(int l);

  int num_tasks() const { return static_cast<int>(tasks_.size()); }
  Task& task(int i) { return *tasks_[static_cast<std::size_t>(i)].task; }
  const Task& task(int i) const { return *tasks_[static_cast<std::size_t>(i)].task; }
  int priority(int i) const { return tasks_[static_cast<std::size_t>(i)].priority; }
  int num_levels() const { return static_cast<int>(levels_.size()); }
  const StackSettings& settings() const { return settings_; }
  const Robot& robot() const { return *robot_; }

  /// Measures every task at (q, qdot_previous) and compares it with its target (targets[i] for task i).
  void evaluate(const Eigen::Ref<const Eigen::VectorXd>& q,
                const Eigen::Ref<const Eigen::VectorXd>& qdot_previous,
                const std::vector<TaskTarget>& targets);
  /// evaluate, then the joint velocity of the stack into qdot (n); returns true if the limits changed it.
  /// Throws ComputationError if the command is not finite.
  bool solve(const Eigen::Ref<const Eigen::VectorXd>& q,
             const Eigen::Ref<const Eigen::VectorXd>& qdot_previous, const std::vector<TaskTarget>& targets,
             Eigen::Ref<Eigen::VectorXd> qdot);
  /// The first half of evaluate: the state at (q, qdot_previous) and every task's value and Jacobian
  /// (Task::measure), before the targets are known.
  void measure(const Eigen::Ref<const Eigen::VectorXd>& q,
               const Eigen::Ref<const Eigen::VectorXd>& qdot_previous);
  /// After measure(): every task compared with its target, then solve's joint velocity at the measured q.
  bool solve_measured(const std::vector<TaskTarget>& targets, Eigen::Ref<Eigen::VectorXd> qdot);

  const StackState& state() const { return state_; }
  StackState& state() { return state_; }

 private:
  struct Entry {
    std::unique_ptr<Task> task;
    int priority;
    std::vector<int> frozen;  // columns zeroed in the solve (the joints the task may not move)
  };
  struct Level {
    // Built in place (levels_ is reserved first): a PseudoInverse is never copied or moved, so that no
    // copy reads the unset state of its eigensolver.
    Level(std::vector<int> members, int rows, int n, int rank, int rank_jn);
    std::vector<int> tasks;              // indices into tasks_
    bool frozen = false;                 // some task of the level may not move some joints
    Eigen::MatrixXd full, jacobian, jn;  // J_l, J_l with the frozen joints' columns zero, J_l N_{l-1}
    // This step's J_l with and without the frozen columns: the task's own Jacobian for a level of one
    // task that moves every joint (no copy), else full and jacobian (full only when frozen).
    const Eigen::MatrixXd* moved = nullptr;
    const Eigen::MatrixXd* whole = nullptr;
    Eigen::VectorXd command, residual;
    Damping damping;  // of pinv and pinv_jn
    PseudoInverse pinv, pinv_jn;
  };

  void build_levels();
  // Task::compare of every task with its target.
  void compare(const std::vector<TaskTarget>& targets);
  // The levels and limits after compare.
  bool solve_compared(const std::vector<TaskTarget>& targets, Eigen::Ref<Eigen::VectorXd> qdot);
  // Stacks the Jacobians and commands of level l's tasks (after evaluate).
  void assemble(Level& level, const std::vector<TaskTarget>& targets);

  const Robot* robot_;
  StackSettings settings_;
  std::vector<Entry> tasks_;
  std::vector<Level> levels_;
  bool built_ = false;
  StackState state_;
  Eigen::MatrixXd null_, update_;
  Eigen::VectorXd w_, z_;
};

}  // namespace manip::control
