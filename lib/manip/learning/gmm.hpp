#pragma once
// Gaussian mixture models on a product of Euclidean and SPD factors (paper, "Gaussian Mixture Model on SPD
// manifolds": Eq:tensorPDFmanifold, Eq:SPD_GMM, Eq:SPD_Estep). One implementation covers the Euclidean GMM
// (every factor Euclidean), "time/position x SPD" models and models with SPD inputs.
//
// Conventions (spd/product.hpp): a data set is a point_size x N matrix, one flat point per column. A
// component's mean is a flat point; its covariance is tangent_size x tangent_size in the tangent
// coordinates at that mean: Euclidean entries, then the Mandel coordinates of Log_mean for each SPD factor
// (Eq:MandelVector), in factor order. The log-likelihood is the natural-log sum over points of
// log p(x_i) of Eq:SPD_GMM with the tangent-space density Eq:tensorPDFmanifold.

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "manip/spd/product.hpp"

namespace manip::learning {

/// A mixture of K Gaussians on a product manifold (Eq:SPD_GMM); a plain struct, serialisable field by field.
struct Gmm {
  spd::ProductManifold manifold;
  Eigen::VectorXd priors;                    ///< pi_k, K entries summing to 1
  std::vector<Eigen::VectorXd> means;        ///< Xi_k, flat points of length manifold.point_size()
  std::vector<Eigen::MatrixXd> covariances;  ///< S_k in tangent coordinates at Xi_k

  int components() const { return static_cast<int>(priors.size()); }
};

/// Throws InvalidInput unless the model is consistent: K >= 1, priors non-negative summing to 1, finite
/// means of point_size with SPD factors SPD, covariances tangent_size square, symmetric, positive definite.
void validate(const Gmm& model);

/// How EM is started.
enum class GmmInit {
  TimeBins,        ///< K groups of equal size along the first coordinate (time), which must be Euclidean
  KMeansPlusPlus,  ///< k-means++ seeding with the manifold distance, then Lloyd iterations on the manifold
};

struct GmmFitOptions {
  int components = 5;                ///< K
  GmmInit init = GmmInit::TimeBins;  ///< initialisation
  std::uint32_t seed = 0;            ///< seed of the std::mt19937 used by k-means++
  double regularization = 1e-8;      ///< added to every covariance diagonal after each M-step
  /// Stop when |LL_t - LL_{t-1}| <= tolerance max(|LL_{t-1}|, N) for N points: relative, but never finer
  /// than tolerance per point (LL crosses zero when the data's units change); 0: never (max_iterations run).
  double tolerance = 1e-8;
  int max_iterations = 200;  ///< cap on the EM iterations of each phase (see overrelaxation)
  /// false: the paper's EM (Eq:SPD_GMM as printed, see fit_gmm) until the tolerance holds or for
  /// max_iterations. true (default): the same, then, from its result, for at most max_iterations more
  /// (so the paper's EM need not converge: on the letter C it wanders by tens in LL), adaptive overrelaxed EM
  /// (Salakhutdinov and Roweis 2003; overrelaxation.hpp) on the generalised M-step that keeps only steps
  /// raising each component's objective: after each such update, the parameters eta of the way along it
  /// replace it when their log-likelihood is higher and their covariances stay above regularization I / 2
  /// (eta = 2, doubled after each success up to 1024, back to 2 after a failure). That second phase never
  /// lowers the log-likelihood, so the default never ends below the paper's EM on the same data and
  /// options; the paper's EM alone can end lower (its weighted Karcher mean is not the mean that maximises
  /// the likelihood of an anisotropic Gaussian) or higher than the generalised EM alone, which stalls where
  /// no step raises the objective. With tolerance 0 every phase runs max_iterations.
  bool overrelaxation = true;
  /// Steps of the mean's Gauss-Newton iteration per M-step, warm-started from the previous mean: exactly
  /// this many in the paper's EM (the authors' example: 10), at most this many in the generalised M-step.
  int mean_max_iterations = 10;
  /// Stop the mean iteration when its tangent update's norm is at most mean_tolerance max(1, |mean|), |mean|
  /// the norm of the flat point (relative for large data, so that any scale converges).
  double mean_tolerance = 1e-10;
};

struct GmmFitResult {
  Gmm model;
  std::vector<double> log_likelihood;     ///< LL of the initial model, then after each EM iteration
  int iterations = 0;                     ///< EM iterations run
  int paper_iterations = 0;               ///< of which iterations of the paper's EM (the first ones)
  bool converged = false;                 ///< the tolerance held (in the last phase) before max_iterations
  bool regularization_dominated = false;  ///< some component's data spread is no larger than the regulariser
  /// One line per component that collapsed, received no data, or whose covariance had its variances raised
  /// by a fraction (at most 1e-6) to be positive definite in double precision.
  std::vector<std::string> warnings;
};

/// Fits a GMM on `manifold` to points (point_size x N) by EM (Eq:SPD_GMM). The paper's EM as printed:
/// E-step Eq:SPD_Estep; M-step per component pi_k = N_k / N, the mean's Gauss-Newton iteration
/// Xi_k <- Exp_{Xi_k}(sum_i p(k|X_i) Log_{Xi_k}(X_i) / N_k) mean_max_iterations times, then the covariance
/// at that mean plus regularization I; no step is refused, so the log-likelihood can decrease. By default
/// (options.overrelaxation) this is followed by a phase that cannot lower it: each M-step keeps the new
/// covariance and each step of the mean, with the covariance re-estimated at it, only if they do not lower
/// the component's expected log-density (the mean iteration stops at the first step that would, or whose
/// Log cannot be computed in double precision), and is overrelaxed. Stops when |LL_t - LL_{t-1}| <=
/// tolerance max(|LL_{t-1}|, N) (never with tolerance 0) in the last phase, or after max_iterations in each.
/// A covariance that is positive semi-definite but not positive definite in double precision (tangents at
/// an ill-conditioned mean) has its variances raised by the smallest fraction, from tangent_size x machine
/// epsilon, that makes it so (reported in warnings).
/// Throws InvalidInput for bad options, a row count other than point_size, non-finite or non-SPD points, or
/// fewer points than components; throws ComputationError naming the component if a covariance is singular
/// (collapsed data with zero regularization) or if Log at a mean of the paper's EM or an initial mean fails
/// (ellipsoids of condition number from about 1e12 on).
GmmFitResult fit_gmm(const spd::ProductManifold& manifold, const Eigen::MatrixXd& points,
                     const GmmFitOptions& options = {});

/// Sum over the columns of points of log p(x_i) under the model (Eq:SPD_GMM).
double log_likelihood(const Gmm& model, const Eigen::MatrixXd& points);

/// Number of free parameters: K - 1 priors, K means of manifold dimension d, K covariances of d(d+1)/2.
int free_parameters(const Gmm& model);

/// Bayesian information criterion -2 LL + free_parameters ln N for a model with log-likelihood LL on N
/// points.
double bic(const Gmm& model, double log_likelihood, int n_points);

struct GmmSelection {
  GmmFitResult best;            ///< the fit with the lowest BIC
  std::vector<int> components;  ///< every K tried
  std::vector<double> bic;      ///< its BIC
};

/// Fits K = min_components..max_components (options.components is ignored) and keeps the lowest BIC.
GmmSelection fit_gmm_bic(const spd::ProductManifold& manifold, const Eigen::MatrixXd& points,
                         int min_components, int max_components, GmmFitOptions options = {});

}  // namespace manip::learning
