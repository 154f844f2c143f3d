#pragma once
// The StateProvider of a Robot with one tip (or its centre of mass) and a ManipulabilitySpec: the
// ellipsoid M, the manipulability Jacobian J_m (and its time derivative) from a ManipulabilityWorkspace,
// and the position task x = the linear rows among spec.rows of the tip position (or CoM), J_x the
// matching rows of the task Jacobian. Rows 3..5 (angular) shape the ellipsoid but are not part of x:
// an orientation is not a vector-space quantity (state.hpp). Example: rows {0,1} of a planar arm give
// D = 2 and x = (x, y); rows {0..5} of the Panda give D = 6 and x = the 3-D tip position.

#include <Eigen/Core>
#include <vector>

#include "manip/control/state.hpp"
#include "manip/kinematics/kinematics.hpp"
#include "manip/kinematics/robot.hpp"
#include "manip/manipulability/manipulability.hpp"

namespace manip::control {

class RobotStateProvider final : public StateProvider {
 public:
  /// Preallocates for `robot` (which must outlive the provider) and `spec`; throws InvalidInput for a
  /// spec with several tips or a grasp matrix, and what ManipulabilityWorkspace throws (ModelError for an
  /// unknown tip).
  RobotStateProvider(const Robot& robot, ManipulabilitySpec spec);

  Dimensions dimensions() const override { return dims_; }
  /// Fills state at (q, qdot); Jm_dot and Jx_dot when derivatives is true. Allocates nothing.
  void update(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& qdot,
              bool derivatives, TrackingState& state) override;

  /// Indices into spec.rows of the rows that form x (the linear ones, in spec order).
  const std::vector<int>& position_rows() const { return position_rows_; }

 private:
  const Robot* robot_;
  ManipulabilityWorkspace workspace_;
  Dimensions dims_;
  int body_ = -1;  // tip body, -1 for the centre of mass
  std::vector<int> position_rows_;
  Data data_;  // kinematics for dJ/dt of a robot with mimic joints
  Jacobian jac_, jac_dot_;
  Eigen::MatrixXd djac_, djac_dot_;
};

}  // namespace manip::control
