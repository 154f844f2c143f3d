#pragma once
// Damped pseudo-inverse used by every controller of this module (singular configurations).
//
// Rule (documented once, here). With the singular values sigma_i of J (m x n) and a damping lambda >= 0,
//   J^+ = sum_i  f_i v_i u_i^T,   f_i = sigma_i / (sigma_i^2 + lambda^2),
// and f_i = 0 for sigma_i <= rank_tolerance * sigma_max (directions numerically absent are dropped).
// lambda is chosen by Damping::rule:
//   None      lambda = 0: the Moore-Penrose pseudo-inverse of the numerical-rank truncation of J.
//   Constant  lambda = Damping::lambda: damped least squares, min |J qdot - v|^2 + lambda^2 |qdot|^2.
//   Adaptive  lambda^2 = Damping::lambda^2 (1 - (sigma_min / threshold)^2) if sigma_min < threshold, else
//             0 (Nakamura-Hanafusa / Maciejewski-Klein): exact away from singularities, damped near them;
//             sigma_min is the smallest of the min(m, n) singular values. threshold and lambda are
//             absolute, in the units of J.
//   Relative  the same law in the scale of J (Damping::relative(): threshold 0.01, lambda 0.1): with
//             r = sigma_min / sigma_max, lambda^2 = (lambda sigma_max)^2 (1 - (r / threshold)^2) if
//             r < threshold, else 0; sigma_min is the smallest singular value above the rank cutoff,
//             structural zeros excluded (below). Scaling J by c > 0 leaves the decision unchanged and
//             scales lambda by c, so that (c J)^+ = J^+ / c: the ellipsoid of a 1 m arm and of a 4 m arm
//             are damped alike. Not the default alone (ByLevel uses it where it fits): a level that stacks
//             rows of other units (a foot's orientation in rad with the CoM's position in m) is
//             ill-conditioned without being near a singularity, and Relative damps it (the floating-base
//             biped of test_stack: primary errors of 0.01 to 0.06 m at thresholds 1e-3 to 0.05, instead of <
//             1e-5). On the Panda's tip ellipsoid it converges further than Adaptive at a lower joint speed
//             (test_spatial_tracking).
//   ByLevel   a Stack's rule (stack.hpp), resolved per level before any pseudo-inverse sees it: Relative
//             (its defaults) for a level whose rows share one unit, Adaptive (its defaults) for a level
//             that mixes units (a foot's orientation with the CoM's position). The default of a task file.
// The singular values come from the symmetric eigendecomposition of the smaller Gram matrix (J J^T or
// J^T J), so singular values below ~1e-8 sigma_max are not resolved; min(m, n) must be <= 21.
// A workspace may be told that its matrices have rank at most k (e.g. J N with a nullspace projector N
// of rank k): the min(m, n) - k smallest singular values are then structural zeros, dropped, and
// sigma_min above is the k-th largest.
// Structural zeros: a column (tall J) or row (wide J) with norm <= 1e-14 ||J||_F, zero up to rounding
// (e.g. a joint turning about the axis through the tip point), is set to zero exactly. Up to a permutation
// J = [A 0] (or [A; 0]), whose singular values are those of A plus exact zeros, so that
// J^+ = [A^+; 0] (or [A^+ 0]) with the lambda of the rule above: for Adaptive, sigma_min = 0 when such a
// zero is among the min(m, n) (or k) largest singular values; Relative judges A's own singular values
// (a joint that never moves the task, such as the Panda's last joint for an ellipsoid on its axis, does
// not make every configuration singular). Only A's Gram matrix is factorised.
// Fast path (same result up to rounding): when the rule leaves lambda fixed and no direction can be
// dropped, i.e. the Gram matrix minus sigma_floor^2 I is positive definite (sigma_floor = the Adaptive
// threshold, the Relative threshold times sqrt(trace) >= sigma_max, or rank_tolerance * sqrt(trace), which
// bounds the cutoff from above; tested by its leading principal minors up to 3 x 3, else by an L D L^T
// factorisation), J^+ is J^T (J J^T + lambda^2 I)^-1 (or its tall twin) from one L D L^T factorisation
// instead of the eigendecomposition.

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

namespace manip::control {

/// How the pseudo-inverse is damped near singular configurations (see the file comment).
struct Damping {
  enum class Rule { None, Constant, Adaptive, Relative, ByLevel };
  Rule rule = Rule::Adaptive;
  /// Constant: the damping; Adaptive: the largest damping, at sigma_min = 0; Relative: the same in units
  /// of sigma_max
  double lambda = 0.05;
  /// Adaptive: damping acts when sigma_min < threshold; Relative: when sigma_min < threshold sigma_max
  double threshold = 0.05;
  double rank_tolerance = 1e-9;  ///< relative singular value below which a direction is dropped

  /// The scale-aware rule with its defaults (file comment).
  static Damping relative() { return {Rule::Relative, 0.1, 0.01}; }
  /// A stack's rule by level (file comment); lambda and threshold are those of the rule chosen.
  static Damping by_level() { return {Rule::ByLevel, 0.05, 0.05}; }
};

/// Throws InvalidInput unless the damping parameters are finite and non-negative (threshold > 0 when
/// Adaptive or Relative).
void validate(const Damping& damping);

/// Preallocated workspace computing the damped pseudo-inverse of m x n matrices; compute() and solve()
/// allocate nothing once constructed for that shape.
class PseudoInverse {
 public:
  /// Workspace for m x n matrices (a size 0 gives an empty J^+) of rank at most `rank` (-1: min(m, n));
  /// throws InvalidInput if min(m, n) > 21, a size is negative or rank > min(m, n).
  PseudoInverse(int rows, int cols, int rank = -1);

  /// Computes J^+ (n x m) of j (rows x cols as constructed) with the damping rule; throws InvalidInput on
  /// a shape mismatch or non-finite entries.
  void compute(const Eigen::Ref<const Eigen::MatrixXd>& j, const Damping& damping);
  /// x = J^+ b (b: m, x: n) without forming J^+ (matrix() keeps the last compute's); same checks as
  /// compute, plus the sizes of b and x.
  void solve(const Eigen::Ref<const Eigen::MatrixXd>& j, const Damping& damping,
             const Eigen::Ref<const Eigen::VectorXd>& b, Eigen::Ref<Eigen::VectorXd> x);

  const Eigen::MatrixXd& matrix() const { return pinv_; }  ///< J^+, n x m, after compute
  double damping() const { return lambda_; }               ///< the lambda used by the last compute/solve

 private:
  using Gram = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 21, 21>;
  using GramVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 21, 1>;
  using GramIndex = Eigen::Matrix<int, Eigen::Dynamic, 1, 0, 21, 1>;
  // Checks j and sets the inverse of A's Gram matrix (A: j without its structural zeros): the L D L^T
  // factor of Gram + lambda^2 I (fast_) or the eigen factors. False when J^+ = 0 (empty or zero matrix).
  bool factorize(const Eigen::Ref<const Eigen::MatrixXd>& j, const Damping& damping);
  // y <- W y, W = (Gram + lambda^2 I)^-1 or U f(S) U^T on the kept indices, 0 on the structural zeros.
  void apply_gram_inverse(GramVector& y);
  // The same on a vector of the kept indices only.
  void apply_kept_inverse(GramVector& y);
  // Whether gram_ + shift I is positive definite: its leading principal minors up to 3 x 3, above a
  // square-root-free L D L^T on the fixed-max-size storage (chol_; gram_'s upper triangle is not read).
  bool definite(double shift);

  int rows_, cols_, rank_;
  bool fast_ = false;
  bool reduced_ = false;  // some structural zeros: gram_ is the kept part of full_
  GramIndex kept_;        // indices of the full Gram matrix that are not structural zeros
  Gram full_, gram_, chol_, shifted_, weighted_;
  GramVector factor_, diagonal_, y_, z_, r_;  // diagonal_: of J's full Gram matrix
  // The factor L D L^T of Gram + lambda^2 I (fast_) and 1 / D: plain loops without square roots, on a fixed
  // 3 x 3 buffer up to 3 x 3 (a planar ellipsoid's or a tip position's Gram matrix) and on the max-21
  // storage above: about half of Eigen's LLT time on these sizes (its dynamic-size triangular kernels; the
  // planar step's share 14 -> 8 %, the Panda 6 x 6 step 56.5k -> 55.5k instructions).
  static constexpr Eigen::Index kTinyGram = 3;
  Eigen::Matrix3d tiny_factor_ = Eigen::Matrix3d::Identity();
  Eigen::Vector3d tiny_inverse_ = Eigen::Vector3d::Ones();
  Gram factor_lower_;
  GramVector factor_inverse_;
  // L D L^T = gram_ + shift I; false unless positive definite.
  bool factor(double shift);
  // y[0 .. g) <- (L L^T)^-1 y with that L.
  void factor_solve(double* y) const;
  // factorize's fast path on a Gram matrix of size N <= kTinyGram, the same operations on fixed sizes:
  // false (nothing set) where it does not apply (a structural zero, a rank bound below N, or not definite),
  // and the general path decides.
  template <int N>
  bool factorize_tiny(const Eigen::Ref<const Eigen::MatrixXd>& j, const Damping& damping);
  // x = J^+ b after factorize_tiny succeeded for size N.
  template <int N>
  void solve_tiny(const Eigen::Ref<const Eigen::MatrixXd>& j, const Eigen::Ref<const Eigen::VectorXd>& b,
                  Eigen::Ref<Eigen::VectorXd> x) const;
  Eigen::SelfAdjointEigenSolver<Gram> eigen_;
  Eigen::MatrixXd pinv_;
  double lambda_ = 0.0;
};

/// v <- (I - J^+ J) v, the projection onto the nullspace of j with pinv = J^+ computed for j;
/// scratch has j.rows() entries. Allocates nothing.
void project_nullspace(const Eigen::Ref<const Eigen::MatrixXd>& j, const PseudoInverse& pinv,
                       Eigen::Ref<Eigen::VectorXd> v, Eigen::Ref<Eigen::VectorXd> scratch);

}  // namespace manip::control
