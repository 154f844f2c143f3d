#include "manip/manipulability/manipulability.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <type_traits>

#include "manip/error.hpp"
#include "manip/spd/mandel.hpp"

namespace manip {
namespace {

std::string ints(const std::vector<int>& v) {
  std::string out = "{";
  for (std::size_t i = 0; i < v.size(); ++i) out += (i ? "," : "") + std::to_string(v[i]);
  return out + "}";
}

/// The task rows `rows` of dJ/dq, all linear (< 3), into rows first.. of djt: jacobian_joint_derivative's
/// linear parts, w_k x v_i for k <= i and w_i x v_k for k > i, without its angular ones.
void linear_joint_derivative(const Jacobian& jac, const std::vector<int>& rows, Eigen::Index first,
                             Eigen::MatrixXd& djt) {
  const Eigen::Index n = jac.cols();
  for (Eigen::Index k = 0; k < n; ++k)
    for (Eigen::Index i = 0; i < n; ++i) {
      const Eigen::Vector3d d = k <= i ? Eigen::Vector3d(jac.col(k).tail<3>().cross(jac.col(i).head<3>()))
                                       : Eigen::Vector3d(jac.col(i).tail<3>().cross(jac.col(k).head<3>()));
      for (std::size_t r = 0; r < rows.size(); ++r)
        djt(first + static_cast<Eigen::Index>(r), k * n + i) = d(rows[r]);
    }
}

/// a b^T for a, b with D rows, D fixed at compile time, and the same number of columns: the sum of the
/// outer products of their columns, in registers.
template <int D, class A, class B>
Eigen::Matrix<double, D, D> outer_products(const A& a, const B& b) {
  Eigen::Matrix<double, D, D> x = Eigen::Matrix<double, D, D>::Zero();
  for (Eigen::Index j = 0; j < a.cols(); ++j)
    x.noalias() += a.col(j).template head<D>() * b.col(j).template head<D>().transpose();
  return x;
}

/// X_k = dA_k (A W)^T for A = J (one tip, all six rows, no mimic joints) without forming dJ/dq: column i
/// of dJ/dq_k is [w_k x v_i; w_k x w_i] for i >= k and [w_i x v_k; 0] for i < k (jacobian_joint_derivative),
/// so with P_k = sum_{i >= k} J_i (A W)_i^T = B - sum_{i < k} J_i (A W)_i^T and
/// Q_k = sum_{i < k} w_i (A W)_i^T
///   X_k = [w_k x P_k^top - v_k x Q_k; w_k x P_k^bottom]  (w x applied to each column).
/// Call x(k) for k = 0, 1, ... in turn. Row-major, so that each row of six is in SIMD registers.
class TwistProducts {
 public:
  using Rows6 = Eigen::Matrix<double, 6, 6, Eigen::RowMajor>;
  TwistProducts(const Jacobian& jac, const Eigen::MatrixXd& aw, const SymMatrix& b)
      : jac_(jac), aw_(aw), p_(b) {}
  Rows6 operator()(Eigen::Index k) {
    const Eigen::Vector3d v = jac_.col(k).head<3>(), w = jac_.col(k).tail<3>();
    Rows6 x;
    for (int h = 0; h < 6; h += 3) {
      x.row(h) = w(1) * p_.row(h + 2) - w(2) * p_.row(h + 1);
      x.row(h + 1) = w(2) * p_.row(h) - w(0) * p_.row(h + 2);
      x.row(h + 2) = w(0) * p_.row(h + 1) - w(1) * p_.row(h);
    }
    x.row(0) -= v(1) * q_.row(2) - v(2) * q_.row(1);
    x.row(1) -= v(2) * q_.row(0) - v(0) * q_.row(2);
    x.row(2) -= v(0) * q_.row(1) - v(1) * q_.row(0);
    const Eigen::Matrix<double, 1, 6> awk = aw_.col(k).head<6>().transpose();
    for (int r = 0; r < 6; ++r) p_.row(r) -= jac_(r, k) * awk;
    for (int r = 0; r < 3; ++r) q_.row(r) += w(r) * awk;
    return x;
  }

 private:
  const Jacobian& jac_;
  const Eigen::MatrixXd& aw_;
  Rows6 p_;
  Eigen::Matrix<double, 3, 6, Eigen::RowMajor> q_ = Eigen::Matrix<double, 3, 6, Eigen::RowMajor>::Zero();
};

/// Velocity and dynamic ellipsoids, D >= 2 fixed at compile time: for every k in turn, dB_k = X_k + X_k^T
/// with X_k = x(k) (D x D), into block k of the tensor (D x D n) and, as its Mandel vector, column k of J_m.
template <int D, class X>
void symmetric_blocks(X&& x_of, Eigen::MatrixXd& tensor, Eigen::MatrixXd& jm) {
  for (Eigen::Index k = 0; k < jm.cols(); ++k) {
    const auto x = x_of(k);
    const Eigen::Matrix<double, D, D> db = x + x.transpose();
    tensor.block<D, D>(0, k * D) = db;
    auto out = jm.col(k);
    int i = 0;
    for (; i < D; ++i) out(i) = db(i, i);
    for (int offset = 1; offset < D; ++offset)
      for (int r = 0; r + offset < D; ++r) out(i++) = std::sqrt(2.0) * db(r, r + offset);
  }
}

/// Calls f(std::integral_constant<int, D>()) for the D in [First, 6] equal to d.
template <int First = 2, class F>
void with_fixed_dim(Eigen::Index d, F&& f) {
  if constexpr (First <= kMaxSpdDim) {
    if (d == First) return f(std::integral_constant<int, First>());
    with_fixed_dim<First + 1>(d, f);
  }
}

/// out = a b^T (+ out if accumulate) for a, b with D = a.rows() <= 6 rows (D = 1: a dot product).
void product_transposed(const Eigen::Ref<const Eigen::MatrixXd>& a,
                        const Eigen::Ref<const Eigen::MatrixXd>& b, SymMatrix& out, bool accumulate = false) {
  if (a.rows() == 1) {
    out.resize(1, 1);
    out(0, 0) = (accumulate ? out(0, 0) : 0.0) + a.row(0).dot(b.row(0));
    return;
  }
  with_fixed_dim(a.rows(), [&](auto dim) {
    if (accumulate)
      out += outer_products<decltype(dim)::value>(a, b);
    else
      out = outer_products<decltype(dim)::value>(a, b);
  });
}

/// out = the Mandel vector of the symmetric D x D matrix sym (mandel.hpp's order: the diagonal, then the
/// superdiagonals).
void mandel_column(const Eigen::Ref<const Eigen::MatrixXd>& sym, Eigen::MatrixXd::ColXpr out) {
  const Eigen::Index d = sym.rows();
  Eigen::Index i = 0;
  for (; i < d; ++i) out(i) = sym(i, i);
  for (Eigen::Index offset = 1; offset < d; ++offset)
    for (Eigen::Index r = 0; r + offset < d; ++r) out(i++) = std::sqrt(2.0) * sym(r, r + offset);
}

}  // namespace

ManipulabilityWorkspace::ManipulabilityWorkspace(const Robot& robot, ManipulabilitySpec spec)
    : robot_(&robot), spec_(std::move(spec)), n_(robot.num_joints()), data_(robot) {
  const std::string what = "manipulability spec: ";
  const int max_row = spec_.center_of_mass ? 3 : 6;
  rows_ = static_cast<int>(spec_.rows.size());
  if (rows_ == 0) throw InvalidInput(what + "no task rows");
  for (std::size_t i = 0; i < spec_.rows.size(); ++i) {
    const int r = spec_.rows[i];
    if (r < 0 || r >= max_row)
      throw InvalidInput(what + "task rows " + ints(spec_.rows) + " must lie in [0, " +
                         std::to_string(max_row) + ")");
    for (std::size_t j = 0; j < i; ++j)
      if (spec_.rows[j] == r)
        throw InvalidInput(what + "task rows " + ints(spec_.rows) + " repeat " + std::to_string(r));
  }
  if (spec_.center_of_mass) {
    if (!spec_.tips.empty()) throw InvalidInput(what + "give either tips or center_of_mass, not both");
    if (spec_.grasp.size() != 0)
      throw InvalidInput(what + "a grasp matrix needs tips, not the centre of mass");
    if (!(robot.total_mass() > 0.0))
      throw ModelError(robot.source() + ": the centre-of-mass ellipsoid needs a positive total mass");
  } else {
    if (spec_.tips.empty()) throw InvalidInput(what + "no tip link (and center_of_mass not set)");
    for (const std::string& tip : spec_.tips) tip_bodies_.push_back(robot.body_index(tip));
  }
  const int stacked = spec_.center_of_mass ? rows_ : rows_ * static_cast<int>(spec_.tips.size());
  if (spec_.grasp.size() != 0) {
    const Eigen::MatrixXd& g = spec_.grasp;
    if (g.cols() != stacked || g.rows() < 1 || g.rows() > kMaxSpdDim || !g.allFinite())
      throw InvalidInput(what + "grasp matrix is " + std::to_string(g.rows()) + "x" +
                         std::to_string(g.cols()) + ", expected D x " + std::to_string(stacked) +
                         " (D <= 6, tips x rows columns), finite");
    const Eigen::LLT<Eigen::MatrixXd> ggt(g * g.transpose());
    if (ggt.info() != Eigen::Success) throw InvalidInput(what + "grasp matrix G does not have full row rank");
    grasp_map_ = ggt.solve(g);
    dim_ = static_cast<int>(g.rows());
  } else {
    if (stacked != rows_) throw InvalidInput(what + "several tips need a grasp matrix");
    dim_ = rows_;
  }
  if (spec_.weights.size() != 0) {
    if (spec_.weights.size() != n_ || !spec_.weights.allFinite() || !(spec_.weights.minCoeff() > 0.0))
      throw InvalidInput(what + "weights must be " + std::to_string(n_) + " positive finite joint limits");
    omega_ = spec_.weights.array().square();
    if (spec_.type == ManipulabilityType::Force) omega_ = omega_.cwiseInverse();
    weighted_ = true;
  } else {
    omega_ = Eigen::VectorXd::Ones(n_);
  }
  if (spec_.type == ManipulabilityType::Dynamic) robot.require_dynamics();

  whole_jacobian_ = !spec_.center_of_mass && spec_.tips.size() == 1 && spec_.rows == task_rows::full;
  twist_products_ = whole_jacobian_ && !robot.has_mimic() && spec_.grasp.size() == 0 &&
                    spec_.type != ManipulabilityType::Dynamic;
  qdot_.setZero(n_);
  jac_.setZero(6, n_);
  jac_dot_.setZero(6, n_);
  djac_.setZero(6, n_ * n_);
  djac_dot_.setZero(6, n_ * n_);
  for (Eigen::MatrixXd* m : {&jt_, &jt_dot_}) m->setZero(stacked, n_);
  for (Eigen::MatrixXd* m : {&djt_, &djt_dot_}) m->setZero(stacked, n_ * n_);
  for (Eigen::MatrixXd* m : {&a0_, &a0_dot_, &a_, &a_dot_, &aw_, &aw_dot_}) m->setZero(dim_, n_);
  for (Eigen::MatrixXd* m : {&da0_, &da0_dot_}) m->setZero(dim_, n_ * n_);
  for (Eigen::MatrixXd* m : {&inertia_inv_, &inertia_inv_dot_, &nn_}) m->setZero(n_, n_);
  for (SymMatrix* m : {&m_, &m_dot_, &b_, &x_, &y_}) m->setZero(dim_, dim_);
  // Size the factorisations by factorising identities: a constructed-but-not-computed Eigen::LLT has an
  // uninitialised info field, which copying the workspace would read (UBSan: invalid enum load).
  inertia_llt_.compute(Eigen::MatrixXd::Identity(n_, n_));
  b_llt_.compute(SymMatrix::Identity(dim_, dim_));
  for (Eigen::MatrixXd* m : {&tensor_, &tensor_dot_, &db_}) m->setZero(dim_, dim_ * n_);
  for (Eigen::MatrixXd* m : {&jm_, &jm_dot_}) m->setZero(mandel::size(dim_), n_);
  if (spec_.type == ManipulabilityType::Dynamic) {
    da_stack_.setZero(dim_ * n_, n_);
    da_dot_stack_.setZero(dim_ * n_, n_);
    side_.setZero(dim_, n_ * n_);
    stack_scratch_.setZero(dim_ * n_, n_);
  }
}

void ManipulabilityWorkspace::task_terms(Data& data, const Eigen::VectorXd* qdot) {
  const Robot& robot = *robot_;
  if (spec_.type == ManipulabilityType::Dynamic) {
    if (qdot)
      inertia_matrix_time_derivatives(robot, data, *qdot);
    else
      inertia_matrix_derivative(robot, data);
  }
  if (spec_.center_of_mass) {
    if (qdot)
      center_of_mass_time_derivatives(robot, data, *qdot);
    else
      center_of_mass_derivative(robot, data);
    for (int r = 0; r < rows_; ++r) {
      const int row = spec_.rows[static_cast<std::size_t>(r)];
      jt_.row(r) = data.com_jacobian.row(row);
      djt_.row(r) = data.com_jacobian_derivative.row(row);
      if (qdot) {
        jt_dot_.row(r) = data.com_jacobian_dot.row(row);
        djt_dot_.row(r) = data.com_jacobian_derivative_dot.row(row);
      }
    }
  } else {
    // Linear task rows only, no mimic joints: only those rows of dJ/dq are formed.
    const bool linear_rows =
        !robot.has_mimic() && std::all_of(spec_.rows.begin(), spec_.rows.end(), [](int r) { return r < 3; });
    for (std::size_t c = 0; c < tip_bodies_.size(); ++c) {
      const int tip = tip_bodies_[c];
      const Eigen::Vector3d point = data.pose[static_cast<std::size_t>(tip)].translation();
      if (qdot)
        frame_jacobian_time_derivatives(robot, data, tip, point, *qdot, jac_, djac_, jac_dot_, djac_dot_);
      else if (linear_rows || twist_products_)
        frame_jacobian(robot, data, tip, point, jac_);
      else
        frame_jacobian_derivative(robot, data, tip, point, jac_, djac_);
      if (linear_rows && !qdot)
        linear_joint_derivative(jac_, spec_.rows, static_cast<Eigen::Index>(c) * rows_, djt_);
      if (whole_jacobian_) {  // J_t = J; dJ_t/dq is read from djac_ itself
        jt_ = jac_;
        if (qdot) jt_dot_ = jac_dot_;
        continue;
      }
      for (int r = 0; r < rows_; ++r) {
        const int row = spec_.rows[static_cast<std::size_t>(r)];
        const Eigen::Index out = static_cast<Eigen::Index>(c) * rows_ + r;
        jt_.row(out) = jac_.row(row);
        if (linear_rows && !qdot) continue;
        djt_.row(out) = djac_.row(row);
        if (qdot) {
          jt_dot_.row(out) = jac_dot_.row(row);
          djt_dot_.row(out) = djac_dot_.row(row);
        }
      }
    }
  }
  if (grasp_map_.size() != 0) {
    a0_.noalias() = grasp_map_ * jt_;
    da0_.noalias() = grasp_map_ * (whole_jacobian_ ? djac_ : djt_);
    if (qdot) {
      a0_dot_.noalias() = grasp_map_ * jt_dot_;
      da0_dot_.noalias() = grasp_map_ * (whole_jacobian_ ? djac_dot_ : djt_dot_);
    }
  }
}

void ManipulabilityWorkspace::ellipsoid_terms(const Data& data, bool derivative) {
  const Eigen::Index n = n_, d = dim_;
  // Without a grasp map A_0 is J_t itself; without dynamics A is A_0 (no copies).
  const bool mapped = grasp_map_.size() != 0, dynamic = spec_.type == ManipulabilityType::Dynamic;
  const Eigen::MatrixXd& a0 = mapped ? a0_ : jt_;
  const Eigen::MatrixXd& da0 = mapped ? da0_ : whole_jacobian_ ? djac_ : djt_;
  const Eigen::MatrixXd& a0_dot = mapped ? a0_dot_ : jt_dot_;
  const Eigen::MatrixXd& da0_dot = mapped ? da0_dot_ : whole_jacobian_ ? djac_dot_ : djt_dot_;
  const Eigen::MatrixXd& a = dynamic ? a_ : a0;
  const Eigen::MatrixXd& a_dot = dynamic ? a_dot_ : a0_dot;
  if (dynamic) {
    // Upsilon = A_0 Lambda^-1 and its derivatives (Eq:DynManipJacobian), every k at once:
    //   dA_k = (dA_0k - A dLambda_k) Lambda^-1,
    //   d/dt dA_k = (d/dt dA_0k - A_dot dLambda_k - A d/dt dLambda_k) Lambda^-1 + (dA_0k - A dLambda_k) d/dt
    //   Lambda^-1,
    // with the n blocks side by side (D x n*n) for the products on the left and stacked (D n x n) for those
    // on the right.
    inertia_llt_.compute(data.inertia);
    if (inertia_llt_.info() != Eigen::Success)
      throw ComputationError("dynamic manipulability: the joint-space inertia is not positive definite at q");
    inertia_inv_.setIdentity();
    inertia_llt_.solveInPlace(inertia_inv_);
    a_.noalias() = a0 * inertia_inv_;
    side_.noalias() = -a_ * data.inertia_derivative;
    side_ += da0;
    stack(side_, stack_scratch_);
    da_stack_.noalias() = stack_scratch_ * inertia_inv_;
    if (derivative) {
      nn_.noalias() = data.inertia_dot * inertia_inv_;
      inertia_inv_dot_.noalias() = -inertia_inv_ * nn_;
      a_dot_.noalias() = a0_dot * inertia_inv_;
      a_dot_.noalias() += a0 * inertia_inv_dot_;
      da_dot_stack_.noalias() = stack_scratch_ * inertia_inv_dot_;
      side_.noalias() = -a_dot_ * data.inertia_derivative;
      side_.noalias() -= a_ * data.inertia_derivative_dot;
      side_ += da0_dot;
      stack(side_, stack_scratch_);
      da_dot_stack_.noalias() += stack_scratch_ * inertia_inv_;
    }
  }
  // dA_k and d/dt dA_k: block k of dA_0 (D x n*n) or, dynamic, of the stacked products (D n x n).
  const Eigen::MatrixXd &da_stack = da_stack_, &da_dot_stack = da_dot_stack_;
  const auto da = [&](Eigen::Index k) {
    return dynamic ? da_stack.block(k * d, 0, d, n) : da0.block(0, k * n, d, n);
  };
  const auto da_dot = [&](Eigen::Index k) {
    return dynamic ? da_dot_stack.block(k * d, 0, d, n) : da0_dot.block(0, k * n, d, n);
  };

  if (weighted_) aw_.noalias() = a * omega_.asDiagonal();
  const Eigen::MatrixXd& aw = weighted_ ? aw_ : a;
  product_transposed(a, aw, b_);
  const bool force = spec_.type == ManipulabilityType::Force;
  if (force) {
    b_llt_.compute(b_);
    if (b_llt_.info() != Eigen::Success)
      throw ComputationError("force manipulability: J W^-1 J^T is singular at q (a kinematic singularity)");
    m_ = b_llt_.solve(SymMatrix::Identity(d, d));
    m_ = (0.5 * (m_ + m_.transpose())).eval();
  } else {
    m_ = b_;
  }
  // dB_k = X_k + X_k^T with X_k = dA_k W A^T (Eq:VelocityManipJacobian and its weighted/dynamic twins),
  // one D x D product per k on sizes fixed at compile time.
  if (twist_products_ && !force) {
    symmetric_blocks<6>(TwistProducts(jac_, aw, b_), tensor_, jm_);
  } else if (!force && d > 1) {
    with_fixed_dim(d, [&](auto dim) {
      constexpr int D = decltype(dim)::value;
      symmetric_blocks<D>([&](Eigen::Index k) { return outer_products<D>(da(k), aw); }, tensor_, jm_);
    });
  } else {  // force ellipsoids (Eq:InvDeriv) and D = 1
    std::optional<TwistProducts> twist;
    if (twist_products_) twist.emplace(jac_, aw, b_);
    for (Eigen::Index k = 0; k < n; ++k) {
      if (twist)
        x_ = (*twist)(k);
      else
        product_transposed(da(k), aw, x_);
      auto block = tensor_.middleCols(k * d, d);
      if (force) {
        auto db = db_.middleCols(k * d, d);
        db = x_ + x_.transpose();
        y_.noalias() = db * m_;
        x_.noalias() = -m_ * y_;  // Eq:InvDeriv
        block = 0.5 * (x_ + x_.transpose());
      } else {
        block = x_ + x_.transpose();
      }
      mandel_column(block, jm_.col(k));
    }
  }
  if (!derivative) return;

  m_dot_.setZero();
  for (Eigen::Index k = 0; k < n; ++k) m_dot_ += qdot_(k) * tensor_.middleCols(k * d, d);
  if (weighted_) aw_dot_.noalias() = a_dot * omega_.asDiagonal();
  const Eigen::MatrixXd& aw_dot = weighted_ ? aw_dot_ : a_dot;
  // d/dt dB_k = dA_dot_k W A^T + dA_k W A_dot^T + (.)^T (Eq:ManipJacobianTimeDer).
  for (Eigen::Index k = 0; k < n; ++k) {
    product_transposed(da(k), aw_dot, x_);
    product_transposed(da_dot(k), aw, x_, true);
    auto block = tensor_dot_.middleCols(k * d, d);
    if (force) {
      // d/dt (-M dB_k M) = -M_dot dB_k M - M dB_dot_k M - M dB_k M_dot.
      const auto db = db_.middleCols(k * d, d);
      y_ = x_ + x_.transpose();
      x_.noalias() = y_ * m_;
      y_.noalias() = m_ * x_;
      x_.noalias() = db * m_;
      y_.noalias() += m_dot_ * x_;
      x_.noalias() = db * m_dot_;
      y_.noalias() += m_ * x_;
      block = -0.5 * (y_ + y_.transpose());
    } else {
      block = x_ + x_.transpose();
    }
    mandel_column(block, jm_dot_.col(k));
  }
}

void ManipulabilityWorkspace::stack(const Eigen::MatrixXd& side_by_side, Eigen::MatrixXd& out) const {
  const Eigen::Index d = dim_;
  for (Eigen::Index k = 0; k < n_; ++k) out.middleRows(k * d, d) = side_by_side.middleCols(k * n_, n_);
}

void ManipulabilityWorkspace::compute(const Eigen::Ref<const Eigen::VectorXd>& q) {
  forward_kinematics(*robot_, data_, q);
  kinematics_ = nullptr;
  task_terms(data_, nullptr);
  ellipsoid_terms(data_, false);
}

void ManipulabilityWorkspace::compute(Data& kinematics) {
  if (kinematics.pose.size() != static_cast<std::size_t>(robot_->num_bodies()))
    throw InvalidInput("manipulability: the kinematic workspace is of another robot (" +
                       std::to_string(kinematics.pose.size()) + " bodies, expected " +
                       std::to_string(robot_->num_bodies()) + ")");
  kinematics_ = &kinematics;
  task_terms(kinematics, nullptr);
  ellipsoid_terms(kinematics, false);
}

void ManipulabilityWorkspace::compute_derivative(const Eigen::Ref<const Eigen::VectorXd>& q,
                                                 const Eigen::Ref<const Eigen::VectorXd>& qdot) {
  if (qdot.size() != n_ || !qdot.allFinite())
    throw InvalidInput("compute_derivative: qdot must have " + std::to_string(n_) + " finite entries");
  qdot_ = qdot;
  forward_kinematics(*robot_, data_, q);
  kinematics_ = nullptr;
  task_terms(data_, &qdot_);
  ellipsoid_terms(data_, true);
}

SymMatrix manipulability(const Robot& robot, const ManipulabilitySpec& spec,
                         const Eigen::Ref<const Eigen::VectorXd>& q) {
  ManipulabilityWorkspace ws(robot, spec);
  ws.compute(q);
  return ws.manipulability();
}

Eigen::MatrixXd manipulability_jacobian(const Robot& robot, const ManipulabilitySpec& spec,
                                        const Eigen::Ref<const Eigen::VectorXd>& q) {
  ManipulabilityWorkspace ws(robot, spec);
  ws.compute(q);
  return ws.manipulability_jacobian();
}

}  // namespace manip
