#pragma once
// Acceleration-based manipulability tracking (paper, "Acceleration-based controller"): a PD reference
// on the manipulability (Eq:RefManipAcc) resolved through the manipulability Jacobian and its time
// derivative (Eq:ManipSecDeriv, Eq:InvManipAcc). Conventions of state.hpp.

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "manip/control/gain.hpp"
#include "manip/control/pseudo_inverse.hpp"
#include "manip/control/state.hpp"
#include "manip/control/velocity.hpp"
#include "manip/spd/types.hpp"

namespace manip::control {

struct AccelerationSettings {
  Priority priority = Priority::Main;
  Gain stiffness_M = Gain::scalar(1.0);  ///< K_p of Eq:RefManipAcc (D~)
  Gain damping_M = Gain::scalar(2.0);    ///< K_d of Eq:RefManipAcc (D~)
  Gain stiffness_x = Gain::scalar(1.0);  ///< position task stiffness (r), Priority::Secondary
  Gain damping_x = Gain::scalar(2.0);    ///< position task damping (r), Priority::Secondary
  /// K_d,null (1/s, >= 0), Priority::Secondary: a_M - K_d,null qdot is projected into the nullspace of the
  /// position task. a_M damps only the joint velocities that move M (through Jm); with K_d,null = 0 (the
  /// law as the paper writes it) the others, in the nullspace of the position task, are undamped and
  /// grow without bound.
  double nullspace_damping = 2.0;
  /// Priority::Secondary: how a_M enters the nullspace (see the class comment). Projected is the paper's
  /// law; TaskPriority is for cases where Jm is poorly conditioned, where Projected can diverge.
  NullspaceLaw nullspace = NullspaceLaw::Projected;
  Damping damping;
};

/// a_M   = Jm^+ (K_p vec(Log_M(M_hat)) + K_d vec(Mdot_hat - Mdot) - Jm_dot qdot), vec(Mdot) = Jm qdot
///         (Eq:RefManipAcc into Eq:InvManipAcc);
/// qddot = a_M                                              (Priority::Main)
/// qddot = Jx^+ a_x + (I - Jx^+ Jx) (a_M - K_d,null qdot),   (Priority::Secondary, "in a similar way as
///   a_x = xddot_hat + K_dx (xdot_hat - Jx qdot)               Eq:ManipTrackSecTask")
///         + K_px (x_hat - x) - Jx_dot qdot.
/// NullspaceLaw::TaskPriority replaces a_M by z, the damped least-squares solution (settings.damping, rank
/// bound n - r) of W Jm N z = W (vec(Mddot) - Jm_dot qdot - Jm Jx^+ a_x) with W U = vec(L^-1 mat(U) L^-T),
/// M = L L^T: the part of the reference that the nullspace can produce, measured in the affine-invariant
/// metric at M (|W vec(U)| = |U|_M, the metric of Eq:SPDdist and of Log_M). Why: a_M = Jm^+ (...) grows
/// as 1 / sigma_min(Jm), and through the Jm_dot qdot term quadratically in qdot, which the linear
/// K_d,null cannot hold (the joint speeds blow up in finite time where Jm is poorly conditioned); and
/// N a_M, the Euclidean least squares in Mandel coordinates then projected, need not decrease d(M, M_hat)
/// once M_hat is out of the nullspace's reach. z has no component the nullspace cannot produce, its
/// least squares is that of d's metric, and the damping bounds it where W Jm N is near singular.
/// Needs state.Jm_dot (and Jx_dot): providers are called with derivatives = true.
class AccelerationTracking final : public Controller {
 public:
  /// Preallocates for dims; throws InvalidInput if Secondary has no task rows or nullspace_damping is not
  /// finite and >= 0.
  AccelerationTracking(const Dimensions& dims, AccelerationSettings settings);

  Order order() const override { return Order::Acceleration; }
  /// Joint acceleration for the state and target (target.M; target.x with Priority::Secondary).
  void compute(const TrackingState& state, const Target& target, Eigen::Ref<Eigen::VectorXd> qddot) override;

  const AccelerationSettings& settings() const { return settings_; }
  /// vec(Mddot) reference of Eq:RefManipAcc at the last compute (D~).
  const MandelVector& reference_acceleration() const { return reference_; }

 private:
  // Secondary: a_x into ax_, the position task's acceleration (Eq:ManipTrackSecTask's first term).
  void position_acceleration(const TrackingState& state, const Target& target);
  // TaskPriority: z into a_ (class comment), pinv_x_ computed for Jx.
  void task_priority_acceleration(const TrackingState& state);

  AccelerationSettings settings_;
  Dimensions dims_;
  PseudoInverse pinv_m_, pinv_x_, pinv_jn_;
  MandelVector reference_, term_, work_;
  Eigen::VectorXd a_, a0_, ax_, tx_, tx2_;
  Eigen::MatrixXd null_, jn_;  // N, W Jm N (TaskPriority)
  Eigen::LLT<SymMatrix> llt_;  // of M (TaskPriority)
  SymMatrix u_;
};

}  // namespace manip::control
