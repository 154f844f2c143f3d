#pragma once
// The tracking task shared by manip-track and manip-compare: its options (flags, or keys of a JSON task
// file given with --config: key = long flag name without "--", flags override the file) and their parsing
// into lib's typed description (control::TrackScenario, lib/manip/control/track_scenario.hpp), whose
// validate() holds the rules of which values go together and whose batch simulates the cases.

#include <CLI/CLI.hpp>
#include <Eigen/Core>
#include <cstdint>
#include <exception>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "common/tool.hpp"
#include "manip/control/pseudo_inverse.hpp"
#include "manip/control/simulation.hpp"
#include "manip/control/state.hpp"
#include "manip/control/track_scenario.hpp"
#include "manip/control/velocity.hpp"
#include "manip/formats/shard.hpp"
#include "manip/formats/trajectory_file.hpp"
#include "manip/kinematics/robot.hpp"
#include "manip/manipulability/manipulability.hpp"

namespace manip::tool {

/// Every option of a tracking task as given (strings, parsed by resolve()). Empty = not given.
struct TrackOptions {
  std::string config, robot, tip, manipulability = "velocity", task_rows;
  std::vector<std::string> q0;
  std::string q0_file;
  std::string q0_sample;                 ///< "uniform:N", "grid:K" or "around:N:SPREAD" (posture search)
  std::optional<std::uint64_t> q0_seed;  ///< seed of --q0-sample (default 0)
  std::string reference;
  std::vector<int> reference_run;
  std::vector<std::string> path;
  std::string target_M, target_q, direction;
  bool hold_position = false, pair = false, no_model_limits = false;
  std::string controller, priority = "main", order = "velocity";
  std::optional<double> gain_M;  ///< 1 when not given
  double gain_x = 1.0, gain_Md = 2.0, gain_xd = 2.0;
  std::string nullspace_law = "projected";
  double nullspace_damping = 2.0;
  std::string gain_M_diag, gain_M_precision;
  std::optional<double> dt;  ///< not given: the reference's time step
  std::optional<int> steps;  ///< not given: the reference's length - 1
  std::string damping = "by-level";
  std::optional<double> damping_lambda, damping_threshold;  ///< not given: the rule's defaults
  std::string q_min, q_max, qdot_max, posture, posture_gain;
  std::string actuator_limits;  ///< weights of the ellipsoid (Eq:WeightedFK); empty = unweighted
  int threads = 0;
  double max_joint_speed = 100.0;  ///< rad/s (or m/s): a run above it is reported (issue 18.6)
  double max_step_change = 0.5;    ///< rad (or m) in one step: likewise
  bool strict = false;             ///< fail (exit 1, no output) instead of warning
  std::string shard;               ///< "K/N": keep shard K of N of the cases (formats/shard.hpp)
};

/// Registers the options of TrackOptions (and --config) on app, with units and defaults in the help.
void add_track_options(CLI::App& app, TrackOptions& options);

/// Applies the JSON task file `path` to app's options that were not given on the command line, except the
/// keys in `ignored` (options the calling tool sets itself, e.g. manip-compare's "controller"). Values:
/// a string, number or boolean is one value; an array of numbers is one comma-separated list ("q0":
/// [0.1, 0.2]); an array of strings or of arrays gives one value per element (a repeatable option:
/// "q0": [[0.1, 0.2], [0.3, 0.4]], "path": ["a.csv", "b.csv"]). Throws FileError / InvalidInput naming
/// the file and key.
void apply_config(CLI::App& app, const std::string& path, const std::set<std::string>& ignored = {});

/// The values of --controller, in the order of its help (control::track_controllers()).
const std::vector<std::string>& controller_names();

/// A resolved tracking task: the batch of lib (control::TrackBatch: robot, spec, controller settings,
/// cases) and what the tool records about it.
struct TrackProblem {
  control::TrackBatch batch;
  std::string robot_name;  ///< --robot as given
  std::vector<std::string> joint_names;
  std::vector<nlohmann::ordered_json> settings;  ///< per case: its fully resolved options (a valid --config)
  std::optional<formats::ShardInfo> shard;       ///< set by --shard: the cases are that block of the batch
};

/// The flag of each field of control::TrackScenario, for lib's messages ("gain_M" -> "--gain-M").
const control::FieldNames& flag_names();

/// Parses the options and reads their files into a control::TrackScenario (registering input files on
/// ctx) and resolves it by lib, whose rules name the options. With options.shard, keeps that shard's
/// cases (keep_cases) and records it, the batch digest taken over the resolved settings of all cases.
/// Throws InvalidInput / FileError / ModelError naming the option, file, field and index.
TrackProblem resolve(const TrackOptions& options, ToolContext& ctx);

/// The resolved settings of every case of `problem`, as one JSON text (what identifies a batch).
std::string settings_text(const TrackProblem& problem);

/// Keeps the cases `range` of problem's cases (indices relative to the current first case).
void keep_cases(TrackProblem& problem, formats::CaseRange range);

using TrackResult = control::TrackResult;

/// Simulates every case (control::TrackBatch::simulate_all) on `threads` threads (0: all cores). With a
/// context, shows the runs done as progress (on a terminal only).
std::vector<TrackResult> simulate_all(const TrackProblem& problem, int threads,
                                      const ToolContext* ctx = nullptr);

/// The trajectory file of the results: one run per case (t, q, x, M, diagnostics distance,
/// position_error, joint_speed, step_change, limited, step_time), file metadata from the problem, each
/// run's command the resolved command line reproducing it alone (output `output`).
formats::Trajectory to_trajectory(const TrackProblem& problem, const std::vector<TrackResult>& results,
                                  const std::string& command, const std::string& output);

/// Registers --max-joint-speed, --max-step-change and --strict (the divergence bounds) on app.
void add_divergence_options(CLI::App& app, TrackOptions& options);

/// One line per run whose joint speed or single-step change passed the options' bounds, e.g. "run 3:
/// joint speed 1497 rad/s at t = 0.12 s (bound 100 rad/s)", runs numbered from `first`; with --strict
/// the first is a ComputationError.
std::vector<std::string> divergence_warnings(const TrackOptions& options,
                                             const std::vector<const Eigen::VectorXd*>& joint_speed,
                                             const std::vector<const Eigen::VectorXd*>& step_change,
                                             const std::vector<const Eigen::VectorXd*>& times,
                                             std::size_t first = 0);

/// Per run: initial and final affine-invariant distance (null without an ellipsoid target), final
/// position error (null without a position target), maximal joint speed, largest single-step change of q.
nlohmann::json run_summary(const control::Trajectory& result);

}  // namespace manip::tool
