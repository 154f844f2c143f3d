#include "common/track_config.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <exception>
#include <fstream>
#include <map>
#include <sstream>

#include "manip/control/posture_sampling.hpp"
#include "manip/control/pseudo_inverse.hpp"
#include "manip/control/velocity.hpp"
#include "manip/error.hpp"
#include "manip/formats/csv_table.hpp"
#include "manip/formats/robot_spec.hpp"
#include "manip/formats/validation.hpp"
#include "manip/number_text.hpp"

namespace manip::tool {

namespace {

constexpr double kMaxResultBytes = 4e9;

std::string trim(std::string_view s) {
  const auto begin = s.find_first_not_of(" \t\r");
  if (begin == std::string_view::npos) return "";
  return std::string(s.substr(begin, s.find_last_not_of(" \t\r") - begin + 1));
}

std::vector<std::string> split(std::string_view s, char separator) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (true) {
    const auto end = s.find(separator, start);
    parts.push_back(
        trim(s.substr(start, end == std::string_view::npos ? std::string_view::npos : end - start)));
    if (end == std::string_view::npos) return parts;
    start = end + 1;
  }
}

std::optional<double> number(const std::string& text) {
  double value = 0.0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error != std::errc() || end != text.data() + text.size() || !std::isfinite(value)) return std::nullopt;
  return value;
}

// "a,b,c" -> vector; `what` names the option in the message.
Eigen::VectorXd parse_list(const std::string& text, const std::string& what) {
  const auto parts = split(text, ',');
  Eigen::VectorXd v(static_cast<Eigen::Index>(parts.size()));
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const auto value = number(parts[i]);
    if (!value)
      throw InvalidInput(what + ": entry " + std::to_string(i + 1) + ": expected a finite number, got '" +
                         parts[i] + "'");
    v(static_cast<Eigen::Index>(i)) = *value;
  }
  return v;
}

template <class T>
T pick(const std::string& value, const std::string& what, const std::map<std::string, T>& choices) {
  const auto it = choices.find(value);
  if (it == choices.end()) throw InvalidInput(what + ": unknown value '" + value + "'");
  return it->second;
}

std::string run_label(std::size_t i) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "/runs/%04zu", i);
  return buffer;
}

// --q0-sample uniform:N | grid:K | around:N:SPREAD.
control::PostureSampling parse_sampling(const std::string& text, std::uint64_t seed) {
  const auto parts = split(text, ':');
  const std::string what = "--q0-sample '" + text + "'";
  const auto count = [&](const std::string& t) {
    const auto v = number(t);
    if (!v || *v != std::floor(*v) || *v < 1 || *v > 1e7)
      throw InvalidInput(what + ": expected a count from 1 to 10^7, got '" + t + "'");
    return static_cast<int>(*v);
  };
  control::PostureSampling s;
  s.seed = seed;
  if (parts[0] == "uniform" && parts.size() == 2) {
    s.kind = control::PostureSampling::Kind::Uniform;
    s.count = count(parts[1]);
  } else if (parts[0] == "grid" && parts.size() == 2) {
    s.kind = control::PostureSampling::Kind::Grid;
    s.count = count(parts[1]);
  } else if (parts[0] == "around" && parts.size() == 3) {
    s.kind = control::PostureSampling::Kind::Around;
    s.count = count(parts[1]);
    const auto spread = number(parts[2]);
    if (!spread || *spread < 0)
      throw InvalidInput(what + ": expected a spread >= 0 (rad or m), got '" + parts[2] + "'");
    s.spread = *spread;
  } else {
    throw InvalidInput(what + ": expected uniform:N, grid:K or around:N:SPREAD");
  }
  return s;
}

// JSON value of a task file -> the option's inputs (see apply_config).
// The values of --damping.
const std::map<std::string, control::Damping::Rule>& damping_rules() {
  static const std::map<std::string, control::Damping::Rule> rules = {
      {"none", control::Damping::Rule::None},
      {"constant", control::Damping::Rule::Constant},
      {"adaptive", control::Damping::Rule::Adaptive},
      {"relative", control::Damping::Rule::Relative},
      {"by-level", control::Damping::Rule::ByLevel}};
  return rules;
}

std::vector<std::string> config_inputs(const nlohmann::json& value, const std::string& where) {
  const auto scalar = [&](const nlohmann::json& v) -> std::string {
    if (v.is_string()) return v.get<std::string>();
    if (v.is_boolean()) return v.get<bool>() ? "true" : "false";
    if (v.is_number()) return v.dump();
    throw InvalidInput(where + ": expected a string, number, boolean or array of them");
  };
  const auto joined = [&](const nlohmann::json& array) {
    std::string text;
    for (const auto& v : array) {
      if (!v.is_number()) throw InvalidInput(where + ": expected an array of numbers");
      if (!text.empty()) text += ',';
      text += v.dump();
    }
    return text;
  };
  if (!value.is_array()) return {scalar(value)};
  if (!value.empty() && value.front().is_number()) return {joined(value)};
  std::vector<std::string> inputs;
  for (const auto& v : value) inputs.push_back(v.is_array() ? joined(v) : scalar(v));
  return inputs;
}

}  // namespace

const std::vector<std::string>& controller_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (const auto& entry : control::track_controllers()) v.push_back(entry.first);
    return v;
  }();
  return names;
}

const control::FieldNames& flag_names() {
  static const control::FieldNames names = {{"robot", "--robot"},
                                            {"tip", "--tip"},
                                            {"type", "--manipulability"},
                                            {"task_rows", "--task-rows"},
                                            {"weights", "--actuator-limits"},
                                            {"q0", "--q0"},
                                            {"q0 or q0_sampling", "--q0, --q0-file or --q0-sample"},
                                            {"q0_sampling", "--q0-sample"},
                                            {"q0_seed", "--q0-seed"},
                                            {"path", "--path"},
                                            {"reference", "--reference"},
                                            {"target_M", "--target-M"},
                                            {"target_q", "--target-q"},
                                            {"direction", "--direction"},
                                            {"hold_position", "--hold-position"},
                                            {"pair", "--pair"},
                                            {"controller", "--controller"},
                                            {"priority", "--priority"},
                                            {"order", "--order"},
                                            {"gain_M", "--gain-M"},
                                            {"gain_M_diagonal", "--gain-M-diag"},
                                            {"gain_M_precision", "--gain-M-precision"},
                                            {"nullspace_law", "--nullspace-law"},
                                            {"law projected-jacobian", "task-priority"},
                                            {"nullspace_damping", "--nullspace-damping"},
                                            {"posture", "--posture"},
                                            {"posture_gain", "--posture-gain"},
                                            {"q_min", "--q-min"},
                                            {"q_max", "--q-max"},
                                            {"qdot_max", "--qdot-max"},
                                            {"model_limits", "--no-model-limits"},
                                            {"dt", "--dt"},
                                            {"steps", "--steps"}};
  return names;
}

void add_track_options(CLI::App& app, TrackOptions& o) {
  app.add_option("--config", o.config,
                 "JSON task file: keys are the long option names without '--' (e.g. \"robot\", \"q0\", "
                 "\"gain-M\"); options given on the command line override it")
      ->type_name("FILE");
  app.add_option("--robot", o.robot,
                 "Robot: a URDF file, or a planar arm 'planar:n=N;length=L[;mass=m]' or "
                 "'planar:lengths=l1,l2,...[;masses=...]' (links in m, masses in kg). Required")
      ->type_name("ROBOT");
  app.add_option("--tip", o.tip,
                 "Tip link (default: the model's only leaf; required when it has several, listed)")
      ->type_name("LINK");
  app.add_option("--manipulability", o.manipulability, "Ellipsoid type (default: velocity)")
      ->check(CLI::IsMember({"velocity", "force", "dynamic"}));
  app.add_option("--task-rows", o.task_rows,
                 "Rows of the tip Jacobian, 0-2 linear (m), 3-5 angular (default: 0,1 for planar arms, "
                 "0,1,2,3,4,5 for URDF); the linear ones form the position task x")
      ->type_name("LIST");
  app.add_option("--q0", o.q0, "Initial configuration a,b,... (rad or m); repeat for a batch")
      ->type_name("LIST");
  app.add_option("--q0-file", o.q0_file, "CSV of initial configurations: a header row, one row per run")
      ->type_name("FILE");
  app.add_option("--q0-sample", o.q0_sample,
                 "Posture search: more initial configurations, after those of --q0 and --q0-file: "
                 "uniform:N (N uniform within the joint limits), grid:K (K evenly spaced values per joint "
                 "from limit to limit, K^n configurations, the last joint fastest) or around:N:SPREAD (N "
                 "around the first --q0, each joint uniform within +-SPREAD rad or m, clamped into the "
                 "limits); the same on every machine for a --q0-seed (default: none)")
      ->type_name("SPEC");
  app.add_option("--q0-seed", o.q0_seed, "Seed of --q0-sample (default: 0)")->type_name("N");
  app.add_option("--reference", o.reference,
                 "Reference profile (trajectory file): x (m) and/or M, with M_cov for precision gains; "
                 "sample k is the target of step k")
      ->type_name("FILE");
  app.add_option("--reference-run", o.reference_run, "Run(s) of the reference to track (default: all)")
      ->type_name("N");
  app.add_option("--path", o.path,
                 "Cartesian path CSV 't,x,y[,z]' (s, m; one column per position row): the robot follows "
                 "it (teacher mode, default controller position); repeat for a batch")
      ->type_name("FILE");
  app.add_option(
         "--target-M", o.target_M,
         "Fixed desired ellipsoid 'm11,m12;m21,m22' (rows separated by ';'), D x D SPD, in the units of "
         "--manipulability's ellipsoid (default: none)")
      ->type_name("MATRIX");
  app.add_option("--target-q", o.target_q, "Fixed desired ellipsoid: the one of configuration a,b,... (rad)")
      ->type_name("LIST");
  app.add_option(
         "--direction", o.direction,
         "Direction u of the compatibility index, D entries (task-space axes; normalised; default: none)")
      ->type_name("LIST");
  app.add_flag("--hold-position", o.hold_position, "Position target: hold the initial tip position");
  app.add_flag("--pair", o.pair,
               "Pair the k-th q0 with the k-th reference run or path (default: every q0 with every target, "
               "q0 outer)");
  app.add_option("--controller", o.controller,
                 "Control law (default: geometric with a target ellipsoid, position without); "
                 "stein|volume|log-volume|compatibility are gradient baselines with step gain --gain-M")
      ->check(CLI::IsMember(controller_names()));
  app.add_option("--priority", o.priority,
                 "main: the manipulability is the only task; nullspace: it acts in the nullspace of the "
                 "position task (default: main)")
      ->check(CLI::IsMember({"main", "nullspace"}));
  app.add_option("--order", o.order,
                 "velocity: joint-velocity control; acceleration: joint-acceleration control with a double "
                 "integrator, geometric only (default: velocity)")
      ->check(CLI::IsMember({"velocity", "acceleration"}));
  app.add_option("--gain-M", o.gain_M,
                 "Scalar K_M (1/s; acceleration: stiffness, 1/s^2), the scale of --gain-M-precision, or the "
                 "gradient step alpha (default: 1)");
  app.add_option("--gain-M-diag", o.gain_M_diag,
                 "Diagonal K_M, D(D+1)/2 entries in Mandel order, 1/s (default: none; not with --gain-M)")
      ->type_name("LIST");
  app.add_option("--gain-M-precision", o.gain_M_precision,
                 "K_M = gain-M * inverse of the reference's M_cov per sample (Eq:FullGainMat), its "
                 "diagonal or full")
      ->check(CLI::IsMember({"diagonal", "full"}));
  app.add_option("--gain-x", o.gain_x, "Scalar K_x (1/s; acceleration: stiffness, 1/s^2) (default: 1)");
  app.add_option("--gain-Md", o.gain_Md, "Acceleration: damping K_d of the ellipsoid, 1/s (default: 2)");
  app.add_option("--gain-xd", o.gain_xd, "Acceleration: damping of the position task, 1/s (default: 2)");
  app.add_option("--nullspace-law", o.nullspace_law,
                 "--priority nullspace: projected, the paper's N J^+ K_M e (Eq:ManipTrackSecTask), or "
                 "task-priority, N (J N)^+ K_M e (acceleration: the least squares of J N qddot in the "
                 "metric at M, for poorly conditioned J) (default: projected)")
      ->check(CLI::IsMember({"projected", "task-priority"}));
  app.add_option(
      "--nullspace-damping", o.nullspace_damping,
      "Acceleration with --priority nullspace: joint-velocity damping K_d,null of the nullspace "
      "motion, 1/s; 0 is the law as printed, whose nullspace velocities do not settle (default: 2)");
  app.add_option("--dt", o.dt, "Control period, s (default: the reference's or path's time step, else 0.01)");
  app.add_option("--steps", o.steps,
                 "Number of control updates N; the output has N + 1 samples (default: the reference's or "
                 "path's length - 1, else 100)");
  app.add_option("--damping", o.damping,
                 "Pseudo-inverse damping rule (lib/manip/control/pseudo_inverse.hpp): adaptive (absolute "
                 "threshold), relative (in the scale of the Jacobian, for small robots such as a hand), or "
                 "by-level: relative for the velocity controllers, adaptive for --order acceleration and "
                 "when --damping-lambda or --damping-threshold is given (default: by-level)")
      ->check(CLI::IsMember(damping_rules()));
  app.add_option("--damping-lambda", o.damping_lambda,
                 "Largest damping lambda, in the units of the Jacobian's singular values; relative: times "
                 "sigma_max (default: 0.05; relative 0.1)");
  app.add_option("--damping-threshold", o.damping_threshold,
                 "Smallest singular value below which damping acts: adaptive absolute, relative a ratio "
                 "sigma_min / sigma_max (default: 0.05; relative 0.01)");
  app.add_option("--q-min", o.q_min,
                 "Lower joint limits, n entries (rad or m) (default: the model's, none for planar arms)")
      ->type_name("LIST");
  app.add_option("--q-max", o.q_max,
                 "Upper joint limits, n entries (rad or m) (default: the model's, none for planar arms)")
      ->type_name("LIST");
  app.add_option("--qdot-max", o.qdot_max,
                 "Joint speed limits, n entries (rad/s or m/s) (default: the model's, none for planar arms)")
      ->type_name("LIST");
  app.add_option("--actuator-limits", o.actuator_limits,
                 "Actuator contribution W = diag(w), n positive entries: maximal joint velocities (rad/s or "
                 "m/s) of a velocity ellipsoid M = J W W^T J^T (Eq:WeightedFK, "
                 "Eq:WeightedVelocityManipJacobian), maximal joint torques (N m or N) of a force or dynamic "
                 "one; it weights every ellipsoid of the run, --target-q's too (default: none, W = I)")
      ->type_name("LIST");
  app.add_option("--posture", o.posture,
                 "Nullspace posture a,b,... (rad) of the main-task manipulability controllers "
                 "(Eq:ManipTrackNullspace) (default: none)")
      ->type_name("LIST");
  app.add_option("--posture-gain", o.posture_gain, "Posture gains, 1/s: one value or n (default: 1)")
      ->type_name("LIST");
  app.add_flag(
      "--no-model-limits", o.no_model_limits,
      "Ignore the model's URDF joint limits (position, velocity), honoured by default where --q-min/--q-max "
      "or --qdot-max are not given");
  app.add_option("--threads", o.threads, "Threads for a batch; 0: all cores (default: 0)")
      ->check(CLI::NonNegativeNumber);
}

void apply_config(CLI::App& app, const std::string& path, const std::set<std::string>& ignored) {
  std::ifstream in(path);
  if (!in) throw FileError(path + ": no such file or not readable");
  std::stringstream text;
  text << in.rdbuf();
  nlohmann::json task;
  try {
    task = nlohmann::json::parse(text.str());
  } catch (const nlohmann::json::parse_error& e) {
    throw FileError(path + ": not a JSON document (byte " + std::to_string(e.byte) + ")");
  }
  if (!task.is_object()) throw FileError(path + ": expected a JSON object of options");
  for (const auto& [key, value] : task.items()) {
    const std::string where = path + ": key '" + key + "'";
    if (key == "config") throw InvalidInput(where + ": a task file cannot name another one");
    if (ignored.count(key) > 0) continue;
    CLI::Option* option = nullptr;
    try {
      option = app.get_option("--" + key);
    } catch (const CLI::OptionNotFound&) {
      throw InvalidInput(where + ": unknown (keys are the long option names without '--', see --help)");
    }
    if (option->count() > 0) continue;
    try {
      option->add_result(config_inputs(value, where));
      option->run_callback();
    } catch (const CLI::ParseError& e) {
      throw InvalidInput(where + ": " + e.what());
    }
  }
}

TrackProblem resolve(const TrackOptions& o, ToolContext& ctx) {
  const control::FieldNames& names = flag_names();
  control::TrackScenario s;
  s.gain_M = o.gain_M;
  if (!o.gain_M_diag.empty()) s.gain_M_diagonal = parse_list(o.gain_M_diag, "--gain-M-diag");
  if (o.robot.empty()) {  // lib refuses it (after the rules before the robot's): add where it can be given
    try {
      s.validate(names);
    } catch (const InvalidInput& e) {
      if (std::string(e.what()) != "--robot is required") throw;
    }
    throw InvalidInput("--robot is required (or the task file's key 'robot')");
  }

  TrackProblem p;
  const bool planar = formats::is_planar_spec(o.robot);
  if (!planar) ctx.add_input(o.robot);
  const auto robot = std::make_shared<const Robot>(formats::load_robot(o.robot));
  s.robot = robot;
  s.robot_name = p.robot_name = o.robot;
  const int n = robot->num_joints();
  for (int j = 0; j < n; ++j) p.joint_names.push_back(robot->body(robot->joint_body(j)).joint_name);
  s.tip = formats::tip_or_only_leaf(*robot, o.robot, o.tip);
  s.type = pick<ManipulabilityType>(o.manipulability, "--manipulability",
                                    {{"velocity", ManipulabilityType::Velocity},
                                     {"force", ManipulabilityType::Force},
                                     {"dynamic", ManipulabilityType::Dynamic}});
  const std::vector<int>& default_rows = planar ? task_rows::planar : task_rows::full;
  s.task_rows = o.task_rows.empty() ? Eigen::Map<const Eigen::VectorXi>(
                                          default_rows.data(), static_cast<Eigen::Index>(default_rows.size()))
                                          .cast<double>()
                                          .eval()
                                    : parse_list(o.task_rows, "--task-rows");
  if (!o.actuator_limits.empty()) s.weights = parse_list(o.actuator_limits, "--actuator-limits");

  // Initial configurations.
  for (std::size_t i = 0; i < o.q0.size(); ++i)
    s.q0.push_back(parse_list(o.q0[i], "--q0 #" + std::to_string(i + 1)));
  if (!o.q0_file.empty()) {
    ctx.add_input(o.q0_file);
    const formats::CsvTable table = formats::read_csv_table(o.q0_file);
    if (static_cast<int>(table.header.size()) != n)
      throw InvalidInput(o.q0_file + ":1: expected " + std::to_string(n) + " columns of joint positions (" +
                         o.robot + " has " + std::to_string(n) + " joints), got " +
                         std::to_string(table.header.size()));
    s.q0.insert(s.q0.end(), table.rows.begin(), table.rows.end());
  }
  if (!o.q0_sample.empty()) {
    s.q0_sampling = parse_sampling(o.q0_sample, o.q0_seed.value_or(0));
    s.q0_sampling_label = o.q0_sample;
  }
  s.q0_seed = o.q0_seed.has_value();

  // Targets: paths or reference runs (each with the keys that record it in the case's settings).
  std::vector<nlohmann::ordered_json> target_settings;
  for (const auto& file : o.path) {
    ctx.add_input(file);
    const formats::CsvTable table = formats::read_csv_table(file, formats::time_series_header("coordinate"));
    formats::require_increasing_time(table);
    const auto columns = static_cast<Eigen::Index>(table.header.size()) - 1;
    control::TrackTarget target;
    target.kind = control::TrackTarget::Kind::Path;
    target.label = file;
    target.t.resize(static_cast<Eigen::Index>(table.rows.size()));
    for (std::size_t k = 0; k < table.rows.size(); ++k) {
      target.t(static_cast<Eigen::Index>(k)) = table.rows[k](0);
      target.x.push_back(table.rows[k].tail(columns));
    }
    if (target.t.size() >= 2) target.dt = formats::uniform_time_step(target.t, file + ": column 't'");
    s.targets.push_back(std::move(target));
    target_settings.push_back({{"path", file}});
  }
  if (!o.reference.empty()) {
    s.reference = true;
    ctx.add_input(o.reference);
    const formats::Trajectory ref = formats::read_trajectory(o.reference);
    std::vector<int> runs = o.reference_run;
    if (runs.empty())
      for (std::size_t i = 0; i < ref.runs.size(); ++i) runs.push_back(static_cast<int>(i));
    for (const int index : runs) {
      if (index < 0 || index >= static_cast<int>(ref.runs.size()))
        throw InvalidInput("--reference-run " + std::to_string(index) + ": " + o.reference + " has " +
                           std::to_string(ref.runs.size()) + " run(s)");
      const formats::Run& run = ref.runs[static_cast<std::size_t>(index)];
      control::TrackTarget target;
      target.label = o.reference + ": " + run_label(static_cast<std::size_t>(index));
      target.t = run.t;
      if (run.M) target.M = *run.M;
      if (run.x)
        for (Eigen::Index k = 0; k < run.x->rows(); ++k) target.x.push_back(run.x->row(k).transpose());
      target.M_cov = run.M_cov;
      if (run.t.size() >= 2) target.dt = formats::uniform_time_step(run.t, target.label + "/t");
      s.targets.push_back(std::move(target));
      target_settings.push_back({{"reference", o.reference}, {"reference-run", index}});
    }
  }
  if (target_settings.empty()) target_settings.emplace_back(nlohmann::ordered_json::object());
  if (!o.target_M.empty())
    for (const auto& row : split(o.target_M, ';'))
      s.target_M.push_back(parse_list(row, "--target-M row " + std::to_string(s.target_M.size() + 1)));
  if (!o.target_q.empty()) s.target_q = parse_list(o.target_q, "--target-q");
  if (!o.direction.empty()) s.direction = parse_list(o.direction, "--direction");
  s.hold_position = o.hold_position;
  s.pair = o.pair;

  // Controller.
  if (!o.controller.empty())
    s.controller = pick<control::TrackController>(
        o.controller, "--controller",
        std::map<std::string, control::TrackController>(control::track_controllers().begin(),
                                                        control::track_controllers().end()));
  s.priority = o.priority == "nullspace" ? control::Priority::Secondary : control::Priority::Main;
  s.acceleration = o.order == "acceleration";
  s.gain_M_precision = o.gain_M_precision.empty()         ? control::PrecisionGain::None
                       : o.gain_M_precision == "diagonal" ? control::PrecisionGain::Diagonal
                                                          : control::PrecisionGain::Full;
  s.gain_x = o.gain_x;
  s.gain_Md = o.gain_Md;
  s.gain_xd = o.gain_xd;
  // --nullspace-law task-priority: N (J N)^+ K_M e at velocity order (NullspaceLaw::ProjectedJacobian, the
  // pseudo-inverse of the projected Jacobian, without the task file's subtraction of J qdot_1), the
  // acceleration controller's least squares at acceleration order (NullspaceLaw::TaskPriority).
  s.nullspace_law = o.nullspace_law != "task-priority" ? control::NullspaceLaw::Projected
                    : s.acceleration                   ? control::NullspaceLaw::TaskPriority
                                                       : control::NullspaceLaw::ProjectedJacobian;
  s.nullspace_damping = o.nullspace_damping;
  s.damping = pick<control::Damping::Rule>(o.damping, "--damping", damping_rules());
  s.damping_lambda = o.damping_lambda;
  s.damping_threshold = o.damping_threshold;
  if (!o.posture.empty()) s.posture = parse_list(o.posture, "--posture");
  if (!o.posture_gain.empty()) s.posture_gain = parse_list(o.posture_gain, "--posture-gain");
  if (!o.q_min.empty()) s.limits.lower = parse_list(o.q_min, "--q-min");
  if (!o.q_max.empty()) s.limits.upper = parse_list(o.q_max, "--q-max");
  if (!o.qdot_max.empty()) s.limits.velocity = parse_list(o.qdot_max, "--qdot-max");
  s.model_limits = !o.no_model_limits;
  s.dt = o.dt;
  s.steps = o.steps;

  p.batch = control::resolve(s, names);
  const control::TrackBatch& b = p.batch;

  // Resolved settings shared by every case (a valid task file once q0 and the target are added).
  const std::string controller = control::controller_name(b.controller);
  nlohmann::ordered_json base = {
      {"robot", o.robot},
      {"tip", s.tip},
      {"manipulability", o.manipulability},
      {"task-rows", list_text(Eigen::Map<const Eigen::VectorXi>(b.spec.rows.data(),
                                                                static_cast<Eigen::Index>(b.spec.rows.size()))
                                  .cast<double>())},
      {"controller", controller},
      {"priority", o.priority},
      {"order", o.order},
      {"gain-M", b.alpha},
      {"gain-x", o.gain_x}};
  if (b.acceleration) {
    base["gain-Md"] = o.gain_Md;
    base["gain-xd"] = o.gain_xd;
    if (b.priority == control::Priority::Secondary) base["nullspace-damping"] = o.nullspace_damping;
  }
  if (b.nullspace_law != control::NullspaceLaw::Projected) base["nullspace-law"] = o.nullspace_law;
  const std::pair<const char*, const std::string*> optional_lists[] = {
      {"gain-M-diag", &o.gain_M_diag},
      {"gain-M-precision", &o.gain_M_precision},
      {"direction", &o.direction},
      {"q-min", &o.q_min},
      {"q-max", &o.q_max},
      {"qdot-max", &o.qdot_max},
      {"actuator-limits", &o.actuator_limits}};
  for (const auto& [key, value] : optional_lists)
    if (!value->empty()) base[key] = *value;
  if (b.posture.size() > 0) {
    base["posture"] = list_text(b.posture);
    base["posture-gain"] = list_text(b.posture_gain);
  }
  // The resolved rule (by-level becomes the rule it chose), so that the settings reproduce the run.
  for (const auto& [rule_name, rule] : damping_rules())
    if (rule == b.damping.rule) base["damping"] = rule_name;
  base["damping-lambda"] = b.damping.lambda;
  base["damping-threshold"] = b.damping.threshold;
  if (o.hold_position) base["hold-position"] = true;
  if (o.no_model_limits) base["no-model-limits"] = true;
  // A fixed target is recorded with every target.
  if (!o.target_M.empty() || !o.target_q.empty())
    for (auto& t : target_settings)
      t[o.target_M.empty() ? "target-q" : "target-M"] = o.target_M.empty() ? o.target_q : o.target_M;
  for (const control::TrackCase& c : b.cases) {
    nlohmann::ordered_json settings = base;
    settings["q0"] = list_text(c.q0);
    settings.update(target_settings[c.target_index]);
    settings["dt"] = c.simulation.dt;
    settings["steps"] = c.simulation.steps;
    p.settings.push_back(std::move(settings));
  }
  if (!o.shard.empty()) {
    const formats::Shard shard = formats::parse_shard(o.shard, "--shard");
    const formats::CaseRange range = formats::shard_range(b.cases.size(), shard);
    p.shard = formats::ShardInfo{shard, b.cases.size(), formats::batch_digest(settings_text(p))};
    keep_cases(p, range);
  }
  // The results are held in memory until written: refuse a batch that cannot fit (issue 18.8).
  p.batch.require_fits(kMaxResultBytes, names);
  return p;
}

std::string settings_text(const TrackProblem& p) {
  nlohmann::ordered_json all = nlohmann::ordered_json::array();
  for (const auto& settings : p.settings) all.push_back(settings);
  return all.dump();
}

void keep_cases(TrackProblem& p, formats::CaseRange range) {
  p.batch.keep(range.begin, range.end);
  p.settings.erase(p.settings.begin() + static_cast<std::ptrdiff_t>(range.end), p.settings.end());
  p.settings.erase(p.settings.begin(), p.settings.begin() + static_cast<std::ptrdiff_t>(range.begin));
}

std::vector<TrackResult> simulate_all(const TrackProblem& p, int threads, const ToolContext* ctx) {
  std::optional<Progress> progress;
  if (ctx != nullptr) progress.emplace(*ctx, "simulating", p.batch.cases.size(), "runs");
  if (!progress) return p.batch.simulate_all(threads);
  return p.batch.simulate_all(threads, [&] { progress->advance(); });
}

formats::Trajectory to_trajectory(const TrackProblem& p, const std::vector<TrackResult>& results,
                                  const std::string& command, const std::string& output) {
  formats::Trajectory out;
  out.meta.robot = p.robot_name;
  const control::TrackBatch& b = p.batch;
  out.meta.tip = b.spec.tips.front();
  out.meta.manipulability = b.spec.type == ManipulabilityType::Velocity ? "velocity"
                            : b.spec.type == ManipulabilityType::Force  ? "force"
                                                                        : "dynamic";
  out.meta.task_rows = b.spec.rows;
  out.meta.units = "SI";
  out.meta.command = command;
  out.shard = p.shard;
  const bool named =
      std::all_of(p.joint_names.begin(), p.joint_names.end(), [](const auto& s) { return !s.empty(); });
  if (named) out.meta.joint_names = p.joint_names;
  for (std::size_t i = 0; i < results.size(); ++i) {
    const control::Trajectory& r = results[i].trajectory;
    const control::TrackCase& c = b.cases[i];
    const nlohmann::ordered_json& settings = p.settings[i];
    formats::Run run;
    run.t = r.t.array() + c.t0;
    run.q = r.q.transpose();
    if (r.x.rows() > 0) run.x = r.x.transpose();
    run.M = r.M;
    // A fixed target (one sample, or the held initial position) is a dataset of its own (issue 18.19).
    if (c.reference.M.size() == 1) run.M_target = c.reference.M.front();
    if (c.reference.x.size() == 1) run.x_target = c.reference.x.front();
    if (c.reference.x.empty() && c.simulation.hold_initial_position && r.x.rows() > 0)
      run.x_target = Eigen::VectorXd(r.x.col(0));
    if (r.distance.size() > 0) run.diagnostics["distance"] = r.distance;
    if (r.position_error.size() > 0) run.diagnostics["position_error"] = r.position_error;
    run.diagnostics["joint_speed"] = r.joint_speed;
    run.diagnostics["step_change"] = r.step_change;
    run.diagnostics["limited"] = r.limited.cast<double>();
    run.diagnostics["step_time"] = results[i].step_time;
    std::vector<std::string> args = {"manip-track"};
    for (const auto& [key, value] : settings.items()) {
      args.push_back("--" + key);
      if (value.is_boolean()) continue;
      args.push_back(value.is_string()         ? value.get<std::string>()
                     : value.is_number_float() ? number_text(value.get<double>())
                                               : value.dump());
    }
    args.insert(args.end(), {"-o", output});
    std::vector<const char*> argv;
    for (const auto& a : args) argv.push_back(a.c_str());
    run.meta.command = quote_command_line(static_cast<int>(argv.size()), argv.data());
    // The run's label and resolved settings as attributes of their own (issue 19, format version 2).
    run.meta.label = "case " + std::to_string(b.first_case + i);
    run.meta.settings = settings.dump();
    out.runs.push_back(std::move(run));
  }
  return out;
}

void add_divergence_options(CLI::App& app, TrackOptions& o) {
  app.add_option("--max-joint-speed", o.max_joint_speed,
                 "Warn about a run whose joint speed |qdot| passes this bound, rad/s (default: 100)")
      ->check(CLI::PositiveNumber);
  app.add_option("--max-step-change", o.max_step_change,
                 "Warn about a run whose joints move more than this in one step, rad or m (default: 0.5)")
      ->check(CLI::PositiveNumber);
  app.add_flag("--strict", o.strict, "Fail (exit 1, no output) instead of warning when a bound is passed");
}

std::vector<std::string> divergence_warnings(const TrackOptions& o,
                                             const std::vector<const Eigen::VectorXd*>& joint_speed,
                                             const std::vector<const Eigen::VectorXd*>& step_change,
                                             const std::vector<const Eigen::VectorXd*>& times,
                                             std::size_t first) {
  std::vector<std::string> lines;
  const auto check = [&](std::size_t run, const Eigen::VectorXd& v, double bound, const char* what,
                         const char* unit) {
    Eigen::Index at = 0;
    if (v.size() == 0 || !(v.maxCoeff(&at) > bound)) return;
    const std::string line = "run " + std::to_string(first + run) + ": " + what + " " + number_text(v(at)) +
                             " " + unit + " at t = " + number_text((*times[run])(at)) + " s (bound " +
                             number_text(bound) + " " + unit + ")";
    if (o.strict) throw ComputationError(line + "; --strict");
    lines.push_back(line);
  };
  for (std::size_t i = 0; i < joint_speed.size(); ++i) {
    check(i, *joint_speed[i], o.max_joint_speed, "joint speed", "rad/s");
    check(i, *step_change[i], o.max_step_change, "step change", "rad");
  }
  return lines;
}

nlohmann::json run_summary(const control::Trajectory& r) {
  const auto last = [](const Eigen::VectorXd& v) -> nlohmann::json {
    return v.size() > 0 ? nlohmann::json(v(v.size() - 1)) : nlohmann::json(nullptr);
  };
  return {
      {"initial_distance", r.distance.size() > 0 ? nlohmann::json(r.distance(0)) : nlohmann::json(nullptr)},
      {"final_distance", last(r.distance)},
      {"final_position_error", last(r.position_error)},
      {"max_joint_speed", r.joint_speed.maxCoeff()},
      {"max_step_change", r.step_change.maxCoeff()}};
}

}  // namespace manip::tool
