#pragma once
// Acceleration-based manipulability tracking (paper, "Acceleration-based controller"): a PD reference
// on the manipulability (Eq:RefManipAcc) resolved through the manipulability Jacobian and its time
// derivative (Eq:ManipSecDeriv, Eq:InvManipAcc). Conventions of state.hpp.

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "manip/control/acceleration_stack.hpp"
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
/// Needs state.Jm_dot (and Jx_dot): providers are called with derivatives = true. The laws are solved by the
/// acceleration stack's solver (AccelerationLevels; as a stack of tasks: AccelerationStack with a
/// PositionTask above a ManipulabilityTask).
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
  // The metric at M on the ellipsoid's level (NullspaceLaw::TaskPriority): W U = vec(L^-1 mat(U) L^-T).
  class EllipsoidMetric final : public AccelerationLevels::Metric {
   public:
    explicit EllipsoidMetric(int dim);
    void weigh(int level, Eigen::Ref<Eigen::MatrixXd> jn, Eigen::Ref<Eigen::VectorXd> residual) override;
    Eigen::LLT<SymMatrix> llt;  // of M

   private:
    SymMatrix u_;
  };

  // Secondary: a_x, the position task's acceleration (Eq:ManipTrackSecTask's first term), into ax.
  void position_acceleration(const TrackingState& state, const Target& target,
                             Eigen::Ref<Eigen::VectorXd> ax);

  AccelerationSettings settings_;
  Dimensions dims_;
  // The solver of the acceleration stack (acceleration_stack.hpp): (Jx, a_x) then (Jm, a_M) with
  // Priority::Secondary, (Jm, a_M) alone with Priority::Main.
  AccelerationLevels levels_;
  EllipsoidMetric metric_;
  MandelVector reference_, term_, work_;
  Eigen::VectorXd tx_, tx2_;
};

}  // namespace manip::control
