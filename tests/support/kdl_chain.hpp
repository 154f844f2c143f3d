#pragma once
// orocos-kdl as an independent peer of the kinematics module: the KDL chain of a Robot (tests/kdl checks
// agreement, tests/bench/bench_kdl.cpp times both in one run).

#include <kdl/chain.hpp>

#include "manip/kinematics/robot.hpp"

namespace manip::test {

/// The KDL chain from the root to body `tip`, segment by segment as kdl_parser builds it from a URDF: a
/// segment per link, its joint at the joint origin in the parent frame, its tip the child link frame, its
/// inertia about the CoM in that frame.
KDL::Chain kdl_chain(const Robot& robot, int tip);

}  // namespace manip::test
