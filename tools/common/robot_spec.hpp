#pragma once
// The tools' robot option: a URDF file, or a planar arm "planar:n=N;length=L[;mass=m]" /
// "planar:lengths=l1,l2,...[;masses=...]" (links in m, masses in kg).

#include <string>

#include "manip/kinematics/robot.hpp"

namespace manip::tool {

/// The robot of `spec`: parse_planar_chain of what follows "planar:", otherwise Robot::from_urdf_file(spec).
/// Throws ModelError for a bad planar description, FileError or ModelError for an unreadable URDF.
Robot load_robot(const std::string& spec);

}  // namespace manip::tool
