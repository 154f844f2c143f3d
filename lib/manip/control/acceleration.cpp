#include "manip/control/acceleration.hpp"

#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "manip/error.hpp"
#include "manip/spd/mandel.hpp"

namespace manip::control {

namespace {

// The rows of the levels, after the checks of the settings (the constructor's messages).
std::vector<int> level_rows(const Dimensions& dims, const AccelerationSettings& settings) {
  validate(settings.damping);
  if (settings.priority == Priority::Secondary && dims.task_rows == 0)
    throw InvalidInput("acceleration tracking: Priority::Secondary needs a position task (task rows > 0)");
  if (!std::isfinite(settings.nullspace_damping) || settings.nullspace_damping < 0.0)
    throw InvalidInput("acceleration tracking: expected a finite nullspace damping >= 0");
  if (settings.priority == Priority::Secondary) return {dims.task_rows, dims.mandel()};
  return {dims.mandel()};
}

}  // namespace

AccelerationTracking::EllipsoidMetric::EllipsoidMetric(int dim)
    : llt(SymMatrix::Identity(dim, dim)),  // factorised: copies never read an unset info
      u_(SymMatrix::Zero(dim, dim)) {}

void AccelerationTracking::EllipsoidMetric::weigh(int /*level*/, Eigen::Ref<Eigen::MatrixXd> jn,
                                                  Eigen::Ref<Eigen::VectorXd> residual) {
  u_ = mandel::mat(residual);
  whiten(llt, u_);
  residual = mandel::vec(u_);
  for (Eigen::Index k = 0; k < jn.cols(); ++k) {
    u_ = mandel::mat(jn.col(k));
    whiten(llt, u_);
    jn.col(k) = mandel::vec(u_);
  }
}

AccelerationTracking::AccelerationTracking(const Dimensions& dims, AccelerationSettings settings)
    : settings_(std::move(settings)),
      dims_(dims),
      levels_(dims.joints, level_rows(dims, settings_)),
      metric_(dims.dim),
      reference_(MandelVector::Zero(dims.mandel())),
      term_(MandelVector::Zero(dims.mandel())),
      work_(MandelVector::Zero(dims.mandel())),
      tx_(Eigen::VectorXd::Zero(dims.task_rows)),
      tx2_(Eigen::VectorXd::Zero(dims.task_rows)) {
  for (int l = 0; l < levels_.num_levels(); ++l) levels_.damping(l) = settings_.damping;
}

void AccelerationTracking::position_acceleration(const TrackingState& state, const Target& target,
                                                 Eigen::Ref<Eigen::VectorXd> ax) {
  const int r = dims_.task_rows;
  if (target.x.size() != r || !target.x.allFinite())
    throw InvalidInput("target: expected a finite desired task position of size " + std::to_string(r));
  tx_ = target.x - state.x;
  settings_.stiffness_x.apply(tx_, ax);
  tx_.setZero();
  tx_.noalias() -= state.Jx * state.qdot;
  if (target.x_dot.size() > 0) {
    if (target.x_dot.size() != r || !target.x_dot.allFinite())
      throw InvalidInput("target: expected a finite desired task velocity of size " + std::to_string(r));
    tx_ += target.x_dot;
  }
  settings_.damping_x.apply(tx_, tx2_);
  ax += tx2_;
  if (target.x_ddot.size() > 0) {
    if (target.x_ddot.size() != r || !target.x_ddot.allFinite())
      throw InvalidInput("target: expected a finite desired task acceleration of size " + std::to_string(r));
    ax += target.x_ddot;
  }
  ax.noalias() -= state.Jx_dot * state.qdot;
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
  // Eq:InvManipAcc: the ellipsoid's level commands a_M = vec(Mddot) - Jm_dot qdot.
  const bool secondary = settings_.priority == Priority::Secondary;
  const int m = secondary ? 1 : 0;
  Eigen::VectorXd& a_m = levels_.command(m);
  a_m = reference_;
  a_m.noalias() -= state.Jm_dot * state.qdot;
  levels_.jacobian(m) = state.Jm;
  const bool metric = secondary && settings_.nullspace == NullspaceLaw::TaskPriority;
  if (secondary) {
    position_acceleration(state, target, levels_.command(0));
    levels_.jacobian(0) = state.Jx;
    if (metric) metric_.llt.compute(state.M);  // SPD: tracking_error checked it
  }
  levels_.solve(settings_.nullspace, settings_.nullspace_damping, state.qdot, metric ? &metric_ : nullptr,
                qddot);
  if (!qddot.allFinite()) throw ComputationError("controller: the command is not finite");
}

}  // namespace manip::control
