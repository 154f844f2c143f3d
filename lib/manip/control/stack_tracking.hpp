#pragma once
// A task stack (stack.hpp) in the kinematic simulation loop of simulation.hpp: the one-tip flag path
// (track_scenario.hpp) composes its controllers as stacks and keeps that loop's channels, checks and
// messages. A StackTracking holds the stack and the role by which the loop's Target drives each task, and
// presents the stack as the loop's StateProvider (Stack::measure at q; it fills q, qdot, x and M of the
// TrackingState, the members the loop reads, not Jm or Jx) and as its Controller (Stack::solve_measured
// against the Target). The forward kinematics and the manipulability Jacobian are computed once a step, by
// the stack's tasks; M is the manipulability or gradient task's, else that of the spec on the stack's
// kinematics.

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "manip/control/stack.hpp"
#include "manip/control/state.hpp"
#include "manip/manipulability/manipulability.hpp"

namespace manip::control {

class StackTracking {
 public:
  /// What the loop's Target gives a task: Position: value = x_hat, velocity = xdot_hat; Manipulability:
  /// M = M_hat, gain = the sample's K_M; Gradient: M = M_hat, direction; Posture: value = the posture
  /// given to the constructor (the posture task's rows).
  enum class Role { Position, Manipulability, Gradient, Posture };

  /// `stack` (velocity control, no limits of its own: the loop enforces them) with roles[i] for task i;
  /// x is the linear rows of spec.rows of spec's tip position (one tip, as RobotStateProvider), M spec's
  /// ellipsoid. Throws InvalidInput for a role count other than the task count, a Posture role without a
  /// posture of the posture task's rows, or a spec RobotStateProvider refuses.
  StackTracking(std::unique_ptr<Stack> stack, std::vector<Role> roles, const ManipulabilitySpec& spec,
                Eigen::VectorXd posture = Eigen::VectorXd());
  StackTracking(const StackTracking&) = delete;
  StackTracking& operator=(const StackTracking&) = delete;

  StateProvider& provider() { return provider_; }
  Controller& controller() { return controller_; }
  Stack& stack() { return *stack_; }
  const Dimensions& dimensions() const { return dims_; }

 private:
  class Provider final : public StateProvider {
   public:
    explicit Provider(StackTracking& owner) : owner_(owner) {}
    Dimensions dimensions() const override { return owner_.dims_; }
    /// derivatives must be false (velocity control). Allocates nothing.
    void update(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& qdot,
                bool derivatives, TrackingState& state) override;

   private:
    StackTracking& owner_;
  };
  class Law final : public Controller {
   public:
    explicit Law(StackTracking& owner) : owner_(owner) {}
    Order order() const override { return Order::Velocity; }
    /// The stack's joint velocity at the state's q (measured by the provider). Allocates nothing. A
    /// non-finite command throws ComputationError in the words of the controller the flag path ran
    /// before: "position tracking: the command is not finite" (the position task alone), "controller:
    /// the command is not finite" (with a gradient or posture task), else the stack's own message.
    void compute(const TrackingState& state, const Target& target,
                 Eigen::Ref<Eigen::VectorXd> command) override;

   private:
    StackTracking& owner_;
  };

  std::unique_ptr<Stack> stack_;
  std::vector<Role> roles_;
  std::vector<TaskTarget> targets_;
  Eigen::VectorXd posture_;
  const char* overflow_ = nullptr;  // the message of a non-finite command (Law::compute), or the stack's
  Dimensions dims_;
  int body_ = -1;                                       // tip body
  std::vector<int> position_rows_;                      // rows of the tip position that form x
  const SymMatrix* manipulability_ = nullptr;           // a manipulability or gradient task's M
  std::unique_ptr<ManipulabilityWorkspace> ellipsoid_;  // else M of the spec on the stack's kinematics
  Provider provider_{*this};
  Law controller_{*this};
};

}  // namespace manip::control
