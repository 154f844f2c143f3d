#pragma once
// A stack of tasks solved by priority for a joint acceleration (paper, "Acceleration-based controller":
// Eq:ManipSecDeriv, Eq:RefManipAcc, Eq:InvManipAcc, and the position task "in a similar way as
// Eq:ManipTrackSecTask"). The tasks are those of the velocity stack (task.hpp, tasks.hpp); each supplies,
// at q and the joint velocity qdot, its error e, Jacobian J, task velocity J qdot and drift Jdot qdot
// (Task::measure_rates), and commands the task acceleration
//   a = yddot_hat + K_d (ydot_hat - J qdot) + K_p e - Jdot qdot,
// K_p the task's gain (or the target's), K_d its damping gain (add(), or the target's), ydot_hat the target's
// velocity (vec(Mdot_hat) for an ellipsoid), yddot_hat its acceleration; for vec(M) with the geometric error
// this is Eq:RefManipAcc into Eq:InvManipAcc. Tasks of one priority form a level (J_l, a_l stacked).
// Level 1: qddot_1 = J_1^+ a_1. Each further level l enters in the nullspace N_{l-1} of the levels above:
//   Projected     qddot_l = qddot_{l-1} + N_{l-1} (J_l^+ a_l - c_l),
//   TaskPriority  qddot_l = qddot_{l-1} + N_{l-1} (z_l - c_l), z_l the least squares of
//                 W J_l N_{l-1} z = W (a_l - J_l qddot_{l-1}), W the level's metric (Task::weigh per task:
//                 the affine-invariant one of Eq:SPDdist at M for an ellipsoid, the identity otherwise;
//                 AccelerationStackSettings::task_metric = false: the identity everywhere),
// with c_l = K_d,null qdot at the lowest level (below the first) and 0 elsewhere: the joint-space damping of
// the velocities the levels above leave free (AccelerationSettings::nullspace_damping, acceleration.hpp:
// without it they are undamped and grow). N_1 = I - J_1^+ J_1, N_l = N_{l-1} - (J_l N_{l-1})^+ J_l N_{l-1}
// (the projector onto the nullspace of W J_l N_{l-1} is that of J_l N_{l-1}). With the position task at
// level 1 and the ellipsoid at level 2 this is AccelerationTracking's Priority::Secondary law (Projected or
// NullspaceLaw::TaskPriority), with the ellipsoid alone its Priority::Main.
// Pseudo-inverses are damped as in the velocity stack (stack.hpp, pseudo_inverse.hpp: Damping::ByLevel by
// the level's units); rank bounds as there. Where the damping acts the projectors are approximate.
// The simulation is the double integrator of simulation.hpp: qdot_{t+1} = qdot_t + qddot_t dt (made
// admissible by the joint limits), q_{t+1} = q_t + qdot_{t+1} dt.

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "manip/control/gain.hpp"
#include "manip/control/pseudo_inverse.hpp"
#include "manip/control/stack_simulation.hpp"
#include "manip/control/state.hpp"
#include "manip/control/task.hpp"
#include "manip/control/velocity.hpp"

namespace manip::control {

struct AccelerationStackSettings {
  NullspaceLaw law = NullspaceLaw::Projected;  ///< how levels below the first enter
  Damping damping;                             ///< of every pseudo-inverse (ByLevel: per level)
  /// K_d,null (1/s, finite, >= 0): c = K_d,null qdot at the lowest level below the first (file comment).
  double nullspace_damping = 2.0;
  /// TaskPriority: each level's least squares in its tasks' metric (Task::weigh); false: Euclidean.
  bool task_metric = true;
  JointLimits limits;  ///< honoured by simulate() on each integrated velocity; empty = none
  double dt = 0.01;    ///< s, > 0: simulate()'s period
};

/// What a task is asked to reach at one step at the acceleration level.
struct AccelerationTarget {
  TaskTarget task;                ///< e's target (value, M), ydot_hat (velocity), a K_p override (gain)
  Eigen::VectorXd acceleration;   ///< yddot_hat (m rows); empty = 0
  const Gain* damping = nullptr;  ///< overrides the task's K_d for this step
};

/// The solver of the acceleration stack on levels filled by the caller (J_l, a_l, the damping of each
/// level): the laws of the file comment, for a caller whose quantities are not tasks (AccelerationTracking,
/// from a TrackingState). solve() allocates nothing.
class AccelerationLevels {
 public:
  /// The metric W of a task-priority level (file comment), applied in place to the rows of J_l N_{l-1}
  /// and of the residual a_l - J_l qddot_{l-1}.
  class Metric {
   public:
    virtual ~Metric() = default;
    virtual void weigh(int level, Eigen::Ref<Eigen::MatrixXd> jn, Eigen::Ref<Eigen::VectorXd> residual) = 0;
  };

  /// Levels of rows[l] rows (the first the highest, each >= 1) over n joints, J_l of rank <= min(rows, n)
  /// and J_l N_{l-1} of rank <= n - (rows above) too; throws InvalidInput for no level or an empty one.
  AccelerationLevels(int joints, const std::vector<int>& rows);

  int num_levels() const { return static_cast<int>(levels_.size()); }
  Eigen::MatrixXd& jacobian(int l) { return at(l).jacobian; }  ///< J_l, to fill before solve
  Eigen::VectorXd& command(int l) { return at(l).command; }    ///< a_l, to fill before solve
  Damping& damping(int l) { return at(l).damping; }            ///< of level l's pseudo-inverses
  const Eigen::VectorXd& command(int l) const { return levels_[static_cast<std::size_t>(l)].command; }

  /// qddot (n) of the levels by `law`, with K_d,null qdot at the lowest level below the first and the
  /// task-priority least squares in `metric` (nullptr: Euclidean). What the pseudo-inverses throw; the
  /// caller checks that qddot is finite.
  void solve(NullspaceLaw law, double nullspace_damping, const Eigen::Ref<const Eigen::VectorXd>& qdot,
             Metric* metric, Eigen::Ref<Eigen::VectorXd> qddot);

 private:
  struct Level {
    // Built in place (levels_ is reserved first): a PseudoInverse is never copied or moved.
    Level(int rows, int n, int rank, int rank_jn);
    Eigen::MatrixXd jacobian, jn;  // J_l, J_l N_{l-1} (weighted by W for TaskPriority)
    Eigen::VectorXd command, residual;
    Damping damping;
    PseudoInverse pinv, pinv_jn;
  };
  Level& at(int l);

  std::vector<Level> levels_;
  Eigen::MatrixXd null_, update_;
  Eigen::VectorXd w_, z_;
};

/// Tasks by priority and the preallocated acceleration solver (file comment). solve() allocates nothing.
class AccelerationStack {
 public:
  /// An empty stack for `robot` (which must outlive it); throws InvalidInput on bad settings.
  AccelerationStack(const Robot& robot, AccelerationStackSettings settings);

  /// Adds a task at `priority` (0 is the highest; levels are the distinct priorities in increasing order)
  /// with its damping gain K_d (its gain is K_p). Throws InvalidInput for a task of another joint count, a
  /// name already in the stack, a negative priority or a K_d of the wrong size.
  void add(std::unique_ptr<Task> task, int priority, Gain damping = Gain::scalar(2.0));

  int num_tasks() const { return static_cast<int>(tasks_.size()); }
  Task& task(int i) { return *tasks_[static_cast<std::size_t>(i)].task; }
  const Task& task(int i) const { return *tasks_[static_cast<std::size_t>(i)].task; }
  int priority(int i) const { return tasks_[static_cast<std::size_t>(i)].priority; }
  const Gain& damping(int i) const { return tasks_[static_cast<std::size_t>(i)].damping; }
  int num_levels() const { return levels_ ? levels_->num_levels() : 0; }
  const AccelerationStackSettings& settings() const { return settings_; }
  const Robot& robot() const { return *robot_; }

  /// Measures every task at (q, qdot): its value, Jacobian and rates (J qdot, Jdot qdot).
  void measure(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& qdot);
  /// measure, then every task's error against targets[i].
  void evaluate(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& qdot,
                const std::vector<AccelerationTarget>& targets);
  /// evaluate, then the joint acceleration of the stack into qddot (n). Throws InvalidInput on targets of
  /// the wrong shape, ComputationError if the command is not finite.
  void solve(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& qdot,
             const std::vector<AccelerationTarget>& targets, Eigen::Ref<Eigen::VectorXd> qddot);
  /// solve at the (q, qdot) of the last measure (a caller that reads the measured tasks before it forms
  /// the targets, as AccelerationStackTracking): the errors against targets, then qddot. Same throws.
  void solve_measured(const std::vector<AccelerationTarget>& targets, Eigen::Ref<Eigen::VectorXd> qddot);
  /// Forms the levels now (else the first solve after an add does: a caller that must not allocate in
  /// its first step). Throws InvalidInput without tasks.
  void prepare() {
    if (!levels_) build_levels();
  }
  /// Task i's commanded acceleration a (file comment) of the last solve.
  Eigen::Ref<const Eigen::VectorXd> command(int i) const;

  const StackState& state() const { return state_; }  ///< q, qdot (as qdot_previous), kinematics
  StackState& state() { return state_; }

 private:
  struct Entry {
    std::unique_ptr<Task> task;
    int priority;
    Gain damping;
    int level, offset;            // its rows in its level
    Eigen::VectorXd scratch, kd;  // m each: ydot_hat - J qdot, K_d of it
  };
  // The tasks' metrics (Task::weigh) on their rows of a level.
  class TaskMetric final : public AccelerationLevels::Metric {
   public:
    explicit TaskMetric(std::vector<Entry>& tasks) : tasks_(&tasks) {}
    void weigh(int level, Eigen::Ref<Eigen::MatrixXd> jn, Eigen::Ref<Eigen::VectorXd> residual) override;

   private:
    std::vector<Entry>* tasks_;
  };

  void build_levels();
  // J_l and a_l of every task (after evaluate).
  void assemble(const std::vector<AccelerationTarget>& targets);
  void require_targets(const std::vector<AccelerationTarget>& targets) const;
  void require_command(const Eigen::Ref<const Eigen::VectorXd>& qddot) const;
  // Every task's error against its target (after measure).
  void compare(const std::vector<AccelerationTarget>& targets);
  // assemble, then the levels' solve into qddot and its check.
  void finish(const std::vector<AccelerationTarget>& targets, Eigen::Ref<Eigen::VectorXd> qddot);

  const Robot* robot_;
  AccelerationStackSettings settings_;
  std::vector<Entry> tasks_;
  std::unique_ptr<AccelerationLevels> levels_;  // built at the first solve after an add
  StackState state_;
};

/// The targets of one task over time, as TaskReference (stack_simulation.hpp): sample t drives step t
/// (min(t, size - 1)); no samples: hold the task's value at q0 (Task::hold). stiffness, if not empty,
/// overrides K_p per sample the same way.
struct AccelerationReference {
  std::vector<AccelerationTarget> samples;
  std::vector<Gain> stiffness;
};

/// Runs `steps` updates of the stack from (q0, qdot0; empty qdot0 = 0) by the double integrator (file
/// comment) with the stack's dt and limits; references[i] drives task i. Sample t of the trajectory holds
/// q_t and qdot_t, the velocity with which q_t was reached. Throws InvalidInput on inconsistent inputs and
/// ComputationError naming the step if a step fails.
StackTrajectory simulate(AccelerationStack& stack, const std::vector<AccelerationReference>& references,
                         const Eigen::Ref<const Eigen::VectorXd>& q0, int steps,
                         const Eigen::Ref<const Eigen::VectorXd>& qdot0 = Eigen::VectorXd());

}  // namespace manip::control
