#pragma once
// Acceleration-based manipulability tracking (paper, "Acceleration-based controller"): a PD reference
// on the manipulability (Eq:RefManipAcc) resolved through the manipulability Jacobian and its time
// derivative (Eq:ManipSecDeriv, Eq:InvManipAcc). Conventions of state.hpp.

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
  Damping damping;
};

/// a_M   = Jm^+ (K_p vec(Log_M(M_hat)) + K_d vec(Mdot_hat - Mdot) - Jm_dot qdot), vec(Mdot) = Jm qdot
///         (Eq:RefManipAcc into Eq:InvManipAcc);
/// qddot = a_M                                              (Priority::Main)
/// qddot = Jx^+ a_x + (I - Jx^+ Jx) (a_M - K_d,null qdot),   (Priority::Secondary, "in a similar way as
///   a_x = xddot_hat + K_dx (xdot_hat - Jx qdot)               Eq:ManipTrackSecTask")
///         + K_px (x_hat - x) - Jx_dot qdot.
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
  AccelerationSettings settings_;
  Dimensions dims_;
  PseudoInverse pinv_m_, pinv_x_;
  MandelVector reference_, term_, work_;
  Eigen::VectorXd a_, ax_, tx_, tx2_;
};

}  // namespace manip::control
