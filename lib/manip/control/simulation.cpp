#include "manip/control/simulation.hpp"

#include <cmath>
#include <cstdio>
#include <string>

#include "manip/error.hpp"
#include "manip/spd/geometry.hpp"

namespace manip::control {
namespace {

template <class T>
const T& sample(const std::vector<T>& channel, int step) {
  const auto i =
      static_cast<std::size_t>(step) < channel.size() ? static_cast<std::size_t>(step) : channel.size() - 1;
  return channel[i];
}

void check_channel(const std::vector<Eigen::VectorXd>& channel, int size, const char* name) {
  for (std::size_t i = 0; i < channel.size(); ++i)
    if (channel[i].size() != size || !channel[i].allFinite())
      throw InvalidInput(std::string("reference: ") + name + " sample " + std::to_string(i) + ": expected " +
                         std::to_string(size) + " finite entries");
}

void check_channel(const std::vector<SymMatrix>& channel, int dim, const char* name, bool spd) {
  for (std::size_t i = 0; i < channel.size(); ++i) {
    const std::string what = std::string("reference ") + name + " sample " + std::to_string(i);
    if (channel[i].rows() != dim || channel[i].cols() != dim)
      throw InvalidInput(what + ": expected a " + std::to_string(dim) + " x " + std::to_string(dim) +
                         " matrix");
    if (spd)
      spd::require_spd(channel[i], what.c_str());
    else
      spd::require_symmetric(channel[i], what.c_str());
  }
}

// "(a, b, c)" for messages.
std::string vector_text(const Eigen::VectorXd& v) {
  std::string text = "(";
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%.6g", v(i));
    text += (i > 0 ? ", " : "") + std::string(buffer);
  }
  return text + ")";
}

}  // namespace

Trajectory simulate(StateProvider& provider, Controller& controller, const Reference& reference,
                    const Eigen::Ref<const Eigen::VectorXd>& q0, const SimulationSettings& settings,
                    const Eigen::Ref<const Eigen::VectorXd>& qdot0) {
  const Dimensions dims = provider.dimensions();
  const int n = dims.joints, r = dims.task_rows, steps = settings.steps;
  if (!std::isfinite(settings.dt) || !(settings.dt > 0.0) || steps < 0)
    throw InvalidInput("simulation: expected dt > 0 and steps >= 0");
  if (q0.size() != n || !q0.allFinite())
    throw InvalidInput("simulation: expected an initial configuration of " + std::to_string(n) +
                       " finite entries");
  if (qdot0.size() != 0 && (qdot0.size() != n || !qdot0.allFinite()))
    throw InvalidInput("simulation: expected an initial velocity of " + std::to_string(n) +
                       " finite entries");
  validate(settings.limits, n);
  check_channel(reference.M, dims.dim, "M", true);
  check_channel(reference.M_dot, dims.dim, "M_dot", false);
  check_channel(reference.x, r, "x");
  check_channel(reference.x_dot, r, "x_dot");
  check_channel(reference.x_ddot, r, "x_ddot");
  check_channel(reference.direction, dims.dim, "direction");
  const bool acceleration = controller.order() == Controller::Order::Acceleration;

  TrackingState state(dims);
  Eigen::VectorXd q = q0, qdot = qdot0.size() == 0 ? Eigen::VectorXd::Zero(n) : Eigen::VectorXd(qdot0);
  Eigen::VectorXd command = Eigen::VectorXd::Zero(n), next = Eigen::VectorXd::Zero(n);
  Target target;
  Eigen::VectorXd held;

  Trajectory out;
  out.t.resize(steps + 1);
  out.q.resize(n, steps + 1);
  out.qdot.resize(n, steps + 1);
  out.x.resize(r, steps + 1);
  out.M.reserve(static_cast<std::size_t>(steps) + 1);
  out.distance.resize(reference.M.empty() ? 0 : steps + 1);
  const bool has_x = !reference.x.empty() || (settings.hold_initial_position && r > 0);
  out.position_error.resize(has_x ? steps + 1 : 0);
  out.joint_speed.resize(steps + 1);
  out.step_change.resize(steps + 1);
  out.limited = Eigen::Matrix<bool, Eigen::Dynamic, 1>::Constant(steps + 1, false);

  for (int t = 0; t <= steps; ++t) {
    try {
      provider.update(q, qdot, acceleration, state);
      if (t == 0 && reference.x.empty() && settings.hold_initial_position) held = state.x;
      if (!reference.M.empty()) target.M = sample(reference.M, t);
      if (!reference.M_dot.empty()) target.M_dot = sample(reference.M_dot, t);
      if (!reference.x.empty())
        target.x = sample(reference.x, t);
      else if (held.size() > 0)
        target.x = held;
      if (!reference.x_dot.empty()) target.x_dot = sample(reference.x_dot, t);
      if (!reference.x_ddot.empty()) target.x_ddot = sample(reference.x_ddot, t);
      if (!reference.direction.empty()) target.direction = sample(reference.direction, t);
      target.gain_M = reference.gain_M.empty() ? nullptr : &sample(reference.gain_M, t);

      out.t(t) = t * settings.dt;
      out.q.col(t) = q;
      out.qdot.col(t) = qdot;
      out.x.col(t) = state.x;
      if (!spd::is_spd(state.M))
        throw ComputationError(
            "the ellipsoid M is not positive definite at q = " + vector_text(q) +
            ": a singular configuration, or fewer joints move the tip than the ellipsoid has "
            "rows");
      out.M.push_back(state.M);
      if (out.distance.size() > 0) out.distance(t) = spd::distance(state.M, target.M);
      if (out.position_error.size() > 0) out.position_error(t) = (target.x - state.x).norm();
      out.joint_speed(t) = qdot.norm();
      if (!std::isfinite(out.joint_speed(t)))
        throw ComputationError(
            "non-finite joint speed |qdot| (it overflowed: a gain too high, or a diverging law)");
      out.step_change(t) = t == 0 ? 0.0 : (out.q.col(t) - out.q.col(t - 1)).cwiseAbs().maxCoeff();
      if (t == steps) break;

      controller.compute(state, target, command);
      if (acceleration) {
        next = qdot + settings.dt * command;
        out.limited(t + 1) = enforce_limits(settings.limits, q, settings.dt, next);
        qdot = next;
      } else {
        out.limited(t + 1) = enforce_limits(settings.limits, q, settings.dt, command);
        qdot = command;
      }
      q += settings.dt * qdot;
      if (!q.allFinite()) throw ComputationError("the configuration is not finite");
    } catch (const ComputationError& e) {
      throw ComputationError("simulation step " + std::to_string(t) + ": " + e.what());
    }
  }
  return out;
}

}  // namespace manip::control
