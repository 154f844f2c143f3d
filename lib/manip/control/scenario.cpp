#include "manip/control/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <set>
#include <string>

#include "manip/error.hpp"
#include "manip/spd/geometry.hpp"

namespace manip::control {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

std::string number(double x) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.6g", x);
  return buffer;
}

std::string where(std::size_t i, const TaskSpec& t) {
  return "tasks[" + std::to_string(i) + "] '" + t.name + "'";
}

bool valid_name(const std::string& name) {
  return !name.empty() && std::all_of(name.begin(), name.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.' || c == '-';
  });
}

int link_body(const Robot& robot, const std::string& link, const std::string& at) {
  for (int b = 0; b < robot.num_bodies(); ++b)
    if (robot.body(b).name == link) return b;
  throw InvalidInput(at + ": links: no link '" + link + "' in " + robot.source());
}

int joint_index(const Robot& robot, const std::string& joint, const std::string& at) {
  for (int j = 0; j < robot.num_joints(); ++j)
    if (robot.body(robot.joint_body(j)).joint_name == joint) return j;
  throw InvalidInput(at + ": joints: no moving joint '" + joint + "' in " + robot.source());
}

ManipulabilitySpec manipulability_spec(const TaskSpec& t) {
  ManipulabilitySpec spec;
  spec.type = t.type;
  spec.center_of_mass = t.center_of_mass;
  if (!t.center_of_mass) spec.tips = t.links;
  spec.rows = t.rows.empty() ? (t.center_of_mass ? task_rows::translation : task_rows::full) : t.rows;
  spec.grasp = t.grasp;
  spec.weights = t.weights;
  return spec;
}

Gain fixed_gain(const GainSpec& g) {
  switch (g.kind) {
    case GainSpec::Kind::Diagonal:
      return Gain::diagonal(g.diagonal);
    case GainSpec::Kind::Full:
      return Gain::full(g.full);
    case GainSpec::Kind::Scalar:
    case GainSpec::Kind::Precision:
      break;
  }
  return Gain::scalar(g.scalar);
}

std::unique_ptr<Task> make_task(const Scenario& s, const TaskSpec& t, const std::string& at) {
  const Robot& robot = *s.robot;
  const Gain gain = fixed_gain(t.gain);
  const auto one_link = [&]() {
    if (t.links.size() != 1) throw InvalidInput(at + ": links: expected one link");
    return t.links.front() == "com" ? kCenterOfMass : link_body(robot, t.links.front(), at);
  };
  const std::vector<int> position_rows = t.rows.empty() ? std::vector<int>{0, 1, 2} : t.rows;
  switch (t.kind) {
    case TaskSpec::Kind::Position:
      return std::make_unique<PositionTask>(t.name, robot, one_link(), position_rows, gain);
    case TaskSpec::Kind::Orientation: {
      const int body = one_link();
      if (body == kCenterOfMass) throw InvalidInput(at + ": links: the centre of mass has no orientation");
      return std::make_unique<OrientationTask>(t.name, robot, body, gain);
    }
    case TaskSpec::Kind::RelativePosition:
      if (t.links.size() != 2) throw InvalidInput(at + ": links: expected two links (y = p_0 - p_1)");
      return std::make_unique<RelativePositionTask>(t.name, robot, link_body(robot, t.links[0], at),
                                                    link_body(robot, t.links[1], at), position_rows, gain);
    case TaskSpec::Kind::Manipulability:
    case TaskSpec::Kind::Gradient: {
      if (t.center_of_mass != t.links.empty())
        throw InvalidInput(at + ": links: give the tips, or center_of_mass without links");
      for (const auto& link : t.links) link_body(robot, link, at);
      const ManipulabilitySpec spec = manipulability_spec(t);
      if (t.kind == TaskSpec::Kind::Gradient)
        return std::make_unique<GradientTask>(t.name, robot, spec, t.objective, t.gain.scalar);
      return std::make_unique<ManipulabilityTask>(t.name, robot, spec, t.formulation, gain);
    }
    case TaskSpec::Kind::Posture: {
      std::vector<int> selected;
      if (t.joints.empty())
        for (int j = 0; j < robot.num_joints(); ++j) selected.push_back(j);
      for (const auto& joint : t.joints) selected.push_back(joint_index(robot, joint, at));
      return std::make_unique<PostureTask>(t.name, robot.num_joints(), selected, gain, t.derivative_gain);
    }
  }
  throw InvalidInput(at + ": unknown kind");
}

}  // namespace

JointLimits Scenario::effective_limits() const {
  JointLimits out = limits;
  if (!model_limits) return out;
  const bool bounded =
      (robot->q_min().array() > -kInfinity).any() || (robot->q_max().array() < kInfinity).any();
  if (out.lower.size() == 0 && bounded) {
    out.lower = robot->q_min();
    out.upper = robot->q_max();
  }
  if (out.velocity.size() == 0 && (robot->qdot_max().array() < kInfinity).any())
    out.velocity = robot->qdot_max();
  return out;
}

void Scenario::validate() const {
  if (!robot) throw InvalidInput("robot: missing");
  const int n = robot->num_joints();
  if (tasks.empty()) throw InvalidInput("tasks: expected at least one task");
  std::set<std::string> names;
  for (std::size_t i = 0; i < tasks.size(); ++i) {
    const TaskSpec& t = tasks[i];
    if (!valid_name(t.name))
      throw InvalidInput("tasks[" + std::to_string(i) +
                         "]: name: expected letters, digits, '_', '.' or '-', got '" + t.name + "'");
    if (!names.insert(t.name).second) throw InvalidInput(where(i, t) + ": name: given twice");
    if (t.priority < 0) throw InvalidInput(where(i, t) + ": priority: expected >= 0");
    if (t.gain.kind == GainSpec::Kind::Precision && t.reference.gains.empty())
      throw InvalidInput(where(i, t) + ": gain: a precision gain needs a reference with a covariance");
    if (t.kind == TaskSpec::Kind::Gradient && t.gain.kind != GainSpec::Kind::Scalar)
      throw InvalidInput(where(i, t) + ": gain: a gradient task takes a scalar step alpha");
  }
  control::validate(limits, n);
  if (!std::isfinite(dt) || !(dt > 0.0)) throw InvalidInput("simulation: dt: expected a period > 0 s");
  if (steps < 0) throw InvalidInput("simulation: steps: expected N >= 0");
  if (q0.empty()) throw InvalidInput("q0: expected at least one initial configuration");
  const JointLimits bounds = effective_limits();
  for (std::size_t k = 0; k < q0.size(); ++k) {
    const std::string at = "q0[" + std::to_string(k) + "]";
    if (q0[k].size() != n || !q0[k].allFinite())
      throw InvalidInput(at + ": expected " + std::to_string(n) + " finite joint positions (" +
                         robot->source() + " has " + std::to_string(n) + " joints), got " +
                         std::to_string(q0[k].size()));
    if (bounds.lower.size() == 0) continue;
    for (int j = 0; j < n; ++j)
      if (q0[k](j) < bounds.lower(j) || q0[k](j) > bounds.upper(j))
        throw InvalidInput(at + ": joint '" + robot->body(robot->joint_body(j)).joint_name + "' at " +
                           number(q0[k](j)) + " is outside its limits [" + number(bounds.lower(j)) + ", " +
                           number(bounds.upper(j)) + "]");
  }
  // Each task's construction and every reference sample against the task measured at the first q0.
  StackState state(*robot);
  state.update(q0.front(), Eigen::VectorXd::Zero(n));
  for (std::size_t i = 0; i < tasks.size(); ++i) {
    const TaskSpec& t = tasks[i];
    try {
      const auto task = make_task(*this, t, where(i, t));
      if (t.kind != TaskSpec::Kind::Posture)
        for (const auto& joint : t.joints) joint_index(*robot, joint, where(i, t));
      task->measure(state);
      for (std::size_t k = 0; k < t.reference.samples.size(); ++k) {
        try {
          task->compare(t.reference.samples[k]);
        } catch (const InvalidInput& e) {
          throw InvalidInput(where(i, t) + ": reference sample " + std::to_string(k) +
                             (t.source.empty() ? "" : " (" + t.source + ")") + ": " + e.what());
        }
      }
      for (const Gain& g : t.reference.gains)
        if (g.size() != 0 && g.size() != task->rows())
          throw InvalidInput(where(i, t) + ": gain: a per-sample gain of size " + std::to_string(g.size()) +
                             " for " + std::to_string(task->rows()) + " rows");
    } catch (const ComputationError& e) {
      throw InvalidInput(where(i, t) + ": undefined at q0[0]: " + e.what());
    } catch (const InvalidInput& e) {
      const std::string what = e.what();
      if (what.rfind("tasks[", 0) == 0) throw;
      throw InvalidInput(where(i, t) + ": " + what);
    } catch (const ModelError& e) {
      throw InvalidInput(where(i, t) + ": " + e.what());
    }
  }
}

std::unique_ptr<Stack> Scenario::build_stack() const {
  validate();
  StackSettings settings;
  settings.law = law;
  settings.damping = damping;
  settings.limits = effective_limits();
  settings.dt = dt;
  auto stack = std::make_unique<Stack>(*robot, settings);
  for (std::size_t i = 0; i < tasks.size(); ++i) {
    const TaskSpec& t = tasks[i];
    std::vector<int> joints;
    if (t.kind != TaskSpec::Kind::Posture)
      for (const auto& joint : t.joints) joints.push_back(joint_index(*robot, joint, where(i, t)));
    stack->add(make_task(*this, t, where(i, t)), t.priority, std::move(joints));
  }
  return stack;
}

StackTrajectory Scenario::simulate(std::size_t index) const {
  if (index >= q0.size()) throw InvalidInput("scenario: case " + std::to_string(index) + " out of range");
  const auto stack = build_stack();
  std::vector<TaskReference> references;
  for (const TaskSpec& t : tasks) references.push_back(t.reference);
  return control::simulate(*stack, references, q0[index], steps);
}

}  // namespace manip::control
