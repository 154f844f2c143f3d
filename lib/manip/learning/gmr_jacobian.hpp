#pragma once
// The Jacobian of GMR's residual r(M) = sum_k h_k Delta_k(M) (Eq:SPD_GMRmeanParam) for the Newton step of
// Gmr::regress. In coordinates whitened at the estimate M = A A^T (Y = A^-1 Xi_OO,k A^-T, c = A^-1 b A^-T
// for the transported input term b at Xi_OO,k), the estimate is I and a step W moves it to e^W, the
// chart of Chart::advance; by affine invariance the whitened Delta_k is
//   Delta(W) = Log_{e^W}(Y) + Gamma_{Y -> e^W}(c).
// With Y = V diag(lambda) V^T, l = log(lambda), s = sqrt(lambda) and D~ = V^T dW V, its derivative at W = 0
// is V Z~ V^T with
//   Z~ = G o D~ + (Q o D~) C + ((Q o D~) C)^T,   C = V^T c V diag(1 / s),
//   G_ij = (l_i + l_j) / 2 - x coth x,  x = (l_i - l_j) / 2   (Log_{S^2}(Y) = S log(S^-1 Y S^-1) S, the
//          Frechet derivative of log by divided differences; (lambda_i + lambda_j) / (lambda_i - lambda_j)
//          = coth x),
//   Q_ij = s_i / (s_j (s_i + s_j))   (the factor E = Y^1/2 (Y^-1/2 e^W Y^-1/2)^1/2 Y^-1/2 of Eq:spdPT,
//          the square root's derivative by divided differences; E = Y^-1/2 at W = 0).
// At Y = I (every component at the estimate): Z = -dW + (dW c + c dW) / 2.

#include "manip/spd/types.hpp"

namespace manip::learning {

/// Adds weight times the derivative at W = 0 of Delta(W) = Log_{e^W}(Y) + Gamma_{Y -> e^W}(c) (above) to
/// jacobian, in Mandel coordinates (Eq:MandelVector): d vec(Delta) = J vec(dW). root is Y^-1/2 as
/// Chart::log_and_transport gives it (D x D, SPD), c symmetric D x D, jacobian D(D+1)/2 square.
/// Allocates nothing.
void add_update_jacobian(const SymMatrix& root, const SymMatrix& c, double weight, MandelMatrix& jacobian);

}  // namespace manip::learning
