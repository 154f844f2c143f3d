#pragma once
// The paper's redundancy step written directly from its equations with dynamic Eigen types, as a user would
// write it first: the in-process peer of bench_control's BM_GeometricNullspaceStep_* (GUIDE section 7).
// From q, after the library's forward kinematics (both steps share it):
//   J          the tip Jacobian column by column (Eq:JacobianCol, linear rows first)
//   dJ/dq_k    Eq:JacobianJointDerCol, one 6 x n matrix per joint
//   M, J_m     M = Jr Jr^T of the ellipsoid rows, column k of J_m = vec(dJr_k Jr^T + Jr dJr_k^T)
//              (Eq:VelocityManipJacobian in Mandel coordinates, Eq:MandelVector)
//   e          vec(Log_M(M_hat)) = vec(M^1/2 logm(M^-1/2 M_hat M^-1/2) M^1/2) by eigendecompositions
//   (Eq:SPDmaps) qdot       Jx^+ K_x (x_hat - x) + (I - Jx^+ Jx) J_m^+ K_M e   (Eq:ManipTrackSecTask with
//              Eq:ManipTrackFirstTask's J_m^+), scalar gains
// J^+ comes from a singular value decomposition under pseudo_inverse.hpp's Adaptive damping rule, so that
// both steps compute the same command (the benchmark checks it).

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <cmath>
#include <utility>
#include <vector>

#include "manip/control/pseudo_inverse.hpp"
#include "manip/kinematics/kinematics.hpp"
#include "manip/kinematics/robot.hpp"

namespace manip::bench {

class PlainRedundancyStep {
 public:
  PlainRedundancyStep(const Robot& robot, int tip, std::vector<int> ellipsoid_rows,
                      std::vector<int> task_rows, Eigen::MatrixXd desired_M, Eigen::VectorXd desired_x)
      : robot_(robot),
        data_(robot),
        tip_(tip),
        erows_(std::move(ellipsoid_rows)),
        trows_(std::move(task_rows)),
        desired_M_(std::move(desired_M)),
        desired_x_(std::move(desired_x)) {}

  /// The joint velocity of one step at q.
  Eigen::VectorXd step(const Eigen::VectorXd& q) {
    const int n = robot_.num_joints();
    const int d = static_cast<int>(erows_.size()), r = static_cast<int>(trows_.size());
    forward_kinematics(robot_, data_, q);
    const Eigen::Vector3d p = data_.pose[static_cast<std::size_t>(tip_)].translation();

    // Eq:JacobianCol: column i = (w_i x (p - o_i); w_i) for a revolute joint that moves the tip, (w_i; 0)
    // for a prismatic one.
    Eigen::MatrixXd jac = Eigen::MatrixXd::Zero(6, n);
    for (int b = tip_; b >= 0; b = robot_.body(b).parent) {
      const Body& link = robot_.body(b);
      if (link.joint < 0) continue;
      const Eigen::Vector3d w = data_.axis.col(link.joint);
      if (link.type == JointType::Revolute)
        jac.col(link.joint) << w.cross(p - data_.origin.col(link.joint)), w;
      else
        jac.col(link.joint) << w, Eigen::Vector3d::Zero();
    }
    // Eq:JacobianJointDerCol: dJ^i/dq_j = (w_j x v_i; w_j x w_i) for j <= i, (w_i x v_j; 0) for j > i.
    std::vector<Eigen::MatrixXd> djac(static_cast<std::size_t>(n), Eigen::MatrixXd::Zero(6, n));
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const Eigen::Vector3d vi = jac.col(i).head(3), wi = jac.col(i).tail(3);
        const Eigen::Vector3d vj = jac.col(j).head(3), wj = jac.col(j).tail(3);
        if (j <= i)
          djac[static_cast<std::size_t>(j)].col(i) << wj.cross(vi), wj.cross(wi);
        else
          djac[static_cast<std::size_t>(j)].col(i) << wi.cross(vj), Eigen::Vector3d::Zero();
      }

    const Eigen::MatrixXd jr = rows(jac, erows_);
    const Eigen::MatrixXd m = jr * jr.transpose();
    Eigen::MatrixXd jm(d * (d + 1) / 2, n);
    for (int k = 0; k < n; ++k) {
      const Eigen::MatrixXd djr = rows(djac[static_cast<std::size_t>(k)], erows_);
      jm.col(k) = mandel(djr * jr.transpose() + jr * djr.transpose());
    }
    const Eigen::VectorXd e = mandel(log_map(m, desired_M_));

    Eigen::VectorXd x(r);
    for (int i = 0; i < r; ++i) x(i) = p(trows_[static_cast<std::size_t>(i)]);
    const Eigen::MatrixXd jx = rows(jac, trows_);
    const Eigen::MatrixXd jx_pinv = pinv(jx), jm_pinv = pinv(jm);
    const Eigen::MatrixXd nullspace = Eigen::MatrixXd::Identity(n, n) - jx_pinv * jx;
    return jx_pinv * (desired_x_ - x) + nullspace * (jm_pinv * e);
  }

 private:
  static Eigen::MatrixXd rows(const Eigen::MatrixXd& m, const std::vector<int>& which) {
    Eigen::MatrixXd out(static_cast<Eigen::Index>(which.size()), m.cols());
    for (std::size_t i = 0; i < which.size(); ++i) out.row(static_cast<Eigen::Index>(i)) = m.row(which[i]);
    return out;
  }

  // Eq:MandelVector: the diagonal, then the sqrt(2)-scaled superdiagonals one after the other.
  static Eigen::VectorXd mandel(const Eigen::MatrixXd& s) {
    const Eigen::Index d = s.rows();
    Eigen::VectorXd v(d * (d + 1) / 2);
    Eigen::Index k = 0;
    for (Eigen::Index i = 0; i < d; ++i) v(k++) = s(i, i);
    for (Eigen::Index offset = 1; offset < d; ++offset)
      for (Eigen::Index i = 0; i + offset < d; ++i) v(k++) = std::sqrt(2.0) * s(i, i + offset);
    return v;
  }

  // Log_M(X) = M^1/2 logm(M^-1/2 X M^-1/2) M^1/2.
  static Eigen::MatrixXd log_map(const Eigen::MatrixXd& m, const Eigen::MatrixXd& x) {
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> em(m);
    const Eigen::MatrixXd sqrt_m = em.operatorSqrt(), inv_sqrt_m = em.operatorInverseSqrt();
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> ew(inv_sqrt_m * x * inv_sqrt_m);
    const Eigen::MatrixXd log_w = ew.eigenvectors() * ew.eigenvalues().array().log().matrix().asDiagonal() *
                                  ew.eigenvectors().transpose();
    return sqrt_m * log_w * sqrt_m;
  }

  // J^+ = V diag(f) U^T, f_i = s_i / (s_i^2 + lambda^2), 0 below the rank tolerance; Adaptive lambda.
  static Eigen::MatrixXd pinv(const Eigen::MatrixXd& j) {
    const control::Damping damping;
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(j, Eigen::ComputeThinU | Eigen::ComputeThinV);
    const Eigen::VectorXd& s = svd.singularValues();
    const double s_min = s(s.size() - 1), ratio = s_min / damping.threshold;
    const double lambda2 =
        s_min < damping.threshold ? damping.lambda * damping.lambda * (1.0 - ratio * ratio) : 0.0;
    Eigen::VectorXd f = Eigen::VectorXd::Zero(s.size());
    for (Eigen::Index i = 0; i < s.size(); ++i)
      if (s(i) > damping.rank_tolerance * s(0)) f(i) = s(i) / (s(i) * s(i) + lambda2);
    return svd.matrixV() * f.asDiagonal() * svd.matrixU().transpose();
  }

  const Robot& robot_;
  Data data_;
  int tip_;
  std::vector<int> erows_, trows_;
  Eigen::MatrixXd desired_M_;
  Eigen::VectorXd desired_x_;
};

}  // namespace manip::bench
