#include "manip/control/velocity.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "manip/control/manipulability_terms.hpp"
#include "manip/error.hpp"
#include "manip/spd/cholesky.hpp"
#include "manip/spd/geometry.hpp"
#include "manip/spd/mandel.hpp"

namespace manip::control {
namespace {

void require_finite(const Eigen::Ref<const Eigen::VectorXd>& command) {
  if (!command.allFinite()) throw ComputationError("controller: the command is not finite");
}

}  // namespace

const char* law_name(NullspaceLaw law) {
  switch (law) {
    case NullspaceLaw::Projected:
      return "projected";
    case NullspaceLaw::TaskPriority:
      return "task-priority";
    case NullspaceLaw::ProjectedJacobian:
      return "projected-jacobian";
  }
  return "unknown";
}

int nullspace_rank(const Dimensions& dims) {
  return std::min(std::min(dims.mandel(), dims.joints), std::max(dims.joints - dims.task_rows, 0));
}

ManipulabilityTracking::ManipulabilityTracking(const Dimensions& dims, TrackingSettings settings)
    : settings_(std::move(settings)),
      dims_(dims),
      pinv_m_(dims.mandel(), dims.joints),
      pinv_x_(settings_.priority == Priority::Secondary ? dims.task_rows : 0, dims.joints),
      pinv_jn_(dims.mandel(), dims.joints, nullspace_rank(dims)),
      jac_(Eigen::MatrixXd::Zero(dims.mandel(), dims.joints)),
      null_(Eigen::MatrixXd::Zero(dims.joints, dims.joints)),
      jn_(jac_),
      error_(MandelVector::Zero(dims.mandel())),
      scaled_(MandelVector::Zero(dims.mandel())),
      scratch_(MandelVector::Zero(dims.mandel())),
      v_(Eigen::VectorXd::Zero(dims.joints)),
      w_(Eigen::VectorXd::Zero(dims.joints)),
      ex_(Eigen::VectorXd::Zero(dims.task_rows)),
      tx_(Eigen::VectorXd::Zero(dims.task_rows)),
      terms_(dims.dim) {
  validate(settings_.damping);
  const TrackingSettings& s = settings_;
  if (s.priority == Priority::Secondary && dims.task_rows == 0)
    throw InvalidInput("manipulability tracking: Priority::Secondary needs a position task (task rows > 0)");
  if (s.nullspace == NullspaceLaw::TaskPriority)
    throw InvalidInput(
        "manipulability tracking: NullspaceLaw::TaskPriority is the stack's law (stack.hpp); this controller "
        "has Projected and ProjectedJacobian");
  if (s.posture.size() > 0 || s.posture_gain.size() > 0) {
    if (s.priority != Priority::Main)
      throw InvalidInput("manipulability tracking: a posture objective needs Priority::Main");
    if (s.posture.size() != dims.joints || s.posture_gain.size() != dims.joints || !s.posture.allFinite() ||
        !s.posture_gain.allFinite() || s.posture_gain.minCoeff() < 0.0)
      throw InvalidInput("manipulability tracking: expected a finite posture and gains >= 0 of size " +
                         std::to_string(dims.joints));
  }
}

void ManipulabilityTracking::compute(const TrackingState& state, const Target& target,
                                     Eigen::Ref<Eigen::VectorXd> qdot) {
  require_command(qdot, dims_.joints);
  const Eigen::MatrixXd* jac = &state.Jm;
  if (settings_.formulation == Formulation::Geometric) {
    require_consistent(state, false);
    const SymMatrix log = tracking_error(state, target);
    error_ = mandel::vec(log);
  } else {
    require_valid(state, false);
    require_desired_ellipsoid(target, dims_.dim);
    formulation_error(settings_.formulation, state.M, target.M, state.Jm, terms_, error_, jac_);
    if (settings_.formulation == Formulation::CholeskyJacobian) jac = &jac_;
  }
  const Gain& gain = target.gain_M != nullptr ? *target.gain_M : settings_.gain_M;
  gain.apply(error_, scaled_);
  const Damping& damping = settings_.damping;
  if (settings_.priority == Priority::Main) {
    if (settings_.posture.size() == 0) {
      pinv_m_.solve(*jac, damping, scaled_, qdot);
    } else {
      pinv_m_.compute(*jac, damping);
      qdot.noalias() = pinv_m_.matrix() * scaled_;
      v_ = settings_.posture_gain.cwiseProduct(settings_.posture - state.q);
      project_nullspace(*jac, pinv_m_, v_, scratch_);
      qdot += v_;
    }
  } else {
    position_command(state, target, settings_.gain_x, ex_, tx_);
    if (settings_.nullspace == NullspaceLaw::Projected) {
      // Jx^+ ex + (I - Jx^+ Jx) v = v + Jx^+ (ex - Jx v), v = J^+ K_M e: two solves, no J^+ formed.
      pinv_m_.solve(*jac, damping, scaled_, v_);
      tx_ = ex_;
      tx_.noalias() -= state.Jx * v_;
      pinv_x_.solve(state.Jx, damping, tx_, qdot);
      qdot += v_;
    } else {
      pinv_x_.compute(state.Jx, damping);
      null_.setIdentity();
      null_.noalias() -= pinv_x_.matrix() * state.Jx;
      jn_.noalias() = *jac * null_;
      pinv_jn_.solve(jn_, damping, scaled_, w_);
      qdot.noalias() = pinv_x_.matrix() * ex_;
      qdot.noalias() += null_ * w_;
    }
  }
  require_finite(qdot);
}

}  // namespace manip::control
