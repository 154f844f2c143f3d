#include "manip/control/velocity.hpp"

#include <Eigen/Cholesky>
#include <cmath>
#include <string>
#include <utility>

#include "manip/error.hpp"
#include "manip/spd/cholesky.hpp"
#include "manip/spd/geometry.hpp"
#include "manip/spd/mandel.hpp"
#include "manip/spd/stein.hpp"

namespace manip::control {
namespace {

void require_target_M(const Target& target, int dim) {
  if (target.M.rows() != dim || target.M.cols() != dim)
    throw InvalidInput("target: expected a desired ellipsoid of size " + std::to_string(dim) + " x " +
                       std::to_string(dim));
  spd::require_spd(target.M, "desired manipulability ellipsoid");
}

void require_command(Eigen::Ref<Eigen::VectorXd> command, int joints) {
  if (command.size() != joints)
    throw InvalidInput("controller: expected a command of size " + std::to_string(joints));
}

void require_finite(const Eigen::Ref<const Eigen::VectorXd>& command) {
  if (!command.allFinite()) throw ComputationError("controller: the command is not finite");
}

}  // namespace

ManipulabilityTracking::ManipulabilityTracking(const Dimensions& dims, TrackingSettings settings)
    : settings_(std::move(settings)),
      dims_(dims),
      pinv_m_(dims.mandel(), dims.joints),
      pinv_x_(settings_.priority == Priority::Secondary ? dims.task_rows : 0, dims.joints),
      jac_(Eigen::MatrixXd::Zero(dims.mandel(), dims.joints)),
      error_(MandelVector::Zero(dims.mandel())),
      scaled_(MandelVector::Zero(dims.mandel())),
      v_(Eigen::VectorXd::Zero(dims.joints)),
      w_(Eigen::VectorXd::Zero(dims.mandel())),
      ex_(Eigen::VectorXd::Zero(dims.task_rows)),
      tx_(Eigen::VectorXd::Zero(dims.task_rows)) {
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

void ManipulabilityTracking::compute(const TrackingState& state, const Target& target,
                                     Eigen::Ref<Eigen::VectorXd> qdot) {
  require_valid(state, false);
  require_target_M(target, dims_.dim);
  require_command(qdot, dims_.joints);
  switch (settings_.formulation) {
    case Formulation::Geometric: {
      const SymMatrix log = spd::log(state.M, target.M);
      error_ = mandel::vec(log);
      jac_ = state.Jm;
      break;
    }
    case Formulation::Euclidean: {
      const SymMatrix diff = target.M - state.M;
      error_ = mandel::vec(diff);
      jac_ = state.Jm;
      break;
    }
    case Formulation::Cholesky: {
      const SymMatrix dl = spd::cholesky(target.M) - spd::cholesky(state.M);
      const SymMatrix dl2 = dl * dl.transpose();
      error_ = mandel::vec(dl2);
      jac_ = state.Jm;
      break;
    }
    case Formulation::CholeskyJacobian: {
      const SymMatrix l = spd::cholesky(state.M);
      const SymMatrix dl = spd::cholesky(target.M) - l;
      error_ = spd::cholesky_vec(dl);
      for (int k = 0; k < dims_.joints; ++k) {
        const SymMatrix dm = mandel::mat(state.Jm.col(k));
        const SymMatrix dlk = spd::cholesky_derivative(l, dm);
        jac_.col(k) = spd::cholesky_vec(dlk);
      }
      break;
    }
  }
  const Gain& gain = target.gain_M != nullptr ? *target.gain_M : settings_.gain_M;
  gain.apply(error_, scaled_);
  pinv_m_.compute(jac_, settings_.damping);
  v_.noalias() = pinv_m_.matrix() * scaled_;
  if (settings_.priority == Priority::Main) {
    qdot = v_;
    if (settings_.posture.size() > 0) {
      v_ = settings_.posture_gain.cwiseProduct(settings_.posture - state.q);
      project_nullspace(jac_, pinv_m_, v_, w_);
      qdot += v_;
    }
  } else {
    position_command(state, target, settings_.gain_x, ex_, tx_);
    pinv_x_.compute(state.Jx, settings_.damping);
    project_nullspace(state.Jx, pinv_x_, v_, tx_);
    qdot.noalias() = pinv_x_.matrix() * ex_;
    qdot += v_;
  }
  require_finite(qdot);
}

GradientTracking::GradientTracking(const Dimensions& dims, GradientSettings settings)
    : settings_(std::move(settings)),
      dims_(dims),
      pinv_x_(settings_.priority == Priority::Secondary ? dims.task_rows : 0, dims.joints),
      grad_(Eigen::VectorXd::Zero(dims.joints)),
      ex_(Eigen::VectorXd::Zero(dims.task_rows)),
      tx_(Eigen::VectorXd::Zero(dims.task_rows)) {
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
  MandelVector dobj;  // vec(dObjective/dM)
  switch (settings_.objective) {
    case Objective::SteinDivergence: {
      require_target_M(target, d);
      value_ = spd::stein_divergence(target.M, state.M);
      const SymMatrix g = spd::stein_gradient(state.M, target.M);  // S is symmetric in its arguments
      dobj = mandel::vec(g);
      sign = -1.0;
      break;
    }
    case Objective::Volume:
    case Objective::LogVolume: {
      const Eigen::LLT<SymMatrix> llt(state.M);
      const SymMatrix inv = llt.solve(SymMatrix::Identity(d, d));
      const double logdet = 2.0 * llt.matrixLLT().diagonal().array().log().sum();
      dobj = mandel::vec(inv);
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
      const Vec w = Eigen::LLT<SymMatrix>(state.M).solve(u);  // M^-1 u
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
