#pragma once
// Kinematic simulation loop: q_{t+1} = q_t + qdot_t dt for velocity controllers, the semi-implicit
// double integrator qdot_{t+1} = qdot_t + qddot_t dt, q_{t+1} = q_t + qdot_{t+1} dt for acceleration
// controllers; joint limits enforced on every step (enforce_limits).

#include <Eigen/Core>
#include <vector>

#include "manip/control/gain.hpp"
#include "manip/control/state.hpp"
#include "manip/spd/types.hpp"

namespace manip::control {

/// A time-varying reference. Each channel holds one sample per control step (step t uses sample
/// min(t, size - 1), so a single sample is a constant target); an empty channel is absent.
struct Reference {
  std::vector<SymMatrix> M;                ///< desired ellipsoids M_hat_t
  std::vector<SymMatrix> M_dot;            ///< desired ellipsoid velocities (acceleration control)
  std::vector<Eigen::VectorXd> x;          ///< desired task positions x_hat_t
  std::vector<Eigen::VectorXd> x_dot;      ///< desired task velocities
  std::vector<Eigen::VectorXd> x_ddot;     ///< desired task accelerations
  std::vector<Eigen::VectorXd> direction;  ///< compatibility-index directions
  /// Per-sample K_M overriding the controller's (e.g. Gain::precision of the reference covariance,
  /// Eq:FullGainMat).
  std::vector<Gain> gain_M;
};

struct SimulationSettings {
  double dt = 0.01;  ///< s, > 0
  int steps = 100;   ///< number of control updates N >= 0; the trajectory has N + 1 samples
  JointLimits limits;
  /// With no x channel in the reference: hold the initial task position x(q0).
  bool hold_initial_position = false;
};

/// Samples 0..N (the initial state first). Sample t holds the state q_t, qdot_t (the velocity with which
/// q_t was reached; qdot0 for t = 0) and its diagnostics against the reference sample t.
struct Trajectory {
  Eigen::VectorXd t;               ///< times t * dt, N + 1
  Eigen::MatrixXd q, qdot;         ///< n x (N + 1)
  Eigen::MatrixXd x;               ///< r x (N + 1)
  std::vector<SymMatrix> M;        ///< N + 1 ellipsoids
  Eigen::VectorXd distance;        ///< d(M_t, M_hat_t) (Eq:SPDdist); empty without an M channel
  Eigen::VectorXd position_error;  ///< |x_hat_t - x_t|; empty without a position target
  Eigen::VectorXd joint_speed;     ///< |qdot_t|
  Eigen::VectorXd step_change;     ///< max_i |q_t,i - q_t-1,i| (0 for t = 0), the "sudden change"
  Eigen::Matrix<bool, Eigen::Dynamic, 1> limited;  ///< the limits changed the step into sample t
};

/// Runs `settings.steps` control updates from q0 (and qdot0, empty = 0). The provider's and controller's
/// dimensions must agree with the reference channels. Throws InvalidInput on inconsistent inputs and
/// ComputationError (naming the step) if a step fails; allocates only the output up front.
Trajectory simulate(StateProvider& provider, Controller& controller, const Reference& reference,
                    const Eigen::Ref<const Eigen::VectorXd>& q0, const SimulationSettings& settings,
                    const Eigen::Ref<const Eigen::VectorXd>& qdot0 = Eigen::VectorXd());

}  // namespace manip::control
