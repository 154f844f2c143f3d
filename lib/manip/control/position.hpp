#pragma once
// Position-only tracking: the task-space term of Eq:ManipTrackSecTask without the manipulability term in
// its nullspace. It makes a robot a teacher following a Cartesian path, and it is the "no manipulability
// term" comparison of the nullspace controllers. Conventions of state.hpp; pseudo-inverse of
// pseudo_inverse.hpp.

#include <Eigen/Core>

#include "manip/control/gain.hpp"
#include "manip/control/pseudo_inverse.hpp"
#include "manip/control/state.hpp"

namespace manip::control {

struct PositionSettings {
  Gain gain_x = Gain::scalar(1.0);  ///< K_x (r)
  Damping damping;
};

/// qdot = Jx^+ (K_x (x_hat - x) + xdot_hat), the first term of Eq:ManipTrackSecTask (target.x required,
/// target.x_dot optional; target.M is ignored).
class PositionTracking final : public Controller {
 public:
  /// Preallocates for dims; throws InvalidInput without task rows (dims.task_rows == 0) or on a bad damping.
  PositionTracking(const Dimensions& dims, PositionSettings settings);

  Order order() const override { return Order::Velocity; }
  /// Joint velocity for the state and target; reads only state.x and state.Jx (the pseudo-inverse checks
  /// Jx); allocates nothing.
  void compute(const TrackingState& state, const Target& target, Eigen::Ref<Eigen::VectorXd> qdot) override;

  const PositionSettings& settings() const { return settings_; }
  /// K_x (x_hat - x) + xdot_hat of the last compute (r).
  const Eigen::VectorXd& task_velocity() const { return ex_; }

 private:
  PositionSettings settings_;
  Dimensions dims_;
  PseudoInverse pinv_;
  Eigen::VectorXd ex_, scratch_;
};

}  // namespace manip::control
