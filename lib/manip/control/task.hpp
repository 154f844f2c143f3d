#pragma once
// Tasks of a stack (GUIDE section 3, as in mink and pink): each task answers two questions at a
// configuration, its error and its Jacobian, and carries a gain. A Stack (stack.hpp) composes tasks by
// priority. Conventions:
// - A task has m rows. Its value y(q) is the controlled quantity (a tip position, vec(M), q itself);
//   its Jacobian J (m x n) maps joint velocities to the task velocity, ydot = J qdot.
// - Its error e (m) points from the current value to the desired one in the paper's terms: x_hat - x
//   (positions), the rotation vector of R_hat R^T (orientation), vec(Log_M(M_hat)) (Eq:ManipTrackFirstTask),
//   q_hat - q (posture).
// - The commanded task velocity is v = K e + ydot_hat (the feed-forward, 0 unless the target gives one),
//   K the task's gain or the sample's override (a precision gain, Eq:FullGainMat).
// - Rows of positions are world-aligned and linear-first as everywhere (kinematics.hpp).

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "manip/control/gain.hpp"
#include "manip/kinematics/kinematics.hpp"
#include "manip/kinematics/robot.hpp"
#include "manip/spd/types.hpp"

namespace manip::control {

/// What a task is asked to reach at one step. An empty member (size 0) is absent.
struct TaskTarget {
  /// Desired value: positions (m rows), an orientation as a unit quaternion (w, x, y, z), q_hat (posture).
  Eigen::VectorXd value;
  Eigen::VectorXd velocity;    ///< feed-forward ydot_hat (m rows); empty = 0
  SymMatrix M;                 ///< desired ellipsoid M_hat (manipulability tasks)
  Eigen::VectorXd direction;   ///< unit direction of the compatibility index (gradient task)
  const Gain* gain = nullptr;  ///< overrides the task's gain for this step (precision gain)
};

/// The robot's configuration at one step, shared by the tasks of a stack: q, the joint velocity of the
/// previous step and the forward kinematics at q.
struct StackState {
  /// Buffers for `robot` (which must outlive the state).
  explicit StackState(const Robot& robot);
  /// q, qdot_previous and the forward kinematics at q; throws InvalidInput on a wrong size or NaN.
  void update(const Eigen::Ref<const Eigen::VectorXd>& q,
              const Eigen::Ref<const Eigen::VectorXd>& qdot_previous);

  /// Rows of a tip's Jacobian that a task computed at q (a manipulability task's J_t, the spec's rows of
  /// the tip Jacobian), which a task on the same tip takes instead of computing them again.
  struct TipRows {
    int body = -1;
    const std::vector<int>* rows = nullptr;     ///< indices into the 6 twist rows
    const Eigen::MatrixXd* jacobian = nullptr;  ///< rows->size() x n
  };
  /// Offers `jacobian`, the rows `rows` of body's tip Jacobian at this q, to the tasks measured after
  /// (both must outlive the step); ignored unless `sharing` (a Stack's own state, whose tasks live as long
  /// as it does) or when four are offered already. Allocates nothing.
  void share(int body, const std::vector<int>& rows, const Eigen::MatrixXd& jacobian);
  /// The rows of body's tip Jacobian offered since update(), or nullptr.
  const TipRows* shared(int body) const;

  const Robot* robot;
  Eigen::VectorXd q;              ///< n
  Eigen::VectorXd qdot_previous;  ///< n, the command of the previous step (0 at the first)
  Data data;                      ///< forward kinematics at q
  bool sharing = false;           ///< whether share() keeps what it is offered (see there)

 private:
  std::array<TipRows, 4> shared_{};
  int num_shared_ = 0;
};

/// The unit of a task's rows: a level whose tasks share one is damped in its own scale (Damping::ByLevel).
enum class TaskUnit { Length, Angle, Ellipsoid, Joint };

/// One task: error, Jacobian and gain at a state (see the file comment). measure() and compare() allocate
/// nothing.
class Task {
 public:
  virtual ~Task() = default;

  const std::string& name() const { return name_; }
  int rows() const { return static_cast<int>(error_.size()); }       ///< m
  int joints() const { return static_cast<int>(jacobian_.cols()); }  ///< n

  /// Value and Jacobian at the state (tasks may add to its kinematic buffers, e.g. the centre of mass);
  /// throws ComputationError when the task is undefined at q (a singular ellipsoid).
  virtual void measure(StackState& state) = 0;
  /// Whether measure() offers rows of a tip Jacobian to the state (StackState::share): a Stack measures
  /// such tasks first.
  virtual bool shares_jacobian() const { return false; }
  /// The error of the measured value against the target; throws InvalidInput on a target of the wrong
  /// shape (naming the task).
  virtual void compare(const TaskTarget& target) = 0;
  /// measure, then compare.
  void compute(StackState& state, const TaskTarget& target) {
    measure(state);
    compare(target);
  }
  /// The target that holds the task's measured value (value, M), after measure().
  virtual TaskTarget hold() const = 0;
  /// The unit of its rows (m for positions, rad for orientations, the ellipsoid's for vec(M), the joints'
  /// for postures and gradients).
  virtual TaskUnit unit() const = 0;

  const Eigen::VectorXd& value() const { return value_; }        ///< y(q), after compute
  const Eigen::VectorXd& error() const { return error_; }        ///< e, after compute
  const Eigen::MatrixXd& jacobian() const { return jacobian_; }  ///< J (m x n), after compute
  const Gain& gain() const { return gain_; }
  /// Scalar summary of the error for diagnostics: |e| (the affine-invariant distance for the geometric
  /// manipulability error, Eq:SPDdist).
  virtual double error_norm() const { return error_.norm(); }

  /// v = K e + ydot_hat into `command` (m), K the target's gain if it has one, else the task's.
  virtual void command(const StackState& state, const TaskTarget& target,
                       Eigen::Ref<Eigen::VectorXd> command) const;

  /// The acceleration level (acceleration_stack.hpp): measure(), and the measured task velocity J qdot and
  /// the drift Jdot qdot (m each) at q along qdot = state.qdot_previous, the joint velocity of the state
  /// (yddot = J qddot + Jdot qdot, Eq:ManipSecDeriv for vec(M)), value and J from the same computation
  /// where it gives them. The default throws InvalidInput: a task that does not know its Jacobian's time
  /// derivative has no acceleration level. Allocates nothing.
  virtual void measure_rates(StackState& state);
  const Eigen::VectorXd& task_velocity() const { return velocity_; }  ///< J qdot, after measure_rates
  const Eigen::VectorXd& drift() const { return drift_; }             ///< Jdot qdot, after measure_rates
  /// W applied in place to the columns of `rows` (m rows each, after measure()): the metric in which a
  /// task-priority level solves its least squares W J N z = W r. The default is the identity (Euclidean);
  /// a manipulability task's is that of Eq:SPDdist at M (W vec(U) = vec(L^-1 U L^-T), M = L L^T, so
  /// |W vec(U)| = |U|_M). Allocates nothing.
  virtual void weigh(Eigen::Ref<Eigen::MatrixXd> rows);

 protected:
  /// Buffers for m rows, n joints, the value's size and a gain; throws InvalidInput on an empty name or a
  /// diagonal or full gain whose size is not m.
  Task(std::string name, int rows, int joints, int value_size, Gain gain);

  Eigen::VectorXd value_, error_;
  Eigen::MatrixXd jacobian_;
  Eigen::VectorXd velocity_, drift_;  // J qdot, Jdot qdot (measure_rates)

 private:
  std::string name_;
  Gain gain_;
};

}  // namespace manip::control
