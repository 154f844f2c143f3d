#include "kdl_chain.hpp"

#include <Eigen/Geometry>
#include <vector>

#include <kdl/frames.hpp>
#include <kdl/joint.hpp>
#include <kdl/rigidbodyinertia.hpp>
#include <kdl/rotationalinertia.hpp>
#include <kdl/segment.hpp>

namespace manip::test {
namespace {

KDL::Vector to_kdl(const Eigen::Vector3d& v) { return KDL::Vector(v.x(), v.y(), v.z()); }

KDL::Frame to_kdl(const Eigen::Isometry3d& t) {
  const Eigen::Matrix3d& r = t.linear();
  return KDL::Frame(
      KDL::Rotation(r(0, 0), r(0, 1), r(0, 2), r(1, 0), r(1, 1), r(1, 2), r(2, 0), r(2, 1), r(2, 2)),
      to_kdl(t.translation()));
}

}  // namespace

KDL::Chain kdl_chain(const Robot& robot, int tip) {
  std::vector<int> path;
  for (int b = tip; b > 0; b = robot.body(b).parent) path.insert(path.begin(), b);
  KDL::Chain chain;
  for (int b : path) {
    const Body& body = robot.body(b);
    const KDL::Frame placement = to_kdl(body.placement);
    const KDL::Vector axis = placement.M * to_kdl(body.axis);
    KDL::Joint joint(body.joint_name, KDL::Joint::Fixed);
    if (body.type == JointType::Revolute)
      joint = KDL::Joint(body.joint_name, placement.p, axis, KDL::Joint::RotAxis);
    if (body.type == JointType::Prismatic)
      joint = KDL::Joint(body.joint_name, placement.p, axis, KDL::Joint::TransAxis);
    const Eigen::Matrix3d& i = body.inertia.inertia;
    const KDL::RigidBodyInertia inertia(
        body.inertia.mass, to_kdl(body.inertia.com),
        KDL::RotationalInertia(i(0, 0), i(1, 1), i(2, 2), i(0, 1), i(0, 2), i(1, 2)));
    chain.addSegment(KDL::Segment(body.name, joint, placement, inertia));
  }
  return chain;
}

}  // namespace manip::test
