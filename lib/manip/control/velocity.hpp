#pragma once
// Velocity-based manipulability tracking (paper, "Tracking Manipulability Ellipsoids" and "Importance of
// geometry-awareness / Tracking"). Conventions of state.hpp; pseudo-inverses follow pseudo_inverse.hpp.

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "manip/control/gain.hpp"
#include "manip/control/manipulability_terms.hpp"
#include "manip/control/pseudo_inverse.hpp"
#include "manip/control/state.hpp"
#include "manip/spd/types.hpp"

namespace manip::control {

/// Main: manipulability is the only task. Secondary: it acts in the nullspace of the position task.
enum class Priority { Main, Secondary };

/// How a level below the first enters the nullspace N of the levels above it (N = I - Jx^+ Jx for the
/// position task of Priority::Secondary); v is the level's commanded task velocity (K_M e for the
/// manipulability term), J its Jacobian, qdot_above the joint velocity of the levels above. The three laws
/// differ in what they ask of the nullspace:
enum class NullspaceLaw {
  /// + N J^+ v, the paper's law (Eq:ManipTrackSecTask; Eq:ManipTrackNullspace with a posture, J = I): the
  /// minimum-norm velocity for v, then projected. Where J is poorly conditioned, J^+ amplifies v along
  /// directions that N removes again, so the joint speeds can be large.
  Projected,
  /// + N (J N)^+ (v - J qdot_above), task priority (Siciliano and Slotine 1991): the least squares of
  /// J qdot = v among the velocities that leave the levels above unchanged, net of what those levels
  /// already do to the task. The stack's law (stack.hpp, the task file's "task-priority"); the
  /// acceleration controller's TaskPriority is its acceleration form (acceleration.hpp).
  TaskPriority,
  /// + N (J N)^+ v: the pseudo-inverse of the projected Jacobian J N applied to the whole v, without
  /// TaskPriority's subtraction of J qdot_above (the velocity controller's `--nullspace-law
  /// task-priority`). J N has rank <= n - r; its pseudo-inverse treats the other singular values as
  /// structural zeros and damps by the rest. The same position task, smaller joint speeds than Projected,
  /// and J qdot is the part of v that the nullspace can produce on its own.
  ProjectedJacobian
};

/// The law's name: "projected", "task-priority" or "projected-jacobian".
const char* law_name(NullspaceLaw law);

/// Rank bound of J N, N the projector onto the (n - r)-dimensional nullspace of the position task:
/// min(D~, n, n - r).
int nullspace_rank(const Dimensions& dims);

struct TrackingSettings {
  Formulation formulation = Formulation::Geometric;
  Priority priority = Priority::Main;
  Gain gain_M = Gain::scalar(1.0);                   ///< K_M, in the coordinates of the error e (D~)
  Gain gain_x = Gain::scalar(1.0);                   ///< K_x (r), Priority::Secondary
  NullspaceLaw nullspace = NullspaceLaw::Projected;  ///< Priority::Secondary
  Damping damping;
  /// Joint-space objective qdot_N = diag(posture_gain) (posture - q), projected into the nullspace of the
  /// manipulability Jacobian (Eq:ManipTrackNullspace); Priority::Main only; empty = none.
  Eigen::VectorXd posture, posture_gain;
};

/// qdot = J^+ K_M e                                                   (Priority::Main)
///      + (I - J^+ J) qdot_N                                          (with a posture objective)
/// qdot = Jx^+ (K_x (x_hat - x) + xdot_hat) + N J^+ K_M e              (Priority::Secondary)
///                                       (or + N (J N)^+ K_M e, NullspaceLaw::ProjectedJacobian)
/// with e and J chosen by the Formulation and N = I - Jx^+ Jx.
class ManipulabilityTracking final : public Controller {
 public:
  /// Preallocates for dims; throws InvalidInput on inconsistent settings (posture sizes, Secondary
  /// without task rows, posture with Secondary, NullspaceLaw::TaskPriority, which is the stack's).
  ManipulabilityTracking(const Dimensions& dims, TrackingSettings settings);

  Order order() const override { return Order::Velocity; }
  /// Joint velocity for the state and target (target.M required; target.x with Priority::Secondary).
  void compute(const TrackingState& state, const Target& target, Eigen::Ref<Eigen::VectorXd> qdot) override;

  const TrackingSettings& settings() const { return settings_; }
  const MandelVector& error() const { return error_; }  ///< e of the last compute

 private:
  TrackingSettings settings_;
  Dimensions dims_;
  PseudoInverse pinv_m_, pinv_x_, pinv_jn_;
  Eigen::MatrixXd jac_, null_, jn_;  // Jchol; N and J N (NullspaceLaw::ProjectedJacobian)
  MandelVector error_, scaled_, scratch_;
  Eigen::VectorXd v_, w_, ex_, tx_;
  ManipulabilityTermsWorkspace terms_;
};

}  // namespace manip::control
