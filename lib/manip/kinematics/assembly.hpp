#pragma once
// Several robots placed in one world (two Pandas side by side, a hand on an arm's base...): one kinematic
// tree whose root "world" carries each robot's root at its base pose, so that every task of a stack sees one
// q. Bodies and joints are renamed "<name>/<link>" and "<name>/<joint>"; q stacks the robots' coordinates in
// the order given (each robot's own order inside).

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "manip/kinematics/robot.hpp"

namespace manip {

/// One robot of an assembly: a name (the prefix of its links and joints), its model and its base pose in
/// the world.
struct Placement {
  std::string name;
  const Robot* robot = nullptr;
  Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
};

/// The world tree of the placements (see the file comment). Throws InvalidInput for no placement, an empty
/// or repeated name, a name with '/', or a model with a floating base (a placed robot is fixed).
Robot assemble(const std::vector<Placement>& placements);

}  // namespace manip
