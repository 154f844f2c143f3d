#pragma once
// Kinematic simulation of a task stack: q_{t+1} = q_t + qdot_t dt with qdot_t from Stack::solve (velocity
// control, as the paper's simulations), recording every task's value and error over time.

#include <Eigen/Core>
#include <vector>

#include "manip/control/stack.hpp"
#include "manip/control/tasks.hpp"
#include "manip/spd/types.hpp"

namespace manip::control {

/// The targets of one task over time: sample t is the target of step t (min(t, size - 1), so one sample is
/// a constant target); no samples: hold the task's value at q0 (Task::hold). gains, if not empty, override
/// the task's gain per sample the same way (precision gains of a reference's covariance, Eq:FullGainMat).
struct TaskReference {
  std::vector<TaskTarget> samples;
  std::vector<Gain> gains;
};

/// Samples 0..N (the initial state first), as control::Trajectory (simulation.hpp) but per task.
struct StackTrajectory {
  Eigen::VectorXd t;                      ///< times t * dt, N + 1
  Eigen::MatrixXd q, qdot;                ///< n x (N + 1); qdot_t is the velocity that reached q_t
  std::vector<Eigen::MatrixXd> value;     ///< per task, value size x (N + 1)
  std::vector<Eigen::VectorXd> error;     ///< per task, Task::error_norm() at each sample
  std::vector<std::vector<SymMatrix>> M;  ///< per task: its ellipsoids (manipulability tasks; else empty)
  Eigen::VectorXd joint_speed;            ///< |qdot_t|
  Eigen::VectorXd step_change;            ///< max_i |q_t,i - q_t-1,i| (0 for t = 0)
  Eigen::Matrix<bool, Eigen::Dynamic, 1> limited;  ///< the limits changed the step into sample t
};

/// The bookkeeping both stack simulations share (this file's and acceleration_stack.hpp's): the checks of
/// their inputs and the trajectory, sized up front and filled sample by sample.
class TrajectoryRecorder {
 public:
  /// Checks steps >= 0, q0 (`joints` finite entries) and one reference per task (`references` of them),
  /// throwing InvalidInput; sizes the trajectory for the tasks and steps + 1 samples of period dt.
  TrajectoryRecorder(int joints, std::vector<const Task*> tasks, int steps,
                     const Eigen::Ref<const Eigen::VectorXd>& q0, std::size_t references, double dt);
  /// Sample t: t dt, q, qdot, |qdot|, the step change and every task's value, error norm and ellipsoid
  /// (after the tasks were measured at q).
  void record(int t, const Eigen::Ref<const Eigen::VectorXd>& q,
              const Eigen::Ref<const Eigen::VectorXd>& qdot);
  StackTrajectory& trajectory() { return out_; }

 private:
  std::vector<const Task*> tasks_;
  std::vector<const ManipulabilityTask*> manipulability_;  // per task, nullptr for the others
  double dt_;
  StackTrajectory out_;
};

/// Runs `steps` updates of the stack from q0; references[i] drives task i. Throws InvalidInput on
/// inconsistent inputs (naming the task) and ComputationError naming the step if a step fails.
StackTrajectory simulate(Stack& stack, const std::vector<TaskReference>& references,
                         const Eigen::Ref<const Eigen::VectorXd>& q0, int steps);

}  // namespace manip::control
