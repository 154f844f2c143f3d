#include "manip/control/pseudo_inverse.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <type_traits>

#include "manip/error.hpp"

namespace manip::control {

namespace {

bool adaptive(Damping::Rule rule) {
  return rule == Damping::Rule::Adaptive || rule == Damping::Rule::Relative;
}

// The Gram matrix size min(rows, cols), validated.
int gram_size(int rows, int cols) {
  if (rows < 0 || cols < 0 || std::min(rows, cols) > 21)
    throw InvalidInput("pseudo-inverse: expected sizes >= 0 with min(rows, cols) <= 21, got " +
                       std::to_string(rows) + " x " + std::to_string(cols));
  return std::min(rows, cols);
}

// Throws unless the Gram matrix of j, of trace `trace`, is finite: InvalidInput if j has a non-finite entry
// (a NaN or an infinity makes a diagonal entry, a sum of squares, and so the trace non-finite: one test
// instead of a pass over j), else ComputationError (entries so large that their squares overflow).
void require_finite_gram(const Eigen::Ref<const Eigen::MatrixXd>& j, double trace) {
  if (std::isfinite(trace)) return;
  if (!j.allFinite()) throw InvalidInput("pseudo-inverse: the matrix has non-finite entries");
  throw ComputationError("pseudo-inverse: the matrix's entries are too large (its Gram matrix overflows)");
}

// Relative norm below which a column (tall) or row (wide) is a structural zero (file comment).
constexpr double kStructuralZero = 1e-14;

// lambda of the damping rule for the smallest judged singular value sigma_min and the largest sigma_max
// (file comment).
double rule_lambda(const Damping& damping, double sigma_min, double sigma_max) {
  double scale = 1.0;
  switch (damping.rule) {
    case Damping::Rule::None:
      return 0.0;
    case Damping::Rule::Constant:
      return damping.lambda;
    case Damping::Rule::Adaptive:
      break;
    case Damping::Rule::Relative:
      if (!(sigma_max > 0.0)) return 0.0;
      scale = sigma_max;
      break;
    case Damping::Rule::ByLevel:
      throw InvalidInput("damping: the by-level rule is a stack's, resolved per level (stack.hpp)");
  }
  const double ratio = sigma_min / (damping.threshold * scale);
  return ratio < 1.0 ? damping.lambda * scale * std::sqrt(1.0 - ratio * ratio) : 0.0;
}

}  // namespace

void validate(const Damping& damping) {
  const bool finite = std::isfinite(damping.lambda) && std::isfinite(damping.threshold) &&
                      std::isfinite(damping.rank_tolerance);
  if (!finite || damping.lambda < 0.0 || damping.rank_tolerance < 0.0 ||
      (adaptive(damping.rule) && !(damping.threshold > 0.0)))
    throw InvalidInput("damping: expected finite lambda >= 0, rank_tolerance >= 0 and threshold > 0");
}

PseudoInverse::PseudoInverse(int rows, int cols, int rank)
    : rows_(rows),
      cols_(cols),
      rank_(rank < 0 ? gram_size(rows, cols) : rank),
      full_(Gram::Identity(gram_size(rows, cols), gram_size(rows, cols))),
      gram_(full_),
      chol_(full_),
      shifted_(full_),
      weighted_(full_),
      factor_(GramVector::Zero(full_.rows())),
      diagonal_(factor_),
      y_(factor_),
      z_(factor_),
      r_(factor_),
      factor_lower_(full_),
      factor_inverse_(factor_),
      eigen_(static_cast<Eigen::Index>(full_.rows())),
      pinv_(Eigen::MatrixXd::Zero(cols, rows)) {
  if (rank_ > full_.rows())
    throw InvalidInput("pseudo-inverse: rank bound " + std::to_string(rank) +
                       " exceeds min(rows, cols) = " + std::to_string(full_.rows()));
}

namespace {

// The loops of PseudoInverse's small factorisations on a size known at compile time where N > 0 (so that
// they unroll; the same operations in the same order as for N = 0, the runtime size n).

// Calls f(Size<N>{}) with N = n for n in First .. Last, else with N = 0: with_tiny_size for the tiny Gram
// matrices (1 .. 3), with_small_size for the factorisations of the larger ones (4 .. 7: a 6-D ellipsoid's
// J_m on 7 joints, the Panda's joints).
template <int N>
using Size = std::integral_constant<int, N>;
template <int First, int Last, class F>
decltype(auto) with_size_in(Eigen::Index n, F&& f) {
  if constexpr (First > Last) {
    return f(Size<0>{});
  } else {
    if (n == First) return f(Size<First>{});
    return with_size_in<First + 1, Last>(n, f);
  }
}
template <class F>
decltype(auto) with_tiny_size(Eigen::Index n, F&& f) {
  return with_size_in<1, 3>(n, f);
}
template <class F>
decltype(auto) with_small_size(Eigen::Index n, F&& f) {
  return with_size_in<4, 7>(n, f);
}

// The lower triangle of J J^T (size x size, a wide J) added to gram.
template <int N, class Gram>
void wide_gram_loops(const Eigen::Ref<const Eigen::MatrixXd>& j, Eigen::Index size_runtime, Gram& gram) {
  const Eigen::Index size = N > 0 ? N : size_runtime;
  for (Eigen::Index c = 0; c < j.cols(); ++c)
    for (Eigen::Index k = 0; k < size; ++k) {
      const double jk = j(k, c);
      for (Eigen::Index i = k; i < size; ++i) gram(i, k) += j(i, c) * jk;
    }
}

// L D L^T = gram + shift I without square roots: factor holds D on its diagonal and the unit lower L below
// it, inverse 1 / D; false unless positive definite.
template <int N, class Gram, class Factor, class Inverse>
bool ldlt_loops(const Gram& gram, Eigen::Index n_runtime, double shift, Factor& factor, Inverse& inverse) {
  const Eigen::Index n = N > 0 ? N : n_runtime;
  for (Eigen::Index c = 0; c < n; ++c) {
    double d = gram(c, c) + shift;
    for (Eigen::Index k = 0; k < c; ++k) d -= factor(c, k) * factor(c, k) * factor(k, k);
    if (!(d > 0.0)) return false;
    factor(c, c) = d;
    inverse(c) = 1.0 / d;
    for (Eigen::Index i = c + 1; i < n; ++i) {
      double v = gram(i, c);
      for (Eigen::Index k = 0; k < c; ++k) v -= factor(i, k) * factor(c, k) * factor(k, k);
      factor(i, c) = v * inverse(c);
    }
  }
  return true;
}

// y[0 .. n) <- (L D L^T)^-1 y with the factor of ldlt_loops.
template <int N, class Factor, class Inverse>
void ldlt_solve_loops(const Factor& factor, const Inverse& inverse, Eigen::Index n_runtime, double* y) {
  const Eigen::Index n = N > 0 ? N : n_runtime;
  for (Eigen::Index i = 0; i < n; ++i)  // L z = y
    for (Eigen::Index k = 0; k < i; ++k) y[i] -= factor(i, k) * y[k];
  for (Eigen::Index i = n - 1; i >= 0; --i) {  // L^T x = D^-1 z
    double s = y[i] * inverse(i);
    for (Eigen::Index k = i + 1; k < n; ++k) s -= factor(k, i) * y[k];
    y[i] = s;
  }
}

// Whether gram + shift I (N x N, N <= 3, its lower triangle) is positive definite by its leading principal
// minors (Sylvester's criterion): products only, no division or square root on the step's chain. It
// decides the fast path only, whose result the general path gives too (up to rounding) where rounding
// decides differently.
template <int N, class Gram>
bool definite_minors(const Gram& g, double shift) {
  const double a = g(0, 0) + shift;
  if constexpr (N == 1) {
    return a > 0.0;
  } else {
    const double b = g(1, 0), d = g(1, 1) + shift, minor2 = a * d - b * b;
    if constexpr (N == 2) {
      return a > 0.0 && minor2 > 0.0;
    } else {
      const double e = g(2, 0), f = g(2, 1), h = g(2, 2) + shift;
      const double det = a * (d * h - f * f) - b * (b * h - f * e) + e * (b * f - d * e);
      return a > 0.0 && minor2 > 0.0 && det > 0.0;
    }
  }
}

// The fast path's test (file comment): the Gram matrix (trace `trace`) minus floor^2 I positive definite
// rules out a dropped direction and, where `undamped` (the Adaptive and Relative rules with no exact zero
// judged), a damping. Returns floor^2 (both candidates squared: no square root).
double definite_floor2(const Damping& damping, double trace, bool undamped) {
  const double floor2 = damping.rank_tolerance * damping.rank_tolerance * trace;
  if (!undamped) return floor2;
  const double threshold2 = damping.threshold * damping.threshold;
  return std::max(floor2, damping.rule == Damping::Rule::Relative ? threshold2 * trace : threshold2);
}

}  // namespace

template <int N>
bool PseudoInverse::factorize_tiny(const Eigen::Ref<const Eigen::MatrixXd>& j, const Damping& damping) {
  Eigen::Matrix<double, N, N> gram = Eigen::Matrix<double, N, N>::Zero();
  if (rows_ <= cols_) {
    wide_gram_loops<N>(j, N, gram);
  } else {
    for (Eigen::Index k = 0; k < N; ++k)
      for (Eigen::Index i = k; i < N; ++i) gram(i, k) = j.col(i).dot(j.col(k));
  }
  const double trace = gram.trace();
  if (!std::isfinite(trace)) return false;  // the general path throws
  const double zero2 = kStructuralZero * kStructuralZero * trace;
  for (Eigen::Index i = 0; i < N; ++i)
    if (!(gram(i, i) > zero2)) return false;
  const bool undamped = adaptive(damping.rule);  // no exact zero: none is judged
  if (rank_ < N || !definite_minors<N>(gram, -definite_floor2(damping, trace, undamped))) return false;
  const double lambda = undamped ? 0.0 : rule_lambda(damping, 0.0, 0.0);
  if (!ldlt_loops<N>(gram, N, lambda * lambda, tiny_factor_, tiny_inverse_)) return false;
  gram_.resize(N, N);  // kept for factor_solve and compute (the lower triangle, as the general path)
  for (Eigen::Index k = 0; k < N; ++k)
    for (Eigen::Index i = k; i < N; ++i) gram_(i, k) = gram(i, k);
  lambda_ = lambda;
  reduced_ = false;
  fast_ = true;
  return true;
}

template <int N>
void PseudoInverse::solve_tiny(const Eigen::Ref<const Eigen::MatrixXd>& j,
                               const Eigen::Ref<const Eigen::VectorXd>& b,
                               Eigen::Ref<Eigen::VectorXd> x) const {
  double y[N];
  if (rows_ <= cols_) {
    for (int i = 0; i < N; ++i) y[i] = b(i);
    ldlt_solve_loops<N>(tiny_factor_, tiny_inverse_, N, y);
    for (Eigen::Index c = 0; c < cols_; ++c) {
      double s = 0.0;
      for (int i = 0; i < N; ++i) s += j(i, c) * y[i];
      x(c) = s;
    }
  } else {
    for (int i = 0; i < N; ++i) y[i] = j.col(i).dot(b);
    ldlt_solve_loops<N>(tiny_factor_, tiny_inverse_, N, y);
    for (int i = 0; i < N; ++i) x(i) = y[i];
  }
}

bool PseudoInverse::factorize(const Eigen::Ref<const Eigen::MatrixXd>& j, const Damping& damping) {
  if (j.rows() != rows_ || j.cols() != cols_)
    throw InvalidInput("pseudo-inverse: expected a " + std::to_string(rows_) + " x " + std::to_string(cols_) +
                       " matrix, got " + std::to_string(j.rows()) + " x " + std::to_string(j.cols()));
  lambda_ = 0.0;
  if (rows_ == 0 || cols_ == 0 || rank_ == 0) {
    require_finite_gram(j, j.squaredNorm());  // the trace of its Gram matrix
    return false;
  }
  // The common small case first (the fast path without structural zeros).
  const bool tiny = with_tiny_size(std::min(rows_, cols_), [&](auto n) {
    if constexpr (decltype(n)::value > 0) return factorize_tiny<decltype(n)::value>(j, damping);
    return false;
  });
  if (tiny) return true;
  // The lower triangle of A's Gram matrix (A: J without its structural zeros), J J^T (wide) or J^T J (tall)
  // on the kept rows or columns; the upper one is never read (the factorisations, the selfadjoint eigensolver
  // and the kept block of a sorted index list read the lower one only). The diagonal of J's, the squared
  // norms of its rows or columns, decides which are kept: a tall J's first, so that the products of its
  // zero columns are not formed (the Panda's last joint for its tip ellipsoid).
  const Eigen::Index size = std::min(rows_, cols_);
  const bool wide = rows_ <= cols_;
  diagonal_.resize(size);
  if (wide) {
    gram_.resize(size, size);
    gram_.setZero();
    with_tiny_size(size, [&](auto n) { wide_gram_loops<decltype(n)::value>(j, size, gram_); });
    diagonal_ = gram_.diagonal();
  } else {
    for (Eigen::Index i = 0; i < size; ++i) diagonal_(i) = j.col(i).squaredNorm();
  }
  const double trace = diagonal_.sum();
  require_finite_gram(j, trace);
  const double zero2 = kStructuralZero * kStructuralZero * trace;
  Eigen::Index g = 0;
  kept_.resize(size);
  for (Eigen::Index i = 0; i < size; ++i)
    if (diagonal_(i) > zero2) kept_(g++) = static_cast<int>(i);
  kept_.conservativeResize(g);
  reduced_ = g < size;
  if (wide && reduced_) {
    full_ = gram_;
    gram_ = full_(kept_, kept_);
  } else if (!wide) {
    gram_.resize(g, g);
    for (Eigen::Index b = 0; b < g; ++b) {
      gram_(b, b) = diagonal_(kept_(b));
      for (Eigen::Index a = b + 1; a < g; ++a) gram_(a, b) = j.col(kept_(a)).dot(j.col(kept_(b)));
    }
  }
  const bool relative = damping.rule == Damping::Rule::Relative;
  // An exact zero is among the rank_ largest singular values (Relative judges A's own: file comment).
  const bool zero_judged = rank_ > g && !relative;
  const Eigen::Index rank = std::min<Eigen::Index>(rank_, g);
  if (g == 0) {
    lambda_ = rule_lambda(damping, 0.0, 0.0);
    return false;
  }
  fast_ = false;
  if (rank == g) {
    // sigma_max^2 <= trace: sigma_min > rank_tolerance sqrt(trace) rules out a dropped direction; the
    // Adaptive rule leaves lambda = 0 if sigma_min > threshold too (Relative: threshold sqrt(trace)), and
    // lambda is its largest if a zero is judged.
    const bool undamped_if_definite = adaptive(damping.rule) && !zero_judged;
    if (definite(-definite_floor2(damping, gram_.trace(), undamped_if_definite))) {
      lambda_ = undamped_if_definite ? 0.0 : rule_lambda(damping, 0.0, 0.0);
      fast_ = factor(lambda_ * lambda_);
    }
  }
  if (fast_) return true;
  eigen_.compute(gram_);
  if (eigen_.info() != Eigen::Success) throw ComputationError("pseudo-inverse: eigendecomposition failed");
  const auto& values = eigen_.eigenvalues();  // ascending: sigma_i^2
  const Eigen::Index dropped = g - rank;      // structural zeros of a rank-bounded matrix
  const double sigma_max = std::sqrt(std::max(values(g - 1), 0.0));
  const double cutoff = damping.rank_tolerance * sigma_max;
  // Relative judges the smallest singular value above the cutoff (the numerically absent are dropped).
  Eigen::Index judged = dropped;
  while (relative && judged + 1 < g && std::sqrt(std::max(values(judged), 0.0)) <= cutoff) ++judged;
  lambda_ = rule_lambda(damping, zero_judged ? 0.0 : std::sqrt(std::max(values(judged), 0.0)), sigma_max);
  const double lambda2 = lambda_ * lambda_;
  factor_.resize(g);
  for (Eigen::Index i = 0; i < g; ++i) {
    const double s2 = std::max(values(i), 0.0);
    factor_(i) = (i >= dropped && sigma_max > 0.0 && std::sqrt(s2) > cutoff) ? 1.0 / (s2 + lambda2) : 0.0;
  }
  return true;
}

bool PseudoInverse::factor(double shift) {
  const Eigen::Index n = gram_.rows();
  return with_tiny_size(n, [&](auto size) {
    constexpr int N = decltype(size)::value;
    if constexpr (N > 0) return ldlt_loops<N>(gram_, n, shift, tiny_factor_, tiny_inverse_);
    factor_lower_.resize(n, n);
    factor_inverse_.resize(n);
    return with_small_size(n, [&](auto small) {
      return ldlt_loops<decltype(small)::value>(gram_, n, shift, factor_lower_, factor_inverse_);
    });
  });
}

void PseudoInverse::factor_solve(double* y) const {
  const Eigen::Index n = gram_.rows();
  with_tiny_size(n, [&](auto size) {
    constexpr int N = decltype(size)::value;
    if constexpr (N > 0)
      ldlt_solve_loops<N>(tiny_factor_, tiny_inverse_, n, y);
    else
      with_small_size(n, [&](auto small) {
        ldlt_solve_loops<decltype(small)::value>(factor_lower_, factor_inverse_, n, y);
      });
  });
}

bool PseudoInverse::definite(double shift) {
  const Eigen::Index n = gram_.rows();
  return with_tiny_size(n, [&](auto size) {
    constexpr int N = decltype(size)::value;
    if constexpr (N > 0) return definite_minors<N>(gram_, shift);
    chol_.resize(n, n);
    factor_inverse_.resize(n);  // scratch here: factor() sets it after a definite test
    return with_small_size(n, [&](auto small) {
      return ldlt_loops<decltype(small)::value>(gram_, n, shift, chol_, factor_inverse_);
    });
  });
}

void PseudoInverse::apply_kept_inverse(GramVector& y) {
  if (fast_) {
    factor_solve(y.data());
  } else {
    z_.noalias() = eigen_.eigenvectors().transpose() * y;
    z_.array() *= factor_.array();
    y.noalias() = eigen_.eigenvectors() * z_;
  }
}

void PseudoInverse::apply_gram_inverse(GramVector& y) {
  if (!reduced_) {
    apply_kept_inverse(y);
    return;
  }
  r_ = y(kept_);
  apply_kept_inverse(r_);
  y.setZero();
  y(kept_) = r_;
}

void PseudoInverse::compute(const Eigen::Ref<const Eigen::MatrixXd>& j, const Damping& damping) {
  if (!factorize(j, damping)) {
    pinv_.setZero();
    return;
  }
  // Gram = U S^2 U^T; wide: J^+ = J^T W, tall: J^+ = W J^T, W = (Gram + lambda^2 I)^-1 = U f(S) U^T on
  // the kept indices, 0 on the structural zeros.
  if (fast_) {
    shifted_.setIdentity(gram_.rows(), gram_.rows());
    for (Eigen::Index c = 0; c < shifted_.cols(); ++c) factor_solve(shifted_.col(c).data());
  } else {
    shifted_.noalias() = eigen_.eigenvectors() * factor_.asDiagonal() * eigen_.eigenvectors().transpose();
  }
  if (reduced_) {
    weighted_.setZero(std::min(rows_, cols_), std::min(rows_, cols_));
    weighted_(kept_, kept_) = shifted_;
  } else {
    weighted_ = shifted_;
  }
  if (rows_ <= cols_)
    pinv_.noalias() = j.transpose() * weighted_;
  else
    pinv_.noalias() = weighted_ * j.transpose();
  if (!pinv_.allFinite()) throw ComputationError("pseudo-inverse: non-finite result");
}

void PseudoInverse::solve(const Eigen::Ref<const Eigen::MatrixXd>& j, const Damping& damping,
                          const Eigen::Ref<const Eigen::VectorXd>& b, Eigen::Ref<Eigen::VectorXd> x) {
  if (b.size() != rows_ || x.size() != cols_)
    throw InvalidInput("pseudo-inverse: expected a right-hand side of size " + std::to_string(rows_) +
                       " and a solution of size " + std::to_string(cols_));
  if (!factorize(j, damping)) {
    x.setZero();
    return;
  }
  // A tiny Gram matrix's fast path on its size known at compile time, else the general one.
  const bool tiny = fast_ && !reduced_ && with_tiny_size(gram_.rows(), [&](auto size) {
                      constexpr int N = decltype(size)::value;
                      if constexpr (N > 0) solve_tiny<N>(j, b, x);
                      return N > 0;
                    });
  if (!tiny && rows_ <= cols_) {
    y_ = b;
    apply_gram_inverse(y_);
    x.noalias() = j.transpose().lazyProduct(y_);
  } else if (!tiny) {
    y_.noalias() = j.transpose().lazyProduct(b);
    apply_gram_inverse(y_);
    x = y_;
  }
  if (!x.allFinite()) throw ComputationError("pseudo-inverse: non-finite result");
}

void project_nullspace(const Eigen::Ref<const Eigen::MatrixXd>& j, const PseudoInverse& pinv,
                       Eigen::Ref<Eigen::VectorXd> v, Eigen::Ref<Eigen::VectorXd> scratch) {
  scratch.noalias() = j * v;
  v.noalias() -= pinv.matrix() * scratch;
}

}  // namespace manip::control
