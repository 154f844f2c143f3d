#include "manip/control/tasks.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <utility>

#include "manip/control/state.hpp"
#include "manip/error.hpp"
#include "manip/spd/geometry.hpp"
#include "manip/spd/mandel.hpp"

namespace manip::control {
namespace {

std::vector<int> checked_rows(const std::string& task, std::vector<int> rows) {
  if (rows.empty()) throw InvalidInput("task '" + task + "': expected at least one position row");
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (rows[i] < 0 || rows[i] > 2)
      throw InvalidInput("task '" + task + "': position rows are 0, 1, 2 (x, y, z), got " +
                         std::to_string(rows[i]));
    if (std::find(rows.begin(), rows.begin() + static_cast<std::ptrdiff_t>(i), rows[i]) !=
        rows.begin() + static_cast<std::ptrdiff_t>(i))
      throw InvalidInput("task '" + task + "': row " + std::to_string(rows[i]) + " given twice");
  }
  return rows;
}

int checked_body(const std::string& task, const Robot& robot, int body) {
  if (body < 0 || body >= robot.num_bodies())
    throw InvalidInput("task '" + task + "': body index " + std::to_string(body) + " out of range");
  return body;
}

void require_value(const std::string& task, const TaskTarget& target, Eigen::Index size) {
  if (target.value.size() != size || !target.value.allFinite())
    throw InvalidInput("task '" + task + "': expected a finite target value of size " + std::to_string(size) +
                       ", got size " + std::to_string(target.value.size()));
}

void require_target_size(const std::string& task, const TaskTarget& target, int dim) {
  if (target.M.rows() != dim || target.M.cols() != dim)
    throw InvalidInput("task '" + task + "': expected a desired ellipsoid of size " + std::to_string(dim) +
                       " x " + std::to_string(dim));
}

// The tip whose Jacobian rows a workspace's task Jacobian is (StackState::share): one tip without a grasp
// matrix; else -1.
int shared_tip(const Robot& robot, const ManipulabilitySpec& spec) {
  if (spec.center_of_mass || spec.tips.size() != 1 || spec.grasp.size() != 0) return -1;
  return robot.body_index(spec.tips.front());
}

// The rows of a tip's Jacobian offered by another task of the stack, if they include `rows`; `map` keeps
// where they are among the offered rows from one step to the next (the offer is the same each step).
bool take_shared_rows(const StackState& state, int body, const std::vector<int>& rows, SharedRowMap& map,
                      Eigen::MatrixXd& jacobian) {
  const StackState::TipRows* shared = state.shared(body);
  if (shared == nullptr) return false;
  if (map.offered != shared->rows) {
    const std::vector<int>& offered = *shared->rows;
    map.offered = shared->rows;
    map.covers = true;
    for (std::size_t i = 0; i < rows.size(); ++i) {
      const auto it = std::find(offered.begin(), offered.end(), rows[i]);
      map.covers = map.covers && it != offered.end();
      if (map.covers) map.from[i] = it - offered.begin();
    }
  }
  if (!map.covers) return false;
  for (std::size_t i = 0; i < rows.size(); ++i)
    jacobian.row(static_cast<Eigen::Index>(i)) = shared->jacobian->row(map.from[i]);
  return true;
}

// The position rows of a point: a body origin (with its Jacobian's linear rows, those of the same tip's
// Jacobian another task computed at this q if it offers them) or the centre of mass.
void point_terms(const Robot& robot, StackState& state, int body, const std::vector<int>& rows, Jacobian& jac,
                 SharedRowMap& map, Eigen::VectorXd& value, Eigen::MatrixXd& jacobian) {
  Eigen::Vector3d p;
  if (body != kCenterOfMass && take_shared_rows(state, body, rows, map, jacobian)) {
    p = state.data.pose[static_cast<std::size_t>(body)].translation();
    for (std::size_t i = 0; i < rows.size(); ++i) value(static_cast<Eigen::Index>(i)) = p(rows[i]);
    return;
  }
  if (body == kCenterOfMass) {
    center_of_mass(robot, state.data);
    p = state.data.com;
  } else {
    tip_jacobian(robot, state.data, body, jac);
    p = state.data.pose[static_cast<std::size_t>(body)].translation();
  }
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const auto r = static_cast<Eigen::Index>(i);
    value(r) = p(rows[i]);
    if (body == kCenterOfMass)
      jacobian.row(r) = state.data.com_jacobian.row(rows[i]);
    else
      jacobian.row(r) = jac.row(rows[i]);
  }
}

// dJ/dt (6 x n) of the origin of a body along qdot, mimic couplings applied; djac is dJ/dq's scratch.
void tip_jacobian_dot(StackState& state, int body, Jacobian& jac, Eigen::MatrixXd& djac, Jacobian& jac_dot) {
  frame_jacobian_derivative(*state.robot, state.data, body,
                            state.data.pose[static_cast<std::size_t>(body)].translation(), jac, djac);
  jacobian_time_derivative(djac, state.qdot_previous, jac_dot);
}

}  // namespace

// ---------------------------------------------------------------------------------------------------------

PositionTask::PositionTask(std::string name, const Robot& robot, int body, std::vector<int> rows, Gain gain)
    : Task(name, static_cast<int>(rows.size()), robot.num_joints(), static_cast<int>(rows.size()),
           std::move(gain)),
      body_(body == kCenterOfMass ? body : checked_body(name, robot, body)),
      rows_(checked_rows(name, std::move(rows))),
      jac_(Jacobian::Zero(6, robot.num_joints())),
      jac_dot_(jac_),
      djac_(Eigen::MatrixXd::Zero(6, robot.num_joints() * robot.num_joints())) {
  if (body_ == kCenterOfMass && !(robot.total_mass() > 0.0))
    throw ModelError("task '" + name + "': the centre of mass needs link masses (" + robot.source() +
                     " has none)");
}

void PositionTask::measure(StackState& state) {
  point_terms(*state.robot, state, body_, rows_, jac_, shared_map_, value_, jacobian_);
}

void PositionTask::compare(const TaskTarget& target) {
  require_value(name(), target, rows());
  error_ = target.value - value_;
}

void PositionTask::measure_rates(StackState& state) {
  measure(state);
  const Eigen::VectorXd& qdot = state.qdot_previous;
  if (body_ == kCenterOfMass)
    center_of_mass_time_derivatives(*state.robot, state.data, qdot);
  else
    tip_jacobian_dot(state, body_, jac_, djac_, jac_dot_);
  for (std::size_t i = 0; i < rows_.size(); ++i) {
    const auto r = static_cast<Eigen::Index>(i);
    drift_(r) = body_ == kCenterOfMass ? state.data.com_jacobian_dot.row(rows_[i]).dot(qdot)
                                       : jac_dot_.row(rows_[i]).dot(qdot);
  }
  velocity_.noalias() = jacobian_ * qdot;
}

TaskTarget PositionTask::hold() const { return TaskTarget{value_, {}, {}, {}, nullptr}; }

// ---------------------------------------------------------------------------------------------------------

OrientationTask::OrientationTask(std::string name, const Robot& robot, int body, Gain gain)
    : Task(name, 3, robot.num_joints(), 4, std::move(gain)),
      body_(checked_body(name, robot, body)),
      jac_(Jacobian::Zero(6, robot.num_joints())),
      jac_dot_(jac_),
      djac_(Eigen::MatrixXd::Zero(6, robot.num_joints() * robot.num_joints())) {}

void OrientationTask::measure(StackState& state) {
  tip_jacobian(*state.robot, state.data, body_, jac_);
  jacobian_ = jac_.bottomRows<3>();
  rotation_ = state.data.pose[static_cast<std::size_t>(body_)].linear();
  const Eigen::Quaterniond now(rotation_);
  value_ << now.w(), now.x(), now.y(), now.z();
}

void OrientationTask::compare(const TaskTarget& target) {
  require_value(name(), target, 4);
  const Eigen::Quaterniond desired(target.value(0), target.value(1), target.value(2), target.value(3));
  if (std::abs(desired.norm() - 1.0) > 1e-6)
    throw InvalidInput("task '" + name() + "': expected a unit quaternion (w, x, y, z) as target");
  const Eigen::AngleAxisd rotation(desired.toRotationMatrix() * rotation_.transpose());  // R_hat R^T
  error_ = rotation.angle() * rotation.axis();
}

void OrientationTask::measure_rates(StackState& state) {
  measure(state);
  tip_jacobian_dot(state, body_, jac_, djac_, jac_dot_);
  drift_.noalias() = jac_dot_.bottomRows<3>() * state.qdot_previous;
  velocity_.noalias() = jacobian_ * state.qdot_previous;
}

TaskTarget OrientationTask::hold() const { return TaskTarget{value_, {}, {}, {}, nullptr}; }

// ---------------------------------------------------------------------------------------------------------

RelativePositionTask::RelativePositionTask(std::string name, const Robot& robot, int body_a, int body_b,
                                           std::vector<int> rows, Gain gain)
    : Task(name, static_cast<int>(rows.size()), robot.num_joints(), static_cast<int>(rows.size()),
           std::move(gain)),
      body_a_(checked_body(name, robot, body_a)),
      body_b_(checked_body(name, robot, body_b)),
      rows_(checked_rows(name, std::move(rows))),
      jac_a_(Jacobian::Zero(6, robot.num_joints())),
      jac_b_(jac_a_),
      jac_dot_a_(jac_a_),
      jac_dot_b_(jac_a_),
      djac_(Eigen::MatrixXd::Zero(6, robot.num_joints() * robot.num_joints())) {
  if (body_a_ == body_b_) throw InvalidInput("task '" + name + "': the two tips are the same body");
}

void RelativePositionTask::measure(StackState& state) {
  tip_jacobian(*state.robot, state.data, body_a_, jac_a_);
  tip_jacobian(*state.robot, state.data, body_b_, jac_b_);
  const Eigen::Vector3d d = state.data.pose[static_cast<std::size_t>(body_a_)].translation() -
                            state.data.pose[static_cast<std::size_t>(body_b_)].translation();
  for (std::size_t i = 0; i < rows_.size(); ++i) {
    const auto r = static_cast<Eigen::Index>(i);
    value_(r) = d(rows_[i]);
    jacobian_.row(r) = jac_a_.row(rows_[i]) - jac_b_.row(rows_[i]);
  }
}

void RelativePositionTask::compare(const TaskTarget& target) {
  require_value(name(), target, rows());
  error_ = target.value - value_;
}

void RelativePositionTask::measure_rates(StackState& state) {
  measure(state);
  const Eigen::VectorXd& qdot = state.qdot_previous;
  tip_jacobian_dot(state, body_a_, jac_a_, djac_, jac_dot_a_);
  tip_jacobian_dot(state, body_b_, jac_b_, djac_, jac_dot_b_);
  for (std::size_t i = 0; i < rows_.size(); ++i)
    drift_(static_cast<Eigen::Index>(i)) = (jac_dot_a_.row(rows_[i]) - jac_dot_b_.row(rows_[i])).dot(qdot);
  velocity_.noalias() = jacobian_ * qdot;
}

TaskTarget RelativePositionTask::hold() const { return TaskTarget{value_, {}, {}, {}, nullptr}; }

// ---------------------------------------------------------------------------------------------------------

namespace {
int mandel_rows(const Robot& robot, const ManipulabilitySpec& spec) {
  const ManipulabilityWorkspace probe(robot, spec);
  return probe.mandel_dim();
}
}  // namespace

ManipulabilityTask::ManipulabilityTask(std::string name, const Robot& robot, ManipulabilitySpec spec,
                                       Formulation formulation, Gain gain)
    : Task(name, mandel_rows(robot, spec), robot.num_joints(), mandel_rows(robot, spec), std::move(gain)),
      workspace_(robot, std::move(spec)),
      tip_(shared_tip(robot, workspace_.spec())),
      formulation_(formulation),
      desired_(SymMatrix::Identity(workspace_.dim(), workspace_.dim())),
      terms_(workspace_.dim()),
      error_mandel_(MandelVector::Zero(workspace_.mandel_dim())),
      llt_(SymMatrix::Identity(workspace_.dim(), workspace_.dim())),  // factorised: info() is set
      u_(SymMatrix::Zero(workspace_.dim(), workspace_.dim())) {}

void ManipulabilityTask::measure(StackState& state) {
  workspace_.compute(state.data);  // the stack's forward kinematics at q
  if (tip_ >= 0) state.share(tip_, workspace_.spec().rows, workspace_.task_jacobian());
  value_ = mandel::vec(workspace_.manipulability());
  jacobian_ = workspace_.manipulability_jacobian();
}

void ManipulabilityTask::compare(const TaskTarget& target) {
  const SymMatrix& m = workspace_.manipulability();
  require_target_size(name(), target, workspace_.dim());
  const auto require_spd_target = [&] { spd::require_spd(target.M, "desired manipulability ellipsoid"); };
  // The geometric error's spd::log checks the desired ellipsoid itself (the stack does not factorise it
  // twice); its own message is replaced by the task's if that is what it refused (as tracking_error).
  if (formulation_ != Formulation::Geometric) require_spd_target();
  try {
    formulation_error(formulation_, m, target.M, workspace_.manipulability_jacobian(), terms_, error_mandel_,
                      jacobian_);
  } catch (const InvalidInput&) {
    require_spd_target();
    throw;
  }
  desired_ = target.M;
  error_ = error_mandel_;
}

void ManipulabilityTask::measure_rates(StackState& state) {
  if (formulation_ == Formulation::CholeskyJacobian)
    throw InvalidInput("task '" + name() + "': no acceleration level for the Cholesky-Jacobian formulation");
  workspace_.compute_derivative(state.q, state.qdot_previous);
  value_ = mandel::vec(workspace_.manipulability());
  jacobian_ = workspace_.manipulability_jacobian();
  velocity_.noalias() = jacobian_ * state.qdot_previous;
  drift_.noalias() = workspace_.manipulability_jacobian_dot() * state.qdot_previous;
}

void ManipulabilityTask::weigh(Eigen::Ref<Eigen::MatrixXd> rows) {
  llt_.compute(workspace_.manipulability());
  if (llt_.info() != Eigen::Success)
    throw ComputationError("task '" + name() + "': the ellipsoid M is not positive definite");
  for (Eigen::Index k = 0; k < rows.cols(); ++k) {
    u_ = mandel::mat(rows.col(k));
    whiten(llt_, u_);
    rows.col(k) = mandel::vec(u_);
  }
}

double ManipulabilityTask::error_norm() const { return spd::distance(workspace_.manipulability(), desired_); }

TaskTarget ManipulabilityTask::hold() const {
  TaskTarget t;
  t.M = workspace_.manipulability();
  return t;
}

// ---------------------------------------------------------------------------------------------------------

PostureTask::PostureTask(std::string name, int joints, std::vector<int> selected, Gain gain,
                         double derivative_gain)
    : Task(name, static_cast<int>(selected.size()), joints, static_cast<int>(selected.size()),
           std::move(gain)),
      selected_(std::move(selected)),
      derivative_gain_(derivative_gain) {
  if (selected_.empty()) throw InvalidInput("task '" + this->name() + "': expected at least one joint");
  for (std::size_t i = 0; i < selected_.size(); ++i) {
    const int j = selected_[i];
    if (j < 0 || j >= joints)
      throw InvalidInput("task '" + this->name() + "': joint index " + std::to_string(j) +
                         " out of range 0.." + std::to_string(joints - 1));
    if (std::count(selected_.begin(), selected_.end(), j) > 1)
      throw InvalidInput("task '" + this->name() + "': joint " + std::to_string(j) + " given twice");
    jacobian_(static_cast<Eigen::Index>(i), j) = 1.0;
  }
  if (!std::isfinite(derivative_gain_) || derivative_gain_ < 0.0)
    throw InvalidInput("task '" + this->name() + "': expected a finite derivative gain >= 0");
}

void PostureTask::measure(StackState& state) {
  for (std::size_t i = 0; i < selected_.size(); ++i)
    value_(static_cast<Eigen::Index>(i)) = state.q(selected_[i]);
}

void PostureTask::compare(const TaskTarget& target) {
  require_value(name(), target, rows());
  error_ = target.value - value_;
}

void PostureTask::command(const StackState& state, const TaskTarget& target,
                          Eigen::Ref<Eigen::VectorXd> command) const {
  Task::command(state, target, command);
  if (derivative_gain_ == 0.0) return;
  for (std::size_t i = 0; i < selected_.size(); ++i)
    command(static_cast<Eigen::Index>(i)) -= derivative_gain_ * state.qdot_previous(selected_[i]);
}

void PostureTask::measure_rates(StackState& state) {
  measure(state);
  for (std::size_t i = 0; i < selected_.size(); ++i)
    velocity_(static_cast<Eigen::Index>(i)) = state.qdot_previous(selected_[i]);
  drift_.setZero();
}

TaskTarget PostureTask::hold() const { return TaskTarget{value_, {}, {}, {}, nullptr}; }

// ---------------------------------------------------------------------------------------------------------

GradientTask::GradientTask(std::string name, const Robot& robot, ManipulabilitySpec spec, Objective objective,
                           double alpha)
    : Task(name, robot.num_joints(), robot.num_joints(), 1, Gain::scalar(alpha)),
      workspace_(robot, std::move(spec)),
      tip_(shared_tip(robot, workspace_.spec())),
      objective_(objective),
      terms_(workspace_.dim()),
      dobj_(MandelVector::Zero(workspace_.mandel_dim())) {
  jacobian_.setIdentity();
}

void GradientTask::measure(StackState& state) {
  workspace_.compute(state.data);
  if (tip_ >= 0) state.share(tip_, workspace_.spec().rows, workspace_.task_jacobian());
}

void GradientTask::compare(const TaskTarget& target) {
  double sign = 1.0;
  value_(0) = objective_derivative(objective_, workspace_.manipulability(), target.M, target.direction,
                                   terms_, dobj_, sign);
  error_.noalias() = workspace_.manipulability_jacobian().transpose() * dobj_;
  error_ *= sign;
}

TaskTarget GradientTask::hold() const { return TaskTarget{}; }

}  // namespace manip::control
