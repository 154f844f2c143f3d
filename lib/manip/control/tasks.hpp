#pragma once
// The tasks of the paper's controllers and experiments (conventions of task.hpp): positions of a tip or of
// the centre of mass (any linear rows), the orientation of a tip, the relative position of two tips, a
// manipulability ellipsoid (one tip, several tips with a grasp matrix, the centre of mass; every type and
// the Euclidean and Cholesky baselines), a posture, and the gradient baselines.

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "manip/control/manipulability_terms.hpp"
#include "manip/control/task.hpp"
#include "manip/manipulability/manipulability.hpp"

namespace manip::control {

/// A point of the robot: the origin of a body, or the centre of mass (body = kCenterOfMass).
inline constexpr int kCenterOfMass = -1;

/// Where a task's position rows are among the rows of a tip Jacobian another task offers
/// (StackState::share), found at the first step that offers them.
struct SharedRowMap {
  const std::vector<int>* offered = nullptr;  ///< the offered rows the map was made for
  bool covers = false;                        ///< whether they include every row of the task
  std::array<Eigen::Index, 3> from{};         ///< index among the offered rows of each task row
};

/// Position of a tip or of the centre of mass: y = rows of the world position (rows within {0,1,2}),
/// J = the same rows of the tip Jacobian or of J_com (Eq:JacobianBalancing's J_CoM,xy with rows {0,1}); a
/// tip's rows are taken from the state when a task measured before offers them (StackState::share).
class PositionTask final : public Task {
 public:
  /// Throws InvalidInput for rows outside 0..2 or repeated, ModelError for an unknown body or a robot
  /// without mass (centre of mass).
  PositionTask(std::string name, const Robot& robot, int body, std::vector<int> rows, Gain gain);
  void measure(StackState& state) override;
  void compare(const TaskTarget& target) override;
  TaskTarget hold() const override;
  TaskUnit unit() const override { return TaskUnit::Length; }
  /// Jdot qdot: the same rows of the tip's (or the centre of mass's) Jacobian time derivative.
  void measure_rates(StackState& state) override;

 private:
  int body_;
  std::vector<int> rows_;
  Jacobian jac_, jac_dot_;
  Eigen::MatrixXd djac_;
  SharedRowMap shared_map_;
};

/// Orientation of a tip: y = R (stored as the unit quaternion w, x, y, z), e = the rotation vector of
/// R_hat R^T (world axes), J = the angular rows of the tip Jacobian, so that e shrinks as exp(-K t).
class OrientationTask final : public Task {
 public:
  OrientationTask(std::string name, const Robot& robot, int body, Gain gain);
  void measure(StackState& state) override;
  void compare(const TaskTarget& target) override;
  TaskTarget hold() const override;
  TaskUnit unit() const override { return TaskUnit::Angle; }
  /// J qdot is the angular velocity omega, Jdot qdot the angular rows of the tip's Jacobian derivative.
  void measure_rates(StackState& state) override;

 private:
  int body_;
  Jacobian jac_, jac_dot_;
  Eigen::MatrixXd djac_;
  Eigen::Matrix3d rotation_ = Eigen::Matrix3d::Identity();  // R, after measure
};

/// Relative position of two tips: y = rows of p_a - p_b (world axes), J = J_a - J_b (the leader-follower
/// and bimanual tasks: a follower keeps its position relative to a leader).
class RelativePositionTask final : public Task {
 public:
  RelativePositionTask(std::string name, const Robot& robot, int body_a, int body_b, std::vector<int> rows,
                       Gain gain);
  void measure(StackState& state) override;
  void compare(const TaskTarget& target) override;
  TaskTarget hold() const override;
  TaskUnit unit() const override { return TaskUnit::Length; }
  /// Jdot qdot = (Jdot_a - Jdot_b) qdot in the task's rows.
  void measure_rates(StackState& state) override;

 private:
  int body_a_, body_b_;
  std::vector<int> rows_;
  Jacobian jac_a_, jac_b_, jac_dot_a_, jac_dot_b_;
  Eigen::MatrixXd djac_;
};

/// Manipulability ellipsoid of a ManipulabilitySpec (a tip, several tips with a grasp matrix,
/// Eq:MultipleArmsVelocityMapping, or the centre of mass; velocity, force or dynamic; actuator-weighted):
/// y = vec(M), J = J_m (Eq:ManipJacobian), e by the formulation (velocity.hpp): vec(Log_M(M_hat))
/// (Eq:ManipTrackFirstTask), vec(M_hat - M), the Cholesky baselines.
class ManipulabilityTask final : public Task {
 public:
  /// What ManipulabilityWorkspace's constructor throws for the spec.
  ManipulabilityTask(std::string name, const Robot& robot, ManipulabilitySpec spec, Formulation formulation,
                     Gain gain);
  /// Offers its tip's Jacobian rows (J_t of a one-tip spec) to the state (StackState::share).
  void measure(StackState& state) override;
  bool shares_jacobian() const override { return tip_ >= 0; }
  void compare(const TaskTarget& target) override;
  TaskTarget hold() const override;
  TaskUnit unit() const override { return TaskUnit::Ellipsoid; }
  /// The affine-invariant distance d(M, M_hat) (Eq:SPDdist) of the last compute, whatever the formulation
  /// (computed on demand: the control step does not need it).
  double error_norm() const override;
  /// M, Jm, vec(Mdot) = Jm qdot and Jm_dot qdot (Eq:ManipSecDeriv) from one evaluation of the workspace's
  /// time derivative (Appendix D); InvalidInput for Formulation::CholeskyJacobian (its Jacobian is not Jm).
  void measure_rates(StackState& state) override;
  /// The affine-invariant metric at M (Task::weigh): columns U -> vec(L^-1 mat(U) L^-T), M = L L^T.
  void weigh(Eigen::Ref<Eigen::MatrixXd> rows) override;

  const SymMatrix& manipulability() const { return workspace_.manipulability(); }  ///< M, after compute
  int dim() const { return workspace_.dim(); }
  Formulation formulation() const { return formulation_; }

 private:
  ManipulabilityWorkspace workspace_;
  int tip_;  // the body of a one-tip spec without a grasp matrix (its J_t is shared), else -1
  Formulation formulation_;
  SymMatrix desired_;  // M_hat of the last compute
  ManipulabilityTermsWorkspace terms_;
  MandelVector error_mandel_;
  Eigen::LLT<SymMatrix> llt_;  // of M (weigh)
  SymMatrix u_;
};

/// Posture of some joints: y = q_S (S the selected joints, in order), e = q_hat_S - q_S, J = the rows S of
/// the identity; in the nullspace of a manipulability task this is Eq:ManipTrackNullspace's
/// qdot_N = K_q (q_hat - q). With a derivative gain k_d >= 0 the command is K e - k_d qdot_previous,S (the
/// authors' example code damps with the previous step's joint velocity).
class PostureTask final : public Task {
 public:
  /// Throws InvalidInput for a joint index out of range or repeated, or k_d < 0 or not finite.
  PostureTask(std::string name, int joints, std::vector<int> selected, Gain gain,
              double derivative_gain = 0.0);
  void measure(StackState& state) override;
  void compare(const TaskTarget& target) override;
  TaskTarget hold() const override;
  TaskUnit unit() const override { return TaskUnit::Joint; }
  void command(const StackState& state, const TaskTarget& target,
               Eigen::Ref<Eigen::VectorXd> command) const override;
  /// J qdot = qdot_S, Jdot qdot = 0 (k_d, the velocity level's, does not enter).
  void measure_rates(StackState& state) override;

 private:
  std::vector<int> selected_;
  double derivative_gain_;
};

/// Gradient baselines ("Comparisons with manipulability-based optimization", Eq:GradientFormulation): a
/// joint-space task with J = I and e = s grad f(q) (s = -1 for the Stein divergence, minimised; +1 for the
/// volume, log-volume and compatibility index, maximised), its gain the step alpha; value() holds f(q).
class GradientTask final : public Task {
 public:
  /// Throws what ManipulabilityWorkspace's constructor throws for the spec.
  GradientTask(std::string name, const Robot& robot, ManipulabilitySpec spec, Objective objective,
               double alpha);
  /// Offers its tip's Jacobian rows as ManipulabilityTask::measure does.
  void measure(StackState& state) override;
  bool shares_jacobian() const override { return tip_ >= 0; }
  void compare(const TaskTarget& target) override;
  TaskTarget hold() const override;
  TaskUnit unit() const override { return TaskUnit::Joint; }
  double error_norm() const override { return value_(0); }                         ///< the objective f(q)
  const SymMatrix& manipulability() const { return workspace_.manipulability(); }  ///< M, after measure

 private:
  ManipulabilityWorkspace workspace_;
  int tip_;  // as ManipulabilityTask's
  Objective objective_;
  ManipulabilityTermsWorkspace terms_;
  MandelVector dobj_;
};

}  // namespace manip::control
