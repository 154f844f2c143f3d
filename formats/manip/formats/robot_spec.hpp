#pragma once
// The robot every tool and task file names: a URDF path, or "planar:" followed by a planar description
// (manip::parse_planar_chain, e.g. "planar:n=4;length=4;mass=1").

#include <string>

#include "manip/kinematics/robot.hpp"

namespace manip::formats {

/// The prefix of a planar description.
inline constexpr const char* kPlanarPrefix = "planar:";

/// True if `spec` is a planar description rather than a URDF path (a URDF path is an input file).
bool is_planar_spec(const std::string& spec);

/// Loads the robot named by `spec`; ModelError names the file or the bad field.
Robot load_robot(const std::string& spec, bool floating_base = false);

/// The tip a tool takes when none is named: `tip` if given, else the robot's only leaf; InvalidInput
/// "--tip is required: SPEC has several leaves (a, b, ...)" on a tree. The name is not checked.
std::string tip_or_only_leaf(const Robot& robot, const std::string& spec, const std::string& tip);

}  // namespace manip::formats
