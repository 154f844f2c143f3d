#include "manip/control/manipulability_terms.hpp"

#include <cmath>
#include <string>

#include "manip/control/state.hpp"
#include "manip/error.hpp"
#include "manip/spd/cholesky.hpp"
#include "manip/spd/geometry.hpp"
#include "manip/spd/mandel.hpp"

namespace manip::control {
namespace {

double log_det(const Eigen::LLT<SymMatrix>& llt) {
  return 2.0 * llt.matrixLLT().diagonal().array().log().sum();
}

// jchol column k = chol-vec(dL_k), dL_k = L Phi(L^-1 dM_k L^-T), Phi = lower triangle with halved diagonal
// (spd::cholesky_derivative), on preallocated fixed-size buffers; l = L, dl = L_hat - L on return.
void cholesky_jacobian(const SymMatrix& M, const SymMatrix& M_hat, const Eigen::MatrixXd& Jm,
                       ManipulabilityTermsWorkspace& w, MandelVector& error, Eigen::MatrixXd& jchol) {
  w.llt_m.compute(M);
  w.l = w.llt_m.matrixL();
  w.dl = spd::cholesky(M_hat) - w.l;
  error = spd::cholesky_vec(w.dl);
  for (Eigen::Index k = 0; k < Jm.cols(); ++k) {
    w.x = mandel::mat(Jm.col(k));
    whiten(w.llt_m, w.x);  // L^-1 dM L^-T
    w.x.triangularView<Eigen::StrictlyUpper>().setZero();
    w.x.diagonal() *= 0.5;
    w.dl.noalias() = w.l * w.x;
    jchol.col(k) = spd::cholesky_vec(w.dl);
  }
}

}  // namespace

ManipulabilityTermsWorkspace::ManipulabilityTermsWorkspace(int dim)
    : llt_m(SymMatrix::Identity(dim, dim)),  // factorised: copies never read an unset info
      llt_hat(llt_m),
      llt_mid(llt_m),
      l(SymMatrix::Zero(dim, dim)),
      dl(l),
      x(l),
      inv(l),
      inv_mid(l) {}

void formulation_error(Formulation formulation, const SymMatrix& M, const SymMatrix& M_hat,
                       const Eigen::MatrixXd& Jm, ManipulabilityTermsWorkspace& w, MandelVector& error,
                       Eigen::MatrixXd& jchol) {
  switch (formulation) {
    case Formulation::Geometric:
      error = mandel::vec(spd::log(M, M_hat));
      return;
    case Formulation::Euclidean: {
      const SymMatrix diff = M_hat - M;
      error = mandel::vec(diff);
      return;
    }
    case Formulation::Cholesky: {
      const SymMatrix dl = spd::cholesky(M_hat) - spd::cholesky(M);
      const SymMatrix dl2 = dl * dl.transpose();
      error = mandel::vec(dl2);
      return;
    }
    case Formulation::CholeskyJacobian:
      cholesky_jacobian(M, M_hat, Jm, w, error, jchol);
      return;
  }
}

double objective_derivative(Objective objective, const SymMatrix& M, const SymMatrix& M_hat,
                            const Eigen::Ref<const Eigen::VectorXd>& direction,
                            ManipulabilityTermsWorkspace& w, MandelVector& dobj, double& sign) {
  const Eigen::Index d = M.rows();
  sign = 1.0;
  w.llt_m.compute(M);
  switch (objective) {
    case Objective::SteinDivergence: {
      // Eq:SteinDiv, S(M_hat, M) = log det((M_hat + M) / 2) - (log det M_hat + log det M) / 2, and its
      // gradient in M, ((M + M_hat) / 2)^-1 / 2 - M^-1 / 2 (vec takes the symmetric part).
      if (M_hat.rows() != d || M_hat.cols() != d)
        throw InvalidInput("target: expected a desired ellipsoid of size " + std::to_string(d) + " x " +
                           std::to_string(d));
      spd::require_spd(M_hat, "desired manipulability ellipsoid");
      w.llt_hat.compute(M_hat);
      w.inv_mid = 0.5 * (M + M_hat);
      w.llt_mid.compute(w.inv_mid);
      const double value = log_det(w.llt_mid) - 0.5 * (log_det(w.llt_hat) + log_det(w.llt_m));
      w.inv.setIdentity();
      w.llt_m.solveInPlace(w.inv);
      w.inv_mid.setIdentity();
      w.llt_mid.solveInPlace(w.inv_mid);
      w.inv_mid -= w.inv;
      dobj = mandel::vec(w.inv_mid);
      dobj *= 0.5;
      sign = -1.0;
      return value;
    }
    case Objective::Volume:
    case Objective::LogVolume: {
      w.inv.setIdentity();
      w.llt_m.solveInPlace(w.inv);
      const double logdet = log_det(w.llt_m);
      dobj = mandel::vec(w.inv);
      if (objective == Objective::LogVolume) return logdet;
      const double value = std::exp(0.5 * logdet);
      dobj *= 0.5 * value;  // d sqrt(det M) = sqrt(det M) / 2 tr(M^-1 dM)
      return value;
    }
    case Objective::CompatibilityIndex: {
      if (direction.size() != d || !direction.allFinite() || !(direction.norm() > 0.0))
        throw InvalidInput("target: expected a finite non-zero direction of size " + std::to_string(d));
      using Vec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxSpdDim, 1>;
      const Vec u = direction / direction.norm();
      const Vec v = w.llt_m.solve(u);  // M^-1 u
      const double s = u.dot(v);
      w.x = v * v.transpose();
      dobj = mandel::vec(w.x);
      dobj *= 0.5 * std::pow(s, -1.5);  // dc = -s^-3/2 / 2 ds, ds = -tr(M^-1 u u^T M^-1 dM)
      return 1.0 / std::sqrt(s);
    }
  }
  return 0.0;
}

}  // namespace manip::control
