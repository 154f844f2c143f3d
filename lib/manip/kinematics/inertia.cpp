// The joint-space inertia matrix by the composite-rigid-body algorithm, its joint derivatives and their
// time derivatives (kinematics.hpp: inertia_matrix*), in motion coordinates, contracted to q at the end.
//
// Every quantity is a spatial vector in world axes about the world origin, linear part first: the axis
// of motion k is S_k = (o_k x w_k; w_k) (revolute, axis w_k through o_k) or (w_k; 0) (prismatic), a
// body's spatial inertia is (m, h = m c, I_O = I_c + m (|c|^2 1 - c c^T)), applied to a motion (v; w) as
// (m v + w x h; I_O w + h x v). Composite inertias I^c_b (b's subtree) are sums, accumulated from the
// leaves. With F_j = I^c_j S_j and "i <= j" for "i is j or an ancestor of j":
//   Lambda_ij = S_i . F_j                                    (i <= j; 0 for unrelated joints)
// Differentiating (dS_i/dq_k = S_k x S_i for k <= i, dI^c_j/dq_k = S_k x* I^c - I^c S_k x for the part
// of j's subtree that k moves), with X_a = S_a x S_k and G_a = I^c_k S_a, for i <= j:
//   dLambda_ij/dq_k = 0                          if k <= i (a rigid motion of all three factors)
//                   = X_i . F_j                  if i < k <= j
//                   = X_i . G_j + X_j . G_i      if j < k
//                   = 0                          otherwise (k on another branch).
// The time derivatives follow by the product rule, with dS_a/dt = V_a x S_a (V_a the spatial velocity
// of a's body) and dI/dt = V x* I - I V x per body, summed into the composites like the inertias.

#include <Eigen/Core>

#include "manip/kinematics/kinematics.hpp"
#include "manip/kinematics/motion_space.hpp"

namespace manip {
namespace {

using Spatial = Eigen::Matrix<double, 6, 1>;
using Eigen::Matrix3d;
using Eigen::Vector3d;

/// a x b for spatial motions (linear first): (w_a x v_b + v_a x w_b; w_a x w_b).
template <class A, class B>
Spatial motion_cross(const A& a, const B& b) {
  Spatial out;
  const Vector3d va = a.template head<3>(), wa = a.template tail<3>();
  const Vector3d vb = b.template head<3>(), wb = b.template tail<3>();
  out.head<3>() = wa.cross(vb) + va.cross(wb);
  out.tail<3>() = wa.cross(wb);
  return out;
}

/// The spatial inertia (mass, first moment h, rotational inertia about the origin) applied to motion s.
template <class S>
Spatial apply_inertia(double mass, const Vector3d& h, const Matrix3d& rotational, const S& s) {
  Spatial out;
  const Vector3d v = s.template head<3>(), w = s.template tail<3>();
  out.head<3>() = mass * v + w.cross(h);
  out.tail<3>().noalias() = rotational * w;
  out.tail<3>() += h.cross(v);
  return out;
}

/// Composite inertias of every body and, per motion, S and F = I^c S (after forward_kinematics).
void composite_inertias(const Robot& robot, Data& data) {
  Data::Composite& c = data.composite;
  const int bodies = robot.num_bodies();
  for (int b = 0; b < bodies; ++b) {
    const LinkInertia& link = robot.body(b).inertia;
    const auto i = static_cast<std::size_t>(b);
    c.mass(b) = link.mass;
    if (link.mass == 0.0) {
      c.moment.col(b).setZero();
      c.rotational[i].setZero();
      continue;
    }
    const Eigen::Isometry3d& pose = data.pose[i];
    const Vector3d com = pose * link.com;
    c.moment.col(b) = link.mass * com;
    c.rotational[i].noalias() = pose.linear() * link.inertia * pose.linear().transpose();
    c.rotational[i].noalias() -= link.mass * com * com.transpose();
    c.rotational[i].diagonal().array() += link.mass * com.squaredNorm();
  }
  for (int b = bodies - 1; b > 0; --b) {
    const int p = robot.body(b).parent;
    c.mass(p) += c.mass(b);
    c.moment.col(p) += c.moment.col(b);
    c.rotational[static_cast<std::size_t>(p)] += c.rotational[static_cast<std::size_t>(b)];
  }
  for (int k = 0; k < robot.num_motions(); ++k) {
    const int b = robot.motion_body(k);
    const auto w = data.axis.col(k);
    auto s = c.axis.col(k);
    if (robot.body(b).type == JointType::Revolute) {
      s.head<3>() = data.origin.col(k).cross(w);
      s.tail<3>() = w;
    } else {
      s.head<3>() = w;
      s.tail<3>().setZero();
    }
    c.force.col(k) = apply_inertia(c.mass(b), c.moment.col(b), c.rotational[static_cast<std::size_t>(b)], s);
  }
}

/// Body velocities, dS/dt, the composites' time derivatives and dF/dt for the motion velocity qdot.
void composite_time_derivatives(const Robot& robot, Data& data,
                                const Eigen::Ref<const Eigen::VectorXd>& qdot) {
  Data::Composite& c = data.composite;
  const int bodies = robot.num_bodies();
  for (int b = 0; b < bodies; ++b) {
    const Body& body = robot.body(b);
    auto v = c.velocity.col(b);
    if (body.parent < 0)
      v.setZero();
    else
      v = c.velocity.col(body.parent);
    if (body.motion >= 0) v += qdot(body.motion) * c.axis.col(body.motion);
    const auto i = static_cast<std::size_t>(b);
    if (body.inertia.mass == 0.0) {
      c.moment_dot.col(b).setZero();
      c.rotational_dot[i].setZero();
      continue;
    }
    // c_dot = v_O + w x c; I_c_dot = [w x] I_c - I_c [w x]; I_O = I_c + m (|c|^2 1 - c c^T).
    const double mass = body.inertia.mass;
    const Eigen::Isometry3d& pose = data.pose[i];
    const Vector3d com = pose * body.inertia.com, w = v.tail<3>();
    const Vector3d com_dot = v.head<3>() + w.cross(com);
    c.moment_dot.col(b) = mass * com_dot;
    Matrix3d wi;
    const Matrix3d inertia_c = pose.linear() * body.inertia.inertia * pose.linear().transpose();
    for (int col = 0; col < 3; ++col) wi.col(col) = w.cross(Vector3d(inertia_c.col(col)));
    Matrix3d& rd = c.rotational_dot[i];
    rd = wi + wi.transpose();
    rd.noalias() -= mass * (com_dot * com.transpose() + com * com_dot.transpose());
    rd.diagonal().array() += 2.0 * mass * com.dot(com_dot);
  }
  for (int b = bodies - 1; b > 0; --b) {
    const int p = robot.body(b).parent;
    c.moment_dot.col(p) += c.moment_dot.col(b);
    c.rotational_dot[static_cast<std::size_t>(p)] += c.rotational_dot[static_cast<std::size_t>(b)];
  }
  for (int k = 0; k < robot.num_motions(); ++k) {
    const int b = robot.motion_body(k);
    const auto i = static_cast<std::size_t>(b);
    c.axis_dot.col(k) = motion_cross(c.velocity.col(b), c.axis.col(k));
    c.force_dot.col(k) = apply_inertia(0.0, c.moment_dot.col(b), c.rotational_dot[i], c.axis.col(k)) +
                         apply_inertia(c.mass(b), c.moment.col(b), c.rotational[i], c.axis_dot.col(k));
  }
}

/// dLambda/dq (and, if `derivative_dot`, its time derivative) in motion coordinates, after
/// composite_inertias (and composite_time_derivatives): the cases of the file comment.
void composite_derivatives(const Robot& robot, Data& data, Eigen::Ref<Eigen::MatrixXd> derivative,
                           Eigen::Ref<Eigen::MatrixXd>* derivative_dot) {
  Data::Composite& c = data.composite;
  const int m = robot.num_motions();
  derivative.setZero();
  const bool dot = derivative_dot != nullptr;
  if (dot) derivative_dot->setZero();
  for (int k = 0; k < m; ++k) {
    const int bk = robot.motion_body(k);
    const auto ik = static_cast<std::size_t>(bk);
    const double mass = c.mass(bk);
    const Vector3d h = c.moment.col(bk);
    const Matrix3d& rotational = c.rotational[ik];
    const auto sk = c.axis.col(k);
    int count = 0;
    for (int a = c.parent[static_cast<std::size_t>(k)]; a >= 0; a = c.parent[static_cast<std::size_t>(a)]) {
      c.path[static_cast<std::size_t>(count)] = a;
      c.cross.col(count) = motion_cross(c.axis.col(a), sk);
      c.moment_axis.col(count) = apply_inertia(mass, h, rotational, c.axis.col(a));
      if (dot) {
        c.cross_dot.col(count) =
            motion_cross(c.axis_dot.col(a), sk) + motion_cross(c.axis.col(a), c.axis_dot.col(k));
        c.moment_axis_dot.col(count) =
            apply_inertia(0.0, c.moment_dot.col(bk), c.rotational_dot[ik], c.axis.col(a)) +
            apply_inertia(mass, h, rotational, c.axis_dot.col(a));
      }
      ++count;
    }
    const Eigen::Index block = static_cast<Eigen::Index>(k) * m;
    const auto set = [&](Eigen::Ref<Eigen::MatrixXd>& out, int i, int j, double value) {
      out(i, block + j) = value;
      out(j, block + i) = value;
    };
    // i < k <= j: X_i . F_j, j over k's subtree.
    for (int p = 0; p < count; ++p) {
      const int i = c.path[static_cast<std::size_t>(p)];
      const auto x = c.cross.col(p);
      for (int s = c.subtree_begin[static_cast<std::size_t>(k)];
           s < c.subtree_begin[static_cast<std::size_t>(k) + 1]; ++s) {
        const int j = c.subtree[static_cast<std::size_t>(s)];
        set(derivative, i, j, x.dot(c.force.col(j)));
        if (dot)
          set(*derivative_dot, i, j, c.cross_dot.col(p).dot(c.force.col(j)) + x.dot(c.force_dot.col(j)));
      }
    }
    // i <= j < k: X_i . G_j + X_j . G_i, both on k's path (i = path[r] above j = path[p]).
    for (int p = 0; p < count; ++p) {
      const int j = c.path[static_cast<std::size_t>(p)];
      for (int r = p; r < count; ++r) {
        const int i = c.path[static_cast<std::size_t>(r)];
        set(derivative, i, j,
            c.cross.col(r).dot(c.moment_axis.col(p)) + c.cross.col(p).dot(c.moment_axis.col(r)));
        if (dot)
          set(*derivative_dot, i, j,
              c.cross_dot.col(r).dot(c.moment_axis.col(p)) + c.cross.col(r).dot(c.moment_axis_dot.col(p)) +
                  c.cross_dot.col(p).dot(c.moment_axis.col(r)) +
                  c.cross.col(p).dot(c.moment_axis_dot.col(r)));
      }
    }
  }
}

}  // namespace

void inertia_matrix(const Robot& robot, Data& data) {
  robot.require_dynamics();
  composite_inertias(robot, data);
  const Data::Composite& c = data.composite;
  auto inertia = detail::motion_target(robot, data.inertia, data.motion.inertia);
  inertia.setZero();
  for (int k = 0; k < robot.num_motions(); ++k)
    for (int i = k; i >= 0; i = c.parent[static_cast<std::size_t>(i)]) {
      const double value = c.axis.col(i).dot(c.force.col(k));
      inertia(i, k) = value;
      inertia(k, i) = value;
    }
  detail::finish(robot, data.motion.inertia, 1, true, data.inertia);
}

void inertia_matrix_derivative(const Robot& robot, Data& data) {
  inertia_matrix(robot, data);
  auto derivative = detail::motion_target(robot, data.inertia_derivative, data.motion.inertia_derivative);
  composite_derivatives(robot, data, derivative, nullptr);
  detail::finish(robot, data.motion.inertia_derivative, 2, true, data.inertia_derivative);
}

void inertia_matrix_time_derivatives(const Robot& robot, Data& data,
                                     const Eigen::Ref<const Eigen::VectorXd>& qdot_joints) {
  detail::check_velocity(robot, qdot_joints, "inertia_matrix_time_derivatives");
  inertia_matrix(robot, data);
  composite_time_derivatives(robot, data, detail::motion_qdot(robot, data, qdot_joints));
  auto derivative = detail::motion_target(robot, data.inertia_derivative, data.motion.inertia_derivative);
  auto derivative_dot =
      detail::motion_target(robot, data.inertia_derivative_dot, data.motion.inertia_derivative_dot);
  composite_derivatives(robot, data, derivative, &derivative_dot);
  detail::finish(robot, data.motion.inertia_derivative, 2, true, data.inertia_derivative);
  detail::finish(robot, data.motion.inertia_derivative_dot, 2, true, data.inertia_derivative_dot);
  const Eigen::Index n = robot.num_joints();
  data.inertia_dot.setZero();
  for (Eigen::Index k = 0; k < n; ++k)
    data.inertia_dot += qdot_joints(k) * data.inertia_derivative.middleCols(k * n, n);
}

}  // namespace manip
