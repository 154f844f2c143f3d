#pragma once
// Gaussian mixture regression on a product manifold (paper, "Gaussian Mixture Regression on SPD
// manifolds": Eq:condGMR, Eq:SPD_GMRmeanParam, Eq:SPD_GMRmean, Eq:SPD_h, Eq:SPD_GMRcov, Eq:SPD_GMRpt,
// Eq:PT4thcov). Any subset of the model's factors is the input X_II (time, a position, SPD matrices), the
// remaining factors, in order, are the output X_OO. With only Euclidean factors this is classical GMR.
//
// Transport uses the factor E = spd::transport_factor(from, to) of each SPD output factor, U -> E U E^T,
// computed with the logarithm from one eigendecomposition per component and iteration (Chart::
// log_and_transport_many, all components at once); the covariance (T C T^T, T = Mandel matrix of
// U -> E U E^T, equal to Eq:PT4thcov) forms E from the last iteration's. The estimate's chart moves with
// each step (Chart::advance).
//
// Implementation of Eq:SPD_GMRmeanParam: with T_k the block-diagonal transport from Xi_k to
// X^ = (X_II, Xi^_OO), the transported blocks satisfy S~_OI S~_II^-1 = T_O S_OI S_II^-1 T_I^-1, and
// T_I^-1 Log_{X_II}(Xi_II,k) = -Log_{Xi_II,k}(X_II) (transport along the geodesic), so
//   Delta_k = Log_{Xi^_OO}(Xi_OO,k) + Gamma_{Xi_OO,k -> Xi^_OO}(S_OI S_II^-1 Log_{Xi_II,k}(X_II)),
// with the regression matrix S_OI S_II^-1 and the conditional covariance S_OO - S_OI S_II^-1 S_IO of each
// component precomputed once. The output covariance of Eq:SPD_GMRcov is
//   sum_k h_k (T_O,k C_k T_O,k^T + Delta_k Delta_k^T) - d d^T,  d = sum_k h_k Delta_k (zero at convergence).

#include <Eigen/Core>
#include <Eigen/LU>
#include <utility>
#include <vector>

#include "manip/learning/gaussian.hpp"
#include "manip/learning/gmm.hpp"
#include "manip/spd/chart.hpp"
#include "manip/spd/product.hpp"

namespace manip::learning {

/// The product manifold of the listed factors of m, in the listed order; throws InvalidInput for an empty
/// list or an index out of range.
spd::ProductManifold sub_manifold(const spd::ProductManifold& m, const std::vector<int>& factors);

/// Indices of the factors of m that are not in `inputs`, in order; throws InvalidInput unless inputs is a
/// non-empty, strictly increasing list of factor indices that leaves at least one factor.
std::vector<int> output_factors(const spd::ProductManifold& m, const std::vector<int>& inputs);

struct GmrOptions {
  /// Cap on the iterated conditional mean (Eq:SPD_GMRmean). The default EM's model of ellipsoids of
  /// condition 1e4 (tests/learning/test_gmr.cpp) needs up to about 70 at a few inputs.
  int max_iterations = 100;
  /// Stop when the residual sum_k h_k Delta_k is at most tolerance in the norm that is invariant to the
  /// outputs' scale: for an SPD factor the affine-invariant norm at the estimate (Eq:SPDinnerprod), for a
  /// Euclidean factor x the norm divided by max(1, |x|); or when it is at the rounding floor of the
  /// Log, 16 machine epsilon times the largest condition number of the estimate and of the active
  /// components' means (3.6e-7 at condition 1e8).
  double tolerance = 1e-12;
};

/// One regression result: the conditional distribution N(mean, covariance) of Eq:condGMR.
struct GmrPrediction {
  Eigen::VectorXd mean;        ///< Xi^_OO, a flat point of the output manifold
  Eigen::MatrixXd covariance;  ///< S^_OO (Eq:SPD_GMRcov) in tangent coordinates at mean (Mandel for SPD)
  Eigen::VectorXd responsibilities;  ///< h_k (Eq:SPD_h)
  int iterations = 0;                ///< Exp updates of the conditional mean
  /// The tolerance (or the rounding floor) was met within max_iterations; false also when no step
  /// along the update, halved up to 30 times, made the residual smaller (mean is then the last estimate).
  bool converged = false;
};

/// A GMR query object: everything a query needs is precomputed or preallocated by the constructor, so
/// regress() allocates nothing.
class Gmr {
 public:
  /// input_factors: strictly increasing indices of the model's factors that form X_II; the other factors
  /// form X_OO. Throws InvalidInput for an invalid model (validate), bad indices, or no output factor.
  Gmr(const Gmm& model, std::vector<int> input_factors, const GmrOptions& options = {});

  const spd::ProductManifold& input_manifold() const { return input_manifold_; }
  const spd::ProductManifold& output_manifold() const { return output_manifold_; }
  const std::vector<int>& input_factors() const { return input_factors_; }
  const std::vector<int>& output_factors() const { return output_factors_; }

  /// p(X_OO | X_II = input) by Eq:SPD_h, Eq:SPD_GMRmeanParam, Eq:SPD_GMRmean, Eq:SPD_GMRcov with the
  /// covariances transported by Eq:SPD_GMRpt (T C T^T, equal to Eq:PT4thcov). input is a flat point of
  /// input_manifold(); throws InvalidInput for a wrong length, non-finite entries or a non-SPD factor.
  /// The reference stays valid until the next call.
  const GmrPrediction& regress(VectorRef input);
  /// The result of the last regress() call (zeros before the first).
  const GmrPrediction& prediction() const { return prediction_; }

 private:
  struct Component {
    Eigen::VectorXd mean_in, mean_out;  // Xi_II,k and Xi_OO,k
    TangentGaussian input_density;      // N(0, S_II,k)
    Eigen::MatrixXd regression;         // S_OI S_II^-1
    Eigen::MatrixXd conditional;        // S_OO - S_OI S_II^-1 S_IO
    double log_prior = 0.0;
    double condition = 1.0;  // largest condition number of its SPD output means
  };

  // delta_.col(k) for the active components k: Log_mean(Xi_OO,k) + Gamma_{Xi_OO,k -> mean}(b_k), with the
  // charts at mean of the SPD output factors, storing the roots for their transport factors.
  void update_delta(VectorRef mean);
  // Aitken's extrapolation of the fixed-point iteration along one direction: where the update step_ is
  // aligned with the previous one and r times as long (0 < r < 1), as where one slow linear mode remains
  // (nearly singular ellipsoids: r up to 0.8), the iteration would go on along that direction by r^n
  // times the update, so the step direction_ is their sum, step_ / (1 - r). The fixed point and the
  // convergence test are unchanged. The previous step lies in the previous estimate's tangent space, close
  // to the current one when r is small. Damped: after a step that had to be shortened to a fraction
  // taken_ < 1 of the update, the next one starts from that fraction (extrapolated) or twice it (not).
  // Returns the multiplier of step_ in direction_.
  double extrapolate_step();
  // next_ = Exp_mean(direction_) (Eq:SPD_GMRmean) with the charts at mean, which move to next_; throws
  // ComputationError when an Exp is not numerically SPD.
  void exp_step(VectorRef mean);
  // Iterates from mean (charts and residual at mean) until the residual is at most the tolerance or at the
  // rounding floor (true), the iterations reach limit or no step decreases it: the damped fixed-point
  // step until one contracts slowly (ratio above kSlow, or shortened), then (newton_) Newton steps with
  // their line search, falling back to the fixed-point step where that finds no decrease.
  bool solve(Eigen::VectorXd& mean, int limit);
  // Continuation in the homotopy parameter s of set_homotopy, from s = 0 (the weighted Karcher mean of the
  // components' output means, solved from mean) to s = 1, each root the start at the next s, the increment
  // doubled after a success and halved after a failure (down to kMinHomotopyStep). True when s = 1 is
  // solved; mean is then that root. It reaches roots the merit's descent from a component's mean misses:
  // on condition-1e7 models |r| has local minima near them, where J is nearly singular.
  bool follow_homotopy(Eigen::VectorXd& mean);
  // The residual's input terms b_k scaled by s: r_s(M) = sum_k h_k (Log_M(Xi_OO,k) + s Gamma(b_k)).
  void set_homotopy(double s);
  // direction_ = the Newton step -J^-1 r for the residual r = step_ at the estimate, with the Jacobian J of
  // r in the chart of Chart::advance (gmr_jacobian.hpp; block-diagonal by output factor, -sum_k h_k I for a
  // Euclidean one), from the charts and roots of the last residual(). False where J is singular.
  bool newton_step();
  // Takes the step along direction_, halved up to `halvings` times, until the residual's norm at its end
  // is below (1 - sufficient * fraction) times norm, fraction the part of direction_ taken (then
  // multiplied into multiplier); next_, the charts and delta_ are then at that end, and its residual norm is
  // returned. Infinity if none was.
  double line_search(VectorRef mean, double norm, double sufficient, int halvings, double& multiplier);
  // The charts of the SPD output factors at the factors of mean.
  void reset_charts(VectorRef mean);
  // step_ = sum_k h_k Delta_k at mean (delta_ too), with the charts at mean.
  void residual(VectorRef mean);
  // The norm of step_ that GmrOptions::tolerance bounds, and (with_floor) the rounding floor at the
  // estimate mean (from the conditions of its SPD factors and of the active components; 0 without).
  std::pair<double, double> residual_norm(VectorRef mean, bool with_floor) const;
  // transport_ = block-diagonal Mandel matrix of U -> E U E^T from the factors of active component a.
  void output_transport_matrix(int a);

  std::vector<int> input_factors_, output_factors_;
  spd::ProductManifold input_manifold_, output_manifold_;
  GmrOptions options_;
  std::vector<Component> components_;
  GmrPrediction prediction_;
  // Workspace.
  Eigen::VectorXd log_h_, v_, work_, step_, direction_, previous_step_, last_residual_, next_, root_,
      stalled_;
  Eigen::MatrixXd b_, delta_, transport_, product_;
  std::vector<int> active_;  // the components with h_k >= kNegligibleResponsibility, active_count_ of them
  int active_count_ = 0;
  // Per SPD output factor j: Xi_OO,k (D*D x K) and b_k (Mandel x K) of the active components, their updates.
  std::vector<Eigen::MatrixXd> points_, tangents_, updates_;
  // Per SPD output factor j and active component a, at j * K + a: the root Y^-1/2 of Xi_OO,k whitened at
  // the estimate (Chart::log_and_transport), from which the transport factor E is computed for the
  // covariance (only the last iteration's are needed).
  std::vector<SymMatrix> roots_;
  SymMatrix factor_;       // E of one component and factor
  SymMatrix whitened_;     // a tangent vector whitened at the estimate
  MandelMatrix jacobian_;  // the residual's Jacobian for one SPD output factor
  MandelVector solution_;  // the whitened Newton step of one SPD output factor
  Eigen::PartialPivLU<MandelMatrix> lu_;
  std::vector<spd::Chart> estimate_charts_;  // Chart at the current estimate per SPD output factor
  int spd_outputs_ = 0;
  double taken_ = 1.0;     // multiplier of the update in the last step taken
  double homotopy_ = 1.0;  // s of set_homotopy
  bool newton_ = false;    // solve takes Newton steps
};

}  // namespace manip::learning
