#include "manip/control/velocity.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "manip/error.hpp"
#include "manip/spd/cholesky.hpp"
#include "manip/spd/geometry.hpp"
#include "manip/spd/mandel.hpp"

namespace manip::control {
namespace {

void require_finite(const Eigen::Ref<const Eigen::VectorXd>& command) {
  if (!command.allFinite()) throw ComputationError("controller: the command is not finite");
}

double log_det(const Eigen::LLT<SymMatrix>& llt) {
  return 2.0 * llt.matrixLLT().diagonal().array().log().sum();
}

}  // namespace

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
      llt_(SymMatrix::Identity(dims.dim, dims.dim)),  // factorised: copies never read an unset info
      l_(SymMatrix::Zero(dims.dim, dims.dim)),
      dl_(l_),
      x_(l_) {
  validate(settings_.damping);
  const TrackingSettings& s = settings_;
  if (s.priority == Priority::Secondary && dims.task_rows == 0)
    throw InvalidInput("manipulability tracking: Priority::Secondary needs a position task (task rows > 0)");
  if (s.posture.size() > 0 || s.posture_gain.size() > 0) {
    if (s.priority != Priority::Main)
      throw InvalidInput("manipulability tracking: a posture objective needs Priority::Main");
    if (s.posture.size() != dims.joints || s.posture_gain.size() != dims.joints || !s.posture.allFinite() ||
        !s.posture_gain.allFinite() || s.posture_gain.minCoeff() < 0.0)
      throw InvalidInput("manipulability tracking: expected a finite posture and gains >= 0 of size " +
                         std::to_string(dims.joints));
  }
}

void ManipulabilityTracking::cholesky_jacobian_terms(const TrackingState& state, const Target& target) {
  // dL_k = L Phi(L^-1 dM_k L^-T), Phi = lower triangle with halved diagonal (spd::cholesky_derivative),
  // here on preallocated fixed-size buffers.
  llt_.compute(state.M);
  l_ = llt_.matrixL();
  dl_ = spd::cholesky(target.M) - l_;
  error_ = spd::cholesky_vec(dl_);
  for (int k = 0; k < dims_.joints; ++k) {
    x_ = mandel::mat(state.Jm.col(k));
    whiten(llt_, x_);  // L^-1 dM L^-T
    x_.triangularView<Eigen::StrictlyUpper>().setZero();
    x_.diagonal() *= 0.5;
    dl_.noalias() = l_ * x_;
    jac_.col(k) = spd::cholesky_vec(dl_);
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
  }
  switch (settings_.formulation) {
    case Formulation::Geometric:
      break;
    case Formulation::Euclidean: {
      const SymMatrix diff = target.M - state.M;
      error_ = mandel::vec(diff);
      break;
    }
    case Formulation::Cholesky: {
      const SymMatrix dl = spd::cholesky(target.M) - spd::cholesky(state.M);
      const SymMatrix dl2 = dl * dl.transpose();
      error_ = mandel::vec(dl2);
      break;
    }
    case Formulation::CholeskyJacobian:
      cholesky_jacobian_terms(state, target);
      jac = &jac_;
      break;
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

GradientTracking::GradientTracking(const Dimensions& dims, GradientSettings settings)
    : settings_(std::move(settings)),
      dims_(dims),
      pinv_x_(settings_.priority == Priority::Secondary ? dims.task_rows : 0, dims.joints),
      grad_(Eigen::VectorXd::Zero(dims.joints)),
      ex_(Eigen::VectorXd::Zero(dims.task_rows)),
      tx_(Eigen::VectorXd::Zero(dims.task_rows)),
      llt_m_(SymMatrix::Identity(dims.dim, dims.dim)),  // factorised: copies never read an unset info
      llt_hat_(llt_m_),
      llt_mid_(llt_m_),
      inv_(SymMatrix::Zero(dims.dim, dims.dim)),
      inv_mid_(inv_) {
  validate(settings_.damping);
  if (!std::isfinite(settings_.alpha) || !(settings_.alpha > 0.0))
    throw InvalidInput("gradient tracking: expected a finite alpha > 0");
  if (settings_.priority == Priority::Secondary && dims.task_rows == 0)
    throw InvalidInput("gradient tracking: Priority::Secondary needs a position task (task rows > 0)");
}

void GradientTracking::compute(const TrackingState& state, const Target& target,
                               Eigen::Ref<Eigen::VectorXd> qdot) {
  require_valid(state, false);
  require_command(qdot, dims_.joints);
  const int d = dims_.dim;
  double sign = 1.0;
  MandelVector dobj;        // vec(dObjective/dM)
  llt_m_.compute(state.M);  // SPD: require_valid
  switch (settings_.objective) {
    case Objective::SteinDivergence: {
      // Eq:SteinDiv, S(M_hat, M) = log det((M_hat + M) / 2) - (log det M_hat + log det M) / 2, and its
      // gradient in M, ((M + M_hat) / 2)^-1 / 2 - M^-1 / 2 (vec takes the symmetric part).
      require_desired_ellipsoid(target, d);
      llt_hat_.compute(target.M);
      inv_mid_ = 0.5 * (state.M + target.M);
      llt_mid_.compute(inv_mid_);
      value_ = log_det(llt_mid_) - 0.5 * (log_det(llt_hat_) + log_det(llt_m_));
      inv_.setIdentity();
      llt_m_.solveInPlace(inv_);
      inv_mid_.setIdentity();
      llt_mid_.solveInPlace(inv_mid_);
      inv_mid_ -= inv_;
      dobj = mandel::vec(inv_mid_);
      dobj *= 0.5;
      sign = -1.0;
      break;
    }
    case Objective::Volume:
    case Objective::LogVolume: {
      inv_.setIdentity();
      llt_m_.solveInPlace(inv_);
      const double logdet = log_det(llt_m_);
      dobj = mandel::vec(inv_);
      if (settings_.objective == Objective::Volume) {
        value_ = std::exp(0.5 * logdet);
        dobj *= 0.5 * value_;  // d sqrt(det M) = sqrt(det M) / 2 tr(M^-1 dM)
      } else {
        value_ = logdet;
      }
      break;
    }
    case Objective::CompatibilityIndex: {
      if (target.direction.size() != d || !target.direction.allFinite() || !(target.direction.norm() > 0.0))
        throw InvalidInput("target: expected a finite non-zero direction of size " + std::to_string(d));
      using Vec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxSpdDim, 1>;
      const Vec u = target.direction / target.direction.norm();
      const Vec w = llt_m_.solve(u);  // M^-1 u
      const double s = u.dot(w);
      value_ = 1.0 / std::sqrt(s);
      const SymMatrix ww = w * w.transpose();
      dobj = mandel::vec(ww);
      dobj *= 0.5 * std::pow(s, -1.5);  // dc = -s^-3/2 / 2 ds, ds = -tr(M^-1 u u^T M^-1 dM)
      break;
    }
  }
  grad_.noalias() = state.Jm.transpose() * dobj;
  if (settings_.priority == Priority::Main) {
    qdot = (sign * settings_.alpha) * grad_;
  } else {
    position_command(state, target, settings_.gain_x, ex_, tx_);
    pinv_x_.compute(state.Jx, settings_.damping);
    qdot = (sign * settings_.alpha) * grad_;
    project_nullspace(state.Jx, pinv_x_, qdot, tx_);
    qdot.noalias() += pinv_x_.matrix() * ex_;
  }
  require_finite(qdot);
}

}  // namespace manip::control
