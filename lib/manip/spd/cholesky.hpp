#pragma once
// Cholesky helpers for the paper's Cholesky baselines ("Importance of geometry-awareness"): learning on the
// entries of L (S = L L^T) and tracking the Cholesky factor (Eq:CholEuclFormulation,
// Eq:CholJacobianEuclFormulation).

#include "manip/spd/types.hpp"

namespace manip::spd {

/// Lower Cholesky factor L of an SPD matrix s = L L^T.
SymMatrix cholesky(MatrixRef s);
/// The D(D+1)/2 lower-triangular entries of l, column by column (no scaling).
MandelVector cholesky_vec(MatrixRef l);
/// The lower-triangular D x D matrix whose entries, column by column, are v.
SymMatrix cholesky_unvec(VectorRef v);
/// Derivative of the Cholesky factor: dL with ds = dL L^T + L dL^T, dL lower triangular,
/// dL = L Phi(L^-1 ds L^-T) with Phi taking the lower triangle and halving the diagonal.
SymMatrix cholesky_derivative(MatrixRef l, MatrixRef ds);

}  // namespace manip::spd
