#include "manip/control/track_scenario.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <limits>
#include <thread>

#include "manip/control/acceleration_stack.hpp"
#include "manip/control/robot_state.hpp"
#include "manip/control/stack.hpp"
#include "manip/control/tasks.hpp"
#include "manip/error.hpp"
#include "manip/number_text.hpp"
#include "manip/spd/geometry.hpp"

namespace manip::control {
namespace {

// The name of a field in messages: the caller's, else the field's own (or `neutral` where given).
struct Names {
  const FieldNames& map;
  std::string operator()(const std::string& field, const std::string& neutral = "") const {
    const auto it = map.find(field);
    if (it != map.end()) return it->second;
    return neutral.empty() ? field : neutral;
  }
};

const std::vector<std::pair<std::string, TrackController>> kControllers = {
    {"geometric", TrackController::Geometric},  {"euclidean", TrackController::Euclidean},
    {"cholesky", TrackController::Cholesky},    {"cholesky-jacobian", TrackController::CholeskyJacobian},
    {"stein", TrackController::Stein},          {"volume", TrackController::Volume},
    {"log-volume", TrackController::LogVolume}, {"compatibility", TrackController::Compatibility},
    {"position", TrackController::Position}};

bool needs_ellipsoid(TrackController kind) {
  return kind != TrackController::Position && kind != TrackController::Volume &&
         kind != TrackController::LogVolume && kind != TrackController::Compatibility;
}

bool gradient(TrackController kind) {
  return kind == TrackController::Stein || kind == TrackController::Volume ||
         kind == TrackController::LogVolume || kind == TrackController::Compatibility;
}

void require_size(const Eigen::VectorXd& v, Eigen::Index size, const std::string& what,
                  const std::string& expected) {
  if (v.size() != size)
    throw InvalidInput(what + ": expected " + std::to_string(size) + " " + expected + ", got " +
                       std::to_string(v.size()));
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

// A target profile as the simulation takes it.
struct Source {
  Reference reference;
  double t0 = 0.0, dt = 0.01;
  int steps = 100;
};

// What validate() establishes and resolve() builds on.
struct Checked {
  ManipulabilitySpec spec;
  Dimensions dims;
  std::vector<Eigen::VectorXd> q0;
  std::vector<Source> sources;
  TrackController controller = TrackController::Geometric;
  Gain gain_M = Gain::scalar(1.0);
  Damping damping;
  Eigen::VectorXd posture_gain;
  JointLimits limits;
};

Checked check(const TrackScenario& s, const FieldNames& field_names) {
  const Names name{field_names};
  Checked c;
  const double gain_M = s.gain_M.value_or(1.0);
  if (s.gain_M && s.gain_M_diagonal.size() > 0)
    throw InvalidInput(name("gain_M") + " and " + name("gain_M_diagonal") + ": give one of them (" +
                       name("gain_M_diagonal") + " is the whole K_M)");
  if (!s.robot) throw InvalidInput(name("robot") + " is required");
  const Robot& robot = *s.robot;
  const int n = robot.num_joints();
  const std::string joints = "joint positions (" + s.robot_name + " has " + std::to_string(n) + " joints)";

  robot.body_index(s.tip);
  c.spec.type = s.type;
  c.spec.tips = {s.tip};
  c.spec.rows.clear();
  if (s.weights.size() > 0) {
    require_size(s.weights, n, name("weights"), "entries");
    if (!(s.weights.minCoeff() > 0.0))
      throw InvalidInput(name("weights") + ": expected positive limits, got " + list_text(s.weights));
    c.spec.weights = s.weights;
  }
  for (const double r : s.task_rows) {
    if (r != std::floor(r) || r < 0 || r > 5)
      throw InvalidInput(name("task_rows") + ": expected row indices in 0..5, got " + number_text(r));
    c.spec.rows.push_back(static_cast<int>(r));
  }
  const RobotStateProvider probe(robot, c.spec);
  const Dimensions dims = probe.dimensions();
  c.dims = dims;
  const std::string task_text = name("task_rows") + " " + list_text(s.task_rows);

  // Initial configurations.
  for (std::size_t i = 0; i < s.q0.size(); ++i)
    require_size(s.q0[i], n, name("q0") + " #" + std::to_string(i + 1), joints);
  c.q0 = s.q0;
  if (s.q0.empty() && !s.q0_sampling)
    throw InvalidInput(name("q0 or q0_sampling", name("q0") + " or " + name("q0_sampling")) + " is required");
  if (s.q0_seed && !s.q0_sampling) throw InvalidInput(name("q0_seed") + ": needs " + name("q0_sampling"));

  // Targets: paths, reference runs, or one fixed target.
  const bool paths = std::any_of(s.targets.begin(), s.targets.end(),
                                 [](const TrackTarget& t) { return t.kind == TrackTarget::Kind::Path; });
  const bool references =
      s.reference || std::any_of(s.targets.begin(), s.targets.end(),
                                 [](const TrackTarget& t) { return t.kind == TrackTarget::Kind::Reference; });
  if (paths && references)
    throw InvalidInput(name("path") + " and " + name("reference") + ": give one of them");
  for (const TrackTarget& target : s.targets) {
    Source source;
    const std::string& where = target.label;
    if (target.t.size() == 0) throw InvalidInput(where + ": no samples");
    if (target.kind == TrackTarget::Kind::Path) {
      const auto columns = target.x.empty() ? Eigen::Index{0} : target.x.front().size();
      if (columns != dims.task_rows)
        throw InvalidInput(where + ": " + std::to_string(columns) + " position columns, but the task (" +
                           task_text + ") has " + std::to_string(dims.task_rows) + " position rows");
    } else {
      if (target.M.empty() && target.x.empty())
        throw InvalidInput(where + ": expected an x or M channel to track");
      if (!target.M.empty()) {
        const auto got = target.M.front().rows();
        if (got != dims.dim)
          throw InvalidInput(where + "/M: " + std::to_string(got) + " x " + std::to_string(got) +
                             " ellipsoids, but the task of " + s.robot_name + " (" + task_text + ") gives " +
                             std::to_string(dims.dim) + " x " + std::to_string(dims.dim));
      }
      if (!target.x.empty() && target.x.front().size() != dims.task_rows)
        throw InvalidInput(where + "/x: " + std::to_string(target.x.front().size()) +
                           " columns, but the task (" + task_text + ") has " +
                           std::to_string(dims.task_rows) + " position rows");
    }
    source.reference.M = target.M;
    if (!target.x.empty()) {
      source.reference.x = target.x;
      source.reference.x_dot = finite_differences(target.x, target.t);
    }
    if (target.kind == TrackTarget::Kind::Reference && s.gain_M_precision != PrecisionGain::None) {
      if (!target.M_cov) throw InvalidInput(where + "/M_cov: missing, needed by " + name("gain_M_precision"));
      for (std::size_t k = 0; k < target.M_cov->size(); ++k) {
        try {
          source.reference.gain_M.push_back(
              Gain::precision((*target.M_cov)[k], gain_M, s.gain_M_precision == PrecisionGain::Diagonal));
        } catch (const InvalidInput& e) {
          throw InvalidInput(where + "/M_cov[" + std::to_string(k) + "]: " + e.what());
        }
      }
    }
    source.t0 = target.t(0);
    source.steps = static_cast<int>(target.t.size()) - 1;
    source.dt = target.dt;
    c.sources.push_back(std::move(source));
  }
  if (!references && s.gain_M_precision != PrecisionGain::None)
    throw InvalidInput(name("gain_M_precision") + ": needs a " + name("reference") + " with M_cov");
  if (c.sources.empty()) c.sources.emplace_back();

  // Fixed targets, added to every source.
  if (!s.target_M.empty() && s.target_q.size() > 0)
    throw InvalidInput(name("target_M") + " and " + name("target_q") + ": give one");
  std::optional<SymMatrix> fixed_M;
  if (!s.target_M.empty()) {
    const int dim = dims.dim;
    if (static_cast<int>(s.target_M.size()) != dim)
      throw InvalidInput(name("target_M") + ": expected a " + std::to_string(dim) + " x " +
                         std::to_string(dim) + " matrix (rows separated by ';'), got " +
                         std::to_string(s.target_M.size()) + " rows");
    SymMatrix m(dim, dim);
    for (int i = 0; i < dim; ++i) {
      const Eigen::VectorXd& row = s.target_M[static_cast<std::size_t>(i)];
      require_size(row, dim, name("target_M") + " row " + std::to_string(i + 1), "entries");
      m.row(i) = row.transpose();
    }
    spd::require_spd(m, name("target_M").c_str());
    fixed_M = m;
  }
  if (s.target_q.size() > 0) {
    require_size(s.target_q, n, name("target_q"), joints);
    fixed_M = manipulability(robot, c.spec, s.target_q);
    spd::require_spd(*fixed_M, (name("target_q") + ": the ellipsoid of this configuration").c_str());
  }
  if (s.direction.size() > 0) require_size(s.direction, dims.dim, name("direction"), "entries");
  for (auto& source : c.sources) {
    if (fixed_M) {
      if (!source.reference.M.empty())
        throw InvalidInput(name("target_M") + "/" + name("target_q") +
                           ": the reference already gives the ellipsoids");
      source.reference.M = {*fixed_M};
    }
    if (s.hold_position && !source.reference.x.empty())
      throw InvalidInput(name("hold_position") + ": the reference already gives the positions");
    if (s.direction.size() > 0) source.reference.direction = {s.direction};
  }
  const bool has_M = !c.sources.front().reference.M.empty();
  const bool has_x = !c.sources.front().reference.x.empty() || s.hold_position;
  if (!has_M && !has_x)
    throw InvalidInput("no target: give " + name("reference") + ", " + name("path") + ", " +
                       name("target_M") + ", " + name("target_q") + " or " + name("hold_position"));
  if (has_x && dims.task_rows == 0)
    throw InvalidInput("position target: the task (" + task_text + ") has no position rows (0..2)");

  // Controller.
  c.controller = s.controller.value_or(has_M ? TrackController::Geometric : TrackController::Position);
  const std::string controller = name("controller") + " " + controller_name(c.controller);
  const bool secondary = s.priority == Priority::Secondary;
  if (needs_ellipsoid(c.controller) && !has_M)
    throw InvalidInput(controller + ": needs a target ellipsoid (" + name("reference") + " with M, " +
                       name("target_M") + " or " + name("target_q") + ")");
  if ((c.controller == TrackController::Position || secondary) && !has_x)
    throw InvalidInput(
        (c.controller == TrackController::Position ? controller : name("priority") + " nullspace") +
        ": needs a position target (" + name("reference") + " with x, " + name("path") + " or " +
        name("hold_position") + ")");
  if (c.controller == TrackController::Compatibility && s.direction.size() == 0)
    throw InvalidInput(controller + ": needs " + name("direction"));
  if (s.acceleration && c.controller != TrackController::Geometric)
    throw InvalidInput(name("order") + " acceleration: only with " + name("controller") + " geometric");
  if (gradient(c.controller) && (s.gain_M_diagonal.size() > 0 || s.gain_M_precision != PrecisionGain::None))
    throw InvalidInput(controller + ": a gradient baseline takes a scalar " + name("gain_M") + " (alpha)");
  if (s.gain_M_diagonal.size() > 0) {
    require_size(s.gain_M_diagonal, dims.mandel(), name("gain_M_diagonal"), "entries");
    c.gain_M = Gain::diagonal(s.gain_M_diagonal);
  } else {
    c.gain_M = Gain::scalar(gain_M);
  }
  if (!(s.nullspace_damping >= 0.0) || !std::isfinite(s.nullspace_damping))
    throw InvalidInput(name("nullspace_damping") + ": must be finite and >= 0, got " +
                       std::to_string(s.nullspace_damping));
  // The law's name in messages: the caller's for it, if it has one ("law projected-jacobian" ->
  // "task-priority" for manip-track's flag), else law_name.
  const std::string law = name(std::string("law ") + law_name(s.nullspace_law), law_name(s.nullspace_law));
  if (s.nullspace_law != NullspaceLaw::Projected &&
      (!secondary || gradient(c.controller) || c.controller == TrackController::Position))
    throw InvalidInput(name("nullspace_law") + " " + law + ": only with " + name("priority") +
                       " nullspace and a manipulability tracking controller");
  if (s.acceleration && s.nullspace_law == NullspaceLaw::ProjectedJacobian)
    throw InvalidInput(name("nullspace_law") + " " + law + ": only with " + name("order") +
                       " velocity (the acceleration controller's laws are projected and task-priority)");
  Damping::Rule rule = s.damping;
  if (rule == Damping::Rule::ByLevel)
    rule = s.acceleration || s.damping_lambda || s.damping_threshold ? Damping::Rule::Adaptive
                                                                     : Damping::Rule::Relative;
  const Damping defaults = rule == Damping::Rule::Relative ? Damping::relative() : Damping{};
  c.damping.rule = rule;
  c.damping.lambda = s.damping_lambda.value_or(defaults.lambda);
  c.damping.threshold = s.damping_threshold.value_or(defaults.threshold);
  validate(c.damping);
  if (s.posture.size() > 0) {
    const bool tracking = !gradient(c.controller) && c.controller != TrackController::Position;
    if (!tracking || s.acceleration || secondary)
      throw InvalidInput(name("posture") + ": only with a manipulability controller, " + name("priority") +
                         " main, " + name("order") + " velocity");
    require_size(s.posture, n, name("posture"), joints);
    const Eigen::VectorXd gain = s.posture_gain.size() == 0 ? Eigen::VectorXd::Ones(1) : s.posture_gain;
    if (gain.size() != 1 && gain.size() != n)
      throw InvalidInput(name("posture_gain") + ": expected 1 or " + std::to_string(n) + " entries, got " +
                         std::to_string(gain.size()));
    c.posture_gain = gain.size() == 1 ? Eigen::VectorXd::Constant(n, gain(0)) : gain;
  } else if (s.posture_gain.size() > 0) {
    throw InvalidInput(name("posture_gain") + ": needs " + name("posture"));
  }

  // Limits: the given ones, and the model's for the kinds not given.
  JointLimits& limits = c.limits;
  limits = s.limits;
  if (limits.lower.size() > 0) require_size(limits.lower, n, name("q_min"), "entries");
  if (limits.upper.size() > 0) require_size(limits.upper, n, name("q_max"), "entries");
  if (limits.velocity.size() > 0) require_size(limits.velocity, n, name("qdot_max"), "entries");
  if (s.model_limits) {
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
  validate(limits, n);
  if (s.q0_sampling) {
    const std::string sampling = name("q0_sampling") + " '" + s.q0_sampling_label + "'";
    if (s.q0_sampling->kind == PostureSampling::Kind::Around && c.q0.empty())
      throw InvalidInput(name("q0_sampling") + " around: needs " + name("q0") +
                         " (the configuration sampled around)");
    if (s.q0_sampling->kind != PostureSampling::Kind::Around && limits.lower.size() == 0)
      throw InvalidInput(sampling + ": " + s.robot_name + " has no position limits; give " + name("q_min") +
                         " and " + name("q_max"));
    try {
      const auto sampled =
          sample_postures(*s.q0_sampling, limits, c.q0.empty() ? Eigen::VectorXd() : c.q0.front());
      c.q0.insert(c.q0.end(), sampled.begin(), sampled.end());
    } catch (const InvalidInput& e) {
      throw InvalidInput(sampling + ": " + e.what());
    }
  }
  if (limits.lower.size() > 0)
    for (std::size_t k = 0; k < c.q0.size(); ++k)
      for (int j = 0; j < n; ++j)
        if (c.q0[k](j) < limits.lower(j) || c.q0[k](j) > limits.upper(j))
          throw InvalidInput(
              "initial configuration #" + std::to_string(k + 1) + ": joint '" +
              robot.body(robot.joint_body(j)).joint_name + "' at " + number_text(c.q0[k](j)) +
              " is outside its limits [" + number_text(limits.lower(j)) + ", " +
              number_text(limits.upper(j)) + "]" +
              (s.model_limits ? " (" + name("model_limits", "model_limits = false") + " ignores the model's)"
                              : ""));
  if (s.dt && (!(*s.dt > 0.0) || !std::isfinite(*s.dt)))
    throw InvalidInput(name("dt") + ": expected a period > 0 s, got " + number_text(*s.dt));
  if (s.steps && *s.steps < 0)
    throw InvalidInput(name("steps") + ": expected N >= 0, got " + std::to_string(*s.steps));
  if (s.pair && c.q0.size() != c.sources.size())
    throw InvalidInput(name("pair") + ": " + std::to_string(c.q0.size()) + " initial configurations but " +
                       std::to_string(c.sources.size()) + " targets");
  return c;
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

class TimedProvider final : public StateProvider {
 public:
  TimedProvider(StateProvider& inner, StepClock& clock) : inner_(inner), clock_(clock) {}
  Dimensions dimensions() const override { return inner_.dimensions(); }
  void update(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& qdot,
              bool derivatives, TrackingState& state) override {
    const auto start = StepClock::Clock::now();
    inner_.update(q, qdot, derivatives, state);
    clock_.updated(StepClock::Clock::now() - start);
  }

 private:
  StateProvider& inner_;
  StepClock& clock_;
};

class TimedController final : public Controller {
 public:
  TimedController(Controller& inner, StepClock& clock) : inner_(inner), clock_(clock) {}
  Order order() const override { return inner_.order(); }
  void compute(const TrackingState& state, const Target& target,
               Eigen::Ref<Eigen::VectorXd> command) override {
    const auto start = StepClock::Clock::now();
    inner_.compute(state, target, command);
    clock_.computed(StepClock::Clock::now() - start);
  }

 private:
  Controller& inner_;
  StepClock& clock_;
};

}  // namespace

const std::vector<std::pair<std::string, TrackController>>& track_controllers() { return kControllers; }

const std::string& controller_name(TrackController kind) {
  for (const auto& [name, k] : kControllers)
    if (k == kind) return name;
  throw InvalidInput("unknown controller");
}

void TrackScenario::validate(const FieldNames& names) const { (void)check(*this, names); }

TrackBatch resolve(const TrackScenario& s, const FieldNames& names) {
  Checked c = check(s, names);
  TrackBatch b;
  b.robot = s.robot;
  b.spec = std::move(c.spec);
  b.dims = c.dims;
  b.controller = c.controller;
  b.priority = s.priority;
  b.acceleration = s.acceleration;
  b.gain_M = c.gain_M;
  b.alpha = s.gain_M.value_or(1.0);
  b.gain_x = Gain::scalar(s.gain_x);
  b.gain_Md = Gain::scalar(s.gain_Md);
  b.gain_xd = Gain::scalar(s.gain_xd);
  b.nullspace_law = s.nullspace_law;
  b.nullspace_damping = s.nullspace_damping;
  b.damping = c.damping;
  if (s.posture.size() > 0) {
    b.posture = s.posture;
    b.posture_gain = c.posture_gain;
  }
  b.limits = c.limits;
  b.q0 = std::move(c.q0);
  // Cases: every q0 with every source (q0 outer), or pairwise.
  const auto add_case = [&](std::size_t q, std::size_t t) {
    const Source& source = c.sources[t];
    TrackCase k;
    k.q0 = b.q0[q];
    k.reference = source.reference;
    k.t0 = source.t0;
    k.simulation.dt = s.dt.value_or(source.dt);
    k.simulation.steps = s.steps.value_or(source.steps);
    k.simulation.limits = b.limits;
    k.simulation.hold_initial_position = s.hold_position;
    k.q0_index = q;
    k.target_index = t;
    b.cases.push_back(std::move(k));
  };
  if (s.pair) {
    for (std::size_t i = 0; i < b.q0.size(); ++i) add_case(i, i);
  } else {
    for (std::size_t q = 0; q < b.q0.size(); ++q)
      for (std::size_t t = 0; t < c.sources.size(); ++t) add_case(q, t);
  }
  return b;
}

void TrackBatch::keep(std::size_t begin, std::size_t end) {
  cases.erase(cases.begin() + static_cast<std::ptrdiff_t>(end), cases.end());
  cases.erase(cases.begin(), cases.begin() + static_cast<std::ptrdiff_t>(begin));
  first_case += begin;
}

void TrackBatch::require_fits(double max_bytes, const FieldNames& field_names) const {
  const Names name{field_names};
  const double n = robot ? robot->num_joints() : 0;
  double bytes = 0.0;
  for (const TrackCase& c : cases)
    bytes += 8.0 * (c.simulation.steps + 1.0) * (2.0 * n + dims.task_rows + dims.dim * dims.dim + 6.0);
  if (bytes > max_bytes)
    throw InvalidInput("the batch's results would take " + number_text(std::round(bytes / 1e8) / 10.0) +
                       " GB (" + std::to_string(cases.size()) + " runs of up to " +
                       std::to_string(cases.front().simulation.steps + 1) + " samples), more than " +
                       number_text(max_bytes / 1e9) + " GB: lower " + name("steps") + " or split the batch");
}

std::unique_ptr<StackTracking> TrackBatch::make_stack() const {
  using K = TrackController;
  using Role = StackTracking::Role;
  if (acceleration) throw InvalidInput("track batch: acceleration order: make_acceleration_controller");
  const Robot& r = *robot;
  const int n = r.num_joints();
  // Levels: the position task (position, priority nullspace), the manipulability or gradient task, the
  // posture. The joint-space levels (J = I) are not damped, as in the controllers of velocity.hpp.
  const bool position = controller == K::Position || priority == Priority::Secondary;
  const int main_level = position ? 1 : 0;
  StackSettings settings;
  settings.law = nullspace_law;
  settings.damping = damping;
  const Damping undamped{Damping::Rule::None};
  if (gradient(controller)) settings.level_damping.emplace_back(main_level, undamped);
  // The posture task moves the joints of a positive gain (a zero gain leaves its joint to the level
  // above; none: no posture task).
  std::vector<int> postured;
  Eigen::VectorXd posture_gains(n);
  for (int j = 0; j < posture.size(); ++j)
    if (posture_gain(j) > 0.0) {
      posture_gains(static_cast<Eigen::Index>(postured.size())) = posture_gain(j);
      postured.push_back(j);
    }
  posture_gains.conservativeResize(static_cast<Eigen::Index>(postured.size()));
  if (!postured.empty()) settings.level_damping.emplace_back(main_level + 1, undamped);
  auto stack = std::make_unique<Stack>(r, settings);
  std::vector<Role> roles;
  if (position) {
    const RobotStateProvider probe(r, spec);
    std::vector<int> rows;
    for (const int i : probe.position_rows()) rows.push_back(spec.rows[static_cast<std::size_t>(i)]);
    stack->add(std::make_unique<PositionTask>("x", r, r.body_index(spec.tips.front()), rows, gain_x), 0);
    roles.push_back(Role::Position);
  }
  if (gradient(controller)) {
    const Objective objective = controller == K::Stein       ? Objective::SteinDivergence
                                : controller == K::Volume    ? Objective::Volume
                                : controller == K::LogVolume ? Objective::LogVolume
                                                             : Objective::CompatibilityIndex;
    stack->add(std::make_unique<GradientTask>("f", r, spec, objective, alpha), main_level);
    roles.push_back(Role::Gradient);
  } else if (controller != K::Position) {
    const Formulation formulation = controller == K::Geometric   ? Formulation::Geometric
                                    : controller == K::Euclidean ? Formulation::Euclidean
                                    : controller == K::Cholesky  ? Formulation::Cholesky
                                                                 : Formulation::CholeskyJacobian;
    stack->add(std::make_unique<ManipulabilityTask>("M", r, spec, formulation, gain_M), main_level);
    roles.push_back(Role::Manipulability);
  }
  Eigen::VectorXd posture_target(static_cast<Eigen::Index>(postured.size()));
  if (!postured.empty()) {
    for (std::size_t i = 0; i < postured.size(); ++i)
      posture_target(static_cast<Eigen::Index>(i)) = posture(postured[i]);
    stack->add(std::make_unique<PostureTask>("posture", n, postured, Gain::diagonal(posture_gains)),
               main_level + 1);
    roles.push_back(Role::Posture);
  }
  return std::make_unique<StackTracking>(std::move(stack), std::move(roles), spec, posture_target);
}

std::unique_ptr<AccelerationStackTracking> TrackBatch::make_acceleration_controller() const {
  using Role = AccelerationStackTracking::Role;
  if (!acceleration) throw InvalidInput("track batch: the velocity controllers are stacks (make_stack)");
  const Robot& r = *robot;
  AccelerationStackSettings settings;
  settings.law = nullspace_law;
  settings.damping = damping;
  settings.nullspace_damping = nullspace_damping;
  auto stack = std::make_unique<AccelerationStack>(r, settings);
  std::vector<Role> roles;
  int level = 0;
  if (priority == Priority::Secondary) {
    const RobotStateProvider probe(r, spec);
    std::vector<int> rows;
    for (const int i : probe.position_rows()) rows.push_back(spec.rows[static_cast<std::size_t>(i)]);
    stack->add(std::make_unique<PositionTask>("x", r, r.body_index(spec.tips.front()), rows, gain_x), level++,
               gain_xd);
    roles.push_back(Role::Position);
  }
  stack->add(std::make_unique<ManipulabilityTask>("M", r, spec, Formulation::Geometric, gain_M), level,
             gain_Md);
  roles.push_back(Role::Manipulability);
  return std::make_unique<AccelerationStackTracking>(std::move(stack), std::move(roles), spec);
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

TrackResult TrackBatch::simulate(std::size_t i) const {
  std::unique_ptr<AccelerationStackTracking> acceleration_stack;
  std::unique_ptr<StackTracking> stack;
  StateProvider* provider = nullptr;
  Controller* law = nullptr;
  if (acceleration) {
    acceleration_stack = make_acceleration_controller();
    provider = &acceleration_stack->provider();
    law = &acceleration_stack->controller();
  } else {
    stack = make_stack();
    provider = &stack->provider();
    law = &stack->controller();
  }
  const TrackCase& c = cases.at(i);
  StepClock clock(c.simulation.steps);
  TimedProvider timed_provider(*provider, clock);
  TimedController timed_controller(*law, clock);
  TrackResult result;
  result.trajectory = control::simulate(timed_provider, timed_controller, c.reference, c.q0, c.simulation);
  result.step_time = clock.times();
  return result;
}

std::vector<TrackResult> TrackBatch::simulate_all(int threads, const std::function<void()>& done) const {
  const std::size_t count = cases.size();
  std::vector<TrackResult> results(count);
  std::vector<std::exception_ptr> errors(count);
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  const std::size_t workers =
      std::min<std::size_t>(count, threads > 0 ? static_cast<std::size_t>(threads) : cores);
  std::atomic<std::size_t> next{0};
  const auto work = [&] {
    for (std::size_t i = next++; i < count; i = next++) {
      try {
        results[i] = simulate(i);
      } catch (...) {
        errors[i] = std::current_exception();
      }
      if (done) done();
    }
  };
  if (workers <= 1) {
    work();
  } else {
    std::vector<std::thread> pool;
    for (std::size_t w = 0; w < workers; ++w) pool.emplace_back(work);
    for (auto& t : pool) t.join();
  }
  rethrow_first(errors, first_case);
  return results;
}

}  // namespace manip::control
