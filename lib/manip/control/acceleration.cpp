#include "manip/control/acceleration.hpp"

#include <cmath>
#include <string>
#include <utility>

#include "manip/error.hpp"
#include "manip/spd/mandel.hpp"

namespace manip::control {

AccelerationTracking::AccelerationTracking(const Dimensions& dims, AccelerationSettings settings)
    : settings_(std::move(settings)),
      dims_(dims),
      pinv_m_(dims.mandel(), dims.joints),
      pinv_x_(settings_.priority == Priority::Secondary ? dims.task_rows : 0, dims.joints),
      reference_(MandelVector::Zero(dims.mandel())),
      term_(MandelVector::Zero(dims.mandel())),
      work_(MandelVector::Zero(dims.mandel())),
      a_(Eigen::VectorXd::Zero(dims.joints)),
      ax_(Eigen::VectorXd::Zero(dims.task_rows)),
      tx_(Eigen::VectorXd::Zero(dims.task_rows)),
      tx2_(Eigen::VectorXd::Zero(dims.task_rows)) {
  validate(settings_.damping);
  if (settings_.priority == Priority::Secondary && dims.task_rows == 0)
    throw InvalidInput("acceleration tracking: Priority::Secondary needs a position task (task rows > 0)");
  if (!std::isfinite(settings_.nullspace_damping) || settings_.nullspace_damping < 0.0)
    throw InvalidInput("acceleration tracking: expected a finite nullspace damping >= 0");
}

void AccelerationTracking::compute(const TrackingState& state, const Target& target,
                                   Eigen::Ref<Eigen::VectorXd> qddot) {
  require_consistent(state, true);
  const int d = dims_.dim, r = dims_.task_rows;
  require_command(qddot, dims_.joints);
  // Eq:RefManipAcc: K_p vec(Log_M(M_hat)) + K_d vec(Mdot_hat - Mdot).
  const SymMatrix log = tracking_error(state, target);
  work_ = mandel::vec(log);
  settings_.stiffness_M.apply(work_, reference_);
  work_.setZero();
  work_.noalias() -= state.Jm * state.qdot;
  if (target.M_dot.size() > 0) {
    if (target.M_dot.rows() != d || target.M_dot.cols() != d || !target.M_dot.allFinite())
      throw InvalidInput("target: expected a finite desired ellipsoid velocity of size " + std::to_string(d));
    const SymMatrix mdot = target.M_dot;
    work_ += mandel::vec(mdot);
  }
  settings_.damping_M.apply(work_, term_);
  reference_ += term_;
  // Eq:InvManipAcc: a_M = Jm^+ (vec(Mddot) - Jm_dot qdot).
  work_ = reference_;
  work_.noalias() -= state.Jm_dot * state.qdot;
  pinv_m_.compute(state.Jm, settings_.damping);
  a_.noalias() = pinv_m_.matrix() * work_;
  if (settings_.priority == Priority::Main) {
    qddot = a_;
  } else {
    if (target.x.size() != r || !target.x.allFinite())
      throw InvalidInput("target: expected a finite desired task position of size " + std::to_string(r));
    tx_ = target.x - state.x;
    settings_.stiffness_x.apply(tx_, ax_);
    tx_.setZero();
    tx_.noalias() -= state.Jx * state.qdot;
    if (target.x_dot.size() > 0) {
      if (target.x_dot.size() != r || !target.x_dot.allFinite())
        throw InvalidInput("target: expected a finite desired task velocity of size " + std::to_string(r));
      tx_ += target.x_dot;
    }
    settings_.damping_x.apply(tx_, tx2_);
    ax_ += tx2_;
    if (target.x_ddot.size() > 0) {
      if (target.x_ddot.size() != r || !target.x_ddot.allFinite())
        throw InvalidInput("target: expected a finite desired task acceleration of size " +
                           std::to_string(r));
      ax_ += target.x_ddot;
    }
    ax_.noalias() -= state.Jx_dot * state.qdot;
    pinv_x_.compute(state.Jx, settings_.damping);
    a_ -= settings_.nullspace_damping * state.qdot;
    project_nullspace(state.Jx, pinv_x_, a_, tx_);
    qddot.noalias() = pinv_x_.matrix() * ax_;
    qddot += a_;
  }
  if (!qddot.allFinite()) throw ComputationError("controller: the command is not finite");
}

}  // namespace manip::control
