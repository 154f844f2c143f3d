#pragma once
// Shared by the control tests: models, seeded configurations, and the independent reference formulas the
// controllers are checked against.

#include <Eigen/Core>
#include <random>
#include <string>
#include <utility>

#include "kinematic_provider.hpp"
#include "manip/control/manipulability_terms.hpp"
#include "manip/control/pseudo_inverse.hpp"
#include "manip/control/state.hpp"
#include "manip/kinematics/robot.hpp"

namespace manip::test {

inline std::string control_robot_path(const std::string& file) {
  return std::string(MANIP_SOURCE_DIR) + "/data/robots/" + file;
}

/// Moore-Penrose pseudo-inverse by complete orthogonal decomposition (independent of PseudoInverse).
/// test_support.cpp: the decompositions are compiled once, not in every test file.
Eigen::MatrixXd reference_pinv(const Eigen::MatrixXd& j);

/// Moore-Penrose pseudo-inverse of a matrix of known rank: the largest `rank` singular values inverted, the
/// others taken as zeros (by SVD; for J N, whose structural zeros are rounding-level, not exact).
Eigen::MatrixXd reference_pinv(const Eigen::MatrixXd& j, int rank);

/// Random configuration in [-pi, pi]^n.
inline Eigen::VectorXd random_q(int n, std::mt19937& rng, double range = 3.14159) {
  std::uniform_real_distribution<double> u(-range, range);
  Eigen::VectorXd q(n);
  for (int i = 0; i < n; ++i) q(i) = u(rng);
  return q;
}

/// State of the provider at q (qdot = 0 unless given).
inline control::TrackingState state_at(control::StateProvider& p, const Eigen::VectorXd& q,
                                       const Eigen::VectorXd& qdot = Eigen::VectorXd()) {
  control::TrackingState s(p.dimensions());
  p.update(q, qdot.size() ? qdot : Eigen::VectorXd::Zero(q.size()).eval(), true, s);
  return s;
}

/// The position-only law qdot = Jx^+ (K_x (x_hat - x) + xdot_hat) (the first term of Eq:ManipTrackSecTask)
/// from a TrackingState, with the pseudo-inverse of pseudo_inverse.hpp: the reference level of the nullspace
/// controllers' position error and the formula the position stacks are checked against.
class PositionLaw final : public control::Controller {
 public:
  PositionLaw(const control::Dimensions& dims, control::Gain gain, control::Damping damping)
      : gain_(std::move(gain)),
        damping_(damping),
        pinv_(dims.task_rows, dims.joints),
        ex_(Eigen::VectorXd::Zero(dims.task_rows)),
        scratch_(ex_) {}
  Order order() const override { return Order::Velocity; }
  void compute(const control::TrackingState& state, const control::Target& target,
               Eigen::Ref<Eigen::VectorXd> qdot) override {
    control::position_command(state, target, gain_, ex_, scratch_);
    pinv_.compute(state.Jx, damping_);
    qdot.noalias() = pinv_.matrix() * ex_;
  }

 private:
  control::Gain gain_;
  control::Damping damping_;
  control::PseudoInverse pinv_;
  Eigen::VectorXd ex_, scratch_;
};

/// The gradient baselines (Eq:GradientFormulation) from a TrackingState: qdot = s alpha grad (main) or
/// Jx^+ (K_x (x_hat - x) + xdot_hat) + (I - Jx^+ Jx) s alpha grad (nullspace), grad = Jm^T vec(df/dM),
/// s = -1 for the Stein divergence, else +1: the formula the gradient stacks are checked against.
class GradientLaw final : public control::Controller {
 public:
  GradientLaw(const control::Dimensions& dims, control::Objective objective, bool nullspace, double alpha,
              control::Gain gain_x, control::Damping damping)
      : objective_(objective),
        nullspace_(nullspace),
        alpha_(alpha),
        position_(dims, std::move(gain_x), damping),
        pinv_(dims.task_rows, dims.joints),
        damping_(damping),
        terms_(dims.dim),
        qx_(Eigen::VectorXd::Zero(dims.joints)) {}
  Order order() const override { return Order::Velocity; }
  void compute(const control::TrackingState& state, const control::Target& target,
               Eigen::Ref<Eigen::VectorXd> qdot) override {
    double sign = 1.0;
    MandelVector dobj;
    control::objective_derivative(objective_, state.M, target.M, target.direction, terms_, dobj, sign);
    const Eigen::VectorXd step = sign * alpha_ * (state.Jm.transpose() * dobj);
    if (!nullspace_) {
      qdot = step;
      return;
    }
    position_.compute(state, target, qx_);
    pinv_.compute(state.Jx, damping_);
    const Eigen::MatrixXd n =
        Eigen::MatrixXd::Identity(state.Jx.cols(), state.Jx.cols()) - pinv_.matrix() * state.Jx;
    qdot = qx_ + n * step;
  }

 private:
  control::Objective objective_;
  bool nullspace_;
  double alpha_;
  PositionLaw position_;
  control::PseudoInverse pinv_;
  control::Damping damping_;
  control::ManipulabilityTermsWorkspace terms_;
  Eigen::VectorXd qx_;
};

}  // namespace manip::test
