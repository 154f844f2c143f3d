#include "manip/kinematics/kinematics.hpp"

#include <cmath>
#include <string>

#include "manip/error.hpp"

namespace manip {
namespace {

using Eigen::Vector3d;

/// Computes the CoM Jacobian of every massive body into data.body_jacobian (after forward_kinematics).
void update_body_jacobians(const Robot& robot, Data& data) {
  for (std::size_t m = 0; m < data.mass_bodies.size(); ++m) {
    const int b = data.mass_bodies[m];
    const Vector3d com = data.pose[static_cast<std::size_t>(b)] * robot.body(b).inertia.com;
    frame_jacobian(robot, data, b, com, data.body_jacobian[m]);
  }
}

void update_body_jacobian_derivatives(Data& data) {
  for (std::size_t m = 0; m < data.mass_bodies.size(); ++m)
    jacobian_joint_derivative(data.body_jacobian[m], data.body_jacobian_derivative[m]);
}

/// World-aligned rotational inertia R I R^T of body b about its CoM.
Eigen::Matrix3d world_inertia(const Robot& robot, const Data& data, int b) {
  const Eigen::Matrix3d& r = data.pose[static_cast<std::size_t>(b)].linear();
  return r * robot.body(b).inertia.inertia * r.transpose();
}

/// y = M_b J_b with M_b = diag(m I, I_w): the body's momentum map (6 x n).
void momentum_map(double mass, const Eigen::Matrix3d& inertia_w, const Jacobian& jac, Jacobian& y) {
  y.topRows<3>() = mass * jac.topRows<3>();
  y.bottomRows<3>().noalias() = inertia_w * jac.bottomRows<3>();
}

}  // namespace

Data::Data(const Robot& robot) {
  const int n = robot.num_joints();
  pose.assign(static_cast<std::size_t>(robot.num_bodies()), Eigen::Isometry3d::Identity());
  axis.setZero(3, n);
  origin.setZero(3, n);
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
  const std::size_t count = mass_bodies.size();
  body_jacobian.assign(count, Jacobian::Zero(6, n));
  body_jacobian_derivative.assign(count, Eigen::MatrixXd::Zero(6, n * n));
  body_jacobian_dot.assign(count, Jacobian::Zero(6, n));
  body_jacobian_derivative_dot.assign(count, Eigen::MatrixXd::Zero(6, n * n));
  scratch_y.setZero(6, n);
  scratch_ydot.setZero(6, n);
  scratch_cross.setZero(6, n);
  scratch_nn.setZero(n, n);
}

void forward_kinematics(const Robot& robot, Data& data, const Eigen::Ref<const Eigen::VectorXd>& q) {
  if (q.size() != robot.num_joints())
    throw InvalidInput("forward_kinematics: q has " + std::to_string(q.size()) + " entries, the robot has " +
                       std::to_string(robot.num_joints()) + " joints");
  if (!q.allFinite()) throw InvalidInput("forward_kinematics: q is not finite");
  for (int b = 0; b < robot.num_bodies(); ++b) {
    const Body& body = robot.body(b);
    Eigen::Isometry3d frame =
        body.parent < 0 ? body.placement : data.pose[static_cast<std::size_t>(body.parent)] * body.placement;
    if (body.joint >= 0) {
      data.axis.col(body.joint) = frame.linear() * body.axis;
      data.origin.col(body.joint) = frame.translation();
      const double qj = q(body.joint);
      if (body.type == JointType::Revolute && body.axis == Vector3d::UnitZ()) {
        // The common URDF/DH case: R Rot_z(q) only mixes R's first two columns.
        const double c = std::cos(qj), s = std::sin(qj);
        const Vector3d x = frame.linear().col(0), y = frame.linear().col(1);
        frame.linear().col(0) = c * x + s * y;
        frame.linear().col(1) = c * y - s * x;
      } else if (body.type == JointType::Revolute) {
        frame.linear() = frame.linear() * Eigen::AngleAxisd(qj, body.axis).toRotationMatrix();
      } else
        frame.translation() += data.axis.col(body.joint) * qj;
    }
    data.pose[static_cast<std::size_t>(b)] = frame;
  }
}

void frame_jacobian(const Robot& robot, const Data& data, int body, const Vector3d& point, Jacobian& jac) {
  jac.setZero(6, robot.num_joints());
  for (int b = body; b >= 0; b = robot.body(b).parent) {
    const Body& link = robot.body(b);
    if (link.joint < 0) continue;
    const auto w = data.axis.col(link.joint);
    if (link.type == JointType::Revolute) {
      jac.col(link.joint).head<3>() = w.cross(point - data.origin.col(link.joint));
      jac.col(link.joint).tail<3>() = w;
    } else {
      jac.col(link.joint).head<3>() = w;
    }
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

void center_of_mass(const Robot& robot, Data& data) {
  if (!(robot.total_mass() > 0.0))
    throw ModelError(robot.source() + ": cannot compute the centre of mass: the total mass is not positive");
  update_body_jacobians(robot, data);
  data.com.setZero();
  data.com_jacobian.setZero();
  for (std::size_t m = 0; m < data.mass_bodies.size(); ++m) {
    const int b = data.mass_bodies[m];
    const double mass = robot.body(b).inertia.mass;
    data.com += mass * (data.pose[static_cast<std::size_t>(b)] * robot.body(b).inertia.com);
    data.com_jacobian += mass * data.body_jacobian[m].topRows<3>();
  }
  data.com /= robot.total_mass();
  data.com_jacobian /= robot.total_mass();
}

void center_of_mass_derivative(const Robot& robot, Data& data) {
  center_of_mass(robot, data);
  update_body_jacobian_derivatives(data);
  data.com_jacobian_derivative.setZero();
  for (std::size_t m = 0; m < data.mass_bodies.size(); ++m)
    data.com_jacobian_derivative += (robot.body(data.mass_bodies[m]).inertia.mass / robot.total_mass()) *
                                    data.body_jacobian_derivative[m].topRows<3>();
}

namespace {

void check_velocity(const Robot& robot, const Eigen::Ref<const Eigen::VectorXd>& qdot, const char* where) {
  if (qdot.size() != robot.num_joints())
    throw InvalidInput(std::string(where) + ": qdot has " + std::to_string(qdot.size()) +
                       " entries, the robot has " + std::to_string(robot.num_joints()) + " joints");
  if (!qdot.allFinite()) throw InvalidInput(std::string(where) + ": qdot is not finite");
}

/// Per massive body: dJ_b/dt and d/dt(dJ_b/dq), after the body Jacobians and their joint derivatives.
void update_body_time_derivatives(Data& data, const Eigen::Ref<const Eigen::VectorXd>& qdot) {
  for (std::size_t m = 0; m < data.mass_bodies.size(); ++m) {
    jacobian_time_derivative(data.body_jacobian_derivative[m], qdot, data.body_jacobian_dot[m]);
    jacobian_joint_derivative_time_derivative(data.body_jacobian[m], data.body_jacobian_dot[m],
                                              data.body_jacobian_derivative_dot[m]);
  }
}

}  // namespace

void center_of_mass_time_derivatives(const Robot& robot, Data& data,
                                     const Eigen::Ref<const Eigen::VectorXd>& qdot) {
  check_velocity(robot, qdot, "center_of_mass_time_derivatives");
  center_of_mass_derivative(robot, data);
  update_body_time_derivatives(data, qdot);
  data.com_jacobian_dot.setZero();
  data.com_jacobian_derivative_dot.setZero();
  for (std::size_t m = 0; m < data.mass_bodies.size(); ++m) {
    const double share = robot.body(data.mass_bodies[m]).inertia.mass / robot.total_mass();
    data.com_jacobian_dot += share * data.body_jacobian_dot[m].topRows<3>();
    data.com_jacobian_derivative_dot += share * data.body_jacobian_derivative_dot[m].topRows<3>();
  }
}

void inertia_matrix(const Robot& robot, Data& data) {
  robot.require_dynamics();
  update_body_jacobians(robot, data);
  data.inertia.setZero();
  for (std::size_t m = 0; m < data.mass_bodies.size(); ++m) {
    const int b = data.mass_bodies[m];
    const Jacobian& jac = data.body_jacobian[m];
    momentum_map(robot.body(b).inertia.mass, world_inertia(robot, data, b), jac, data.scratch_y);
    data.inertia.noalias() += jac.transpose() * data.scratch_y;
  }
}

namespace {

/// z = Y^T dJ_k + J_w^T (w_k x Y_w): half of body b's contribution to dLambda/dq_k (the other half is z^T).
template <class Out>
void inertia_derivative_half(const Jacobian& jac, const Jacobian& y, const Eigen::MatrixXd& djac,
                             Eigen::Index k, Jacobian& cross, Out&& z) {
  const Eigen::Index n = jac.cols();
  const Vector3d wk = jac.col(k).tail<3>();
  for (Eigen::Index i = 0; i < n; ++i) cross.col(i).head<3>() = wk.cross(Vector3d(y.col(i).tail<3>()));
  z.noalias() = y.transpose() * djac.middleCols(k * n, n);
  z.noalias() += jac.bottomRows<3>().transpose() * cross.topRows<3>();
}

}  // namespace

void inertia_matrix_derivative(const Robot& robot, Data& data) {
  inertia_matrix(robot, data);
  update_body_jacobian_derivatives(data);
  const Eigen::Index n = robot.num_joints();
  data.inertia_derivative.setZero();
  for (std::size_t m = 0; m < data.mass_bodies.size(); ++m) {
    const int b = data.mass_bodies[m];
    const Jacobian& jac = data.body_jacobian[m];
    momentum_map(robot.body(b).inertia.mass, world_inertia(robot, data, b), jac, data.scratch_y);
    for (Eigen::Index k = 0; k < n; ++k) {
      auto block = data.inertia_derivative.middleCols(k * n, n);
      inertia_derivative_half(jac, data.scratch_y, data.body_jacobian_derivative[m], k, data.scratch_cross,
                              data.scratch_nn);
      block += data.scratch_nn + data.scratch_nn.transpose();
    }
  }
}

void inertia_matrix_time_derivatives(const Robot& robot, Data& data,
                                     const Eigen::Ref<const Eigen::VectorXd>& qdot) {
  const Eigen::Index n = robot.num_joints();
  check_velocity(robot, qdot, "inertia_matrix_time_derivatives");
  inertia_matrix_derivative(robot, data);
  update_body_time_derivatives(data, qdot);
  data.inertia_derivative_dot.setZero();
  for (std::size_t m = 0; m < data.mass_bodies.size(); ++m) {
    const int b = data.mass_bodies[m];
    const double mass = robot.body(b).inertia.mass;
    const Eigen::Matrix3d inertia_w = world_inertia(robot, data, b);
    const Jacobian& jac = data.body_jacobian[m];
    const Jacobian& jac_dot = data.body_jacobian_dot[m];
    const Eigen::MatrixXd& djac = data.body_jacobian_derivative[m];
    const Eigen::MatrixXd& djac_dot = data.body_jacobian_derivative_dot[m];
    Jacobian& y = data.scratch_y;
    Jacobian& ydot = data.scratch_ydot;
    Jacobian& cross = data.scratch_cross;
    momentum_map(mass, inertia_w, jac, y);
    // ydot = d/dt (M_b J_b): dI_w/dt = [omega x] I_w - I_w [omega x], omega = J_w qdot.
    const Vector3d omega = jac.bottomRows<3>() * qdot;
    ydot.topRows<3>() = mass * jac_dot.topRows<3>();
    for (Eigen::Index i = 0; i < n; ++i) cross.col(i).head<3>() = omega.cross(Vector3d(jac.col(i).tail<3>()));
    cross.topRows<3>() = jac_dot.bottomRows<3>() - cross.topRows<3>();
    ydot.bottomRows<3>().noalias() = inertia_w * cross.topRows<3>();
    for (Eigen::Index i = 0; i < n; ++i) ydot.col(i).tail<3>() += omega.cross(Vector3d(y.col(i).tail<3>()));
    for (Eigen::Index k = 0; k < n; ++k) {
      // d/dt [Y^T dJ_k + J_w^T (w_k x Y_w)]
      const Vector3d wk = jac.col(k).tail<3>(), wk_dot = jac_dot.col(k).tail<3>();
      Eigen::MatrixXd& z = data.scratch_nn;
      z.noalias() = ydot.transpose() * djac.middleCols(k * n, n);
      z.noalias() += y.transpose() * djac_dot.middleCols(k * n, n);
      for (Eigen::Index i = 0; i < n; ++i) cross.col(i).head<3>() = wk.cross(Vector3d(y.col(i).tail<3>()));
      z.noalias() += jac_dot.bottomRows<3>().transpose() * cross.topRows<3>();
      for (Eigen::Index i = 0; i < n; ++i)
        cross.col(i).head<3>() =
            wk_dot.cross(Vector3d(y.col(i).tail<3>())) + wk.cross(Vector3d(ydot.col(i).tail<3>()));
      z.noalias() += jac.bottomRows<3>().transpose() * cross.topRows<3>();
      data.inertia_derivative_dot.middleCols(k * n, n) += z + z.transpose();
    }
  }
  data.inertia_dot.setZero();
  for (Eigen::Index k = 0; k < n; ++k)
    data.inertia_dot += qdot(k) * data.inertia_derivative.middleCols(k * n, n);
}

}  // namespace manip
