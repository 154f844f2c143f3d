#pragma once
// Robot model (immutable): a kinematic tree of revolute, prismatic and fixed joints with link inertias,
// joint limits and mimic couplings.
//
// Conventions (GUIDE section 4), stated once for the whole kinematics module:
// - The model is a list of bodies (URDF links) in topological order: a body's parent comes before it.
//   Body 0 is the root (the URDF root link, fixed to the world unless a floating base is requested).
//   From a URDF the order is depth first from the root, siblings in the order of their joint names
//   (byte-wise string order), so it depends on the tree alone, not on the order of the file.
// - Body b's world pose is  T_b = T_parent(b) * placement_b * motion_b(q),  where placement_b is the
//   constant pose of the joint frame in the parent body frame (the URDF joint origin) and motion_b is a
//   rotation (revolute) or translation (prismatic) along the unit axis (in the joint frame) by the
//   joint's motion coordinate.
// - Every moving body has a motion coordinate, numbered in body order (its `motion` index). A mimic joint
//   (URDF <mimic joint= multiplier= offset=>) is not a degree of freedom: its motion is
//   multiplier * q_leader + offset, resolved to the root of a chain of mimics. The generalised
//   coordinates q are the other moving joints, numbered in body order; so, with the first rule, q is
//   ordered depth first with siblings by joint name, and along every root-to-leaf path the motion index
//   increases. The Jacobian derivative formulas (Eq:JacobianJointDerCol) are written in motion
//   coordinates and rely on this; kinematics.hpp contracts them to q (J = J_motion C).
// - A floating base prepends six virtual joints (translations along world x, y, z, then rotations about
//   the successive x, y, z axes) named "floating_base_{x,y,z,rx,ry,rz}" at q indices 0..5, unbounded.
// - Link inertias: mass, centre of mass in the body frame, rotational inertia about the centre of mass in
//   the body frame. SI units, radians.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

namespace manip {

enum class JointType { Revolute, Prismatic, Fixed };

/// Inertia of one link: mass (kg), centre of mass (m, body frame), inertia about the CoM (kg m^2, body
/// frame).
struct LinkInertia {
  double mass = 0.0;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();
};

/// Limits of one joint, in its own units (rad, rad/s, N m for revolute; m, m/s, N for prismatic).
/// Unbounded is +-infinity: a URDF joint without a <limit>, the position of a continuous joint, a velocity
/// or effort given as 0 (URDFs such as the Allegro hand's write 0 for "not specified"), a virtual joint.
/// A <limit> without lower or upper gives 0 there, as the URDF specification (and urdfdom) says.
struct JointLimits {
  double lower = -std::numeric_limits<double>::infinity();    ///< position lower bound
  double upper = std::numeric_limits<double>::infinity();     ///< position upper bound
  double velocity = std::numeric_limits<double>::infinity();  ///< bound on |joint velocity|
  double effort = std::numeric_limits<double>::infinity();    ///< bound on |joint force or torque|
};

/// A mimic coupling (URDF <mimic>): the joint's motion is multiplier * (leader's motion) + offset.
struct Mimic {
  std::string joint;  ///< name of the leader joint; empty: the joint is independent
  double multiplier = 1.0;
  double offset = 0.0;
};

/// One body of the tree and the joint that connects it to its parent (for the root: no joint, Fixed).
struct Body {
  std::string name;        ///< link name (tips are chosen by it)
  std::string joint_name;  ///< name of the joint from the parent; empty for the root
  int parent = -1;         ///< index of the parent body, -1 for the root
  Eigen::Isometry3d placement = Eigen::Isometry3d::Identity();  ///< joint frame in the parent body frame
  JointType type = JointType::Fixed;
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  ///< unit joint axis in the joint frame
  LinkInertia inertia;
  bool is_virtual = false;  ///< a floating-base virtual body (massless by design)
  JointLimits limits;       ///< the joint's own limits, as given
  Mimic mimic;              ///< as given; see the class comment for how it is resolved

  // Set by Robot from the fields above (the values given are ignored):
  int motion = -1;  ///< motion coordinate of the joint (column of a motion Jacobian), -1 for a fixed joint
  int joint = -1;   ///< index in q of the coordinate that moves the joint (a mimic: its root leader's), or -1
  double multiplier = 1.0;  ///< motion = multiplier * q(joint) + offset (1 and 0 for an independent joint)
  double offset = 0.0;
};

/// Immutable kinematic tree. Construct with from_urdf_file / from_urdf_string / planar_chain, or from a
/// body list (validated). Throws ModelError for an unusable model.
class Robot {
 public:
  /// Builds from bodies in topological order (parent index < own index, body 0 the root); assigns motion
  /// and q indices in body order, resolves mimic couplings and prepends a floating base if asked.
  /// ModelError names the link or joint: duplicate names, a non-finite number, a zero axis, limits with
  /// lower > upper or a negative velocity or effort bound, a mimic of an unknown or fixed joint, a fixed
  /// joint with a mimic, a cycle of mimics, or mimic limits that leave the leader no position.
  explicit Robot(std::vector<Body> bodies, bool floating_base = false, std::string source = "<model>");

  /// Loads a URDF file; ModelError names the file on a missing file, parse error or unsupported joint.
  static Robot from_urdf_file(const std::string& path, bool floating_base = false);
  /// Loads a URDF document from a string; `source` names it in error messages.
  static Robot from_urdf_string(const std::string& xml, bool floating_base = false,
                                const std::string& source = "<urdf string>");

  /// Number of independent coordinates q (mimic joints excluded): the columns of every Jacobian.
  int num_joints() const { return num_joints_; }
  /// Number of moving joints, mimic joints included (the columns of a motion Jacobian).
  int num_motions() const { return static_cast<int>(motion_body_.size()); }
  /// True if some joint mimics another (num_motions() > num_joints()).
  bool has_mimic() const { return num_motions() != num_joints_; }
  int num_bodies() const { return static_cast<int>(bodies_.size()); }
  const Body& body(int i) const { return bodies_[static_cast<std::size_t>(i)]; }
  const std::vector<Body>& bodies() const { return bodies_; }
  /// Where the model came from (a file path, "<urdf string>", "planar_chain").
  const std::string& source() const { return source_; }

  /// Index of the body named `link`; throws ModelError naming the link and the model if it is unknown.
  int body_index(std::string_view link) const;
  /// Body index of the moving joint with q index `joint`.
  int joint_body(int joint) const { return joint_body_[static_cast<std::size_t>(joint)]; }
  /// Body index of the moving joint with motion index `motion`.
  int motion_body(int motion) const { return motion_body_[static_cast<std::size_t>(motion)]; }
  /// Bodies without children (the candidate tips), in body order.
  const std::vector<int>& leaves() const { return leaves_; }

  /// Limits of q, per q index (size n): the independent joint's own URDF limits, narrowed by those of
  /// the joints that mimic it (lower <= multiplier * q + offset <= upper, |multiplier qdot| <= velocity).
  /// Effort bounds are the independent joint's own. Unbounded entries are +-infinity.
  const Eigen::VectorXd& q_min() const { return q_min_; }
  const Eigen::VectorXd& q_max() const { return q_max_; }
  const Eigen::VectorXd& qdot_max() const { return qdot_max_; }
  const Eigen::VectorXd& effort_max() const { return effort_max_; }
  /// True if body `ancestor` is `body` or one of its ancestors.
  bool supports(int ancestor, int body) const;

  /// Sum of all link masses (kg).
  double total_mass() const { return total_mass_; }
  /// Throws ModelError (naming the link) unless the model can be used for dynamics: no negative mass,
  /// symmetric positive semi-definite link inertias, and a positive mass moved by every joint.
  void require_dynamics() const;

 private:
  std::vector<Body> bodies_;
  std::vector<int> joint_body_, motion_body_, leaves_;
  Eigen::VectorXd q_min_, q_max_, qdot_max_, effort_max_;
  std::string source_;
  std::string dynamics_problem_;  // empty if the model is usable for dynamics
  int num_joints_ = 0;
  double total_mass_ = 0.0;
};

/// Planar serial arm in the xy plane: revolute joints about z, link k a straight segment of lengths[k]
/// along its body x axis, bodies "base", "link1".."linkN" and the tip "ee" at the end of the last link.
/// masses[k] (empty: all zero, kinematics only) is a uniform thin rod: CoM at mid-link, inertia m L^2/12
/// about the body y and z axes.
Robot planar_chain(std::vector<double> lengths, std::vector<double> masses = {});

/// Parses a compact planar description, e.g. "n=4;length=4;mass=1" (4 links of length 4 and mass 1) or
/// "lengths=4,4,2;masses=1,1,0.5"; mass/masses are optional. Throws ModelError naming the bad field.
Robot parse_planar_chain(std::string_view description);

}  // namespace manip
