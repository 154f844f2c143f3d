#pragma once
// Manipulability ellipsoids and manipulability Jacobians (section "Manipulability Jacobian", "Actuators
// contribution", the multi-arm and centre-of-mass cases of section "Experiments", Appendix D).
//
// Conventions, stated once:
// - The task Jacobian J_t is a subset of rows of a geometric Jacobian (rows linear first, world axes;
//   see kinematics.hpp): {0,1} planar xy, {0,1,2} translation, {3,4,5} rotation, {0..5} full twist.
//   With several tips, J_t stacks the selected rows of each tip, J_a = (J_1; ...; J_C) over the shared q
//   (diag(J_1, ..., J_C) of Eq:MultipleArmsVelocityMapping when the arms have disjoint joints), mapped to
//   the object by A_0 = G^+T J_a = (G G^T)^-1 G J_a with the grasp matrix G (D x C*rows). For the centre
//   of mass, J_t is rows of J_com (rows within {0,1,2}, Eq:JacobianBalancing's J_CoM).
// - Ellipsoid map A (D x n): A = A_0 for velocity and force, A = Upsilon = A_0 Lambda^-1 for dynamic.
//   Weights w (optional, n positive numbers; Eq:WeightedFK..Eq:WeightedDynManipJacobian):
//     velocity  M = A W A^T            W = diag(w)^2, w = max joint velocities  (unweighted: W = I)
//     force     M = (A W^-1 A^T)^-1    w = max joint torques, W^-1 = Omega^tau
//     dynamic   M = A W A^T            w = max joint torques, W = (Omega^tau)^-1
// - The manipulability Jacobian tensor dM/dq (D x D x n, Eq:ManipJacobian) is stored as D x D*n with
//   block k = dM/dq_k. The force case uses dM = -M dB M with B = A W^-1 A^T (Eq:InvDeriv); the paper's
//   Eq:ForceManipJacobian and Eq:WeightedForceManipJacobian print the factors M^xdot (= B) where Eq:InvDeriv
//   gives M^F = B^-1; the finite-difference tests confirm B^-1.
// - manipulability_jacobian J_m (D~ x n, D~ = D(D+1)/2): column k = mandel::vec(dM/dq_k) (Eq:MandelVector),
//   so vec(dM/dt) = J_m qdot. The paper's mode-3 matricisation J_(3) is n x D~ = J_m^T, hence its
//   (J_(3)^+)^T in Eq:ManipTrackFirstTask / Eq:InvManipAcc is J_m^+.
// - Time derivatives (Appendix D, Eq:ManipJacobianTimeDer, for the acceleration controller Eq:ManipSecDeriv):
//   dM/dt = sum_k dM/dq_k qdot_k, d/dt (dM/dq) and d/dt J_m, from the analytic dJ/dt, d/dt(dJ/dq)
//   (Eq:JacobianTimeJointDer) and, for dynamic ellipsoids, dLambda/dt and d/dt(dLambda/dq).
// - A ManipulabilityWorkspace allocates everything at construction; compute and compute_derivative
//   allocate nothing afterwards (a test counts allocations).

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <string>
#include <utility>
#include <vector>

#include "manip/kinematics/kinematics.hpp"
#include "manip/kinematics/robot.hpp"
#include "manip/spd/types.hpp"

namespace manip {

enum class ManipulabilityType { Velocity, Force, Dynamic };

/// Common task row sets (indices into a linear-first twist).
namespace task_rows {
inline const std::vector<int> planar = {0, 1};
inline const std::vector<int> translation = {0, 1, 2};
inline const std::vector<int> rotation = {3, 4, 5};
inline const std::vector<int> full = {0, 1, 2, 3, 4, 5};
}  // namespace task_rows

/// What ellipsoid to compute. One tip; several tips with a grasp matrix (multi-arm, hand); or the CoM.
struct ManipulabilitySpec {
  ManipulabilityType type = ManipulabilityType::Velocity;
  std::vector<std::string> tips;            ///< tip link names; empty when center_of_mass is set
  bool center_of_mass = false;              ///< ellipsoid of the centre of mass instead of a tip
  std::vector<int> rows = task_rows::full;  ///< task rows of each tip's Jacobian (CoM: within {0,1,2})
  Eigen::VectorXd weights;                  ///< empty, or n actuator limits (see the header comment)
  Eigen::MatrixXd grasp;                    ///< empty, or the grasp matrix G (D x tips*rows)
};

/// Preallocated workspace computing one ManipulabilitySpec on one Robot (which must outlive it).
class ManipulabilityWorkspace {
 public:
  /// Validates the spec: InvalidInput for bad rows, weights or grasp matrix; ModelError for an unknown
  /// tip, or a robot unusable for dynamics when the type is Dynamic.
  ManipulabilityWorkspace(const Robot& robot, ManipulabilitySpec spec);

  /// M(q), the task Jacobian, dM/dq and J_m at q. ComputationError if M or Lambda is singular at q.
  void compute(const Eigen::Ref<const Eigen::VectorXd>& q);
  /// compute at the q of `kinematics`, whose forward kinematics the caller has done (a workspace of the
  /// same robot, e.g. the one a stack's tasks share): extends it (Jacobian, inertia or CoM derivatives)
  /// instead of repeating the forward kinematics in its own. data() is then `kinematics`, which must
  /// outlive its use. InvalidInput for a workspace of another robot.
  void compute(Data& kinematics);
  /// compute(q) plus dM/dt, d/dt(dM/dq) and d/dt J_m along the joint velocity qdot (Appendix D).
  void compute_derivative(const Eigen::Ref<const Eigen::VectorXd>& q,
                          const Eigen::Ref<const Eigen::VectorXd>& qdot);

  int dim() const { return dim_; }                            ///< D, the ellipsoid's size
  int mandel_dim() const { return (dim_ * (dim_ + 1)) / 2; }  ///< D~ = D(D+1)/2
  int num_joints() const { return n_; }
  const ManipulabilitySpec& spec() const { return spec_; }

  const SymMatrix& manipulability() const { return m_; }        ///< M, D x D
  const Eigen::MatrixXd& task_jacobian() const { return jt_; }  ///< J_t (stacked selected rows), r x n
  /// A (A_0, or Upsilon for dynamic ellipsoids), D x n.
  const Eigen::MatrixXd& ellipsoid_jacobian() const {
    if (spec_.type == ManipulabilityType::Dynamic) return a_;
    return grasp_map_.size() != 0 ? a0_ : jt_;
  }
  const Eigen::MatrixXd& tensor() const { return tensor_; }  ///< dM/dq, D x D*n (block k = dM/dq_k)
  const Eigen::MatrixXd& manipulability_jacobian() const { return jm_; }  ///< J_m, D~ x n
  const SymMatrix& manipulability_dot() const { return m_dot_; }          ///< dM/dt (compute_derivative)
  const Eigen::MatrixXd& tensor_dot() const { return tensor_dot_; }       ///< d/dt dM/dq, D x D*n
  const Eigen::MatrixXd& manipulability_jacobian_dot() const { return jm_dot_; }  ///< d/dt J_m, D~ x n
  /// Kinematic workspace (poses, inertia...) as left by the last compute.
  const Data& data() const { return kinematics_ != nullptr ? *kinematics_ : data_; }

 private:
  void task_terms(Data& data, const Eigen::VectorXd* qdot);
  void ellipsoid_terms(const Data& data, bool derivative);
  void stack(const Eigen::MatrixXd& side_by_side, Eigen::MatrixXd& out) const;

  const Robot* robot_;
  ManipulabilitySpec spec_;
  int n_ = 0, dim_ = 0, rows_ = 0;
  std::vector<int> tip_bodies_;
  bool whole_jacobian_ = false;  // one tip, all six rows in order: J_t = J and dJ_t/dq is djac_
  bool twist_products_ = false;  // and A = J: dB_k from J's columns (TwistProducts), compute forms no dJ/dq
  Eigen::MatrixXd grasp_map_;    // (G G^T)^-1 G, empty for a single tip / CoM
  Eigen::VectorXd omega_;        // diagonal of W (velocity, dynamic) or W^-1 (force)
  bool weighted_ = false;        // W != I: A W is aw_, else A itself
  Eigen::VectorXd qdot_;

  Data data_;
  const Data* kinematics_ = nullptr;  // the caller's workspace of the last compute(Data&), else data_
  Jacobian jac_, jac_dot_;
  Eigen::MatrixXd djac_, djac_dot_;
  Eigen::MatrixXd jt_, djt_, jt_dot_, djt_dot_;  // stacked task rows
  Eigen::MatrixXd a0_, da0_, a0_dot_, da0_dot_;  // after the grasp map
  Eigen::MatrixXd a_, a_dot_, side_;             // dynamic: Upsilon, its time derivative, D x n*n scratch
  Eigen::MatrixXd aw_, aw_dot_;                  // A W (W = diag(omega))
  Eigen::LLT<Eigen::MatrixXd> inertia_llt_;
  Eigen::MatrixXd inertia_inv_, inertia_inv_dot_, nn_;
  Eigen::LLT<SymMatrix> b_llt_;
  SymMatrix m_, m_dot_, b_, x_, y_;
  Eigen::MatrixXd tensor_, tensor_dot_, db_, jm_, jm_dot_;
  // Dynamic: dA_k and d/dt dA_k stacked vertically (D n x n), scratch of that shape.
  Eigen::MatrixXd da_stack_, da_dot_stack_, stack_scratch_;
};

/// Convenience (allocating): M at q for spec.
SymMatrix manipulability(const Robot& robot, const ManipulabilitySpec& spec,
                         const Eigen::Ref<const Eigen::VectorXd>& q);

/// Convenience (allocating): the Mandel manipulability Jacobian J_m (D~ x n) at q for spec.
Eigen::MatrixXd manipulability_jacobian(const Robot& robot, const ManipulabilitySpec& spec,
                                        const Eigen::Ref<const Eigen::VectorXd>& q);

}  // namespace manip
