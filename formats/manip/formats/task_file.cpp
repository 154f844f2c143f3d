#include "manip/formats/task_file.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <map>
#include <memory>
#include <set>

#include "manip/error.hpp"
#include "manip/formats/channel.hpp"
#include "manip/formats/robot_spec.hpp"
#include "manip/formats/text_file.hpp"
#include "manip/formats/trajectory_file.hpp"
#include "manip/kinematics/assembly.hpp"
#include "manip/number_text.hpp"

namespace manip::formats {
namespace {

using control::TaskSpec;
using nlohmann::json;

// Typed access to the document with errors "<source>: <JSON pointer>: <expectation>".
struct Reader {
  std::string source;
  std::filesystem::path base;
  std::vector<std::filesystem::path> inputs;

  [[noreturn]] void fail(const std::string& at, const std::string& what) const {
    throw FileError(source + ": " + (at.empty() ? "/" : at) + ": " + what);
  }
  void keys(const json& j, const std::string& at, const std::set<std::string>& allowed) const {
    if (!j.is_object()) fail(at, "expected an object");
    for (const auto& [key, value] : j.items())
      if (!allowed.contains(key)) fail(at + "/" + key, "unknown key");
  }
  double number(const json& j, const std::string& at) const {
    if (!j.is_number() || !std::isfinite(j.get<double>())) fail(at, "expected a finite number");
    return j.get<double>();
  }
  int integer(const json& j, const std::string& at) const {
    if (!j.is_number_integer()) fail(at, "expected an integer");
    return j.get<int>();
  }
  bool boolean(const json& j, const std::string& at) const {
    if (!j.is_boolean()) fail(at, "expected true or false");
    return j.get<bool>();
  }
  std::string string(const json& j, const std::string& at) const {
    if (!j.is_string()) fail(at, "expected a string");
    return j.get<std::string>();
  }
  Eigen::VectorXd vector(const json& j, const std::string& at) const {
    if (!j.is_array() || j.empty()) fail(at, "expected a non-empty array of numbers");
    Eigen::VectorXd v(static_cast<Eigen::Index>(j.size()));
    for (std::size_t i = 0; i < j.size(); ++i)
      v(static_cast<Eigen::Index>(i)) = number(j[i], at + "/" + std::to_string(i));
    return v;
  }
  Eigen::MatrixXd matrix(const json& j, const std::string& at) const {
    if (!j.is_array() || j.empty() || !j.front().is_array()) fail(at, "expected an array of rows");
    const auto cols = static_cast<Eigen::Index>(j.front().size());
    Eigen::MatrixXd m(static_cast<Eigen::Index>(j.size()), cols);
    for (std::size_t r = 0; r < j.size(); ++r) {
      const Eigen::VectorXd row = vector(j[r], at + "/" + std::to_string(r));
      if (row.size() != cols)
        fail(at + "/" + std::to_string(r), "expected " + std::to_string(cols) + " entries");
      m.row(static_cast<Eigen::Index>(r)) = row.transpose();
    }
    return m;
  }
  std::vector<int> integers(const json& j, const std::string& at) const {
    if (!j.is_array() || j.empty()) fail(at, "expected a non-empty array of integers");
    std::vector<int> v;
    for (std::size_t i = 0; i < j.size(); ++i) v.push_back(integer(j[i], at + "/" + std::to_string(i)));
    return v;
  }
  std::vector<std::string> strings(const json& j, const std::string& at) const {
    if (!j.is_array() || j.empty()) fail(at, "expected a non-empty array of strings");
    std::vector<std::string> v;
    for (std::size_t i = 0; i < j.size(); ++i) v.push_back(string(j[i], at + "/" + std::to_string(i)));
    return v;
  }
  template <class T>
  T choice(const json& j, const std::string& at, const std::map<std::string, T>& choices) const {
    const std::string s = string(j, at);
    const auto it = choices.find(s);
    if (it == choices.end()) {
      std::string names;
      for (const auto& c : choices) names += (names.empty() ? "" : ", ") + c.first;
      fail(at, "unknown value '" + s + "' (expected one of " + names + ")");
    }
    return it->second;
  }
  std::filesystem::path path(const json& j, const std::string& at) {
    const std::filesystem::path p = base / string(j, at);
    inputs.push_back(p);
    return p;
  }
};

Eigen::Isometry3d pose(const Reader& r, const json& j, const std::string& at) {
  r.keys(j, at, {"position", "rpy"});
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  if (j.contains("position")) {
    const Eigen::VectorXd p = r.vector(j["position"], at + "/position");
    if (p.size() != 3) r.fail(at + "/position", "expected 3 numbers (m)");
    t.translation() = p;
  }
  if (j.contains("rpy")) {
    const Eigen::VectorXd a = r.vector(j["rpy"], at + "/rpy");
    if (a.size() != 3) r.fail(at + "/rpy", "expected roll, pitch, yaw (rad)");
    t.linear() = (Eigen::AngleAxisd(a(2), Eigen::Vector3d::UnitZ()) *
                  Eigen::AngleAxisd(a(1), Eigen::Vector3d::UnitY()) *
                  Eigen::AngleAxisd(a(0), Eigen::Vector3d::UnitX()))
                     .toRotationMatrix();
  }
  return t;
}

Robot load_model(Reader& r, const json& j, const std::string& at, bool floating_base) {
  const std::string model = r.string(j, at);
  if (!is_planar_spec(model)) return load_robot(r.path(j, at).string(), floating_base);
  if (floating_base) r.fail(at, "a planar arm has no floating base");
  return load_robot(model);
}

std::shared_ptr<const Robot> read_robot(Reader& r, const json& doc, std::string& name) {
  const bool floating = doc.contains("floating_base") && r.boolean(doc["floating_base"], "/floating_base");
  if (doc.contains("robot") == doc.contains("robots")) r.fail("", "expected one of 'robot' and 'robots'");
  if (doc.contains("robot")) {
    name = r.string(doc["robot"], "/robot");
    return std::make_shared<const Robot>(load_model(r, doc["robot"], "/robot", floating));
  }
  const json& list = doc["robots"];
  if (!list.is_array() || list.empty()) r.fail("/robots", "expected a non-empty array of robots");
  if (floating) r.fail("/floating_base", "placed robots are fixed; give one 'robot' for a floating base");
  std::vector<Robot> models;
  std::vector<Placement> placements;
  models.reserve(list.size());
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string at = "/robots/" + std::to_string(i);
    r.keys(list[i], at, {"name", "model", "base"});
    if (!list[i].contains("name") || !list[i].contains("model")) r.fail(at, "expected 'name' and 'model'");
    models.push_back(load_model(r, list[i]["model"], at + "/model", false));
    Placement p;
    p.name = r.string(list[i]["name"], at + "/name");
    if (list[i].contains("base")) p.base = pose(r, list[i]["base"], at + "/base");
    placements.push_back(p);
    name += (name.empty() ? "" : ",") + p.name;
  }
  for (std::size_t i = 0; i < placements.size(); ++i) placements[i].robot = &models[i];
  try {
    return std::make_shared<const Robot>(assemble(placements));
  } catch (const InvalidInput& e) {
    r.fail("/robots", e.what());
  }
}

// Samples of a reference channel, on the scenario's time grid; the feed-forward of a position channel by
// finite differences.
void read_reference(Reader& r, const json& j, const std::string& at, TaskSpec& task, double& dt, int& steps,
                    bool& grid_from_file) {
  r.keys(j, at, {"file", "run", "channel"});
  if (!j.contains("file") || !j.contains("channel")) r.fail(at, "expected 'file' and 'channel'");
  const std::filesystem::path file = r.path(j["file"], at + "/file");
  const int index = j.contains("run") ? r.integer(j["run"], at + "/run") : 0;
  const std::string channel = r.string(j["channel"], at + "/channel");
  const Trajectory trajectory = read_trajectory(file);
  if (index < 0 || index >= static_cast<int>(trajectory.runs.size()))
    r.fail(at + "/run", file.string() + " has " + std::to_string(trajectory.runs.size()) + " run(s)");
  const Run& run = trajectory.runs[static_cast<std::size_t>(index)];
  char label[32];
  std::snprintf(label, sizeof label, "/runs/%04d", index);
  task.source = file.string() + ": " + label + "/" + channel;
  // The time grid: uniform, and the scenario's (nothing silently re-timed).
  const Eigen::VectorXd& t = run.t;
  if (t.size() >= 2) {
    const double step = uniform_time_step(t, file.string() + ": " + label + "/t");
    if (!grid_from_file) {
      dt = step;
      steps = static_cast<int>(t.size()) - 1;
      grid_from_file = true;
    } else if (std::abs(step - dt) > 1e-9 * std::max(1.0, dt)) {
      throw FileError(file.string() + ": " + label + "/t: time step " + number_text(step) +
                      " s, but the scenario runs at dt = " + number_text(dt) + " s");
    }
  }
  const auto ellipsoid = [&](const std::vector<SymMatrix>* ellipsoids,
                             const std::vector<MandelMatrix>* covariances) {
    if (!ellipsoids) r.fail(at + "/channel", task.source + ": no such channel in " + channels_of(run));
    for (const auto& m : *ellipsoids)
      task.reference.samples.push_back(control::TaskTarget{{}, {}, m, {}, nullptr});
    if (task.gain.kind != control::GainSpec::Kind::Precision) return;
    if (!covariances) r.fail(at, task.source + "_cov: missing, needed by the precision gain");
    for (std::size_t k = 0; k < covariances->size(); ++k) {
      try {
        task.reference.gains.push_back(
            control::Gain::precision((*covariances)[k], task.gain.scalar, task.gain.precision_diagonal));
      } catch (const InvalidInput& e) {
        throw FileError(task.source + "_cov[" + std::to_string(k) + "]: " + e.what());
      }
    }
  };
  const auto rows = [&](const Eigen::MatrixXd* values, bool velocity) {
    if (!values) r.fail(at + "/channel", task.source + ": no such channel in " + channels_of(run));
    for (Eigen::Index k = 0; k < values->rows(); ++k) {
      control::TaskTarget target;
      target.value = values->row(k).transpose();
      if (velocity)
        target.velocity =
            k + 1 < values->rows()
                ? Eigen::VectorXd((values->row(k + 1) - values->row(k)).transpose() / (t(k + 1) - t(k)))
                : Eigen::VectorXd::Zero(values->cols());
      task.reference.samples.push_back(std::move(target));
    }
  };
  if (channel == "q") {
    rows(run.q ? &*run.q : nullptr, false);
    return;
  }
  ChannelName name;
  try {
    name = parse_channel(channel, at);
  } catch (const InvalidInput&) {
    r.fail(at + "/channel", "expected x, M, q, tasks/NAME/value or tasks/NAME/M, got '" + channel + "'");
  }
  // A position's feed-forward is the finite difference of its reference (x; a task's value read by a
  // position or relative-position task); a quaternion's or a posture's has none.
  using K = TaskSpec::Kind;
  if (name.kind == ChannelName::Kind::Spd)
    ellipsoid(spd_channel(run, name), spd_covariance(run, name));
  else
    rows(euclidean_channel(run, name),
         name.task.empty() || task.kind == K::Position || task.kind == K::RelativePosition);
}

control::GainSpec read_gain(const Reader& r, const json& j, const std::string& at) {
  control::GainSpec g;
  if (j.is_number()) {
    g.scalar = r.number(j, at);
    return g;
  }
  r.keys(j, at, {"diagonal", "full", "precision", "scale"});
  if (j.contains("diagonal")) {
    g.kind = control::GainSpec::Kind::Diagonal;
    g.diagonal = r.vector(j["diagonal"], at + "/diagonal");
  } else if (j.contains("full")) {
    g.kind = control::GainSpec::Kind::Full;
    g.full = r.matrix(j["full"], at + "/full");
  } else if (j.contains("precision")) {
    g.kind = control::GainSpec::Kind::Precision;
    g.precision_diagonal =
        r.choice<bool>(j["precision"], at + "/precision", {{"diagonal", true}, {"full", false}});
    g.scalar = j.contains("scale") ? r.number(j["scale"], at + "/scale") : 1.0;
  } else {
    r.fail(at, "expected a number, or one of 'diagonal', 'full', 'precision'");
  }
  if (j.contains("scale") && g.kind != control::GainSpec::Kind::Precision)
    r.fail(at + "/scale", "only with 'precision'");
  return g;
}

TaskSpec read_task(Reader& r, const json& j, const std::string& at, const Robot& robot, double& dt,
                   int& steps, bool& grid_from_file) {
  r.keys(j, at,
         {"name", "type", "priority", "link", "links", "rows", "joints", "ellipsoid", "center_of_mass",
          "grasp", "actuator_limits", "formulation", "objective", "gain", "derivative_gain", "target", "hold",
          "reference", "direction"});
  if (!j.contains("name") || !j.contains("type")) r.fail(at, "expected 'name' and 'type'");
  TaskSpec t;
  using K = TaskSpec::Kind;
  t.name = r.string(j["name"], at + "/name");
  t.kind = r.choice<K>(j["type"], at + "/type",
                       {{"position", K::Position},
                        {"orientation", K::Orientation},
                        {"relative_position", K::RelativePosition},
                        {"manipulability", K::Manipulability},
                        {"posture", K::Posture},
                        {"gradient", K::Gradient}});
  if (j.contains("priority")) t.priority = r.integer(j["priority"], at + "/priority");
  if (j.contains("link") && j.contains("links")) r.fail(at, "give 'link' or 'links', not both");
  if (j.contains("link")) t.links = {r.string(j["link"], at + "/link")};
  if (j.contains("links")) t.links = r.strings(j["links"], at + "/links");
  if (j.contains("rows")) t.rows = r.integers(j["rows"], at + "/rows");
  if (j.contains("joints")) t.joints = r.strings(j["joints"], at + "/joints");
  if (j.contains("ellipsoid"))
    t.type = r.choice<ManipulabilityType>(j["ellipsoid"], at + "/ellipsoid",
                                          {{"velocity", ManipulabilityType::Velocity},
                                           {"force", ManipulabilityType::Force},
                                           {"dynamic", ManipulabilityType::Dynamic}});
  if (j.contains("center_of_mass")) t.center_of_mass = r.boolean(j["center_of_mass"], at + "/center_of_mass");
  if (j.contains("grasp")) t.grasp = r.matrix(j["grasp"], at + "/grasp");
  if (j.contains("actuator_limits")) {
    t.weights = r.vector(j["actuator_limits"], at + "/actuator_limits");
    if (t.weights.size() != robot.num_joints() || !(t.weights.minCoeff() > 0.0))
      r.fail(at + "/actuator_limits", "expected " + std::to_string(robot.num_joints()) + " positive limits");
  }
  if (j.contains("formulation"))
    t.formulation =
        r.choice<control::Formulation>(j["formulation"], at + "/formulation",
                                       {{"geometric", control::Formulation::Geometric},
                                        {"euclidean", control::Formulation::Euclidean},
                                        {"cholesky", control::Formulation::Cholesky},
                                        {"cholesky-jacobian", control::Formulation::CholeskyJacobian}});
  if (j.contains("objective"))
    t.objective = r.choice<control::Objective>(j["objective"], at + "/objective",
                                               {{"stein", control::Objective::SteinDivergence},
                                                {"volume", control::Objective::Volume},
                                                {"log-volume", control::Objective::LogVolume},
                                                {"compatibility", control::Objective::CompatibilityIndex}});
  if (j.contains("gain")) t.gain = read_gain(r, j["gain"], at + "/gain");
  if (j.contains("derivative_gain"))
    t.derivative_gain = r.number(j["derivative_gain"], at + "/derivative_gain");
  const int given = static_cast<int>(j.contains("target")) + static_cast<int>(j.contains("reference")) +
                    static_cast<int>(j.contains("hold") && r.boolean(j["hold"], at + "/hold"));
  const bool needs_target = t.kind != K::Gradient || t.objective == control::Objective::SteinDivergence;
  if (needs_target && given != 1) r.fail(at, "expected one of 'target', 'reference' and \"hold\": true");
  if (!needs_target && given != 0) r.fail(at, "this objective takes no target");
  if (j.contains("target")) {
    control::TaskTarget target;
    if (t.kind == K::Manipulability || t.kind == K::Gradient)
      target.M = r.matrix(j["target"], at + "/target");
    else
      target.value = r.vector(j["target"], at + "/target");
    t.reference.samples = {target};
  }
  if (j.contains("reference"))
    read_reference(r, j["reference"], at + "/reference", t, dt, steps, grid_from_file);
  if (j.contains("direction")) {
    const Eigen::VectorXd u = r.vector(j["direction"], at + "/direction");
    if (t.reference.samples.empty()) t.reference.samples.emplace_back();
    for (auto& s : t.reference.samples) s.direction = u;
  }
  return t;
}

}  // namespace

TaskFile parse_task_file(std::string_view text, const std::string& source,
                         const std::filesystem::path& base) {
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::parse_error& e) {
    throw FileError(source + ": not a JSON document (byte " + std::to_string(e.byte) + ")");
  }
  Reader r{source, base, {}};
  r.keys(doc, "",
         {"format", "version", "robot", "robots", "floating_base", "limits", "solver", "q0", "simulation",
          "tasks"});
  if (!doc.contains("format") || doc["format"] != kTaskFormat)
    r.fail("/format", std::string("expected \"") + kTaskFormat + "\"");
  if (!doc.contains("version") || !doc["version"].is_number_integer() ||
      doc["version"].get<int>() != kTaskVersion)
    r.fail("/version", "expected " + std::to_string(kTaskVersion));
  TaskFile out;
  control::Scenario& s = out.scenario;
  s.robot = read_robot(r, doc, out.robot_name);
  const int n = s.robot->num_joints();

  bool grid_from_file = false;
  if (doc.contains("simulation")) {
    const json& sim = doc["simulation"];
    r.keys(sim, "/simulation", {"dt", "steps"});
    if (sim.contains("dt")) {
      s.dt = r.number(sim["dt"], "/simulation/dt");
      if (!(s.dt > 0.0)) r.fail("/simulation/dt", "expected a period > 0 s");
      grid_from_file = true;  // references must then be on this grid
    }
  }
  int steps = s.steps;
  if (!doc.contains("tasks") || !doc["tasks"].is_array() || doc["tasks"].empty())
    r.fail("/tasks", "expected a non-empty array of tasks");
  for (std::size_t i = 0; i < doc["tasks"].size(); ++i)
    s.tasks.push_back(
        read_task(r, doc["tasks"][i], "/tasks/" + std::to_string(i), *s.robot, s.dt, steps, grid_from_file));
  s.steps = steps;
  if (doc.contains("simulation") && doc["simulation"].contains("steps")) {
    s.steps = r.integer(doc["simulation"]["steps"], "/simulation/steps");
    if (s.steps < 0) r.fail("/simulation/steps", "expected N >= 0");
  }

  if (!doc.contains("q0")) r.fail("/q0", "expected the initial configuration(s)");
  const json& q0 = doc["q0"];
  if (q0.is_array() && !q0.empty() && q0.front().is_array()) {
    for (std::size_t k = 0; k < q0.size(); ++k) s.q0.push_back(r.vector(q0[k], "/q0/" + std::to_string(k)));
  } else {
    s.q0.push_back(r.vector(q0, "/q0"));
  }
  if (doc.contains("solver")) {
    const json& sol = doc["solver"];
    r.keys(sol, "/solver", {"law", "damping", "damping_lambda", "damping_threshold"});
    if (sol.contains("law"))
      s.law = r.choice<control::NullspaceLaw>(sol["law"], "/solver/law",
                                              {{"projected", control::NullspaceLaw::Projected},
                                               {"task-priority", control::NullspaceLaw::TaskPriority}});
    if (sol.contains("damping"))
      s.damping.rule = r.choice<control::Damping::Rule>(sol["damping"], "/solver/damping",
                                                        {{"none", control::Damping::Rule::None},
                                                         {"constant", control::Damping::Rule::Constant},
                                                         {"adaptive", control::Damping::Rule::Adaptive},
                                                         {"relative", control::Damping::Rule::Relative},
                                                         {"by-level", control::Damping::Rule::ByLevel}});
    else if (sol.contains("damping_lambda") || sol.contains("damping_threshold"))
      s.damping.rule = control::Damping::Rule::Adaptive;  // the parameters of the rule before by-level
    if (s.damping.rule == control::Damping::Rule::Relative) s.damping = control::Damping::relative();
    if (s.damping.rule == control::Damping::Rule::ByLevel &&
        (sol.contains("damping_lambda") || sol.contains("damping_threshold")))
      r.fail("/solver/damping",
             "the by-level rule takes no damping_lambda or damping_threshold (each level's "
             "rule has its own); name the rule: adaptive, relative or constant");
    if (sol.contains("damping_lambda"))
      s.damping.lambda = r.number(sol["damping_lambda"], "/solver/damping_lambda");
    if (sol.contains("damping_threshold"))
      s.damping.threshold = r.number(sol["damping_threshold"], "/solver/damping_threshold");
  }
  if (doc.contains("limits")) {
    const json& lim = doc["limits"];
    r.keys(lim, "/limits", {"model", "q_min", "q_max", "qdot_max"});
    if (lim.contains("model")) s.model_limits = r.boolean(lim["model"], "/limits/model");
    const auto sized = [&](const char* key) {
      const Eigen::VectorXd v = r.vector(lim[key], std::string("/limits/") + key);
      if (v.size() != n) r.fail(std::string("/limits/") + key, "expected " + std::to_string(n) + " entries");
      return v;
    };
    if (lim.contains("q_min") != lim.contains("q_max")) r.fail("/limits", "give q_min and q_max together");
    if (lim.contains("q_min")) {
      s.limits.lower = sized("q_min");
      s.limits.upper = sized("q_max");
    }
    if (lim.contains("qdot_max")) s.limits.velocity = sized("qdot_max");
  }
  s.validate();
  out.inputs = std::move(r.inputs);
  return out;
}

TaskFile read_task_file(const std::filesystem::path& path) {
  return parse_task_file(read_text_file(path), path.string(), path.parent_path());
}

}  // namespace manip::formats
