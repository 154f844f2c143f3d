#include "manip/control/position.hpp"

#include <string>
#include <utility>

#include "manip/error.hpp"

namespace manip::control {

PositionTracking::PositionTracking(const Dimensions& dims, PositionSettings settings)
    : settings_(std::move(settings)),
      dims_(dims),
      pinv_(dims.task_rows, dims.joints),
      ex_(Eigen::VectorXd::Zero(dims.task_rows)),
      scratch_(Eigen::VectorXd::Zero(dims.task_rows)) {
  validate(settings_.damping);
  if (dims.task_rows < 1) throw InvalidInput("position tracking: needs a position task (task rows > 0)");
}

void PositionTracking::compute(const TrackingState& state, const Target& target,
                               Eigen::Ref<Eigen::VectorXd> qdot) {
  // Only x and Jx are read: unlike require_valid, a singular ellipsoid M is no reason to stop.
  if (state.x.size() != dims_.task_rows || !state.x.allFinite() || qdot.size() != dims_.joints)
    throw InvalidInput("position tracking: expected a finite task position of size " +
                       std::to_string(dims_.task_rows) + " and a command of size " +
                       std::to_string(dims_.joints));
  position_command(state, target, settings_.gain_x, ex_, scratch_);
  pinv_.compute(state.Jx, settings_.damping);
  qdot.noalias() = pinv_.matrix() * ex_;
  if (!qdot.allFinite()) throw ComputationError("position tracking: the command is not finite");
}

}  // namespace manip::control
