#pragma once
// Forward kinematics, geometric Jacobians and their derivatives, centre of mass, joint-space inertia.
//
// Conventions (GUIDE section 4), stated once:
// - Jacobians are "hybrid" geometric Jacobians: 6 x n, rows linear velocity first (0..2), then angular
//   velocity (3..5), both in world-aligned axes, the linear part being the velocity of the tip point.
//   The paper's Appendix B (Eq:JacobianCol) writes columns angular-first, J^i = (w^i; v^i); here the
//   column is J^i = (v^i; w^i), and every formula below is that translation.
// - A derivative of a matrix with respect to q is a 3rd-order tensor (Eq:MatVecDeriv) stored as a matrix
//   of n blocks side by side: block k (columns k*c .. k*c+c-1 for a matrix with c columns) is dX/dq_k.
//   The second derivative of J is stored as n*n blocks of 6 x n: block (j + k*n) is d2J/(dq_j dq_k).
// - Model/Data split: `Robot` is immutable, `Data` holds every buffer, sized at construction. After
//   construction, forward_kinematics, frame_jacobian, jacobian_joint_derivative, jacobian_time_derivative,
//   jacobian_joint_derivative_time_derivative, center_of_mass*, inertia_matrix* allocate nothing when the
//   outputs passed in already have the right size (GUIDE section 7).
// - The derivative formulas depend only on J and on joint indices increasing along root-to-leaf paths,
//   which Robot guarantees for motion coordinates; they hold for any point fixed to a body, at any body
//   of the tree. With mimic joints (robot.hpp) they are applied to the motion Jacobian J_m (6 x
//   num_motions) and contracted to q: J = J_m C with C = d(motion)/dq (num_motions x n, one entry, the
//   multiplier, per row), so dJ/dq_k = sum_f C_fk dJ_m/dm_f C, Lambda = C^T Lambda_m C, and so on
//   (contract_to_joints). Everything below that takes the Robot does this; the free functions taking
//   only J are for a robot without mimic joints, or for motion Jacobians.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "manip/kinematics/robot.hpp"

namespace manip {

/// A geometric Jacobian, 6 x n (linear rows first).
using Jacobian = Eigen::Matrix<double, 6, Eigen::Dynamic>;

/// Preallocated workspace of one Robot (Pinocchio-style Data). Filled by the functions below.
struct Data {
  explicit Data(const Robot& robot);

  std::vector<Eigen::Isometry3d> pose;  ///< world pose of every body (forward_kinematics)
  Eigen::Matrix3Xd axis;                ///< world unit axis of every moving joint, 3 x num_motions
  Eigen::Matrix3Xd origin;              ///< world origin of every moving joint's frame, 3 x num_motions

  Eigen::Vector3d com = Eigen::Vector3d::Zero();  ///< centre of mass, world (center_of_mass)
  Eigen::Matrix3Xd com_jacobian;                  ///< d com / dq, 3 x n (center_of_mass)
  Eigen::MatrixXd com_jacobian_derivative;        ///< d J_com / dq, 3 x n*n (center_of_mass_derivative)
  Eigen::Matrix3Xd com_jacobian_dot;              ///< d J_com / dt, 3 x n (center_of_mass_time_derivatives)
  Eigen::MatrixXd com_jacobian_derivative_dot;    ///< d/dt (d J_com / dq), 3 x n*n

  Eigen::MatrixXd inertia;                 ///< joint-space inertia Lambda(q), n x n (Eq:InertiaMat)
  Eigen::MatrixXd inertia_derivative;      ///< dLambda/dq, n x n*n (Eq:InertiaMatJointDer, see below)
  Eigen::MatrixXd inertia_dot;             ///< dLambda/dt, n x n (inertia_matrix_time_derivatives)
  Eigen::MatrixXd inertia_derivative_dot;  ///< d/dt (dLambda/dq), n x n*n

  /// Motion-coordinate counterparts of the outputs above for a robot with mimic joints, contracted to q
  /// at the end of each function; empty for a robot without mimic joints. Internal buffers.
  struct MotionSpace {
    Eigen::VectorXd qdot;
    Eigen::MatrixXd com_jacobian, com_jacobian_derivative, com_jacobian_dot, com_jacobian_derivative_dot;
    Eigen::MatrixXd inertia, inertia_derivative, inertia_derivative_dot;
    Jacobian jac, jac_dot;
    Eigen::MatrixXd djac, djac_dot;
  } motion;

  // Per massive body (index into robot bodies, CoM Jacobian and its derivatives, in motion coordinates):
  // internal buffers.
  std::vector<int> mass_bodies;
  std::vector<Jacobian> body_jacobian;
  std::vector<Eigen::MatrixXd> body_jacobian_derivative;
  std::vector<Jacobian> body_jacobian_dot;
  std::vector<Eigen::MatrixXd> body_jacobian_derivative_dot;

  /// Buffers of the composite-rigid-body algorithm (inertia_matrix*), internal. Spatial vectors are
  /// linear part first, world axes, about the world origin: a motion (v; w), a force (f; n).
  struct Composite {
    std::vector<int> parent;         ///< per motion: the motion of the nearest moving ancestor, or -1
    std::vector<int> subtree_begin;  ///< per motion k: subtree[subtree_begin[k] .. subtree_begin[k+1]]
    std::vector<int> subtree;        ///< the motions of k's subtree, k first
    std::vector<int> path;           ///< scratch: the strict moving ancestors of one motion
    /// Per body: the composite spatial inertia of its subtree (mass, first moment sum m c, rotational
    /// inertia about the world origin) and the time derivatives of the last two.
    Eigen::VectorXd mass;
    Eigen::Matrix3Xd moment, moment_dot;
    std::vector<Eigen::Matrix3d> rotational, rotational_dot;
    Eigen::Matrix<double, 6, Eigen::Dynamic> velocity;  ///< per body: its spatial velocity
    /// Per motion: the spatial axis S, its time derivative, F = I^c S with I^c the composite inertia of
    /// the joint's body, and its time derivative.
    Eigen::Matrix<double, 6, Eigen::Dynamic> axis, axis_dot, force, force_dot;
    /// Scratch per motion k along its path: S_a x S_k, I^c_k S_a and their time derivatives.
    Eigen::Matrix<double, 6, Eigen::Dynamic> cross, cross_dot, moment_axis, moment_axis_dot;
  } composite;
};

/// Computes the world pose of every body and the world axis/origin of every joint for q (size n).
/// Throws InvalidInput if q has the wrong size or is not finite.
void forward_kinematics(const Robot& robot, Data& data, const Eigen::Ref<const Eigen::VectorXd>& q);

/// Geometric Jacobian (6 x n, linear first, world axes) of the point `point` (world coordinates) rigidly
/// attached to body `body`, after forward_kinematics. Columns of joints that do not move the body are 0.
void frame_jacobian(const Robot& robot, const Data& data, int body, const Eigen::Vector3d& point,
                    Jacobian& jac);

/// Geometric Jacobian at the origin of body `body` (the tip frame), after forward_kinematics.
void tip_jacobian(const Robot& robot, const Data& data, int body, Jacobian& jac);

/// Motion Jacobian (6 x num_motions): frame_jacobian with a column per moving joint, mimic joints
/// included (J_m in the convention above; equal to frame_jacobian for a robot without mimic joints).
void motion_jacobian(const Robot& robot, const Data& data, int body, const Eigen::Vector3d& point,
                     Jacobian& jac);

/// Contracts a quantity written in motion coordinates to q (the convention above): each of the
/// `column_order` motion indices of a column (first index fastest, as the derivative blocks are laid
/// out) and, if `rows`, the row index. x_motion has num_motions^column_order columns; x must already be
/// sized (n or the rows of x_motion) x n^column_order. Allocates nothing.
void contract_to_joints(const Robot& robot, const Eigen::Ref<const Eigen::MatrixXd>& x_motion,
                        int column_order, bool rows, Eigen::Ref<Eigen::MatrixXd> x);

/// Motion velocities (num_motions) of a joint velocity qdot (n): C qdot.
void motion_velocity(const Robot& robot, const Eigen::Ref<const Eigen::VectorXd>& qdot,
                     Eigen::Ref<Eigen::VectorXd> motion_qdot);

/// J (6 x n) and dJ/dq (6 x n*n) of the point `point` (world) fixed to body `body`, after
/// forward_kinematics, mimic couplings applied: frame_jacobian and jacobian_joint_derivative for a robot
/// without mimic joints, their contraction from motion coordinates otherwise.
void frame_jacobian_derivative(const Robot& robot, Data& data, int body, const Eigen::Vector3d& point,
                               Jacobian& jac, Eigen::MatrixXd& djac);

/// frame_jacobian_derivative plus dJ/dt (6 x n, Eq:JacobianTimeDer) and d/dt(dJ/dq) (6 x n*n,
/// Eq:JacobianTimeJointDer) for joint velocity qdot (n), mimic couplings applied.
void frame_jacobian_time_derivatives(const Robot& robot, Data& data, int body, const Eigen::Vector3d& point,
                                     const Eigen::Ref<const Eigen::VectorXd>& qdot, Jacobian& jac,
                                     Eigen::MatrixXd& djac, Jacobian& jac_dot, Eigen::MatrixXd& djac_dot);

/// dJ/dq (6 x n*n, block k = dJ/dq_k) of a geometric Jacobian J of a point on a body:
/// Eq:JacobianJointDerCol translated to linear-first columns J^i = (v^i; w^i):
///   j <= i: dJ^i/dq_j = (w^j x v^i; w^j x w^i),   j > i: dJ^i/dq_j = (w^i x v^j; 0).
void jacobian_joint_derivative(const Eigen::Ref<const Jacobian>& jac, Eigen::MatrixXd& djac);

/// d2J/dq2 (6 x n*n*n, block j + k*n = d2J/(dq_j dq_k)), by differentiating the cross products of
/// jacobian_joint_derivative once more; equal to Eq:JacobianJointSecDerCol (Appendix D).
void jacobian_joint_second_derivative(const Eigen::Ref<const Jacobian>& jac, const Eigen::MatrixXd& djac,
                                      Eigen::MatrixXd& d2jac);

/// dJ/dt = sum_k dJ/dq_k qdot_k (Eq:JacobianTimeDer), 6 x n.
void jacobian_time_derivative(const Eigen::MatrixXd& djac, const Eigen::Ref<const Eigen::VectorXd>& qdot,
                              Jacobian& jac_dot);

/// d/dt (dJ/dq) = sum_k d2J/(dq_j dq_k) qdot_k (Eq:JacobianTimeJointDer), 6 x n*n, computed in O(n^2)
/// from J and dJ/dt by the product rule on jacobian_joint_derivative's cross products.
void jacobian_joint_derivative_time_derivative(const Eigen::Ref<const Jacobian>& jac,
                                               const Eigen::Ref<const Jacobian>& jac_dot,
                                               Eigen::MatrixXd& djac_dot);

/// Centre of mass (world) and its Jacobian J_com (3 x n) into data.com / data.com_jacobian, after
/// forward_kinematics. Throws ModelError if the robot has no mass.
void center_of_mass(const Robot& robot, Data& data);

/// center_of_mass plus dJ_com/dq (3 x n*n) into data.com_jacobian_derivative.
void center_of_mass_derivative(const Robot& robot, Data& data);

/// center_of_mass_derivative plus dJ_com/dt (3 x n) and d/dt(dJ_com/dq) (3 x n*n) for joint velocity qdot
/// into data.com_jacobian_dot / data.com_jacobian_derivative_dot.
void center_of_mass_time_derivatives(const Robot& robot, Data& data,
                                     const Eigen::Ref<const Eigen::VectorXd>& qdot);

/// Joint-space inertia matrix Lambda(q) = sum_b J_b^T diag(m_b I, R_b I_b R_b^T) J_b (Eq:InertiaMat with
/// linear-first J_b, the Jacobian at body b's CoM) into data.inertia, after forward_kinematics. Computed
/// by the composite-rigid-body algorithm (inertia.cpp): Lambda_ij = S_i^T I^c_j S_j for i an ancestor of
/// j (or j itself), S the joints' spatial axes and I^c_j the summed spatial inertia of j's subtree;
/// bodies of zero mass contribute nothing. Throws ModelError (Robot::require_dynamics) for missing, zero
/// or negative masses.
void inertia_matrix(const Robot& robot, Data& data);

/// inertia_matrix plus dLambda/dq (n x n*n) into data.inertia_derivative: Eq:InertiaMatJointDer
/// including the term the paper omits (the world-aligned link inertia R_b I_b R_b^T also depends on q),
/// computed from the composite inertias in O(1) per entry (inertia.cpp).
void inertia_matrix_derivative(const Robot& robot, Data& data);

/// inertia_matrix_derivative plus dLambda/dt (n x n) and d/dt(dLambda/dq) (n x n*n) for joint velocity
/// qdot into data.inertia_dot / data.inertia_derivative_dot (for Appendix D's dynamic case), by the
/// product rule on inertia_matrix_derivative's terms.
void inertia_matrix_time_derivatives(const Robot& robot, Data& data,
                                     const Eigen::Ref<const Eigen::VectorXd>& qdot);

}  // namespace manip
