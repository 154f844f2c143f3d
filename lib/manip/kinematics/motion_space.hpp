#pragma once
// Internal to the kinematics module (kinematics.cpp, inertia.cpp): the helpers that compute a quantity in
// motion coordinates and contract it to q for a robot with mimic joints (kinematics.hpp's convention).

#include <Eigen/Core>
#include <string>

#include "manip/error.hpp"
#include "manip/kinematics/kinematics.hpp"

namespace manip::detail {

/// InvalidInput naming `where` unless qdot has n finite entries.
inline void check_velocity(const Robot& robot, const Eigen::Ref<const Eigen::VectorXd>& qdot,
                           const char* where) {
  if (qdot.size() != robot.num_joints())
    throw InvalidInput(std::string(where) + ": qdot has " + std::to_string(qdot.size()) +
                       " entries, the robot has " + std::to_string(robot.num_joints()) + " joints");
  if (!qdot.allFinite()) throw InvalidInput(std::string(where) + ": qdot is not finite");
}

/// The joint velocity in motion coordinates: qdot itself without mimic joints, else data.motion.qdot.
inline Eigen::Ref<const Eigen::VectorXd> motion_qdot(const Robot& robot, Data& data,
                                                     const Eigen::Ref<const Eigen::VectorXd>& qdot) {
  if (!robot.has_mimic()) return qdot;
  motion_velocity(robot, qdot, data.motion.qdot);
  return data.motion.qdot;
}

/// Where a function writes an output computed in motion coordinates: the output itself without mimic
/// joints, else its motion-space buffer (then contracted into the output by `finish`).
template <class Output>
Eigen::Ref<Eigen::MatrixXd> motion_target(const Robot& robot, Output& output, Eigen::MatrixXd& buffer) {
  if (robot.has_mimic()) return buffer;
  return output;
}

template <class Output>
void finish(const Robot& robot, const Eigen::MatrixXd& buffer, int column_order, bool rows, Output& output) {
  if (robot.has_mimic()) contract_to_joints(robot, buffer, column_order, rows, output);
}

}  // namespace manip::detail
