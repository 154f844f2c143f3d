#include "manip/kinematics/robot.hpp"

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <mutex>
#include <sstream>
#include <unordered_map>
#include <unordered_set>

#include "manip/error.hpp"

namespace manip {
namespace {

bool finite(const Eigen::MatrixXd& m) { return m.allFinite(); }

std::string quote(std::string_view s) {
  std::string out(1, '\'');
  out.append(s);
  out.push_back('\'');
  return out;
}

constexpr double kInf = std::numeric_limits<double>::infinity();

/// Validates the limits of a moving joint and maps the URDF's "0 = not specified" velocity and effort to
/// infinity (robot.hpp, JointLimits).
void check_limits(Body& b, const std::string& source) {
  JointLimits& l = b.limits;
  const std::string what = source + ": joint " + quote(b.joint_name) + ": ";
  if (std::isnan(l.lower) || std::isnan(l.upper) || std::isnan(l.velocity) || std::isnan(l.effort))
    throw ModelError(what + "a limit is NaN");
  if (l.lower > l.upper)
    throw ModelError(what + "lower limit " + std::to_string(l.lower) + " above upper limit " +
                     std::to_string(l.upper));
  if (l.velocity < 0.0) throw ModelError(what + "negative velocity limit " + std::to_string(l.velocity));
  if (l.effort < 0.0) throw ModelError(what + "negative effort limit " + std::to_string(l.effort));
  if (l.velocity == 0.0) l.velocity = kInf;
  if (l.effort == 0.0) l.effort = kInf;
}

/// Resolves every mimic joint to the root of its chain of leaders: joint, multiplier and offset such that
/// its motion is multiplier * q(joint) + offset.
void resolve_mimics(std::vector<Body>& bodies, const std::unordered_map<std::string, int>& joints,
                    const std::string& source) {
  for (Body& b : bodies) {
    if (b.type == JointType::Fixed || b.mimic.joint.empty()) continue;
    const std::string what = source + ": mimic joint " + quote(b.joint_name) + ": ";
    double a = 1.0, o = 0.0;
    std::string chain = quote(b.joint_name);
    std::vector<const Body*> seen{&b};
    for (const Body* follower = &b;;) {
      const Mimic& m = follower->mimic;
      if (!std::isfinite(m.multiplier) || !std::isfinite(m.offset))
        throw ModelError(source + ": mimic joint " + quote(follower->joint_name) +
                         ": multiplier and offset must be finite");
      const auto it = joints.find(m.joint);
      if (it == joints.end()) throw ModelError(what + "unknown leader joint " + quote(m.joint));
      const Body& leader = bodies[static_cast<std::size_t>(it->second)];
      if (leader.type == JointType::Fixed)
        throw ModelError(what + "leader joint " + quote(m.joint) + " is fixed");
      // motion = a * (m.multiplier * leader + m.offset) + o
      o += a * m.offset;
      a *= m.multiplier;
      chain += " -> " + quote(leader.joint_name);
      if (std::find(seen.begin(), seen.end(), &leader) != seen.end())
        throw ModelError(what + "the mimic couplings form a cycle (" + chain + ")");
      seen.push_back(&leader);
      if (leader.mimic.joint.empty()) {
        b.joint = leader.joint;
        break;
      }
      follower = &leader;
    }
    b.multiplier = a;
    b.offset = o;
  }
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
  std::unordered_map<std::string, int> joints;  // joint name -> body
  for (std::size_t i = 0; i < bodies.size(); ++i) {
    Body& b = bodies[i];
    const int index = static_cast<int>(i);
    if (!names.insert(b.name).second) throw ModelError(source_ + ": duplicate link name " + quote(b.name));
    if (i == 0 && b.parent != -1) throw ModelError(source_ + ": the first link must be the root");
    if (i > 0 && (b.parent < 0 || b.parent >= index))
      throw ModelError(source_ + ": link " + quote(b.name) + " has no parent listed before it");
    if (i == 0) b.type = JointType::Fixed;
    if (i > 0 && !b.joint_name.empty() && !joints.emplace(b.joint_name, index).second)
      throw ModelError(source_ + ": duplicate joint name " + quote(b.joint_name));
    if (!finite(b.placement.matrix()) || !finite(b.axis) || !std::isfinite(b.inertia.mass) ||
        !finite(b.inertia.com) || !finite(b.inertia.inertia))
      throw ModelError(source_ + ": link " + quote(b.name) + " has a non-finite number");
    b.motion = b.joint = -1;
    b.multiplier = 1.0;
    b.offset = 0.0;
    if (b.type == JointType::Fixed) {
      if (!b.mimic.joint.empty())
        throw ModelError(source_ + ": fixed joint " + quote(b.joint_name) + " cannot mimic " +
                         quote(b.mimic.joint));
      continue;
    }
    const double norm = b.axis.norm();
    if (norm < 1e-12) throw ModelError(source_ + ": joint " + quote(b.joint_name) + " has a zero axis");
    b.axis /= norm;
    check_limits(b, source_);
    b.motion = static_cast<int>(motion_body_.size());
    motion_body_.push_back(index);
    if (b.mimic.joint.empty()) {
      b.joint = num_joints_++;
      joint_body_.push_back(index);
    }
  }
  resolve_mimics(bodies, joints, source_);
  q_min_.setConstant(num_joints_, -kInf);
  q_max_.setConstant(num_joints_, kInf);
  qdot_max_.setConstant(num_joints_, kInf);
  effort_max_.setConstant(num_joints_, kInf);
  for (int m : motion_body_) {
    const Body& b = bodies[static_cast<std::size_t>(m)];
    const auto j = static_cast<Eigen::Index>(b.joint);
    if (b.mimic.joint.empty()) {
      q_min_(j) = std::max(q_min_(j), b.limits.lower);
      q_max_(j) = std::min(q_max_(j), b.limits.upper);
      qdot_max_(j) = std::min(qdot_max_(j), b.limits.velocity);
      effort_max_(j) = b.limits.effort;
      continue;
    }
    // lower <= a q + o <= upper and |a qdot| <= velocity, for the mimic's own limits.
    const double a = b.multiplier, o = b.offset;
    const std::string& leader = bodies[static_cast<std::size_t>(joint_body_[j])].joint_name;
    if (a == 0.0) {
      if (o < b.limits.lower || o > b.limits.upper)
        throw ModelError(source_ + ": mimic joint " + quote(b.joint_name) + " is held at " +
                         std::to_string(o) + ", outside its limits");
      continue;
    }
    const double lo = (b.limits.lower - o) / a, hi = (b.limits.upper - o) / a;
    q_min_(j) = std::max(q_min_(j), std::min(lo, hi));
    q_max_(j) = std::min(q_max_(j), std::max(lo, hi));
    qdot_max_(j) = std::min(qdot_max_(j), b.limits.velocity / std::abs(a));
    if (q_min_(j) > q_max_(j))
      throw ModelError(source_ + ": the limits of mimic joint " + quote(b.joint_name) + " leave joint " +
                       quote(leader) + " no position");
  }
  bodies_ = std::move(bodies);
  std::vector<bool> has_child(bodies_.size(), false);
  for (const Body& b : bodies_)
    if (b.parent >= 0) has_child[static_cast<std::size_t>(b.parent)] = true;
  for (std::size_t i = 0; i < bodies_.size(); ++i)
    if (!has_child[i]) leaves_.push_back(static_cast<int>(i));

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
      dynamics_problem_ = "link " + quote(b.name) + " has negative mass " + std::to_string(b.inertia.mass);
    } else if ((inertia - inertia.transpose()).norm() > 1e-12 * (1.0 + inertia.norm()) ||
               Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(inertia, Eigen::EigenvaluesOnly)
                       .eigenvalues()
                       .minCoeff() < -1e-12 * (1.0 + inertia.norm())) {
      dynamics_problem_ = "link " + quote(b.name) + " has an inertia tensor that is not symmetric PSD";
    }
  }
  for (std::size_t i = 0; i < bodies_.size() && dynamics_problem_.empty(); ++i) {
    const Body& b = bodies_[i];
    if (b.type != JointType::Fixed && !(subtree[i] > 0.0))
      dynamics_problem_ = "joint " + quote(b.joint_name) + " moves zero mass (link " + quote(b.name) +
                          " and its children are massless; a planar arm needs link masses, e.g. "
                          "'planar:n=4;length=4;mass=1', a URDF link an <inertial> with a <mass>)";
  }
}

int Robot::body_index(std::string_view link) const {
  for (std::size_t i = 0; i < bodies_.size(); ++i)
    if (bodies_[i].name == link) return static_cast<int>(i);
  throw ModelError(source_ + ": unknown link " + quote(link));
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

/// Body of the URDF link `link` moved by `joint` (null for the root) from the parent body `parent`.
Body to_body(const urdf::Link& link, const urdf::Joint* joint, int parent, const std::string& source) {
  Body b;
  b.name = link.name;
  b.parent = parent;
  b.inertia = to_inertia(link);
  if (!joint) return b;
  b.joint_name = joint->name;
  b.placement = to_isometry(joint->parent_to_joint_origin_transform);
  b.axis = Eigen::Vector3d(joint->axis.x, joint->axis.y, joint->axis.z);
  if (const auto& l = joint->limits) {
    if (joint->type != urdf::Joint::CONTINUOUS) {
      b.limits.lower = l->lower;
      b.limits.upper = l->upper;
    }
    b.limits.velocity = l->velocity;
    b.limits.effort = l->effort;
  }
  if (const auto& m = joint->mimic) b.mimic = {m->joint_name, m->multiplier, m->offset};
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
      throw ModelError(source + ": joint " + quote(joint->name) + " has unsupported type " +
                       urdf_type_name(joint->type) + " (supported: revolute, continuous, prismatic, fixed)");
  }
  return b;
}

/// The bodies of a parsed URDF in the documented order (robot.hpp): depth first from the root, siblings
/// by joint name. Built from the joint list with an explicit stack, so that neither a cycle nor a deep
/// tree can exhaust the call stack; a link with two parent joints or a link the root does not reach (a
/// cycle of joints) is a ModelError naming the link.
std::vector<Body> urdf_bodies(const urdf::ModelInterface& model, const std::string& source) {
  // urdfdom's joints_ is a std::map: iterating it visits the joints by name.
  std::unordered_map<std::string, const urdf::Joint*> parent_joint;
  std::unordered_map<std::string, std::vector<const urdf::Joint*>> child_joints;
  for (const auto& [name, joint] : model.joints_) {
    const auto [it, inserted] = parent_joint.emplace(joint->child_link_name, joint.get());
    if (!inserted)
      throw ModelError(source + ": link " + quote(joint->child_link_name) + " has two parent joints " +
                       quote(it->second->name) + " and " + quote(name) + " (a URDF must be a tree)");
    child_joints[joint->parent_link_name].push_back(joint.get());
  }
  std::vector<Body> out;
  std::vector<std::pair<const urdf::Joint*, int>> stack;  // (joint to a child link, its parent body)
  const auto push_children = [&](const std::string& link, int body) {
    const auto it = child_joints.find(link);
    if (it == child_joints.end()) return;
    for (auto j = it->second.rbegin(); j != it->second.rend(); ++j) stack.emplace_back(*j, body);
  };
  const urdf::Link& root = *model.getRoot();
  out.push_back(to_body(root, nullptr, -1, source));
  push_children(root.name, 0);
  while (!stack.empty()) {
    const auto [joint, parent] = stack.back();
    stack.pop_back();
    const urdf::LinkConstSharedPtr link = model.getLink(joint->child_link_name);
    if (!link)
      throw ModelError(source + ": joint " + quote(joint->name) + " names an unknown child link " +
                       quote(joint->child_link_name));
    const int index = static_cast<int>(out.size());
    out.push_back(to_body(*link, joint, parent, source));
    push_children(link->name, index);
  }
  if (out.size() != model.links_.size()) {
    std::unordered_set<std::string> reached;
    for (const Body& b : out) reached.insert(b.name);
    for (const auto& entry : model.links_)
      if (!reached.count(entry.first))
        throw ModelError(source + ": link " + quote(entry.first) + " is not connected to the root link " +
                         quote(root.name) + " (a cycle of joints)");
  }
  return out;
}

/// Routes urdfdom's console_bridge messages into a string while parsing (nothing reaches stderr) and
/// keeps the first error, which names the cause; console_bridge's handler is global, hence the lock.
/// `silent`: no message is formatted at all (see from_urdf_string).
class UrdfLogCapture : public console_bridge::OutputHandler {
 public:
  explicit UrdfLogCapture(bool silent) : lock_(mutex()) {
    previous_level_ = console_bridge::getLogLevel();
    console_bridge::setLogLevel(silent ? console_bridge::CONSOLE_BRIDGE_LOG_NONE
                                       : console_bridge::CONSOLE_BRIDGE_LOG_ERROR);
    console_bridge::useOutputHandler(this);
  }
  ~UrdfLogCapture() override {
    console_bridge::restorePreviousOutputHandler();
    console_bridge::setLogLevel(previous_level_);
  }
  UrdfLogCapture(const UrdfLogCapture&) = delete;
  UrdfLogCapture& operator=(const UrdfLogCapture&) = delete;

  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR && first_error_.empty()) first_error_ = text;
  }
  const std::string& first_error() const { return first_error_; }

 private:
  static std::mutex& mutex() {
    static std::mutex m;
    return m;
  }
  std::lock_guard<std::mutex> lock_;
  console_bridge::LogLevel previous_level_;
  std::string first_error_;
};

/// Clears the links' child lists, which hold shared pointers: a cyclic URDF would otherwise leak, and a
/// deep one would be destroyed by a recursion as deep as the tree.
struct UrdfTreeReleaser {
  const urdf::ModelInterfaceSharedPtr& model;
  ~UrdfTreeReleaser() {
    if (model)
      for (auto& entry : model->links_) entry.second->child_links.clear();
  }
};

}  // namespace

Robot Robot::from_urdf_file(const std::string& path, bool floating_base) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw ModelError(path + ": is a directory, not a URDF file");
  std::ifstream in(path);
  if (!in) throw ModelError(path + ": cannot open URDF file");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw ModelError(path + ": cannot read URDF file");
  return from_urdf_string(text.str(), floating_base, path);
}

Robot Robot::from_urdf_string(const std::string& xml, bool floating_base, const std::string& source) {
  // urdfdom 3.0 passes some messages that quote the document (a number it cannot parse) to printf as the
  // format: a '%' there is a format directive ("%n" aborts, "%s" reads the stack; found by
  // fuzz_urdf_loader). A document with a '%' is checked as a copy with '?' for '%', and parsed itself with
  // urdfdom's messages off.
  const bool percent = xml.find('%') != std::string::npos;
  std::string error;
  if (percent) {
    std::string copy = xml;
    std::replace(copy.begin(), copy.end(), '%', '?');
    const UrdfLogCapture capture(false);
    const urdf::ModelInterfaceSharedPtr checked = urdf::parseURDF(copy);
    const UrdfTreeReleaser release{checked};
    error = capture.first_error();
  }
  urdf::ModelInterfaceSharedPtr model;
  {
    const UrdfLogCapture capture(percent);
    model = urdf::parseURDF(xml);
    if (!percent) error = capture.first_error();
  }
  const UrdfTreeReleaser release{model};
  // urdfdom also reports some errors and returns a model without the element (an inertial whose origin
  // does not parse: the link would have no mass): refused too.
  if (!model || !model->getRoot() || !error.empty())
    throw ModelError(source + ": URDF parse error" +
                     (error.empty() ? " (not a valid URDF robot)"
                                    : ": " + error + (percent ? " ('%' shown as '?')" : "")));
  return Robot(urdf_bodies(*model, source), floating_base, source);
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
    throw ModelError("planar description: field " + quote(field) + " has a bad number " + quote(text));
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
      throw ModelError("planar description: expected key=value, got " + quote(item));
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
      throw ModelError("planar description: unknown field " + quote(key) +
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
