#pragma once
// Velocity-based manipulability tracking (paper, "Tracking Manipulability Ellipsoids" and "Importance of
// geometry-awareness / Tracking"). Conventions of state.hpp; pseudo-inverses follow pseudo_inverse.hpp.

#include <Eigen/Core>

#include "manip/control/gain.hpp"
#include "manip/control/pseudo_inverse.hpp"
#include "manip/control/state.hpp"
#include "manip/spd/types.hpp"

namespace manip::control {

/// Which error and Jacobian drive the manipulability term.
enum class Formulation {
  Geometric,        ///< e = vec(Log_M(M_hat)), J = Jm (Eq:ManipTrackFirstTask, Eq:ManipTrackSecTask)
  Euclidean,        ///< e = vec(M_hat - M), J = Jm (Eq:EuclFormulation, Eq:EuclFormulationNullspace)
  Cholesky,         ///< e = vec(dL dL^T), dL = L_hat - L, J = Jm (Eq:CholEuclFormulation, ...Nullspace)
  CholeskyJacobian  ///< e = chol-vec(L_hat - L), J = Jchol, column k = chol-vec(dL/dq_k)
                    ///< (Eq:CholJacobianEuclFormulation, ...Nullspace)
};

/// Main: manipulability is the only task. Secondary: it acts in the nullspace of the position task.
enum class Priority { Main, Secondary };

struct TrackingSettings {
  Formulation formulation = Formulation::Geometric;
  Priority priority = Priority::Main;
  Gain gain_M = Gain::scalar(1.0);  ///< K_M, in the coordinates of the error e (D~)
  Gain gain_x = Gain::scalar(1.0);  ///< K_x (r), Priority::Secondary
  Damping damping;
  /// Joint-space objective qdot_N = diag(posture_gain) (posture - q), projected into the nullspace of the
  /// manipulability Jacobian (Eq:ManipTrackNullspace); Priority::Main only; empty = none.
  Eigen::VectorXd posture, posture_gain;
};

/// qdot = J^+ K_M e                                                   (Priority::Main)
///      + (I - J^+ J) qdot_N                                          (with a posture objective)
/// qdot = Jx^+ (K_x (x_hat - x) + xdot_hat) + (I - Jx^+ Jx) J^+ K_M e  (Priority::Secondary)
/// with e and J chosen by the Formulation.
class ManipulabilityTracking final : public Controller {
 public:
  /// Preallocates for dims; throws InvalidInput on inconsistent settings (posture sizes, Secondary
  /// without task rows, posture with Secondary).
  ManipulabilityTracking(const Dimensions& dims, TrackingSettings settings);

  Order order() const override { return Order::Velocity; }
  /// Joint velocity for the state and target (target.M required; target.x with Priority::Secondary).
  void compute(const TrackingState& state, const Target& target, Eigen::Ref<Eigen::VectorXd> qdot) override;

  const TrackingSettings& settings() const { return settings_; }
  const MandelVector& error() const { return error_; }      ///< e of the last compute
  const Eigen::MatrixXd& jacobian() const { return jac_; }  ///< J of the last compute (D~ x n)

 private:
  TrackingSettings settings_;
  Dimensions dims_;
  PseudoInverse pinv_m_, pinv_x_;
  Eigen::MatrixXd jac_;
  MandelVector error_, scaled_;
  Eigen::VectorXd v_, w_, ex_, tx_;
};

/// Scalar objectives optimised by gradient steps (baselines of "Comparisons with manipulability-based
/// optimization" and Eq:GradientFormulation).
enum class Objective {
  SteinDivergence,    ///< minimise g = S(M_hat, M) (Eq:SteinDiv); needs target.M
  Volume,             ///< maximise w = sqrt(det M) (Yoshikawa's manipulability volume)
  LogVolume,          ///< maximise log det M
  CompatibilityIndex  ///< maximise c = (u^T M^-1 u)^(-1/2), the centre-to-surface distance of the
                      ///< ellipsoid along u = target.direction (Chiu's compatibility index)
};

struct GradientSettings {
  Objective objective = Objective::SteinDivergence;
  Priority priority = Priority::Secondary;
  double alpha = 1.0;               ///< step gain alpha > 0
  Gain gain_x = Gain::scalar(1.0);  ///< K_x, Priority::Secondary
  Damping damping;
};

/// qdot = s alpha grad                                       (Priority::Main)
/// qdot = Jx^+ (K_x (x_hat - x) + xdot_hat) + (I - Jx^+ Jx) s alpha grad   (Priority::Secondary,
/// Eq:GradientFormulation), s = -1 for the Stein divergence (minimised), +1 otherwise; the gradient is
/// analytic: grad_k = <dObjective/dM, dM/dq_k>_F = (Jm^T vec(dObjective/dM))_k.
class GradientTracking final : public Controller {
 public:
  /// Preallocates for dims; throws InvalidInput on a bad alpha or Secondary without task rows.
  GradientTracking(const Dimensions& dims, GradientSettings settings);

  Order order() const override { return Order::Velocity; }
  /// Joint velocity for the state and target.
  void compute(const TrackingState& state, const Target& target, Eigen::Ref<Eigen::VectorXd> qdot) override;

  const GradientSettings& settings() const { return settings_; }
  double objective_value() const { return value_; }          ///< objective at the last compute
  const Eigen::VectorXd& gradient() const { return grad_; }  ///< its gradient w.r.t. q (n)

 private:
  GradientSettings settings_;
  Dimensions dims_;
  PseudoInverse pinv_x_;
  Eigen::VectorXd grad_, ex_, tx_;
  double value_ = 0.0;
};

}  // namespace manip::control
