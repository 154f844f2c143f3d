#include "manip/control/state.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "manip/error.hpp"
#include "manip/spd/geometry.hpp"

namespace manip::control {

TrackingState::TrackingState(const Dimensions& d) : dims(d) {
  if (d.dim < 1 || d.dim > kMaxSpdDim || d.joints < 1 || d.task_rows < 0)
    throw InvalidInput(
        "tracking state: expected 1 <= D <= 6, n >= 1 and r >= 0, got D = " + std::to_string(d.dim) +
        ", n = " + std::to_string(d.joints) + ", r = " + std::to_string(d.task_rows));
  const int n = d.joints, m = d.mandel(), r = d.task_rows;
  q = Eigen::VectorXd::Zero(n);
  qdot = Eigen::VectorXd::Zero(n);
  M = SymMatrix::Identity(d.dim, d.dim);
  Jm = Eigen::MatrixXd::Zero(m, n);
  Jm_dot = Eigen::MatrixXd::Zero(m, n);
  x = Eigen::VectorXd::Zero(r);
  Jx = Eigen::MatrixXd::Zero(r, n);
  Jx_dot = Eigen::MatrixXd::Zero(r, n);
}

void require_consistent(const TrackingState& s, bool derivatives) {
  const int n = s.dims.joints, m = s.dims.mandel(), r = s.dims.task_rows, d = s.dims.dim;
  const bool shapes =
      s.q.size() == n && s.qdot.size() == n && s.M.rows() == d && s.M.cols() == d && s.Jm.rows() == m &&
      s.Jm.cols() == n && s.x.size() == r && s.Jx.rows() == r && s.Jx.cols() == n &&
      (!derivatives ||
       (s.Jm_dot.rows() == m && s.Jm_dot.cols() == n && s.Jx_dot.rows() == r && s.Jx_dot.cols() == n));
  if (!shapes) throw InvalidInput("tracking state: a buffer does not have the sizes of its dimensions");
  const bool finite = s.q.allFinite() && s.qdot.allFinite() && s.Jm.allFinite() && s.x.allFinite() &&
                      s.Jx.allFinite() && (!derivatives || (s.Jm_dot.allFinite() && s.Jx_dot.allFinite()));
  if (!finite) throw InvalidInput("tracking state: non-finite entries");
}

void require_valid(const TrackingState& s, bool derivatives) {
  require_consistent(s, derivatives);
  spd::require_spd(s.M, "current manipulability ellipsoid");
}

namespace {

void require_desired_size(const Target& target, int dim) {
  if (target.M.rows() != dim || target.M.cols() != dim)
    throw InvalidInput("target: expected a desired ellipsoid of size " + std::to_string(dim) + " x " +
                       std::to_string(dim));
}

}  // namespace

void require_desired_ellipsoid(const Target& target, int dim) {
  require_desired_size(target, dim);
  spd::require_spd(target.M, "desired manipulability ellipsoid");
}

void require_command(const Eigen::Ref<const Eigen::VectorXd>& command, int joints) {
  if (command.size() != joints)
    throw InvalidInput("controller: expected a command of size " + std::to_string(joints));
}

SymMatrix tracking_error(const TrackingState& s, const Target& target) {
  require_desired_size(target, s.dims.dim);
  try {
    return spd::log(s.M, target.M);
  } catch (const InvalidInput&) {
    spd::require_spd(s.M, "current manipulability ellipsoid");
    require_desired_ellipsoid(target, s.dims.dim);
    throw;
  }
}

void whiten(const Eigen::LLT<SymMatrix>& llt, SymMatrix& u) {
  llt.matrixL().solveInPlace(u);
  u.transposeInPlace();
  llt.matrixL().solveInPlace(u);
}

void position_command(const TrackingState& state, const Target& target, const Gain& gain,
                      Eigen::Ref<Eigen::VectorXd> ex, Eigen::Ref<Eigen::VectorXd> scratch) {
  const int r = state.dims.task_rows;
  if (target.x.size() != r)
    throw InvalidInput("target: expected a desired task position of size " + std::to_string(r));
  if (!target.x.allFinite()) throw InvalidInput("target: non-finite desired task position");
  scratch = target.x - state.x;
  gain.apply(scratch, ex);
  if (target.x_dot.size() > 0) {
    if (target.x_dot.size() != r || !target.x_dot.allFinite())
      throw InvalidInput("target: expected a finite desired task velocity of size " + std::to_string(r));
    ex += target.x_dot;
  }
}

void validate(const JointLimits& limits, int joints) {
  const auto sized = [joints](const Eigen::VectorXd& v) { return v.size() == 0 || v.size() == joints; };
  if (!sized(limits.lower) || !sized(limits.upper) || !sized(limits.velocity))
    throw InvalidInput("joint limits: expected " + std::to_string(joints) + " entries or none");
  if (limits.lower.size() != limits.upper.size())
    throw InvalidInput("joint limits: lower and upper bounds must be given together");
  if (limits.lower.hasNaN() || limits.upper.hasNaN() || limits.velocity.hasNaN())
    throw InvalidInput("joint limits: NaN bound");
  if (limits.lower.size() > 0 && (limits.upper - limits.lower).minCoeff() < 0.0)
    throw InvalidInput("joint limits: a lower bound exceeds its upper bound");
  if (limits.velocity.size() > 0 && !(limits.velocity.minCoeff() > 0.0))
    throw InvalidInput("joint limits: velocity limits must be > 0");
}

bool enforce_limits(const JointLimits& limits, const Eigen::Ref<const Eigen::VectorXd>& q, double dt,
                    Eigen::Ref<Eigen::VectorXd> qdot) {
  bool changed = false;
  if (limits.velocity.size() > 0) {
    double scale = 1.0;
    for (Eigen::Index i = 0; i < qdot.size(); ++i)
      scale = std::min(scale, limits.velocity(i) / std::max(std::abs(qdot(i)), 1e-300));
    if (scale < 1.0) {
      qdot *= scale;
      changed = true;
    }
  }
  if (limits.lower.size() > 0) {
    for (Eigen::Index i = 0; i < qdot.size(); ++i) {
      const double lo = std::min(0.0, (limits.lower(i) - q(i)) / dt);
      const double hi = std::max(0.0, (limits.upper(i) - q(i)) / dt);
      const double clamped = std::clamp(qdot(i), lo, hi);
      if (clamped != qdot(i)) {
        qdot(i) = clamped;
        changed = true;
      }
    }
  }
  return changed;
}

}  // namespace manip::control
