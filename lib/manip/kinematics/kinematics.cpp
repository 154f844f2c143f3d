#include "manip/kinematics/kinematics.hpp"

#include <cmath>
#include <string>

#include "manip/error.hpp"
#include "manip/kinematics/motion_space.hpp"

namespace manip {
namespace {

using detail::check_velocity;
using detail::finish;
using detail::motion_qdot;
using detail::motion_target;
using Eigen::Vector3d;

/// Computes the CoM Jacobian of every massive body into data.body_jacobian (after forward_kinematics).
void update_body_jacobians(const Robot& robot, Data& data) {
  for (std::size_t m = 0; m < data.mass_bodies.size(); ++m) {
    const int b = data.mass_bodies[m];
    const Vector3d com = data.pose[static_cast<std::size_t>(b)] * robot.body(b).inertia.com;
    motion_jacobian(robot, data, b, com, data.body_jacobian[m]);
  }
}

void update_body_jacobian_derivatives(Data& data) {
  for (std::size_t m = 0; m < data.mass_bodies.size(); ++m)
    jacobian_joint_derivative(data.body_jacobian[m], data.body_jacobian_derivative[m]);
}

/// The tree in motion coordinates and the composite-rigid-body buffers, sized.
void init_composite(const Robot& robot, Data::Composite& c) {
  const int m = robot.num_motions(), bodies = robot.num_bodies();
  c.parent.assign(static_cast<std::size_t>(m), -1);
  c.subtree_begin.assign(1, 0);
  for (int k = 0; k < m; ++k) {
    for (int b = robot.body(robot.motion_body(k)).parent; b >= 0; b = robot.body(b).parent)
      if (robot.body(b).motion >= 0) {
        c.parent[static_cast<std::size_t>(k)] = robot.body(b).motion;
        break;
      }
    for (int j = k; j < m; ++j)
      if (robot.supports(robot.motion_body(k), robot.motion_body(j))) c.subtree.push_back(j);
    c.subtree_begin.push_back(static_cast<int>(c.subtree.size()));
  }
  c.path.assign(static_cast<std::size_t>(m), -1);
  c.mass.setZero(bodies);
  c.moment.setZero(3, bodies);
  c.moment_dot.setZero(3, bodies);
  c.rotational.assign(static_cast<std::size_t>(bodies), Eigen::Matrix3d::Zero());
  c.rotational_dot.assign(static_cast<std::size_t>(bodies), Eigen::Matrix3d::Zero());
  c.velocity.setZero(6, bodies);
  for (auto* x : {&c.axis, &c.axis_dot, &c.force, &c.force_dot, &c.cross, &c.cross_dot, &c.moment_axis,
                  &c.moment_axis_dot})
    x->setZero(6, m);
}

}  // namespace

Data::Data(const Robot& robot) {
  const int n = robot.num_joints();
  pose.assign(static_cast<std::size_t>(robot.num_bodies()), Eigen::Isometry3d::Identity());
  axis.setZero(3, robot.num_motions());
  origin.setZero(3, robot.num_motions());
  com_jacobian.setZero(3, n);
  com_jacobian_derivative.setZero(3, n * n);
  com_jacobian_dot.setZero(3, n);
  com_jacobian_derivative_dot.setZero(3, n * n);
  inertia.setZero(n, n);
  inertia_derivative.setZero(n, n * n);
  inertia_dot.setZero(n, n);
  inertia_derivative_dot.setZero(n, n * n);
  for (int b = 0; b < robot.num_bodies(); ++b)
    if (robot.body(b).inertia.mass != 0.0) mass_bodies.push_back(b);
  if (robot.has_mimic()) {
    const int m = robot.num_motions();
    motion.qdot.setZero(m);
    for (Eigen::MatrixXd* x : {&motion.com_jacobian, &motion.com_jacobian_dot}) x->setZero(3, m);
    for (Eigen::MatrixXd* x : {&motion.com_jacobian_derivative, &motion.com_jacobian_derivative_dot})
      x->setZero(3, m * m);
    motion.inertia.setZero(m, m);
    for (Eigen::MatrixXd* x : {&motion.inertia_derivative, &motion.inertia_derivative_dot})
      x->setZero(m, m * m);
    motion.jac.setZero(6, m);
    motion.jac_dot.setZero(6, m);
    motion.djac.setZero(6, m * m);
    motion.djac_dot.setZero(6, m * m);
  }
  const int m = robot.num_motions();
  const std::size_t count = mass_bodies.size();
  body_jacobian.assign(count, Jacobian::Zero(6, m));
  body_jacobian_derivative.assign(count, Eigen::MatrixXd::Zero(6, m * m));
  body_jacobian_dot.assign(count, Jacobian::Zero(6, m));
  body_jacobian_derivative_dot.assign(count, Eigen::MatrixXd::Zero(6, m * m));
  init_composite(robot, composite);
}

void forward_kinematics(const Robot& robot, Data& data, const Eigen::Ref<const Eigen::VectorXd>& q) {
  if (q.size() != robot.num_joints())
    throw InvalidInput("forward_kinematics: q has " + std::to_string(q.size()) + " entries, the robot has " +
                       std::to_string(robot.num_joints()) + " joints");
  if (!q.allFinite()) throw InvalidInput("forward_kinematics: q is not finite");
  for (int b = 0; b < robot.num_bodies(); ++b) {
    const Body& body = robot.body(b);
    Eigen::Isometry3d& frame = data.pose[static_cast<std::size_t>(b)];
    if (body.parent < 0) {
      frame = body.placement;
    } else {  // rotation and translation composed directly (the last row stays (0 0 0 1))
      const Eigen::Isometry3d& parent = data.pose[static_cast<std::size_t>(body.parent)];
      frame.linear().noalias() = parent.linear() * body.placement.linear();
      frame.translation().noalias() = parent.linear() * body.placement.translation();
      frame.translation() += parent.translation();
    }
    if (body.motion >= 0) {
      const bool z_axis = body.axis == Vector3d::UnitZ();
      data.axis.col(body.motion) = z_axis ? Vector3d(frame.linear().col(2)) : frame.linear() * body.axis;
      data.origin.col(body.motion) = frame.translation();
      const double qj =
          body.mimic.joint.empty() ? q(body.joint) : body.multiplier * q(body.joint) + body.offset;
      if (body.type == JointType::Revolute && z_axis) {
        // The common URDF/DH case: R Rot_z(q) only mixes R's first two columns.
        const double c = std::cos(qj), s = std::sin(qj);
        const Vector3d x = frame.linear().col(0), y = frame.linear().col(1);
        frame.linear().col(0) = c * x + s * y;
        frame.linear().col(1) = c * y - s * x;
      } else if (body.type == JointType::Revolute) {
        frame.linear() = frame.linear() * Eigen::AngleAxisd(qj, body.axis).toRotationMatrix();
      } else
        frame.translation() += data.axis.col(body.motion) * qj;
    }
  }
}

namespace {

/// The motion Jacobian column of the moving joint of body `link` at `point`: (w x (p - o); w) for a
/// revolute joint, (w; 0) for a prismatic one.
Eigen::Matrix<double, 6, 1> motion_column(const Body& link, const Data& data, const Vector3d& point) {
  Eigen::Matrix<double, 6, 1> col;
  const auto w = data.axis.col(link.motion);
  if (link.type == JointType::Revolute) {
    col.head<3>() = w.cross(point - data.origin.col(link.motion));
    col.tail<3>() = w;
  } else {
    col.head<3>() = w;
    col.tail<3>().setZero();
  }
  return col;
}

}  // namespace

void frame_jacobian(const Robot& robot, const Data& data, int body, const Vector3d& point, Jacobian& jac) {
  jac.setZero(6, robot.num_joints());
  const bool coupled = robot.has_mimic();  // then several joints on the path may share a column
  for (int b = body; b >= 0; b = robot.body(b).parent) {
    const Body& link = robot.body(b);
    if (link.motion < 0) continue;
    if (!coupled)
      jac.col(link.joint) = motion_column(link, data, point);
    else
      jac.col(link.joint) += link.multiplier * motion_column(link, data, point);
  }
}

void motion_jacobian(const Robot& robot, const Data& data, int body, const Vector3d& point, Jacobian& jac) {
  jac.setZero(6, robot.num_motions());
  for (int b = body; b >= 0; b = robot.body(b).parent) {
    const Body& link = robot.body(b);
    if (link.motion >= 0) jac.col(link.motion) = motion_column(link, data, point);
  }
}

void contract_to_joints(const Robot& robot, const Eigen::Ref<const Eigen::MatrixXd>& x_motion,
                        int column_order, bool rows, Eigen::Ref<Eigen::MatrixXd> x) {
  const Eigen::Index m = robot.num_motions(), n = robot.num_joints();
  x.setZero();
  for (Eigen::Index c = 0; c < x_motion.cols(); ++c) {
    Eigen::Index target = 0, stride = 1, rest = c;
    double factor = 1.0;
    for (int p = 0; p < column_order; ++p, stride *= n, rest /= m) {
      const Body& b = robot.body(robot.motion_body(static_cast<int>(rest % m)));
      target += b.joint * stride;
      factor *= b.multiplier;
    }
    if (!rows) {
      x.col(target) += factor * x_motion.col(c);
      continue;
    }
    for (Eigen::Index r = 0; r < m; ++r) {
      const Body& b = robot.body(robot.motion_body(static_cast<int>(r)));
      x(b.joint, target) += factor * b.multiplier * x_motion(r, c);
    }
  }
}

void motion_velocity(const Robot& robot, const Eigen::Ref<const Eigen::VectorXd>& qdot,
                     Eigen::Ref<Eigen::VectorXd> motion_qdot) {
  for (int k = 0; k < robot.num_motions(); ++k) {
    const Body& b = robot.body(robot.motion_body(k));
    motion_qdot(k) = b.multiplier * qdot(b.joint);
  }
}

void tip_jacobian(const Robot& robot, const Data& data, int body, Jacobian& jac) {
  frame_jacobian(robot, data, body, data.pose[static_cast<std::size_t>(body)].translation(), jac);
}

void jacobian_joint_derivative(const Eigen::Ref<const Jacobian>& jac, Eigen::MatrixXd& djac) {
  const Eigen::Index n = jac.cols();
  djac.resize(6, n * n);
  for (Eigen::Index k = 0; k < n; ++k) {
    const Vector3d vk = jac.col(k).head<3>(), wk = jac.col(k).tail<3>();
    for (Eigen::Index i = 0; i < n; ++i) {
      auto col = djac.col(k * n + i);
      const Vector3d vi = jac.col(i).head<3>(), wi = jac.col(i).tail<3>();
      if (k <= i) {
        col.head<3>() = wk.cross(vi);
        col.tail<3>() = wk.cross(wi);
      } else {
        col.head<3>() = wi.cross(vk);
        col.tail<3>().setZero();
      }
    }
  }
}

namespace {

/// Shared product rule of the second and time derivatives: differentiates jacobian_joint_derivative's
/// column (k, i) along a direction whose derivative of J is `dj` (6 x n).
template <class DJ>
void differentiate_column(const Eigen::Ref<const Jacobian>& jac, const DJ& dj, Eigen::Index k, Eigen::Index i,
                          Eigen::Ref<Eigen::Matrix<double, 6, 1>> out) {
  const Vector3d vk = jac.col(k).head<3>(), wk = jac.col(k).tail<3>();
  const Vector3d vi = jac.col(i).head<3>(), wi = jac.col(i).tail<3>();
  const Vector3d dvk = dj.col(k).template head<3>(), dwk = dj.col(k).template tail<3>();
  const Vector3d dvi = dj.col(i).template head<3>(), dwi = dj.col(i).template tail<3>();
  if (k <= i) {
    out.head<3>() = dwk.cross(vi) + wk.cross(dvi);
    out.tail<3>() = dwk.cross(wi) + wk.cross(dwi);
  } else {
    out.head<3>() = dwi.cross(vk) + wi.cross(dvk);
    out.tail<3>().setZero();
  }
}

}  // namespace

void jacobian_joint_second_derivative(const Eigen::Ref<const Jacobian>& jac, const Eigen::MatrixXd& djac,
                                      Eigen::MatrixXd& d2jac) {
  const Eigen::Index n = jac.cols();
  d2jac.resize(6, n * n * n);
  for (Eigen::Index l = 0; l < n; ++l) {
    const auto dj = djac.middleCols(l * n, n);  // dJ/dq_l
    for (Eigen::Index k = 0; k < n; ++k)
      for (Eigen::Index i = 0; i < n; ++i)
        differentiate_column(jac, dj, k, i, d2jac.col((k + l * n) * n + i));
  }
}

void jacobian_time_derivative(const Eigen::MatrixXd& djac, const Eigen::Ref<const Eigen::VectorXd>& qdot,
                              Jacobian& jac_dot) {
  const Eigen::Index n = qdot.size();
  jac_dot.setZero(6, n);
  for (Eigen::Index k = 0; k < n; ++k) jac_dot += qdot(k) * djac.middleCols(k * n, n);
}

void jacobian_joint_derivative_time_derivative(const Eigen::Ref<const Jacobian>& jac,
                                               const Eigen::Ref<const Jacobian>& jac_dot,
                                               Eigen::MatrixXd& djac_dot) {
  const Eigen::Index n = jac.cols();
  djac_dot.resize(6, n * n);
  for (Eigen::Index k = 0; k < n; ++k)
    for (Eigen::Index i = 0; i < n; ++i) differentiate_column(jac, jac_dot, k, i, djac_dot.col(k * n + i));
}

namespace {

/// Per massive body: dJ_b/dt and d/dt(dJ_b/dq), after the body Jacobians and their joint derivatives.
void update_body_time_derivatives(Data& data, const Eigen::Ref<const Eigen::VectorXd>& qdot) {
  for (std::size_t m = 0; m < data.mass_bodies.size(); ++m) {
    jacobian_time_derivative(data.body_jacobian_derivative[m], qdot, data.body_jacobian_dot[m]);
    jacobian_joint_derivative_time_derivative(data.body_jacobian[m], data.body_jacobian_dot[m],
                                              data.body_jacobian_derivative_dot[m]);
  }
}

}  // namespace

void frame_jacobian_derivative(const Robot& robot, Data& data, int body, const Vector3d& point, Jacobian& jac,
                               Eigen::MatrixXd& djac) {
  if (!robot.has_mimic()) {
    frame_jacobian(robot, data, body, point, jac);
    jacobian_joint_derivative(jac, djac);
    return;
  }
  const Eigen::Index n = robot.num_joints();
  motion_jacobian(robot, data, body, point, data.motion.jac);
  jacobian_joint_derivative(data.motion.jac, data.motion.djac);
  jac.resize(6, n);
  djac.resize(6, n * n);
  contract_to_joints(robot, data.motion.jac, 1, false, jac);
  contract_to_joints(robot, data.motion.djac, 2, false, djac);
}

void frame_jacobian_time_derivatives(const Robot& robot, Data& data, int body, const Vector3d& point,
                                     const Eigen::Ref<const Eigen::VectorXd>& qdot, Jacobian& jac,
                                     Eigen::MatrixXd& djac, Jacobian& jac_dot, Eigen::MatrixXd& djac_dot) {
  check_velocity(robot, qdot, "frame_jacobian_time_derivatives");
  frame_jacobian_derivative(robot, data, body, point, jac, djac);
  if (!robot.has_mimic()) {
    jacobian_time_derivative(djac, qdot, jac_dot);
    jacobian_joint_derivative_time_derivative(jac, jac_dot, djac_dot);
    return;
  }
  const Eigen::Index n = robot.num_joints();
  jacobian_time_derivative(data.motion.djac, motion_qdot(robot, data, qdot), data.motion.jac_dot);
  jacobian_joint_derivative_time_derivative(data.motion.jac, data.motion.jac_dot, data.motion.djac_dot);
  jac_dot.resize(6, n);
  djac_dot.resize(6, n * n);
  contract_to_joints(robot, data.motion.jac_dot, 1, false, jac_dot);
  contract_to_joints(robot, data.motion.djac_dot, 2, false, djac_dot);
}

void center_of_mass(const Robot& robot, Data& data) {
  if (!(robot.total_mass() > 0.0))
    throw ModelError(robot.source() + ": cannot compute the centre of mass: the total mass is not positive");
  update_body_jacobians(robot, data);
  auto jac = motion_target(robot, data.com_jacobian, data.motion.com_jacobian);
  data.com.setZero();
  jac.setZero();
  for (std::size_t m = 0; m < data.mass_bodies.size(); ++m) {
    const int b = data.mass_bodies[m];
    const double mass = robot.body(b).inertia.mass;
    data.com += mass * (data.pose[static_cast<std::size_t>(b)] * robot.body(b).inertia.com);
    jac += mass * data.body_jacobian[m].topRows<3>();
  }
  data.com /= robot.total_mass();
  jac /= robot.total_mass();
  finish(robot, data.motion.com_jacobian, 1, false, data.com_jacobian);
}

void center_of_mass_derivative(const Robot& robot, Data& data) {
  center_of_mass(robot, data);
  update_body_jacobian_derivatives(data);
  auto djac = motion_target(robot, data.com_jacobian_derivative, data.motion.com_jacobian_derivative);
  djac.setZero();
  for (std::size_t m = 0; m < data.mass_bodies.size(); ++m)
    djac += (robot.body(data.mass_bodies[m]).inertia.mass / robot.total_mass()) *
            data.body_jacobian_derivative[m].topRows<3>();
  finish(robot, data.motion.com_jacobian_derivative, 2, false, data.com_jacobian_derivative);
}

void center_of_mass_time_derivatives(const Robot& robot, Data& data,
                                     const Eigen::Ref<const Eigen::VectorXd>& qdot) {
  check_velocity(robot, qdot, "center_of_mass_time_derivatives");
  center_of_mass_derivative(robot, data);
  update_body_time_derivatives(data, motion_qdot(robot, data, qdot));
  auto jac_dot = motion_target(robot, data.com_jacobian_dot, data.motion.com_jacobian_dot);
  auto djac_dot =
      motion_target(robot, data.com_jacobian_derivative_dot, data.motion.com_jacobian_derivative_dot);
  jac_dot.setZero();
  djac_dot.setZero();
  for (std::size_t m = 0; m < data.mass_bodies.size(); ++m) {
    const double share = robot.body(data.mass_bodies[m]).inertia.mass / robot.total_mass();
    jac_dot += share * data.body_jacobian_dot[m].topRows<3>();
    djac_dot += share * data.body_jacobian_derivative_dot[m].topRows<3>();
  }
  finish(robot, data.motion.com_jacobian_dot, 1, false, data.com_jacobian_dot);
  finish(robot, data.motion.com_jacobian_derivative_dot, 2, false, data.com_jacobian_derivative_dot);
}

}  // namespace manip
