#pragma once
// The one-tip tracking scenario of manip-track's and manip-compare's flags as one typed description:
// robot, ellipsoid spec, controller choice and its settings, the initial configurations and the target
// profiles, limits and simulation settings. validate() holds every rule about which values go together
// (dimensions, incompatible combinations, ranges) and names the offending field; resolve() turns the
// description into a TrackBatch, the product of cases (every initial configuration with every target, or
// pairwise), which simulates its cases over threads. A C++ user fills the same description and gets the
// same runs as the flags.
//
// Messages name the fields by the names of this struct's members ("gain_M and gain_M_diagonal: give one
// of them"); a caller with other names for them (a tool's flags) passes a FieldNames that maps a field to
// its own name ("gain_M" -> "--gain-M"). The fields and their names:
//   robot, tip, type, task_rows, weights, q0, q0_sampling, q0_seed, path, reference, target_M, target_q,
//   direction, hold_position, pair, controller, priority, order, gain_M, gain_M_diagonal, gain_M_precision,
//   nullspace_law, nullspace_damping, posture, posture_gain, q_min, q_max, qdot_max, model_limits, dt,
//   steps; and one group, "q0 or q0_sampling" (where the initial configurations come from).

#include <Eigen/Core>
#include <cstddef>
#include <exception>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "manip/control/acceleration_stack_tracking.hpp"
#include "manip/control/gain.hpp"
#include "manip/control/posture_sampling.hpp"
#include "manip/control/pseudo_inverse.hpp"
#include "manip/control/simulation.hpp"
#include "manip/control/stack_tracking.hpp"
#include "manip/control/state.hpp"
#include "manip/control/velocity.hpp"
#include "manip/kinematics/robot.hpp"
#include "manip/manipulability/manipulability.hpp"

namespace manip::control {

/// Which law produces the joint command.
enum class TrackController {
  Geometric,
  Euclidean,
  Cholesky,
  CholeskyJacobian,
  Stein,
  Volume,
  LogVolume,
  Compatibility,
  Position
};

/// Every controller with its name ("geometric", "euclidean", "cholesky", "cholesky-jacobian", "stein",
/// "volume", "log-volume", "compatibility", "position"), in this order.
const std::vector<std::pair<std::string, TrackController>>& track_controllers();
/// The name of `kind` in track_controllers().
const std::string& controller_name(TrackController kind);

/// How --gain-M-precision scales K_M by the reference's covariance (Eq:FullGainMat).
enum class PrecisionGain { None, Diagonal, Full };

/// One target profile: a sampled Cartesian path (x only) or one run of a reference file (x and/or M, and
/// M_cov for precision gains). Sample k is the target of control step k.
struct TrackTarget {
  enum class Kind { Path, Reference };
  Kind kind = Kind::Reference;
  std::string label;  ///< where it came from, for messages: "path.csv" or "ref.h5: /runs/0002"
  Eigen::VectorXd t;  ///< sample times (s), increasing; the feed-forward velocity of x is its difference
  std::vector<Eigen::VectorXd> x;                  ///< positions (m), one per sample, or empty
  std::vector<SymMatrix> M;                        ///< ellipsoids, one per sample, or empty
  std::optional<std::vector<MandelMatrix>> M_cov;  ///< covariances of M (Mandel), if the file has them
  double dt = 0.01;                                ///< s: the time step of t (0.01 for one sample)
};

/// A field -> name map for messages (fields not in it keep their own name).
using FieldNames = std::map<std::string, std::string>;

/// The description a tool's flags fill. Empty vectors and unset optionals are "not given".
struct TrackScenario {
  std::shared_ptr<const Robot> robot;
  std::string robot_name;  ///< as given (a file or a planar spec), for messages
  std::string tip;         ///< a link of robot
  ManipulabilityType type = ManipulabilityType::Velocity;
  Eigen::VectorXd task_rows = Eigen::Vector2d(0, 1);  ///< rows of the tip Jacobian, integers in 0..5
  Eigen::VectorXd weights;  ///< actuator limits W = diag(w) (Eq:WeightedFK), n positive, or empty

  std::vector<Eigen::VectorXd> q0;             ///< initial configurations, n each
  std::optional<PostureSampling> q0_sampling;  ///< more of them, sampled after q0 (posture search)
  std::string q0_sampling_label;               ///< the sampling as given ("grid:200"), for messages
  bool q0_seed = false;                        ///< a seed was given (it needs q0_sampling)

  std::vector<TrackTarget> targets;       ///< paths or reference runs, not both; empty: one fixed target
  bool reference = false;                 ///< a reference file was given (gain_M_precision needs one)
  std::vector<Eigen::VectorXd> target_M;  ///< fixed desired ellipsoid, its rows (D x D SPD), or empty
  Eigen::VectorXd target_q;               ///< fixed desired ellipsoid: the one of this configuration
  Eigen::VectorXd direction;              ///< compatibility-index direction, D entries, or empty
  bool hold_position = false;             ///< position target: hold x(q0)
  bool pair = false;  ///< pair the k-th q0 with the k-th target (default: all with all, q0 outer)

  std::optional<TrackController> controller;  ///< empty: geometric with a target ellipsoid, else position
  Priority priority = Priority::Main;
  bool acceleration = false;        ///< joint-acceleration control (geometric only)
  std::optional<double> gain_M;     ///< K_M, the scale of the precision gain, or alpha (empty: 1)
  Eigen::VectorXd gain_M_diagonal;  ///< diagonal K_M, D(D+1)/2 entries (Mandel), or empty
  PrecisionGain gain_M_precision = PrecisionGain::None;
  double gain_x = 1.0, gain_Md = 2.0, gain_xd = 2.0;
  /// Priority nullspace: how the manipulability term enters the position task's nullspace. Velocity order:
  /// any law (ProjectedJacobian is manip-track's `--nullspace-law task-priority`); acceleration order:
  /// Projected or TaskPriority (the acceleration stack's laws).
  NullspaceLaw nullspace_law = NullspaceLaw::Projected;
  double nullspace_damping = 2.0;  ///< 1/s, >= 0
  /// ByLevel: the velocity stacks' levels (a position task, a manipulability task) each have one unit, so
  /// Relative; the acceleration stack: Adaptive (under Relative its ellipsoid level stalls where J_m is
  /// anisotropic, README "Task stacks"). With damping_lambda or damping_threshold and no other rule named:
  /// Adaptive (the default before ByLevel).
  Damping::Rule damping = Damping::Rule::ByLevel;
  std::optional<double> damping_lambda, damping_threshold;  ///< empty: the rule's defaults
  Eigen::VectorXd posture;                                  ///< nullspace posture, n entries, or empty
  Eigen::VectorXd posture_gain;                             ///< 1 or n entries, or empty (1)

  JointLimits limits;        ///< given limits, n entries per kind given (override the model's)
  bool model_limits = true;  ///< the model's limits for the kinds not given
  std::optional<double> dt;  ///< empty: the target's time step (0.01 without one)
  std::optional<int> steps;  ///< empty: the target's length - 1 (100 without one)

  /// Throws InvalidInput naming the field (by `names`) of the first rule broken.
  void validate(const FieldNames& names = {}) const;
};

/// One simulated case: an initial configuration and a target (with its own steps and time origin).
struct TrackCase {
  Eigen::VectorXd q0;
  Reference reference;
  SimulationSettings simulation;
  double t0 = 0.0;
  std::size_t q0_index = 0;      ///< into TrackBatch::q0
  std::size_t target_index = 0;  ///< into TrackScenario::targets (0 with the one fixed target)
};

/// One simulated case and the wall-clock seconds of each of its control steps (N + 1 entries: entry t is
/// the state update and controller command of the step into sample t; 0 for t = 0). The times are the
/// only part of a result that depends on the machine and the thread count.
struct TrackResult {
  Trajectory trajectory;
  Eigen::VectorXd step_time;
};

/// A resolved scenario: an immutable robot and spec shared by all cases, the controller settings with
/// their defaults applied, and the cases in input order.
struct TrackBatch {
  std::shared_ptr<const Robot> robot;
  ManipulabilitySpec spec;
  Dimensions dims;
  TrackController controller = TrackController::Geometric;
  Priority priority = Priority::Main;
  bool acceleration = false;
  Gain gain_M = Gain::scalar(1.0);  ///< K_M for the manipulability controllers
  double alpha = 1.0;               ///< step gain of the gradient baselines
  Gain gain_x = Gain::scalar(1.0), gain_Md = Gain::scalar(2.0), gain_xd = Gain::scalar(2.0);
  NullspaceLaw nullspace_law = NullspaceLaw::Projected;
  double nullspace_damping = 2.0;
  Damping damping;                        ///< with its defaults applied
  Eigen::VectorXd posture, posture_gain;  ///< posture_gain n entries with a posture
  JointLimits limits;                     ///< the limits honoured (given, else the model's)
  std::vector<Eigen::VectorXd> q0;        ///< all initial configurations (sampled ones included)
  std::vector<TrackCase> cases;           ///< in input order
  std::size_t first_case = 0;             ///< index of cases.front() in the whole batch (non-zero in a shard)

  /// Keeps the cases [begin, end) (indices relative to the current first case).
  void keep(std::size_t begin, std::size_t end);
  /// The results are held in memory: throws InvalidInput if they would take more than `max_bytes`.
  void require_fits(double max_bytes = 4e9, const FieldNames& names = {}) const;
  /// The velocity-order controller as a task stack (one per case: stacks hold workspaces), levels by
  /// priority: position: the position task x; priority main: the manipulability task M (its formulation)
  /// or the gradient task f (J = I, gain alpha), then with a posture the posture task over the joints of
  /// a positive posture gain (Eq:ManipTrackNullspace); priority nullspace: x, then M or f by
  /// nullspace_law (Eq:ManipTrackSecTask for Projected). Every level is damped by `damping`, the
  /// joint-space levels (J = I) not at all, as the controllers of velocity.hpp. Throws InvalidInput with
  /// acceleration.
  std::unique_ptr<StackTracking> make_stack() const;
  /// The acceleration-order controller as an acceleration stack (one per case), levels by priority:
  /// priority main: the geometric manipulability task M (K_p gain_M, K_d gain_Md); priority nullspace: the
  /// position task x (K_p gain_x, K_d gain_xd), then M by nullspace_law with nullspace_damping
  /// (AccelerationTracking's laws, acceleration.hpp); every level damped by `damping`. Throws InvalidInput
  /// without acceleration.
  std::unique_ptr<AccelerationStackTracking> make_acceleration_controller() const;
  /// Simulates case i (of cases). Throws ComputationError naming the step.
  TrackResult simulate(std::size_t i) const;
  /// Simulates every case on `threads` threads (0: all cores); results in case order, trajectories
  /// independent of the thread count. The first failing case (in case order) is rethrown, its message
  /// prefixed "run <first_case + i>: ". `done`, if given, is called (from any thread) after each case.
  std::vector<TrackResult> simulate_all(int threads, const std::function<void()>& done = {}) const;
};

/// Validates the scenario (names as in validate) and builds its batch.
TrackBatch resolve(const TrackScenario& scenario, const FieldNames& names = {});

/// Rethrows the first error of a batch (in case order), its message prefixed "run <first + i>: " (the
/// error's class kept: InvalidInput, ModelError or ComputationError).
void rethrow_first(const std::vector<std::exception_ptr>& errors, std::size_t first = 0);

}  // namespace manip::control
