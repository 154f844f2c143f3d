#pragma once
// The manipulability terms that the controllers (velocity.hpp) and the tasks (tasks.hpp) share: the error
// and Jacobian of each Formulation, and the value and derivative of each gradient Objective. One home
// for each formula; conventions of state.hpp.

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "manip/spd/types.hpp"

namespace manip::control {

/// Which error and Jacobian drive the manipulability term.
enum class Formulation {
  Geometric,        ///< e = vec(Log_M(M_hat)), J = Jm (Eq:ManipTrackFirstTask, Eq:ManipTrackSecTask)
  Euclidean,        ///< e = vec(M_hat - M), J = Jm (Eq:EuclFormulation, Eq:EuclFormulationNullspace)
  Cholesky,         ///< e = vec(dL dL^T), dL = L_hat - L, J = Jm (Eq:CholEuclFormulation, ...Nullspace)
  CholeskyJacobian  ///< e = chol-vec(L_hat - L), J = Jchol, column k = chol-vec(dL/dq_k)
                    ///< (Eq:CholJacobianEuclFormulation, ...Nullspace)
};

/// Scalar objectives optimised by gradient steps (baselines of "Comparisons with manipulability-based
/// optimization" and Eq:GradientFormulation).
enum class Objective {
  SteinDivergence,    ///< minimise g = S(M_hat, M) (Eq:SteinDiv); needs target.M
  Volume,             ///< maximise w = sqrt(det M) (Yoshikawa's manipulability volume)
  LogVolume,          ///< maximise log det M
  CompatibilityIndex  ///< maximise c = (u^T M^-1 u)^(-1/2), the centre-to-surface distance of the
                      ///< ellipsoid along u = target.direction (Chiu's compatibility index)
};

/// Preallocated buffers of the terms below for D x D ellipsoids.
struct ManipulabilityTermsWorkspace {
  explicit ManipulabilityTermsWorkspace(int dim);
  Eigen::LLT<SymMatrix> llt_m, llt_hat, llt_mid;  // of M, M_hat and (M + M_hat) / 2
  SymMatrix l, dl, x, inv, inv_mid;
};

/// The error e of `formulation` for the ellipsoid M and the desired M_hat (both SPD, checked by the
/// caller): vec(Log_M(M_hat)), vec(M_hat - M), vec(dL dL^T) or chol-vec(L_hat - L) (velocity.hpp). For
/// CholeskyJacobian also its Jacobian into jchol (column k = chol-vec(dL/dq_k), from Jm's columns
/// dM/dq_k); jchol is left untouched otherwise.
void formulation_error(Formulation formulation, const SymMatrix& M, const SymMatrix& M_hat,
                       const Eigen::MatrixXd& Jm, ManipulabilityTermsWorkspace& w, MandelVector& error,
                       Eigen::MatrixXd& jchol);

/// The objective f(M) and vec(df/dM) into dobj; returns f. sign is -1 for an objective to minimise
/// (Stein divergence, needs M_hat), +1 to maximise (volume, log-volume, compatibility index along
/// `direction`, D entries, not zero). Throws InvalidInput for a missing M_hat or a bad direction.
double objective_derivative(Objective objective, const SymMatrix& M, const SymMatrix& M_hat,
                            const Eigen::Ref<const Eigen::VectorXd>& direction,
                            ManipulabilityTermsWorkspace& w, MandelVector& dobj, double& sign);

}  // namespace manip::control
