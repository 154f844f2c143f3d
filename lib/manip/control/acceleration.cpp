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
      pinv_jn_(dims.mandel(), dims.joints, nullspace_rank(dims)),
      reference_(MandelVector::Zero(dims.mandel())),
      term_(MandelVector::Zero(dims.mandel())),
      work_(MandelVector::Zero(dims.mandel())),
      a_(Eigen::VectorXd::Zero(dims.joints)),
      a0_(a_),
      ax_(Eigen::VectorXd::Zero(dims.task_rows)),
      tx_(Eigen::VectorXd::Zero(dims.task_rows)),
      tx2_(Eigen::VectorXd::Zero(dims.task_rows)),
      null_(Eigen::MatrixXd::Zero(dims.joints, dims.joints)),
      jn_(Eigen::MatrixXd::Zero(dims.mandel(), dims.joints)),
      llt_(SymMatrix::Identity(dims.dim, dims.dim)),  // factorised: copies never read an unset info
      u_(SymMatrix::Zero(dims.dim, dims.dim)) {
  validate(settings_.damping);
  if (settings_.priority == Priority::Secondary && dims.task_rows == 0)
    throw InvalidInput("acceleration tracking: Priority::Secondary needs a position task (task rows > 0)");
  if (!std::isfinite(settings_.nullspace_damping) || settings_.nullspace_damping < 0.0)
    throw InvalidInput("acceleration tracking: expected a finite nullspace damping >= 0");
}

void AccelerationTracking::position_acceleration(const TrackingState& state, const Target& target) {
  const int r = dims_.task_rows;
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
      throw InvalidInput("target: expected a finite desired task acceleration of size " + std::to_string(r));
    ax_ += target.x_ddot;
  }
  ax_.noalias() -= state.Jx_dot * state.qdot;
}

void AccelerationTracking::task_priority_acceleration(const TrackingState& state) {
  // W v = vec(L^-1 mat(v) L^-T), applied to work_ - Jm Jx^+ a_x and to the columns of Jm N.
  llt_.compute(state.M);  // SPD: tracking_error checked it
  null_.setIdentity();
  null_.noalias() -= pinv_x_.matrix() * state.Jx;
  a0_.noalias() = pinv_x_.matrix() * ax_;
  work_.noalias() -= state.Jm * a0_;
  u_ = mandel::mat(work_);
  whiten(llt_, u_);
  term_ = mandel::vec(u_);
  jn_.noalias() = state.Jm * null_;
  for (int k = 0; k < dims_.joints; ++k) {
    u_ = mandel::mat(jn_.col(k));
    whiten(llt_, u_);
    jn_.col(k) = mandel::vec(u_);
  }
  pinv_jn_.solve(jn_, settings_.damping, term_, a_);
}

void AccelerationTracking::compute(const TrackingState& state, const Target& target,
                                   Eigen::Ref<Eigen::VectorXd> qddot) {
  require_consistent(state, true);
  const int d = dims_.dim;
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
  if (settings_.priority == Priority::Main) {
    pinv_m_.solve(state.Jm, settings_.damping, work_, qddot);
  } else {
    position_acceleration(state, target);
    pinv_x_.compute(state.Jx, settings_.damping);
    if (settings_.nullspace == NullspaceLaw::Projected)
      pinv_m_.solve(state.Jm, settings_.damping, work_, a_);
    else
      task_priority_acceleration(state);
    a_ -= settings_.nullspace_damping * state.qdot;
    project_nullspace(state.Jx, pinv_x_, a_, tx_);
    qddot.noalias() = pinv_x_.matrix() * ax_;
    qddot += a_;
  }
  if (!qddot.allFinite()) throw ComputationError("controller: the command is not finite");
}

}  // namespace manip::control
