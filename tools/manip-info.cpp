// manip-info: what a robot model is, as the other tools see it: its joints in the order of q (depth
// first, siblings by joint name), their types, limits and mimic couplings, its links and leaves (the
// candidate tips), degrees of freedom and total mass; as text, or one JSON object with --summary json.
// With --q it adds the world position of every body (and the centre of mass) at that configuration, for
// the stick figures of scripts/plotting.

#include <Eigen/Core>
#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "common/tool.hpp"
#include "manip/error.hpp"
#include "manip/formats/robot_spec.hpp"
#include "manip/kinematics/kinematics.hpp"

namespace {

using manip::Body;
using manip::JointType;
using manip::Robot;

const char* type_name(JointType type) {
  switch (type) {
    case JointType::Revolute:
      return "revolute";
    case JointType::Prismatic:
      return "prismatic";
    default:
      return "fixed";
  }
}

/// A bound as JSON: null when unbounded.
nlohmann::json bound(double value) { return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(); }

std::string text(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

nlohmann::json describe(const Robot& robot, const std::string& spec) {
  nlohmann::json joints = nlohmann::json::array(), links = nlohmann::json::array(),
                 leaves = nlohmann::json::array(), order = nlohmann::json::array();
  for (int b = 0; b < robot.num_bodies(); ++b) {
    const Body& body = robot.body(b);
    links.push_back(body.name);
    if (body.parent < 0) continue;
    nlohmann::json j = {{"name", body.joint_name},
                        {"type", type_name(body.type)},
                        {"parent", robot.body(body.parent).name},
                        {"child", body.name},
                        {"q", body.joint >= 0 ? nlohmann::json(body.joint) : nlohmann::json()},
                        {"mimic", nullptr}};
    if (body.type != JointType::Fixed) {
      j["lower"] = bound(body.limits.lower);
      j["upper"] = bound(body.limits.upper);
      j["velocity"] = bound(body.limits.velocity);
      j["effort"] = bound(body.limits.effort);
    }
    if (!body.mimic.joint.empty())
      j["mimic"] = {{"joint", body.mimic.joint},
                    {"multiplier", body.mimic.multiplier},
                    {"offset", body.mimic.offset},
                    {"leader", robot.body(robot.joint_body(body.joint)).joint_name},
                    {"leader_multiplier", body.multiplier},
                    {"leader_offset", body.offset}};
    joints.push_back(std::move(j));
  }
  for (int b : robot.leaves()) leaves.push_back(robot.body(b).name);
  nlohmann::json q_min = nlohmann::json::array(), q_max = nlohmann::json::array(),
                 qdot_max = nlohmann::json::array(), effort_max = nlohmann::json::array();
  for (int j = 0; j < robot.num_joints(); ++j) {
    order.push_back(robot.body(robot.joint_body(j)).joint_name);
    q_min.push_back(bound(robot.q_min()(j)));
    q_max.push_back(bound(robot.q_max()(j)));
    qdot_max.push_back(bound(robot.qdot_max()(j)));
    effort_max.push_back(bound(robot.effort_max()(j)));
  }
  return {{"tool", "manip-info"},
          {"robot", spec},
          {"dof", robot.num_joints()},
          {"moving_joints", robot.num_motions()},
          {"total_mass", robot.total_mass()},
          {"q", order},
          {"q_min", q_min},
          {"q_max", q_max},
          {"qdot_max", qdot_max},
          {"effort_max", effort_max},
          {"joints", joints},
          {"links", links},
          {"leaves", leaves}};
}

void print_text(const Robot& robot, const std::string& spec) {
  std::ostringstream out;
  out << "robot: " << spec << "\n"
      << "degrees of freedom: " << robot.num_joints() << " (" << robot.num_motions()
      << " moving joints; q is depth first from the root, siblings by joint name)\n"
      << "total mass: " << text(robot.total_mass()) << " kg\n"
      << "joints (q index, name, type, parent -> child, position [lower, upper], velocity, effort):\n";
  for (int b = 1; b < robot.num_bodies(); ++b) {
    const Body& body = robot.body(b);
    out << "  ";
    if (body.joint < 0)
      out << "-";
    else
      out << (body.mimic.joint.empty() ? "q" : "~q") << body.joint;
    out << "  " << body.joint_name << "  " << type_name(body.type) << "  " << robot.body(body.parent).name
        << " -> " << body.name;
    if (body.type != JointType::Fixed)
      out << "  [" << text(body.limits.lower) << ", " << text(body.limits.upper) << "]  "
          << text(body.limits.velocity) << "  " << text(body.limits.effort);
    if (!body.mimic.joint.empty())
      out << "  mimics " << body.mimic.joint << " (motion = " << text(body.multiplier) << " q" << body.joint
          << " + " << text(body.offset) << ")";
    out << "\n";
  }
  if (robot.has_mimic()) {
    out << "q limits (narrowed by the mimic joints' own):\n";
    for (int j = 0; j < robot.num_joints(); ++j)
      out << "  q" << j << "  " << robot.body(robot.joint_body(j)).joint_name << "  ["
          << text(robot.q_min()(j)) << ", " << text(robot.q_max()(j)) << "]  " << text(robot.qdot_max()(j))
          << "  " << text(robot.effort_max()(j)) << "\n";
  }
  out << "links:";
  for (const Body& body : robot.bodies()) out << " " << body.name;
  out << "\nleaves:";
  for (int b : robot.leaves()) out << " " << robot.body(b).name;
  out << "\n";
  std::cout << out.str();
}

/// World positions of every body (and the centre of mass, if the robot has mass) at q.
nlohmann::json positions(const Robot& robot, const std::vector<double>& q) {
  if (static_cast<int>(q.size()) != robot.num_joints())
    throw manip::InvalidInput("--q: expected " + std::to_string(robot.num_joints()) + " values, got " +
                              std::to_string(q.size()));
  const Eigen::VectorXd qv = Eigen::Map<const Eigen::VectorXd>(q.data(), static_cast<Eigen::Index>(q.size()));
  if (!qv.allFinite()) throw manip::InvalidInput("--q: expected finite values");
  manip::Data data(robot);
  manip::forward_kinematics(robot, data, qv);
  nlohmann::json out = nlohmann::json::object();
  for (int b = 0; b < robot.num_bodies(); ++b) {
    const Eigen::Vector3d p = data.pose[static_cast<std::size_t>(b)].translation();
    out[robot.body(b).name] = {p.x(), p.y(), p.z()};
  }
  nlohmann::json result = {{"q", q}, {"bodies", out}, {"com", nullptr}};
  if (robot.total_mass() > 0.0) {
    manip::center_of_mass(robot, data);
    result["com"] = {data.com.x(), data.com.y(), data.com.z()};
  }
  return result;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Describes a robot model: joints in the order of q with types, limits (unbounded: inf, or null in "
      "JSON) and mimic couplings, links, leaves, degrees of freedom and total mass."};
  std::string spec;
  bool floating = false;
  app.add_option("robot", spec, "URDF file, or planar:DESCRIPTION (e.g. planar:n=4;length=4;mass=1)")
      ->required();
  app.add_flag("--floating-base", floating, "prepend the six virtual floating-base joints");
  std::vector<double> q;
  app.add_option("--q", q,
                 "a configuration (comma-separated, rad or m, in the order of q): the summary adds the world "
                 "position of every body and the centre of mass as `positions`")
      ->delimiter(',');
  return manip::tool::run(argc, argv, app, [&](manip::tool::ToolContext& ctx) {
    if (!manip::formats::is_planar_spec(spec)) ctx.add_input(spec);
    const Robot robot = manip::formats::load_robot(spec, floating);
    if (ctx.summary_requested()) {
      ctx.summary() = describe(robot, spec);
      if (!q.empty()) ctx.summary()["positions"] = positions(robot, q);
    } else {
      if (!q.empty()) throw manip::InvalidInput("--q: needs --summary json");
      print_text(robot, spec);
    }
  });
}
