#pragma once
// The extrapolated parameters of overrelaxed EM (Salakhutdinov and Roweis, "Adaptive overrelaxed bound
// optimization methods", ICML 2003): from theta and its EM update theta_EM, the mixture eta of the way
// along theta -> theta_EM, in coordinates where every point of the line is a valid mixture.

#include "manip/learning/gmm.hpp"

namespace manip::learning {

/// The mixture eta of the way from `from` to `to` (same manifold and K), component by component:
/// - mean Exp_from(eta Log_from(to)), the geodesic on the product manifold;
/// - covariance L L^T with L = L_from + eta (L_to - L_from), L the lower Cholesky factors, so positive
///   semi-definite for any eta; it stays in the tangent coordinates it was estimated in (a trial point,
///   judged by its likelihood, not a transported estimate);
/// - prior proportional to pi_from (pi_to / pi_from)^eta, or pi_to where either is zero.
/// eta = 0 gives `from`, eta = 1 gives `to`, to rounding. Throws ComputationError if a covariance of `from`
/// or `to` is not positive definite.
Gmm overrelax(const Gmm& from, const Gmm& to, double eta);

}  // namespace manip::learning
