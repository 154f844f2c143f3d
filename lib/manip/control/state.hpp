#pragma once
// What a controller sees at one step, what it is asked to reach, and the common controller interface.
//
// Conventions (stated once for the control module):
// - The manipulability ellipsoid M is D x D SPD (D <= 6); its Mandel vector (Eq:MandelVector, GUIDE
//   section 4) has D~ = D(D+1)/2 entries. The manipulability Jacobian is the Mandel matricisation of the
//   paper's tensor: Jm is D~ x n with column k = mandel::vec(dM/dq_k), so vec(Mdot) = Jm qdot
//   (Eq:ManipJacobian). The paper's (J_(3)^+)^T is Jm^+ here.
// - The task is a vector x (e.g. a tip position, rows of the linear part) with Jacobian Jx (r x n):
//   xdot = Jx qdot. Task errors are x_hat - x (a subtraction), so x must be a vector-space quantity.
// - The tracking error of the ellipsoid is Log_M(M_hat) (GUIDE section 4).
// - Units: SI, radians, seconds.

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "manip/control/gain.hpp"
#include "manip/spd/types.hpp"

namespace manip::control {

/// Sizes of one tracking problem: n joints, D x D ellipsoids, r task rows (0: no position task).
struct Dimensions {
  int joints = 0;
  int dim = 0;
  int task_rows = 0;
  int mandel() const { return dim * (dim + 1) / 2; }  ///< D~
};

/// The robot's state at one step, filled by a StateProvider; buffers sized by the constructor.
struct TrackingState {
  /// Allocates every buffer for dims; throws InvalidInput unless 1 <= D <= 6, n >= 1, r >= 0.
  explicit TrackingState(const Dimensions& dims);

  Dimensions dims;
  Eigen::VectorXd q;       ///< joint positions, n
  Eigen::VectorXd qdot;    ///< joint velocities, n
  SymMatrix M;             ///< current ellipsoid, D x D
  Eigen::MatrixXd Jm;      ///< manipulability Jacobian, D~ x n (Eq:ManipJacobian, Mandel columns)
  Eigen::MatrixXd Jm_dot;  ///< its time derivative, D~ x n (acceleration controllers only)
  Eigen::VectorXd x;       ///< task position, r
  Eigen::MatrixXd Jx;      ///< task Jacobian, r x n
  Eigen::MatrixXd Jx_dot;  ///< its time derivative, r x n (acceleration controllers only)
};

/// Throws InvalidInput unless every buffer of s has the sizes of s.dims and finite entries (Jm_dot and
/// Jx_dot only when derivatives is true).
void require_consistent(const TrackingState& s, bool derivatives);
/// require_consistent, and M is SPD. Called by every controller on entry (those that start with
/// tracking_error, which validates M itself, call require_consistent).
void require_valid(const TrackingState& s, bool derivatives);

/// What to reach at one step. An empty member (size 0) is absent.
struct Target {
  SymMatrix M;                   ///< desired ellipsoid M_hat, D x D
  SymMatrix M_dot;               ///< desired ellipsoid velocity (acceleration control); empty = 0
  Eigen::VectorXd x;             ///< desired task position x_hat, r
  Eigen::VectorXd x_dot;         ///< desired task velocity; empty = 0
  Eigen::VectorXd x_ddot;        ///< desired task acceleration (acceleration control); empty = 0
  Eigen::VectorXd direction;     ///< unit direction, D (compatibility index only)
  const Gain* gain_M = nullptr;  ///< overrides the controller's K_M for this step (precision gain)
};

/// Throws InvalidInput unless target.M is a D x D SPD matrix.
void require_desired_ellipsoid(const Target& target, int dim);
/// Throws InvalidInput unless a command has n = joints entries.
void require_command(const Eigen::Ref<const Eigen::VectorXd>& command, int joints);

/// The tracking error Log_M(M_hat) (GUIDE section 4) of s.M and target.M. Throws InvalidInput if
/// target.M is not D x D, or naming the current or the desired ellipsoid if it is not SPD (spd::log's
/// checks, so that the step does not factorise either ellipsoid twice).
SymMatrix tracking_error(const TrackingState& s, const Target& target);

/// Fills a TrackingState from q (and qdot) for a robot, tip and manipulability type; the adapter from the
/// kinematics and manipulability workspaces. update() must allocate nothing.
class StateProvider {
 public:
  virtual ~StateProvider() = default;
  virtual Dimensions dimensions() const = 0;
  /// Computes q, qdot, M, Jm, x, Jx at (q, qdot), and Jm_dot, Jx_dot when derivatives is true.
  virtual void update(const Eigen::Ref<const Eigen::VectorXd>& q,
                      const Eigen::Ref<const Eigen::VectorXd>& qdot, bool derivatives,
                      TrackingState& state) = 0;
};

/// A tracking controller: a joint velocity (Order::Velocity) or joint acceleration (Order::Acceleration)
/// command from a state and a target. compute() allocates nothing and never returns non-finite values
/// (it throws ComputationError instead).
class Controller {
 public:
  enum class Order { Velocity, Acceleration };
  virtual ~Controller() = default;
  virtual Order order() const = 0;
  /// Writes the command (size n) for the state and target; throws InvalidInput on inconsistent sizes or a
  /// missing target member the controller needs.
  virtual void compute(const TrackingState& state, const Target& target,
                       Eigen::Ref<Eigen::VectorXd> command) = 0;
};

/// u <- L^-1 u L^-T for M = L L^T factorised in llt (D x D): the congruence under which the affine-invariant
/// norm at M becomes the Frobenius norm, |L^-1 u L^-T|_F = |u|_M (Eq:SPDdist). Allocates nothing.
void whiten(const Eigen::LLT<SymMatrix>& llt, SymMatrix& u);

/// ex = K_x (x_hat - x) + xdot_hat (xdot_hat optional): the task-space velocity command of the position
/// task (first term of Eq:ManipTrackSecTask); ex and scratch have r entries. Throws InvalidInput if
/// target.x is missing or not finite.
void position_command(const TrackingState& state, const Target& target, const Gain& gain,
                      Eigen::Ref<Eigen::VectorXd> ex, Eigen::Ref<Eigen::VectorXd> scratch);

/// Joint limits; an empty vector means no limit of that kind. Positions in rad (or m), speeds > 0.
struct JointLimits {
  Eigen::VectorXd lower, upper;  ///< position bounds, n each (or empty)
  Eigen::VectorXd velocity;      ///< maximal |qdot_i|, n (or empty)
};

/// Throws InvalidInput unless the limits have size n or 0, are not NaN, lower <= upper and velocity > 0.
void validate(const JointLimits& limits, int joints);

/// Makes a velocity step admissible, in place: first qdot is scaled uniformly (direction kept) so that
/// |qdot_i| <= velocity_i, then each qdot_i is clamped so that q_i + qdot_i dt stays in [lower_i,
/// upper_i] (a joint already outside is only allowed to move back). Returns true if qdot was changed.
bool enforce_limits(const JointLimits& limits, const Eigen::Ref<const Eigen::VectorXd>& q, double dt,
                    Eigen::Ref<Eigen::VectorXd> qdot);

}  // namespace manip::control
