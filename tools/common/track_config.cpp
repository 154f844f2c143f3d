#include "common/track_config.hpp"

#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>

#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

#include "manip/control/acceleration.hpp"
#include "manip/control/position.hpp"
#include "manip/control/posture_sampling.hpp"
#include "manip/control/pseudo_inverse.hpp"
#include "manip/control/robot_state.hpp"
#include "manip/control/velocity.hpp"
#include "manip/error.hpp"
#include "manip/formats/csv_table.hpp"
#include "manip/formats/robot_spec.hpp"
#include "manip/formats/validation.hpp"
#include "manip/spd/geometry.hpp"

namespace manip::tool {

using formats::number_text;

namespace {

constexpr double kMaxResultBytes = 4e9;

const std::pair<const char*, ControllerKind> kControllers[] = {
    {"geometric", ControllerKind::Geometric},  {"euclidean", ControllerKind::Euclidean},
    {"cholesky", ControllerKind::Cholesky},    {"cholesky-jacobian", ControllerKind::CholeskyJacobian},
    {"stein", ControllerKind::Stein},          {"volume", ControllerKind::Volume},
    {"log-volume", ControllerKind::LogVolume}, {"compatibility", ControllerKind::Compatibility},
    {"position", ControllerKind::Position}};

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

std::string list_text(const Eigen::Ref<const Eigen::VectorXd>& v) {
  std::string text;
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    if (i > 0) text += ',';
    text += number_text(v(i));
  }
  return text;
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

Eigen::VectorXd parse_sized(const std::string& text, const std::string& what, Eigen::Index size,
                            const std::string& expected) {
  Eigen::VectorXd v = parse_list(text, what);
  if (v.size() != size)
    throw InvalidInput(what + ": expected " + std::to_string(size) + " " + expected + ", got " +
                       std::to_string(v.size()));
  return v;
}

// "m11,m12;m21,m22" -> D x D SPD matrix.
SymMatrix parse_matrix(const std::string& text, const std::string& what, int dim) {
  const auto rows = split(text, ';');
  if (static_cast<int>(rows.size()) != dim)
    throw InvalidInput(what + ": expected a " + std::to_string(dim) + " x " + std::to_string(dim) +
                       " matrix (rows separated by ';'), got " + std::to_string(rows.size()) + " rows");
  SymMatrix m(dim, dim);
  for (int i = 0; i < dim; ++i)
    m.row(i) =
        parse_sized(rows[static_cast<std::size_t>(i)], what + " row " + std::to_string(i + 1), dim, "entries")
            .transpose();
  spd::require_spd(m, what.c_str());
  return m;
}

template <class T>
T pick(const std::string& value, const std::string& what, const std::map<std::string, T>& choices) {
  const auto it = choices.find(value);
  if (it == choices.end()) throw InvalidInput(what + ": unknown value '" + value + "'");
  return it->second;
}

// Feed-forward velocities of a sampled path: (x_{k+1} - x_k) / (t_{k+1} - t_k), 0 for the last sample.
std::vector<Eigen::VectorXd> finite_differences(const std::vector<Eigen::VectorXd>& x,
                                                const Eigen::VectorXd& t) {
  std::vector<Eigen::VectorXd> v(x.size(), Eigen::VectorXd::Zero(x.empty() ? 0 : x.front().size()));
  for (std::size_t k = 0; k + 1 < x.size(); ++k) {
    const auto i = static_cast<Eigen::Index>(k);
    v[k] = (x[k + 1] - x[k]) / (t(i + 1) - t(i));
  }
  return v;
}

std::string run_label(std::size_t i) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "/runs/%04zu", i);
  return buffer;
}

/// Wall-clock time of the control steps of one simulation (diagnostics/step_time): the state update
/// at sample t plus the controller's command from it form the step into sample t + 1; sample 0 has no
/// step (0). The provider and controller below wrap the real ones and report to the clock.
class StepClock {
 public:
  explicit StepClock(int steps) : times_(Eigen::VectorXd::Zero(steps + 1)) {}
  using Clock = std::chrono::steady_clock;
  void updated(Clock::duration d) { pending_ = d; }
  void computed(Clock::duration d) {
    if (next_ < times_.size()) times_(next_++) = std::chrono::duration<double>(pending_ + d).count();
  }
  const Eigen::VectorXd& times() const { return times_; }

 private:
  Eigen::VectorXd times_;
  Eigen::Index next_ = 1;
  Clock::duration pending_{};
};

class TimedProvider final : public control::StateProvider {
 public:
  TimedProvider(control::StateProvider& inner, StepClock& clock) : inner_(inner), clock_(clock) {}
  control::Dimensions dimensions() const override { return inner_.dimensions(); }
  void update(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& qdot,
              bool derivatives, control::TrackingState& state) override {
    const auto start = StepClock::Clock::now();
    inner_.update(q, qdot, derivatives, state);
    clock_.updated(StepClock::Clock::now() - start);
  }

 private:
  control::StateProvider& inner_;
  StepClock& clock_;
};

class TimedController final : public control::Controller {
 public:
  TimedController(control::Controller& inner, StepClock& clock) : inner_(inner), clock_(clock) {}
  Order order() const override { return inner_.order(); }
  void compute(const control::TrackingState& state, const control::Target& target,
               Eigen::Ref<Eigen::VectorXd> command) override {
    const auto start = StepClock::Clock::now();
    inner_.compute(state, target, command);
    clock_.computed(StepClock::Clock::now() - start);
  }

 private:
  control::Controller& inner_;
  StepClock& clock_;
};

bool needs_ellipsoid(ControllerKind kind) {
  return kind != ControllerKind::Position && kind != ControllerKind::Volume &&
         kind != ControllerKind::LogVolume && kind != ControllerKind::Compatibility;
}

bool gradient(ControllerKind kind) {
  return kind == ControllerKind::Stein || kind == ControllerKind::Volume ||
         kind == ControllerKind::LogVolume || kind == ControllerKind::Compatibility;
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
    for (const auto& entry : kControllers) v.emplace_back(entry.first);
    return v;
  }();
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
                 "threshold) or relative (in the scale of the Jacobian, for small robots such as a hand) "
                 "(default: adaptive)")
      ->check(CLI::IsMember({"none", "constant", "adaptive", "relative"}));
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
  TrackProblem p;
  const double gain_M = o.gain_M.value_or(1.0);
  if (o.gain_M && !o.gain_M_diag.empty())
    throw InvalidInput("--gain-M and --gain-M-diag: give one of them (--gain-M-diag is the whole K_M)");
  if (o.robot.empty()) throw InvalidInput("--robot is required (or the task file's key 'robot')");
  const bool planar = formats::is_planar_spec(o.robot);
  if (!planar) ctx.add_input(o.robot);
  p.robot = std::make_unique<Robot>(formats::load_robot(o.robot));
  const Robot& robot = *p.robot;
  p.robot_name = o.robot;
  const int n = robot.num_joints();
  for (int j = 0; j < n; ++j) p.joint_names.push_back(robot.body(robot.joint_body(j)).joint_name);

  const std::string tip = formats::tip_or_only_leaf(robot, o.robot, o.tip);
  robot.body_index(tip);
  p.spec.type = pick<ManipulabilityType>(o.manipulability, "--manipulability",
                                         {{"velocity", ManipulabilityType::Velocity},
                                          {"force", ManipulabilityType::Force},
                                          {"dynamic", ManipulabilityType::Dynamic}});
  p.spec.tips = {tip};
  p.spec.rows = planar ? task_rows::planar : task_rows::full;
  if (!o.actuator_limits.empty()) {
    p.spec.weights = parse_sized(o.actuator_limits, "--actuator-limits", n, "entries");
    if (!(p.spec.weights.minCoeff() > 0.0))
      throw InvalidInput("--actuator-limits: expected positive limits, got " + list_text(p.spec.weights));
  }
  if (!o.task_rows.empty()) {
    const Eigen::VectorXd rows = parse_list(o.task_rows, "--task-rows");
    p.spec.rows.clear();
    for (const double r : rows) {
      if (r != std::floor(r) || r < 0 || r > 5)
        throw InvalidInput("--task-rows: expected row indices in 0..5, got " + number_text(r));
      p.spec.rows.push_back(static_cast<int>(r));
    }
  }
  const control::RobotStateProvider probe(robot, p.spec);
  const control::Dimensions dims = probe.dimensions();
  const std::string task_text =
      "--task-rows " + list_text(Eigen::Map<const Eigen::VectorXi>(
                                     p.spec.rows.data(), static_cast<Eigen::Index>(p.spec.rows.size()))
                                     .cast<double>());

  // Initial configurations.
  std::vector<Eigen::VectorXd> q0s;
  const std::string joints = "joint positions (" + o.robot + " has " + std::to_string(n) + " joints)";
  for (std::size_t i = 0; i < o.q0.size(); ++i)
    q0s.push_back(parse_sized(o.q0[i], "--q0 #" + std::to_string(i + 1), n, joints));
  if (!o.q0_file.empty()) {
    ctx.add_input(o.q0_file);
    const formats::CsvTable table = formats::read_csv_table(o.q0_file);
    if (static_cast<int>(table.header.size()) != n)
      throw InvalidInput(o.q0_file + ":1: expected " + std::to_string(n) + " columns of " + joints +
                         ", got " + std::to_string(table.header.size()));
    q0s.insert(q0s.end(), table.rows.begin(), table.rows.end());
  }
  if (q0s.empty() && o.q0_sample.empty()) throw InvalidInput("--q0, --q0-file or --q0-sample is required");
  if (o.q0_seed && o.q0_sample.empty()) throw InvalidInput("--q0-seed: needs --q0-sample");

  // Targets: paths, reference runs, or one fixed target.
  struct Source {
    control::Reference reference;
    double t0 = 0.0, dt = 0.01;
    int steps = 100;
    nlohmann::ordered_json settings = nlohmann::ordered_json::object();
  };
  std::vector<Source> sources;
  const auto take_times = [](Source& s, const Eigen::VectorXd& t, const std::string& where) {
    s.t0 = t(0);
    s.steps = static_cast<int>(t.size()) - 1;
    if (t.size() >= 2) s.dt = formats::uniform_time_step(t, where);
  };
  if (!o.path.empty() && !o.reference.empty()) throw InvalidInput("--path and --reference: give one of them");
  for (const auto& file : o.path) {
    ctx.add_input(file);
    const formats::CsvTable table = formats::read_csv_table(file, formats::time_series_header("coordinate"));
    formats::require_increasing_time(table);
    const int columns = static_cast<int>(table.header.size()) - 1;
    if (columns != dims.task_rows)
      throw InvalidInput(file + ": " + std::to_string(columns) + " position columns, but the task (" +
                         task_text + ") has " + std::to_string(dims.task_rows) + " position rows");
    Source s;
    Eigen::VectorXd t(static_cast<Eigen::Index>(table.rows.size()));
    for (std::size_t k = 0; k < table.rows.size(); ++k) {
      t(static_cast<Eigen::Index>(k)) = table.rows[k](0);
      s.reference.x.push_back(table.rows[k].tail(columns));
    }
    s.reference.x_dot = finite_differences(s.reference.x, t);
    take_times(s, t, file + ": column 't'");
    s.settings["path"] = file;
    sources.push_back(std::move(s));
  }
  if (!o.reference.empty()) {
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
      const std::string where = o.reference + ": " + run_label(static_cast<std::size_t>(index));
      if (!run.M && !run.x) throw InvalidInput(where + ": expected an x or M channel to track");
      Source s;
      if (run.M) {
        const auto got = run.M->front().rows();
        if (got != dims.dim)
          throw InvalidInput(where + "/M: " + std::to_string(got) + " x " + std::to_string(got) +
                             " ellipsoids, but the task of " + o.robot + " (" + task_text + ") gives " +
                             std::to_string(dims.dim) + " x " + std::to_string(dims.dim));
        s.reference.M = *run.M;
      }
      if (run.x) {
        if (run.x->cols() != dims.task_rows)
          throw InvalidInput(where + "/x: " + std::to_string(run.x->cols()) + " columns, but the task (" +
                             task_text + ") has " + std::to_string(dims.task_rows) + " position rows");
        for (Eigen::Index k = 0; k < run.x->rows(); ++k) s.reference.x.push_back(run.x->row(k).transpose());
        s.reference.x_dot = finite_differences(s.reference.x, run.t);
      }
      if (!o.gain_M_precision.empty()) {
        if (!run.M_cov) throw InvalidInput(where + "/M_cov: missing, needed by --gain-M-precision");
        for (std::size_t k = 0; k < run.M_cov->size(); ++k) {
          try {
            s.reference.gain_M.push_back(
                control::Gain::precision((*run.M_cov)[k], gain_M, o.gain_M_precision == "diagonal"));
          } catch (const InvalidInput& e) {
            throw InvalidInput(where + "/M_cov[" + std::to_string(k) + "]: " + e.what());
          }
        }
      }
      take_times(s, run.t, where + "/t");
      s.settings["reference"] = o.reference;
      s.settings["reference-run"] = index;
      sources.push_back(std::move(s));
    }
  } else if (!o.gain_M_precision.empty()) {
    throw InvalidInput("--gain-M-precision: needs a --reference with M_cov");
  }
  if (sources.empty()) sources.emplace_back();

  // Fixed targets, added to every source.
  if (!o.target_M.empty() && !o.target_q.empty()) throw InvalidInput("--target-M and --target-q: give one");
  std::optional<SymMatrix> fixed_M;
  if (!o.target_M.empty()) fixed_M = parse_matrix(o.target_M, "--target-M", dims.dim);
  if (!o.target_q.empty()) {
    const Eigen::VectorXd qd = parse_sized(o.target_q, "--target-q", n, joints);
    fixed_M = manipulability(robot, p.spec, qd);
    spd::require_spd(*fixed_M, "--target-q: the ellipsoid of this configuration");
  }
  Eigen::VectorXd direction;
  if (!o.direction.empty()) direction = parse_sized(o.direction, "--direction", dims.dim, "entries");
  for (auto& s : sources) {
    if (fixed_M) {
      if (!s.reference.M.empty())
        throw InvalidInput("--target-M/--target-q: the reference already gives the ellipsoids");
      s.reference.M = {*fixed_M};
      s.settings[o.target_M.empty() ? "target-q" : "target-M"] = o.target_M.empty() ? o.target_q : o.target_M;
    }
    if (o.hold_position && !s.reference.x.empty())
      throw InvalidInput("--hold-position: the reference already gives the positions");
    if (direction.size() > 0) s.reference.direction = {direction};
  }
  const bool has_M = !sources.front().reference.M.empty();
  const bool has_x = !sources.front().reference.x.empty() || o.hold_position;
  if (!has_M && !has_x)
    throw InvalidInput("no target: give --reference, --path, --target-M, --target-q or --hold-position");
  if (has_x && dims.task_rows == 0)
    throw InvalidInput("position target: the task (" + task_text + ") has no position rows (0..2)");

  // Controller.
  const std::string controller = o.controller.empty() ? (has_M ? "geometric" : "position") : o.controller;
  p.controller = pick<ControllerKind>(
      controller, "--controller",
      std::map<std::string, ControllerKind>(std::begin(kControllers), std::end(kControllers)));
  p.priority = o.priority == "nullspace" ? control::Priority::Secondary : control::Priority::Main;
  p.acceleration = o.order == "acceleration";
  if (needs_ellipsoid(p.controller) && !has_M)
    throw InvalidInput("--controller " + controller +
                       ": needs a target ellipsoid (--reference with M, --target-M or --target-q)");
  if ((p.controller == ControllerKind::Position || p.priority == control::Priority::Secondary) && !has_x)
    throw InvalidInput(std::string(p.controller == ControllerKind::Position ? "--controller position"
                                                                            : "--priority nullspace") +
                       ": needs a position target (--reference with x, --path or --hold-position)");
  if (p.controller == ControllerKind::Compatibility && direction.size() == 0)
    throw InvalidInput("--controller compatibility: needs --direction");
  if (p.acceleration && p.controller != ControllerKind::Geometric)
    throw InvalidInput("--order acceleration: only with --controller geometric");
  if (gradient(p.controller) && (!o.gain_M_diag.empty() || !o.gain_M_precision.empty()))
    throw InvalidInput("--controller " + controller +
                       ": a gradient baseline takes a scalar --gain-M (alpha)");
  p.gain_M =
      o.gain_M_diag.empty()
          ? control::Gain::scalar(gain_M)
          : control::Gain::diagonal(parse_sized(o.gain_M_diag, "--gain-M-diag", dims.mandel(), "entries"));
  p.alpha = gain_M;
  p.gain_x = control::Gain::scalar(o.gain_x);
  p.gain_Md = control::Gain::scalar(o.gain_Md);
  p.gain_xd = control::Gain::scalar(o.gain_xd);
  p.nullspace_law = o.nullspace_law == "task-priority" ? control::NullspaceLaw::TaskPriority
                                                       : control::NullspaceLaw::Projected;
  p.nullspace_damping = o.nullspace_damping;
  if (!(o.nullspace_damping >= 0.0) || !std::isfinite(o.nullspace_damping))
    throw InvalidInput("--nullspace-damping: must be finite and >= 0, got " +
                       std::to_string(o.nullspace_damping));
  if (o.nullspace_law != "projected" && (p.priority != control::Priority::Secondary ||
                                         gradient(p.controller) || p.controller == ControllerKind::Position))
    throw InvalidInput("--nullspace-law " + o.nullspace_law +
                       ": only with --priority nullspace and a manipulability tracking controller");
  p.damping.rule = pick<control::Damping::Rule>(o.damping, "--damping",
                                                {{"none", control::Damping::Rule::None},
                                                 {"constant", control::Damping::Rule::Constant},
                                                 {"adaptive", control::Damping::Rule::Adaptive},
                                                 {"relative", control::Damping::Rule::Relative}});
  const control::Damping defaults =
      p.damping.rule == control::Damping::Rule::Relative ? control::Damping::relative() : control::Damping{};
  p.damping.lambda = o.damping_lambda.value_or(defaults.lambda);
  p.damping.threshold = o.damping_threshold.value_or(defaults.threshold);
  control::validate(p.damping);
  if (!o.posture.empty()) {
    const bool tracking = !gradient(p.controller) && p.controller != ControllerKind::Position;
    if (!tracking || p.acceleration || p.priority != control::Priority::Main)
      throw InvalidInput(
          "--posture: only with a manipulability controller, --priority main, --order velocity");
    p.posture = parse_sized(o.posture, "--posture", n, joints);
    const Eigen::VectorXd gain = parse_list(o.posture_gain.empty() ? "1" : o.posture_gain, "--posture-gain");
    if (gain.size() != 1 && gain.size() != n)
      throw InvalidInput("--posture-gain: expected 1 or " + std::to_string(n) + " entries, got " +
                         std::to_string(gain.size()));
    p.posture_gain = gain.size() == 1 ? Eigen::VectorXd::Constant(n, gain(0)) : gain;
  } else if (!o.posture_gain.empty()) {
    throw InvalidInput("--posture-gain: needs --posture");
  }
  control::JointLimits limits;
  if (!o.q_min.empty()) limits.lower = parse_sized(o.q_min, "--q-min", n, "entries");
  if (!o.q_max.empty()) limits.upper = parse_sized(o.q_max, "--q-max", n, "entries");
  if (!o.qdot_max.empty()) limits.velocity = parse_sized(o.qdot_max, "--qdot-max", n, "entries");
  if (!o.no_model_limits) {  // the model's limits for the kinds not given
    const auto bounded = [](const Eigen::VectorXd& v) {
      return (v.array().abs() < std::numeric_limits<double>::infinity()).any();
    };
    if (limits.lower.size() == 0 && limits.upper.size() == 0 &&
        (bounded(robot.q_min()) || bounded(robot.q_max()))) {
      limits.lower = robot.q_min();
      limits.upper = robot.q_max();
    }
    if (limits.velocity.size() == 0 && bounded(robot.qdot_max())) limits.velocity = robot.qdot_max();
  }
  control::validate(limits, n);
  if (!o.q0_sample.empty()) {
    const control::PostureSampling sampling = parse_sampling(o.q0_sample, o.q0_seed.value_or(0));
    if (sampling.kind == control::PostureSampling::Kind::Around && q0s.empty())
      throw InvalidInput("--q0-sample around: needs --q0 (the configuration sampled around)");
    if (sampling.kind != control::PostureSampling::Kind::Around && limits.lower.size() == 0)
      throw InvalidInput("--q0-sample '" + o.q0_sample + "': " + o.robot +
                         " has no position limits; give --q-min and --q-max");
    try {
      const auto sampled =
          control::sample_postures(sampling, limits, q0s.empty() ? Eigen::VectorXd() : q0s.front());
      q0s.insert(q0s.end(), sampled.begin(), sampled.end());
    } catch (const InvalidInput& e) {
      throw InvalidInput("--q0-sample '" + o.q0_sample + "': " + e.what());
    }
  }
  if (limits.lower.size() > 0)
    for (std::size_t k = 0; k < q0s.size(); ++k)
      for (int j = 0; j < n; ++j)
        if (q0s[k](j) < limits.lower(j) || q0s[k](j) > limits.upper(j))
          throw InvalidInput("initial configuration #" + std::to_string(k + 1) + ": joint '" +
                             p.joint_names[static_cast<std::size_t>(j)] + "' at " + number_text(q0s[k](j)) +
                             " is outside its limits [" + number_text(limits.lower(j)) + ", " +
                             number_text(limits.upper(j)) + "]" +
                             (o.no_model_limits ? "" : " (--no-model-limits ignores the model's)"));
  if (o.dt && (!(*o.dt > 0.0) || !std::isfinite(*o.dt)))
    throw InvalidInput("--dt: expected a period > 0 s, got " + number_text(*o.dt));
  if (o.steps && *o.steps < 0)
    throw InvalidInput("--steps: expected N >= 0, got " + std::to_string(*o.steps));

  // Resolved settings shared by every case (a valid task file once q0 and the target are added).
  nlohmann::ordered_json base = {{"robot", o.robot},
                                 {"tip", tip},
                                 {"manipulability", o.manipulability},
                                 {"task-rows", task_text.substr(std::string("--task-rows ").size())},
                                 {"controller", controller},
                                 {"priority", o.priority},
                                 {"order", o.order},
                                 {"gain-M", gain_M},
                                 {"gain-x", o.gain_x}};
  if (p.acceleration) {
    base["gain-Md"] = o.gain_Md;
    base["gain-xd"] = o.gain_xd;
    if (p.priority == control::Priority::Secondary) base["nullspace-damping"] = o.nullspace_damping;
  }
  if (p.nullspace_law != control::NullspaceLaw::Projected) base["nullspace-law"] = o.nullspace_law;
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
  if (p.posture.size() > 0) {
    base["posture"] = list_text(p.posture);
    base["posture-gain"] = list_text(p.posture_gain);
  }
  base["damping"] = o.damping;
  base["damping-lambda"] = p.damping.lambda;
  base["damping-threshold"] = p.damping.threshold;
  if (o.hold_position) base["hold-position"] = true;
  if (o.no_model_limits) base["no-model-limits"] = true;

  // Cases: every q0 with every source (q0 outer), or pairwise.
  if (o.pair && q0s.size() != sources.size())
    throw InvalidInput("--pair: " + std::to_string(q0s.size()) + " initial configurations but " +
                       std::to_string(sources.size()) + " targets");
  const auto add_case = [&](const Eigen::VectorXd& q0, const Source& s) {
    TrackCase c;
    c.q0 = q0;
    c.reference = s.reference;
    c.t0 = s.t0;
    c.simulation.dt = o.dt.value_or(s.dt);
    c.simulation.steps = o.steps.value_or(s.steps);
    c.simulation.limits = limits;
    c.simulation.hold_initial_position = o.hold_position;
    c.settings = base;
    c.settings["q0"] = list_text(q0);
    c.settings.update(s.settings);
    c.settings["dt"] = c.simulation.dt;
    c.settings["steps"] = c.simulation.steps;
    p.cases.push_back(std::move(c));
  };
  if (o.pair) {
    for (std::size_t i = 0; i < q0s.size(); ++i) add_case(q0s[i], sources[i]);
  } else {
    for (const auto& q0 : q0s)
      for (const auto& s : sources) add_case(q0, s);
  }
  if (!o.shard.empty()) {
    const formats::Shard shard = formats::parse_shard(o.shard, "--shard");
    const formats::CaseRange range = formats::shard_range(p.cases.size(), shard);
    p.shard = formats::ShardInfo{shard, p.cases.size(), formats::batch_digest(settings_text(p))};
    keep_cases(p, range);
  }
  // The results are held in memory until written: refuse a batch that cannot fit (issue 18.8).
  double bytes = 0.0;
  for (const TrackCase& c : p.cases)
    bytes += 8.0 * (c.simulation.steps + 1.0) * (2.0 * n + dims.task_rows + dims.dim * dims.dim + 6.0);
  if (bytes > kMaxResultBytes)
    throw InvalidInput("the batch's results would take " + number_text(std::round(bytes / 1e8) / 10.0) +
                       " GB (" + std::to_string(p.cases.size()) + " runs of up to " +
                       std::to_string(p.cases.front().simulation.steps + 1) +
                       " samples), more than 4 GB: lower --steps or split the batch");
  return p;
}

std::string settings_text(const TrackProblem& p) {
  nlohmann::ordered_json all = nlohmann::ordered_json::array();
  for (const TrackCase& c : p.cases) all.push_back(c.settings);
  return all.dump();
}

void keep_cases(TrackProblem& p, formats::CaseRange range) {
  p.cases.erase(p.cases.begin() + static_cast<std::ptrdiff_t>(range.end), p.cases.end());
  p.cases.erase(p.cases.begin(), p.cases.begin() + static_cast<std::ptrdiff_t>(range.begin));
  p.first_case += range.begin;
}

namespace {

// The members the velocity settings share, set by name (not positionally: the settings structs grow).
template <class Settings>
Settings velocity_settings(const TrackProblem& p) {
  Settings s;
  s.priority = p.priority;
  s.gain_x = p.gain_x;
  s.damping = p.damping;
  return s;
}

}  // namespace

std::unique_ptr<control::Controller> make_controller(const TrackProblem& p, const control::Dimensions& dims) {
  using K = ControllerKind;
  switch (p.controller) {
    case K::Position:
      return std::make_unique<control::PositionTracking>(dims,
                                                         control::PositionSettings{p.gain_x, p.damping});
    case K::Geometric:
    case K::Euclidean:
    case K::Cholesky:
    case K::CholeskyJacobian: {
      if (p.acceleration) {
        control::AccelerationSettings s;
        s.priority = p.priority;
        s.stiffness_M = *p.gain_M;
        s.damping_M = p.gain_Md;
        s.stiffness_x = p.gain_x;
        s.damping_x = p.gain_xd;
        s.nullspace_damping = p.nullspace_damping;
        s.nullspace = p.nullspace_law;
        s.damping = p.damping;
        return std::make_unique<control::AccelerationTracking>(dims, std::move(s));
      }
      const std::map<K, control::Formulation> formulation = {
          {K::Geometric, control::Formulation::Geometric},
          {K::Euclidean, control::Formulation::Euclidean},
          {K::Cholesky, control::Formulation::Cholesky},
          {K::CholeskyJacobian, control::Formulation::CholeskyJacobian}};
      auto s = velocity_settings<control::TrackingSettings>(p);
      s.formulation = formulation.at(p.controller);
      s.gain_M = *p.gain_M;
      s.nullspace = p.nullspace_law;
      s.posture = p.posture;
      s.posture_gain = p.posture_gain;
      return std::make_unique<control::ManipulabilityTracking>(dims, std::move(s));
    }
    case K::Stein:
    case K::Volume:
    case K::LogVolume:
    case K::Compatibility: {
      const std::map<K, control::Objective> objective = {
          {K::Stein, control::Objective::SteinDivergence},
          {K::Volume, control::Objective::Volume},
          {K::LogVolume, control::Objective::LogVolume},
          {K::Compatibility, control::Objective::CompatibilityIndex}};
      auto s = velocity_settings<control::GradientSettings>(p);
      s.objective = objective.at(p.controller);
      s.alpha = p.alpha;
      return std::make_unique<control::GradientTracking>(dims, std::move(s));
    }
  }
  throw InvalidInput("unknown controller");
}

void rethrow_first(const std::vector<std::exception_ptr>& errors, std::size_t first) {
  for (std::size_t i = 0; i < errors.size(); ++i) {
    if (!errors[i]) continue;
    const std::string prefix = "run " + std::to_string(first + i) + ": ";
    try {
      std::rethrow_exception(errors[i]);
    } catch (const InvalidInput& e) {
      throw InvalidInput(prefix + e.what());
    } catch (const ModelError& e) {
      throw ModelError(prefix + e.what());
    } catch (const ComputationError& e) {
      throw ComputationError(prefix + e.what());
    }
  }
}

std::vector<TrackResult> simulate_all(const TrackProblem& p, int threads, const ToolContext* ctx) {
  const std::size_t count = p.cases.size();
  std::optional<Progress> progress;
  if (ctx != nullptr) progress.emplace(*ctx, "simulating", count, "runs");
  std::vector<TrackResult> results(count);
  std::vector<std::exception_ptr> errors(count);
  const int parallelism = threads > 0 ? threads : tbb::info::default_concurrency();
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism,
                            static_cast<std::size_t>(parallelism));
  tbb::parallel_for(
      tbb::blocked_range<std::size_t>(0, count), [&](const tbb::blocked_range<std::size_t>& range) {
        for (std::size_t i = range.begin(); i != range.end(); ++i) {
          try {
            control::RobotStateProvider provider(*p.robot, p.spec);
            const auto controller = make_controller(p, provider.dimensions());
            const TrackCase& c = p.cases[i];
            StepClock clock(c.simulation.steps);
            TimedProvider timed_provider(provider, clock);
            TimedController timed_controller(*controller, clock);
            results[i].trajectory =
                control::simulate(timed_provider, timed_controller, c.reference, c.q0, c.simulation);
            results[i].step_time = clock.times();
          } catch (...) {
            errors[i] = std::current_exception();
          }
          if (progress) progress->advance();
        }
      });
  rethrow_first(errors, p.first_case);
  return results;
}

formats::Trajectory to_trajectory(const TrackProblem& p, const std::vector<TrackResult>& results,
                                  const std::string& command, const std::string& output) {
  formats::Trajectory out;
  out.meta.robot = p.robot_name;
  out.meta.tip = p.spec.tips.front();
  out.meta.manipulability = p.spec.type == ManipulabilityType::Velocity ? "velocity"
                            : p.spec.type == ManipulabilityType::Force  ? "force"
                                                                        : "dynamic";
  out.meta.task_rows = p.spec.rows;
  out.meta.units = "SI";
  out.meta.command = command;
  out.shard = p.shard;
  const bool named =
      std::all_of(p.joint_names.begin(), p.joint_names.end(), [](const auto& s) { return !s.empty(); });
  if (named) out.meta.joint_names = p.joint_names;
  for (std::size_t i = 0; i < results.size(); ++i) {
    const control::Trajectory& r = results[i].trajectory;
    const TrackCase& c = p.cases[i];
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
    for (const auto& [key, value] : c.settings.items()) {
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
    run.meta.label = "case " + std::to_string(p.first_case + i);
    run.meta.settings = c.settings.dump();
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
