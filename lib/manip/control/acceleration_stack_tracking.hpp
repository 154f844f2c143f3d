#pragma once
// An acceleration-level task stack (acceleration_stack.hpp) in the kinematic simulation loop of
// simulation.hpp, as StackTracking (stack_tracking.hpp) is the velocity-level one: manip-track's
// `--order acceleration` composes its controller as a stack and keeps that loop's channels, checks and
// messages. An AccelerationStackTracking holds the stack and the role by which the loop's Target drives
// each task, and presents the stack as the loop's StateProvider (AccelerationStack::measure at q and qdot;
// it fills q, qdot, x and M of the TrackingState, the members the loop reads, not the Jacobians or their
// derivatives) and as its Controller (AccelerationStack::solve_measured against the Target). The forward
// kinematics, the manipulability Jacobian and their time derivatives are computed once a step, by the
// stack's tasks; M is the manipulability task's, else that of the spec on the stack's kinematics.

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "manip/control/acceleration_stack.hpp"
#include "manip/control/state.hpp"
#include "manip/manipulability/manipulability.hpp"

namespace manip::control {

class AccelerationStackTracking {
 public:
  /// What the loop's Target gives a task: Position: value = x_hat, velocity = xdot_hat, acceleration =
  /// xddot_hat; Manipulability: M = M_hat, velocity = vec(Mdot_hat), gain = the sample's K_M (K_p of
  /// Eq:RefManipAcc, a precision gain).
  enum class Role { Position, Manipulability };

  /// `stack` (no limits of its own: the loop enforces them) with roles[i] for task i; x is the linear rows
  /// of spec.rows of spec's tip position (one tip, as RobotStateProvider), M spec's ellipsoid. Throws
  /// InvalidInput for no stack, a role count other than the task count, or a spec RobotStateProvider
  /// refuses.
  AccelerationStackTracking(std::unique_ptr<AccelerationStack> stack, std::vector<Role> roles,
                            const ManipulabilitySpec& spec);
  AccelerationStackTracking(const AccelerationStackTracking&) = delete;
  AccelerationStackTracking& operator=(const AccelerationStackTracking&) = delete;

  StateProvider& provider() { return provider_; }
  Controller& controller() { return controller_; }
  AccelerationStack& stack() { return *stack_; }
  const Dimensions& dimensions() const { return dims_; }

 private:
  class Provider final : public StateProvider {
   public:
    explicit Provider(AccelerationStackTracking& owner) : owner_(owner) {}
    Dimensions dimensions() const override { return owner_.dims_; }
    /// Measures the stack at (q, qdot) (the tasks' rates always: `derivatives` is for the loop's other
    /// providers). Allocates nothing.
    void update(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& qdot,
                bool derivatives, TrackingState& state) override;

   private:
    AccelerationStackTracking& owner_;
  };
  class Law final : public Controller {
   public:
    explicit Law(AccelerationStackTracking& owner) : owner_(owner) {}
    Order order() const override { return Order::Acceleration; }
    /// The stack's joint acceleration at the state's q and qdot (measured by the provider). Allocates
    /// nothing. Targets are checked as AccelerationTracking checks them (its messages); a non-finite
    /// command throws ComputationError "controller: the command is not finite", as it did.
    void compute(const TrackingState& state, const Target& target,
                 Eigen::Ref<Eigen::VectorXd> command) override;

   private:
    AccelerationStackTracking& owner_;
  };

  std::unique_ptr<AccelerationStack> stack_;
  std::vector<Role> roles_;
  std::vector<AccelerationTarget> targets_;
  Dimensions dims_;
  int body_ = -1;                                       // tip body
  std::vector<int> position_rows_;                      // rows of the tip position that form x
  const SymMatrix* manipulability_ = nullptr;           // a manipulability task's M
  std::unique_ptr<ManipulabilityWorkspace> ellipsoid_;  // else M of the spec on the stack's kinematics
  Provider provider_{*this};
  Law controller_{*this};
};

}  // namespace manip::control
