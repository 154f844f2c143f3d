#include "manip/kinematics/robot.hpp"

#include <urdf_parser/urdf_parser.h>
#include <Eigen/Eigenvalues>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
#include <unordered_set>

#include "manip/error.hpp"

namespace manip {
namespace {

bool finite(const Eigen::MatrixXd& m) { return m.allFinite(); }

std::string quoted(std::string_view s) {
  std::string out(1, '\'');
  out.append(s);
  out.push_back('\'');
  return out;
}

/// Six virtual bodies (and a virtual root) carrying the floating-base joints.
std::vector<Body> floating_base_bodies() {
  std::vector<Body> out(7);
  out[0].name = "floating_base";
  out[0].is_virtual = true;
  const char* names[6] = {"floating_base_x",  "floating_base_y",  "floating_base_z",
                          "floating_base_rx", "floating_base_ry", "floating_base_rz"};
  for (int k = 0; k < 6; ++k) {
    Body& b = out[static_cast<std::size_t>(k + 1)];
    b.name = names[k];
    b.joint_name = names[k];
    b.parent = k;
    b.type = k < 3 ? JointType::Prismatic : JointType::Revolute;
    b.axis = Eigen::Vector3d::Unit(k % 3);
    b.is_virtual = true;
  }
  return out;
}

}  // namespace

Robot::Robot(std::vector<Body> bodies, bool floating_base, std::string source) : source_(std::move(source)) {
  if (bodies.empty()) throw ModelError(source_ + ": the model has no links");
  if (floating_base) {
    std::vector<Body> all = floating_base_bodies();
    const int shift = static_cast<int>(all.size());
    for (Body& b : bodies) {
      b.parent = b.parent < 0 ? shift - 1 : b.parent + shift;
      all.push_back(std::move(b));
    }
    bodies = std::move(all);
  }
  std::unordered_set<std::string> names;
  for (std::size_t i = 0; i < bodies.size(); ++i) {
    Body& b = bodies[i];
    const int index = static_cast<int>(i);
    if (!names.insert(b.name).second) throw ModelError(source_ + ": duplicate link name " + quoted(b.name));
    if (i == 0 && b.parent != -1) throw ModelError(source_ + ": the first link must be the root");
    if (i > 0 && (b.parent < 0 || b.parent >= index))
      throw ModelError(source_ + ": link " + quoted(b.name) + " has no parent listed before it");
    if (i == 0) b.type = JointType::Fixed;
    if (!finite(b.placement.matrix()) || !finite(b.axis) || !std::isfinite(b.inertia.mass) ||
        !finite(b.inertia.com) || !finite(b.inertia.inertia))
      throw ModelError(source_ + ": link " + quoted(b.name) + " has a non-finite number");
    if (b.type != JointType::Fixed) {
      const double norm = b.axis.norm();
      if (norm < 1e-12) throw ModelError(source_ + ": joint " + quoted(b.joint_name) + " has a zero axis");
      b.axis /= norm;
      b.joint = num_joints_++;
      joint_body_.push_back(index);
    } else {
      b.joint = -1;
    }
  }
  bodies_ = std::move(bodies);

  // Dynamics usability, reported by require_dynamics() only when dynamics are asked for.
  std::vector<double> subtree(bodies_.size(), 0.0);
  for (std::size_t i = bodies_.size(); i-- > 0;) {
    const Body& b = bodies_[i];
    total_mass_ += b.inertia.mass;
    subtree[i] += b.inertia.mass;
    if (b.parent >= 0) subtree[static_cast<std::size_t>(b.parent)] += subtree[i];
    if (!dynamics_problem_.empty()) continue;
    const Eigen::Matrix3d& inertia = b.inertia.inertia;
    if (b.inertia.mass < 0.0) {
      dynamics_problem_ = "link " + quoted(b.name) + " has negative mass " + std::to_string(b.inertia.mass);
    } else if ((inertia - inertia.transpose()).norm() > 1e-12 * (1.0 + inertia.norm()) ||
               Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(inertia, Eigen::EigenvaluesOnly)
                       .eigenvalues()
                       .minCoeff() < -1e-12 * (1.0 + inertia.norm())) {
      dynamics_problem_ = "link " + quoted(b.name) + " has an inertia tensor that is not symmetric PSD";
    }
  }
  for (std::size_t i = 0; i < bodies_.size() && dynamics_problem_.empty(); ++i) {
    const Body& b = bodies_[i];
    if (b.type != JointType::Fixed && !(subtree[i] > 0.0))
      dynamics_problem_ = "joint " + quoted(b.joint_name) + " moves zero mass (link " + quoted(b.name) +
                          " and its children are massless; a planar arm needs link masses, e.g. "
                          "'planar:n=4;length=4;mass=1', a URDF link an <inertial> with a <mass>)";
  }
}

int Robot::body_index(std::string_view link) const {
  for (std::size_t i = 0; i < bodies_.size(); ++i)
    if (bodies_[i].name == link) return static_cast<int>(i);
  throw ModelError(source_ + ": unknown link " + quoted(link));
}

bool Robot::supports(int ancestor, int body) const {
  for (int b = body; b >= 0; b = bodies_[static_cast<std::size_t>(b)].parent)
    if (b == ancestor) return true;
  return false;
}

void Robot::require_dynamics() const {
  if (!dynamics_problem_.empty())
    throw ModelError(source_ + ": cannot compute dynamics: " + dynamics_problem_);
}

// ---------------------------------------------------------------------------------------------- URDF

namespace {

Eigen::Isometry3d to_isometry(const urdf::Pose& p) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::Quaterniond(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z).toRotationMatrix();
  t.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
  return t;
}

LinkInertia to_inertia(const urdf::Link& link) {
  LinkInertia out;
  if (!link.inertial) return out;
  const urdf::Inertial& in = *link.inertial;
  const Eigen::Isometry3d origin = to_isometry(in.origin);
  Eigen::Matrix3d i;
  i << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
  out.mass = in.mass;
  out.com = origin.translation();
  out.inertia = origin.linear() * i * origin.linear().transpose();
  return out;
}

const char* urdf_type_name(int type) {
  switch (type) {
    case urdf::Joint::FLOATING:
      return "floating";
    case urdf::Joint::PLANAR:
      return "planar";
    default:
      return "unknown";
  }
}

void add_link(const urdf::Link& link, int parent, const std::string& source, std::vector<Body>& out) {
  Body b;
  b.name = link.name;
  b.parent = parent;
  b.inertia = to_inertia(link);
  if (const auto& joint = link.parent_joint) {
    b.joint_name = joint->name;
    b.placement = to_isometry(joint->parent_to_joint_origin_transform);
    b.axis = Eigen::Vector3d(joint->axis.x, joint->axis.y, joint->axis.z);
    switch (joint->type) {
      case urdf::Joint::REVOLUTE:
      case urdf::Joint::CONTINUOUS:
        b.type = JointType::Revolute;
        break;
      case urdf::Joint::PRISMATIC:
        b.type = JointType::Prismatic;
        break;
      case urdf::Joint::FIXED:
        b.type = JointType::Fixed;
        break;
      default:
        throw ModelError(source + ": joint " + quoted(joint->name) + " has unsupported type " +
                         urdf_type_name(joint->type) +
                         " (supported: revolute, continuous, prismatic, fixed)");
    }
  }
  const int index = static_cast<int>(out.size());
  out.push_back(std::move(b));
  for (const auto& child : link.child_links) add_link(*child, index, source, out);
}

}  // namespace

Robot Robot::from_urdf_file(const std::string& path, bool floating_base) {
  std::ifstream in(path);
  if (!in) throw ModelError(path + ": cannot open URDF file");
  std::ostringstream text;
  text << in.rdbuf();
  return from_urdf_string(text.str(), floating_base, path);
}

Robot Robot::from_urdf_string(const std::string& xml, bool floating_base, const std::string& source) {
  const urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(xml);
  if (!model || !model->getRoot()) throw ModelError(source + ": URDF parse error (not a valid URDF robot)");
  std::vector<Body> bodies;
  add_link(*model->getRoot(), -1, source, bodies);
  return Robot(std::move(bodies), floating_base, source);
}

// ------------------------------------------------------------------------------------------- planar

Robot planar_chain(std::vector<double> lengths, std::vector<double> masses) {
  const std::string source = "planar_chain";
  if (lengths.empty()) throw ModelError(source + ": needs at least one link");
  if (!masses.empty() && masses.size() != lengths.size())
    throw ModelError(source + ": " + std::to_string(masses.size()) + " masses for " +
                     std::to_string(lengths.size()) + " links");
  masses.resize(lengths.size(), 0.0);
  std::vector<Body> bodies(1);
  bodies[0].name = "base";
  for (std::size_t k = 0; k < lengths.size(); ++k) {
    const double length = lengths[k];
    if (!(length > 0.0) || !std::isfinite(length))
      throw ModelError(source + ": link " + std::to_string(k + 1) + " length must be positive and finite");
    Body b;
    b.name = "link" + std::to_string(k + 1);
    b.joint_name = "joint" + std::to_string(k + 1);
    b.parent = static_cast<int>(k);
    b.type = JointType::Revolute;
    b.axis = Eigen::Vector3d::UnitZ();
    if (k > 0) b.placement.translation() = Eigen::Vector3d(lengths[k - 1], 0.0, 0.0);
    b.inertia.mass = masses[k];
    b.inertia.com = Eigen::Vector3d(length / 2.0, 0.0, 0.0);
    const double rod = masses[k] * length * length / 12.0;
    b.inertia.inertia = Eigen::Vector3d(0.0, rod, rod).asDiagonal();
    bodies.push_back(std::move(b));
  }
  Body ee;
  ee.name = "ee";
  ee.joint_name = "ee_joint";
  ee.parent = static_cast<int>(lengths.size());
  ee.placement.translation() = Eigen::Vector3d(lengths.back(), 0.0, 0.0);
  bodies.push_back(std::move(ee));
  return Robot(std::move(bodies), false, source);
}

namespace {

double parse_number(std::string_view text, std::string_view field) {
  double value = 0.0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || end != text.data() + text.size() || text.empty())
    throw ModelError("planar description: field " + quoted(field) + " has a bad number " + quoted(text));
  return value;
}

std::vector<double> parse_list(std::string_view text, std::string_view field) {
  std::vector<double> out;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t comma = std::min(text.find(',', start), text.size());
    out.push_back(parse_number(text.substr(start, comma - start), field));
    start = comma + 1;
  }
  return out;
}

}  // namespace

Robot parse_planar_chain(std::string_view description) {
  std::vector<double> lengths, masses;
  double count = 0.0, length = 0.0, mass = 0.0;
  bool has_count = false, has_length = false, has_mass = false;
  std::size_t start = 0;
  while (start < description.size()) {
    const std::size_t semi = std::min(description.find(';', start), description.size());
    const std::string_view item = description.substr(start, semi - start);
    start = semi + 1;
    if (item.empty()) continue;
    const std::size_t eq = item.find('=');
    if (eq == std::string_view::npos)
      throw ModelError("planar description: expected key=value, got " + quoted(item));
    const std::string_view key = item.substr(0, eq), value = item.substr(eq + 1);
    if (key == "n") {
      count = parse_number(value, key);
      has_count = true;
    } else if (key == "length") {
      length = parse_number(value, key);
      has_length = true;
    } else if (key == "mass") {
      mass = parse_number(value, key);
      has_mass = true;
    } else if (key == "lengths") {
      lengths = parse_list(value, key);
    } else if (key == "masses") {
      masses = parse_list(value, key);
    } else {
      throw ModelError("planar description: unknown field " + quoted(key) +
                       " (expected n, length, mass, lengths, masses)");
    }
  }
  if (has_count || has_length) {
    if (!has_count || !has_length || !lengths.empty())
      throw ModelError("planar description: give either n and length, or lengths");
    if (count < 1.0 || count > 64.0 || count != std::floor(count))
      throw ModelError("planar description: field 'n' must be an integer in [1, 64]");
    lengths.assign(static_cast<std::size_t>(count), length);
  }
  if (has_mass) {
    if (!masses.empty()) throw ModelError("planar description: give either mass or masses");
    masses.assign(lengths.size(), mass);
  }
  if (lengths.empty()) throw ModelError("planar description: no links (give n and length, or lengths)");
  return planar_chain(std::move(lengths), std::move(masses));
}

}  // namespace manip
