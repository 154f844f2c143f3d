#pragma once
// A tracking scenario as one typed description (what a task file says, formats/README.md "Task file"):
// the robot, the stack of tasks with their priorities, gains and references, the initial configurations,
// the limits and the simulation settings. validate() names the offending field; build_stack() makes the
// Stack of one case; simulate() runs one case. A C++ user builds the same description and gets the same
// runs as manip-track --task.

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "manip/control/stack.hpp"
#include "manip/control/stack_simulation.hpp"
#include "manip/control/tasks.hpp"
#include "manip/kinematics/robot.hpp"
#include "manip/manipulability/manipulability.hpp"

namespace manip::control {

/// How a task's gain is given: a scalar, a diagonal, a full SPD matrix, or per sample from the
/// reference's covariance (K = scale * precision, its diagonal or full, Eq:FullGainMat).
struct GainSpec {
  enum class Kind { Scalar, Diagonal, Full, Precision };
  Kind kind = Kind::Scalar;
  double scalar = 1.0;       ///< Scalar; the scale of Precision
  Eigen::VectorXd diagonal;  ///< Diagonal
  Eigen::MatrixXd full;      ///< Full
  bool precision_diagonal =
      true;  ///< Precision: keep the diagonal of the precision (the paper's experiments)
};

/// One task of the stack.
struct TaskSpec {
  enum class Kind { Position, Orientation, RelativePosition, Manipulability, Posture, Gradient };
  std::string name;  ///< unique, [A-Za-z0-9_.-]+ (it names the task's channels in the output)
  Kind kind = Kind::Position;
  int priority = 0;  ///< 0 is the highest; tasks of one priority form a level
  /// Links: Position/Orientation one link ("com" for the centre of mass, Position only);
  /// RelativePosition two (y = p_0 - p_1); Manipulability/Gradient the tips (empty with center_of_mass).
  std::vector<std::string> links;
  bool center_of_mass = false;  ///< Manipulability/Gradient: the CoM ellipsoid
  std::vector<int> rows;        ///< Position/RelativePosition: within 0..2; Manipulability: 0..5
  ManipulabilityType type = ManipulabilityType::Velocity;
  Eigen::MatrixXd grasp;    ///< Manipulability: the grasp matrix G (D x tips*rows), or empty
  Eigen::VectorXd weights;  ///< Manipulability: actuator limits (Eq:WeightedFK), n, or empty
  Formulation formulation = Formulation::Geometric;
  Objective objective = Objective::SteinDivergence;  ///< Gradient
  std::vector<std::string> joints;  ///< Posture: the joints held; other kinds: the joints the task may
                                    ///< move (its Jacobian's other columns are zero); empty = all
  GainSpec gain;
  double derivative_gain = 0.0;  ///< Posture: k_d >= 0 on the previous joint velocity
  /// The targets over time (stack_simulation.hpp): empty = hold the value at q0.
  TaskReference reference;
  std::string source;  ///< where the reference came from (file, run, channel), for messages
};

/// Everything one manip-track --task run needs.
struct Scenario {
  std::shared_ptr<const Robot> robot;
  std::vector<TaskSpec> tasks;
  NullspaceLaw law = NullspaceLaw::Projected;
  Damping damping = Damping::by_level();  ///< ByLevel: each level in its own scale (stack.hpp)
  bool model_limits = true;               ///< honour the model's position and velocity limits
  JointLimits limits;                     ///< extra limits (override the model's where given); empty = none
  std::vector<Eigen::VectorXd> q0;        ///< one case per initial configuration
  double dt = 0.01;                       ///< s
  int steps = 100;                        ///< control updates; N + 1 samples

  /// Throws InvalidInput naming the field ("tasks[2] 'grip': rows: ...") of the first violation: names,
  /// links, rows, grasp sizes, gains, reference sizes, q0 sizes and limits, dt > 0, steps >= 0.
  void validate() const;
  /// The limits the stack honours: `limits`, and the model's (if model_limits) for the kinds it leaves
  /// empty; unbounded entries are infinite.
  JointLimits effective_limits() const;
  /// A Stack of the tasks (validated first).
  std::unique_ptr<Stack> build_stack() const;
  /// Runs case `index` (its q0). Throws ComputationError naming the step.
  StackTrajectory simulate(std::size_t index) const;
};

}  // namespace manip::control
