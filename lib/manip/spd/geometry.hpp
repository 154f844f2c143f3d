#pragma once
// Affine-invariant Riemannian geometry of SPD matrices (paper, "Riemannian manifold of SPD matrices").
// All functions take D x D matrices, D <= 6, and throw manip::InvalidInput, never return NaN, when a
// point is not SPD, a tangent vector is not symmetric, or an entry is not finite.
//
// Implementation note: every map is evaluated through a Cholesky factor A (S = A A^T) instead of S^(1/2):
// Log_S(X) = A log(A^-1 X A^-T) A^T holds for any such A (affine invariance), and costs one Cholesky and
// one symmetric eigendecomposition.

#include "manip/spd/types.hpp"

namespace manip::spd {

/// Throws InvalidInput naming `what` unless s is square, D <= 6, finite, symmetric and positive definite.
void require_spd(MatrixRef s, const char* what);
/// Throws InvalidInput naming `what` unless u is square, D <= 6, finite and symmetric.
void require_symmetric(MatrixRef u, const char* what);
/// True if s is square, D <= 6, finite, symmetric and positive definite.
bool is_spd(MatrixRef s);

/// Logarithmic map Log_base(x) in T_base (Eq:SPDmaps).
SymMatrix log(MatrixRef base, MatrixRef x);
/// Exponential map Exp_base(u) (Eq:SPDmaps).
SymMatrix exp(MatrixRef base, MatrixRef u);
/// Affine-invariant distance ||log(a^-1/2 b a^-1/2)||_F (Eq:SPDdist).
double distance(MatrixRef a, MatrixRef b);
/// Riemannian inner product <u, v>_base = tr(base^-1 u base^-1 v) (Eq:SPDinnerprod).
double inner(MatrixRef base, MatrixRef u, MatrixRef v);
/// Norm of u in the metric at base.
double norm(MatrixRef base, MatrixRef u);
/// Point at parameter t on the geodesic from a (t = 0) to b (t = 1): Exp_a(t Log_a(b)).
SymMatrix geodesic(MatrixRef a, MatrixRef b, double t);

/// E = (to from^-1)^(1/2), so that transport(from, to, u) = E u E^T (GUIDE section 4, Eq:spdPT).
SymMatrix transport_factor(MatrixRef from, MatrixRef to);
/// Parallel transport of u in T_from to T_to along the geodesic (Eq:spdPT, GUIDE section 4 form).
SymMatrix transport(MatrixRef from, MatrixRef to, MatrixRef u);
/// Mandel matrix T of u -> E u E^T: vec(transport(from, to, u)) = T vec(u).
MandelMatrix transport_mandel(MatrixRef from, MatrixRef to);
/// Transport of a covariance given in Mandel coordinates: T cov T^T (equals Eq:PT4thcov).
MandelMatrix transport_covariance(MatrixRef from, MatrixRef to, MatrixRef cov);

/// Matrix functions of a symmetric matrix through its eigendecomposition.
SymMatrix sym_log(MatrixRef s);            ///< log of an SPD matrix
SymMatrix sym_exp(MatrixRef u);            ///< exp of a symmetric matrix
SymMatrix sym_sqrt(MatrixRef s);           ///< principal square root of an SPD matrix
SymMatrix sym_pow(MatrixRef s, double p);  ///< s^p of an SPD matrix

}  // namespace manip::spd
