#include "manip/learning/gmm.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>
#include <optional>
#include <random>
#include <string>

#include "manip/error.hpp"
#include "manip/learning/gaussian.hpp"
#include "manip/learning/overrelaxation.hpp"
#include "manip/spd/geometry.hpp"

namespace manip::learning {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using spd::Factor;
using spd::ProductManifold;

namespace {

using ConstSquare = Eigen::Map<const MatrixXd>;

std::string str(long long v) { return std::to_string(v); }
std::string str(double v) {
  std::string s(32, '\0');
  s.resize(static_cast<std::size_t>(std::snprintf(s.data(), s.size(), "%g", v)));
  return s;
}
std::string component_name(int k) { return "component " + str(static_cast<long long>(k)); }

// Throws InvalidInput unless points (point_size x N) are finite with SPD factors SPD.
void check_points(const ProductManifold& m, const MatrixXd& points, const std::string& what) {
  if (points.rows() != m.point_size()) {
    throw InvalidInput(what + ": points have " + str(static_cast<long long>(points.rows())) +
                       " rows, expected the manifold's point size " +
                       str(static_cast<long long>(m.point_size())));
  }
  for (Eigen::Index i = 0; i < points.cols(); ++i) {
    if (!points.col(i).allFinite())
      throw InvalidInput(what + ": point " + str(static_cast<long long>(i)) + " is not finite");
    for (std::size_t f = 0; f < m.factors().size(); ++f) {
      const Factor& fac = m.factors()[f];
      if (fac.kind != Factor::Kind::Spd) continue;
      if (!spd::is_spd(
              ConstSquare(points.col(i).data() + m.point_offset(static_cast<int>(f)), fac.dim, fac.dim))) {
        throw InvalidInput(what + ": point " + str(static_cast<long long>(i)) + ", factor " +
                           str(static_cast<long long>(f)) + " is not a symmetric positive definite matrix");
      }
    }
  }
}

// Tangent vectors Log_mean(x_i) of all points (tangent_size x N), the points validated by check_points.
void compute_tangents(const ProductManifold& m, const VectorXd& mean, const MatrixXd& points, MatrixXd& out) {
  m.log_many(mean, points, out);
}

// Below this, exp is subnormal or zero: far below eps of the log-sum-exp's column sum (>= 1), and libm's
// underflow path is slow (most entries, for components far away in time).
constexpr double kExpFloor = -708.0;

// Sum over points of log sum_k pi_k N(Log_{Xi_k}(x_i) | 0, S_k) (Eq:SPD_GMM); fills the responsibilities
// p(k | x_i) of Eq:SPD_Estep into resp (N x K) when it is given. The log-sum-exp runs component by
// component on contiguous columns over all points; a point of zero density under every component gives
// -infinity.
double mixture_log_likelihood(const std::vector<MatrixXd>& tangents, const VectorXd& priors,
                              const std::vector<MatrixXd>& covariances, MatrixXd* resp) {
  const Eigen::Index n = tangents.front().cols();
  const int k_count = static_cast<int>(priors.size());
  MatrixXd own;
  MatrixXd& logp = resp ? *resp : own;  // N x K, column k: log pi_k N_k, then p(k | x_i)
  logp.resize(n, k_count);
  for (int k = 0; k < k_count; ++k) {
    const TangentGaussian g(covariances[k], component_name(k));
    g.log_densities(tangents[k], logp.col(k));
    logp.col(k).array() += priors(k) > 0.0 ? std::log(priors(k)) : -std::numeric_limits<double>::infinity();
  }
  Eigen::ArrayXd top = logp.col(0).array();
  for (int k = 1; k < k_count; ++k) top = top.max(logp.col(k).array());
  top = top.unaryExpr([](double v) { return std::isfinite(v) ? v : 0.0; });
  Eigen::ArrayXd sum = Eigen::ArrayXd::Zero(n);
  for (int k = 0; k < k_count; ++k) {
    logp.col(k) =
        (logp.col(k).array() - top).unaryExpr([](double v) { return v < kExpFloor ? 0.0 : std::exp(v); });
    sum += logp.col(k).array();
  }
  if (resp) resp->array().colwise() *= sum.inverse();
  return (top + sum.log()).sum();
}

double uniform01(std::mt19937& rng) { return static_cast<double>(rng()) / 4294967296.0; }

// EM state: the parameters plus, for each component, the tangent vectors of all points at its mean.
class Em {
 public:
  Em(const ProductManifold& m, const MatrixXd& x, const GmmFitOptions& opt)
      : m_(m),
        x_(x),
        opt_(opt),
        n_(static_cast<int>(x.cols())),
        k_(opt.components),
        d_(m.tangent_size()),
        means_(k_, VectorXd::Zero(m.point_size())),
        covs_(k_, MatrixXd::Identity(d_, d_)),
        priors_(VectorXd::Constant(k_, 1.0 / k_)),
        tangents_(k_, MatrixXd(d_, n_)),
        trial_tangents_(k_, MatrixXd(d_, n_)),
        loadings_(k_, 0.0),
        resp_(n_, k_),
        step_(d_),
        next_mean_(m.point_size()),
        candidate_(d_, n_),
        densities_(n_) {}

  // K contiguous groups of equal size after sorting by the first coordinate.
  void init_time_bins() {
    if (m_.factors().front().kind != Factor::Kind::Euclidean) {
      throw InvalidInput("fit_gmm: time-bin initialisation needs a Euclidean first factor (time)");
    }
    std::vector<int> order(n_);
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [this](int a, int b) { return x_(0, a) < x_(0, b); });
    std::vector<int> labels(n_);
    for (int j = 0; j < n_; ++j) labels[order[j]] = static_cast<int>(static_cast<long long>(j) * k_ / n_);
    for (int k = 0; k < k_; ++k) {
      const VectorXd w = one_hot(labels, k);
      means_[k] = x_ * w / w.sum();  // arithmetic start: the SPD cone is convex
    }
    fit_assignment(labels);
  }

  // k-means++ seeding with the manifold distance, then Lloyd iterations with iterated tangent-space means.
  void init_kmeans(std::uint32_t seed) {
    std::mt19937 rng(seed);
    means_[0] = x_.col(std::min(n_ - 1, static_cast<int>(uniform01(rng) * n_)));
    VectorXd d2(n_);
    for (int i = 0; i < n_; ++i) d2(i) = m_.distance_squared(means_[0], x_.col(i));
    for (int k = 1; k < k_; ++k) {
      const double total = d2.sum();
      int pick = std::min(n_ - 1, static_cast<int>(uniform01(rng) * n_));
      if (total > 0.0) {
        const double target = uniform01(rng) * total;
        double acc = 0.0;
        for (pick = 0; pick < n_ - 1; ++pick) {
          acc += d2(pick);
          if (acc > target) break;
        }
      }
      means_[k] = x_.col(pick);
      for (int i = 0; i < n_; ++i) d2(i) = std::min(d2(i), m_.distance_squared(means_[k], x_.col(i)));
    }
    std::vector<int> labels = nearest();
    for (int it = 0; it < kLloydIterations; ++it) {
      for (int k = 0; k < k_; ++k) assignment_mean(labels, k);
      std::vector<int> next = nearest();
      if (next == labels) break;
      labels = std::move(next);
    }
    fit_assignment(labels);
  }

  // E-step (Eq:SPD_Estep): responsibilities and the log-likelihood of the current parameters.
  double e_step() { return mixture_log_likelihood(tangents_, priors_, covs_, &resp_); }

  // M-step (Eq:SPD_GMM) from the responsibilities of the last E-step, as a generalised EM: each candidate
  // below is kept only if it raises the expected log-density Q_k of its component, so the log-likelihood
  // cannot decrease. Candidates: the covariance re-estimated at the current mean (the regularised estimate
  // S + regularization I is not Q's maximiser, and can lower Q when S is nearly singular), then each step
  // of the iterated tangent-space mean, warm-started from the previous mean, with the covariance
  // re-estimated at it; the iteration stops at the first step that would lower Q (the weighted Karcher
  // mean maximises Q only for an isotropic covariance), after mean_max_iterations steps, or when the step
  // is below mean_tolerance. Q_k comes from the weighted scatter of the tangents
  // (TangentGaussian::expected_log_density), or point by point as the E-step evaluates it once a
  // covariance is too ill-conditioned for the scatter's (exceeds_scatter_accuracy); the tangents at the
  // kept mean are reused by the next E-step.
  void m_step() {
    for (int k = 0; k < k_; ++k) {
      const VectorXd w = resp_.col(k);
      const double nk = w.sum();
      priors_(k) = nk / n_;
      if (nk <= kMinWeight) {
        estimate_covariance(k, nk);
        keep_candidate_covariance(k);
        continue;
      }
      weighted_scatter(tangents_[k], w, scatter_);
      const TangentGaussian kept(covs_[k], component_name(k));
      bool by_points = exceeds_scatter_accuracy(kept, covs_[k]);
      double best = by_points ? pointwise_q(kept, tangents_[k], w) : kept.expected_log_density(scatter_, nk);
      const auto covariance_raises_q = [&](const MatrixXd& tangents) {  // covariance re-estimated at tangents
        estimate_covariance(k, nk);
        if (!by_points && exceeds_scatter_accuracy(candidate_density_, candidate_cov_)) {
          by_points = true;
          best = pointwise_q(TangentGaussian(covs_[k], component_name(k)), tangents_[k], w);
        }
        const double q = by_points ? pointwise_q(candidate_density_, tangents, w)
                                   : candidate_density_.expected_log_density(scatter_, nk);
        if (q < best) return false;
        best = q;
        keep_candidate_covariance(k);
        return true;
      };
      covariance_raises_q(tangents_[k]);
      iterate_mean(means_[k], x_, w, nk, opt_.mean_max_iterations, tangents_[k],
                   [&](const MatrixXd& tangents) {
                     weighted_scatter(tangents, w, scatter_);
                     return covariance_raises_q(tangents);
                   });
    }
  }

  // The M-step of Eq:SPD_GMM as printed, from the responsibilities of the last E-step: pi_k = N_k / N;
  // the mean's Gauss-Newton iteration Xi_k <- Exp_{Xi_k}(sum_i p(k|X_i) Log_{Xi_k}(X_i) / N_k), run exactly
  // mean_max_iterations times from the previous mean (the authors' example: nbIter steps per M-step);
  // then S_k = sum_i p(k|X_i) Log_{Xi_k}(X_i) Log_{Xi_k}(X_i)^T / N_k at that mean, plus regularization I.
  // No step is refused; a Log that fails in double precision throws ComputationError naming the component.
  void paper_m_step() {
    for (int k = 0; k < k_; ++k) {
      const VectorXd w = resp_.col(k);
      const double nk = w.sum();
      priors_(k) = nk / n_;
      if (nk > kMinWeight) {
        for (int it = 0; it < opt_.mean_max_iterations; ++it) {
          step_.noalias() = tangents_[k] * w;
          step_ /= nk;
          m_.exp(means_[k], step_, next_mean_);
          means_[k].swap(next_mean_);
          if (!tangents_at(means_[k], x_, tangents_[k])) {
            throw ComputationError("fit_gmm: " + component_name(k) +
                                   ": Log of the data at its mean fails in double precision (ellipsoids of "
                                   "condition number from about 1e12 on)");
          }
        }
        weighted_scatter(tangents_[k], w, scatter_);
      }
      estimate_covariance(k, nk);
      keep_candidate_covariance(k);
    }
  }

  Gmm model() const { return Gmm{m_, priors_, means_, covs_}; }

  // Replaces the parameters by `candidate` if its log-likelihood exceeds ll, which then becomes it, with
  // the tangents and responsibilities at it; false, changing nothing, if it does not, if a covariance is
  // below the regularization floor (keeps_regularization), or where a Log or a covariance's Cholesky factor
  // fails in double precision.
  bool adopt_if_better(Gmm& candidate, double& ll) {
    for (int k = 0; k < k_; ++k)
      if (!keeps_regularization(candidate.covariances[k])) return false;
    for (int k = 0; k < k_; ++k)
      if (!tangents_at(candidate.means[k], x_, trial_tangents_[k])) return false;
    double trial = 0.0;
    try {  // the floor's factor can exist where the covariance's own fails, at the edge of double precision
      trial = mixture_log_likelihood(trial_tangents_, candidate.priors, candidate.covariances, &trial_resp_);
    } catch (const ComputationError&) {
      return false;
    }
    if (!(trial > ll)) return false;
    ll = trial;
    means_.swap(candidate.means);
    covs_.swap(candidate.covariances);
    priors_.swap(candidate.priors);
    tangents_.swap(trial_tangents_);
    resp_.swap(trial_resp_);
    return true;
  }
  /// The fraction by which component k's variances were raised to make its covariance positive definite
  /// in double precision (estimate_covariance); 0 if they were not.
  double loading(int k) const { return loadings_[k]; }

 private:
  static constexpr int kLloydIterations = 20;
  static constexpr int kInitMeanIterations = 20;  // the initial means are iterated to mean_tolerance
  static constexpr double kMinWeight = 1e-10;
  static constexpr double kMaxLoading = 1e-6;       // see estimate_covariance
  static constexpr double kScatterCondition = 1e8;  // see exceeds_scatter_accuracy

  VectorXd one_hot(const std::vector<int>& labels, int k) const {
    VectorXd w(n_);
    for (int i = 0; i < n_; ++i) w(i) = labels[i] == k ? 1.0 : 0.0;
    return w;
  }

  std::vector<int> nearest() const {
    std::vector<int> labels(n_, 0);
    for (int i = 0; i < n_; ++i) {
      double best = std::numeric_limits<double>::infinity();
      for (int k = 0; k < k_; ++k) {
        const double d = m_.distance_squared(means_[k], x_.col(i));
        if (d < best) best = d, labels[i] = k;
      }
    }
    return labels;
  }

  // True if Q_k from the weighted scatter may differ from the E-step's pointwise sum by more than about
  // N_k 1e-8: the difference grows as N_k eps times the condition number of the covariance's correlation
  // matrix, estimated here by its lower bound max_a cov_aa / L_aa^2 (the variance of coordinate a over its
  // variance given the coordinates before it; L the Cholesky factor). On ellipsoids of condition 1e5 to 1e8
  // that bound reached 9e15, and steps kept on the scatter's Q lowered LL by up to 112.
  static bool exceeds_scatter_accuracy(const TangentGaussian& g, const MatrixXd& cov) {
    return (cov.diagonal().array() / g.lower().diagonal().array().square()).maxCoeff() > kScatterCondition;
  }

  // True if cov - regularization I / 2 is positive definite. Every covariance of the M-step exceeds
  // regularization I (scatter / N_k + regularization I); overrelaxing a shrinking covariance past that
  // could collapse a component onto its data, which the regularization is there to prevent. Half of it is
  // the floor kept: where the data spans fewer dimensions than the tangent space (3x3 demonstrations), the
  // M-step's covariances have eigenvalues at the regularization, and every candidate would fail the full
  // floor by rounding.
  bool keeps_regularization(const MatrixXd& cov) {
    floor_ = cov;
    floor_.diagonal().array() -= 0.5 * opt_.regularization;
    floor_factor_.compute(floor_);
    return floor_factor_.info() == Eigen::Success &&
           (floor_factor_.matrixLLT().diagonal().array() > 0.0).all();
  }

  // Q_k = sum_i w_i log N(u_i | 0, cov) point by point, as the E-step evaluates it.
  double pointwise_q(const TangentGaussian& g, const MatrixXd& tangents, const VectorXd& w) {
    g.log_densities(tangents, densities_);
    return w.dot(densities_);
  }

  // candidate_cov_ = scatter_ / N_k + regularization I (Eq:SPD_GMM), regularization I alone for a
  // component without data, factorised into candidate_density_. In the Mandel coordinates at an
  // ill-conditioned mean, the covariance of ellipsoids turning about it has a correlation matrix of
  // condition up to the mean's squared condition times that of the whitened data (ellipsoids of condition
  // 2e6: 2.4e16 in extended precision), so its Cholesky factor can fail in double precision although the
  // estimate is positive semi-definite. Then each variance is raised by the smallest fraction d eps 10^j that
  // makes the factor exist (candidate_loading_; d eps sufficed on all such data); beyond kMaxLoading that
  // would change the model rather than round it, and the data has collapsed.
  void estimate_covariance(int k, double nk) {
    if (nk > kMinWeight) {
      candidate_cov_ = scatter_ / nk;
    } else {
      candidate_cov_.setZero(d_, d_);
    }
    candidate_cov_.diagonal().array() += opt_.regularization;
    candidate_loading_ = 0.0;
    if (candidate_density_.factorize(candidate_cov_)) return;
    variances_ = candidate_cov_.diagonal();
    for (double f = d_ * std::numeric_limits<double>::epsilon(); f <= kMaxLoading; f *= 10.0) {
      candidate_cov_.diagonal() = (1.0 + f) * variances_;
      if (candidate_density_.factorize(candidate_cov_)) {
        candidate_loading_ = f;
        return;
      }
    }
    throw ComputationError("fit_gmm: " + component_name(k) +
                           ": covariance is not positive definite even with its variances raised by " +
                           str(kMaxLoading) + " (collapsed data?); use a positive regularization");
  }

  void keep_candidate_covariance(int k) {
    covs_[k].swap(candidate_cov_);
    loadings_[k] = candidate_loading_;
  }

  // Xi_k <- the iterated tangent-space mean of the points labelled k, started from Xi_k (unchanged if
  // none is).
  void assignment_mean(const std::vector<int>& labels, int k) {
    std::vector<Eigen::Index> members;
    for (int i = 0; i < n_; ++i)
      if (labels[i] == k) members.push_back(i);
    if (members.empty()) return;
    const MatrixXd own = x_(Eigen::all, members);
    MatrixXd at_mean(d_, own.cols());
    initial_tangents(k, own, at_mean);
    iterate_mean(means_[k], own, VectorXd::Ones(own.cols()), static_cast<double>(own.cols()),
                 kInitMeanIterations, at_mean, [](const MatrixXd&) { return true; });
  }

  // Means and covariances of hard assignments, the mean iteration started from means_[k].
  void fit_assignment(const std::vector<int>& labels) {
    for (int k = 0; k < k_; ++k) {
      assignment_mean(labels, k);
      initial_tangents(k, x_, tangents_[k]);
      const VectorXd w = one_hot(labels, k);
      weighted_scatter(tangents_[k], w, scatter_);
      estimate_covariance(k, w.sum());
      keep_candidate_covariance(k);
      priors_(k) = w.sum() / n_;
    }
  }

  // Log_mean of the points into out; false where double precision cannot take it (a whitened point or the
  // mean not positive definite after rounding: ellipsoids of condition from about 1e12 on).
  bool tangents_at(const VectorXd& mean, const MatrixXd& points, MatrixXd& out) const {
    try {
      compute_tangents(m_, mean, points, out);
      return true;
    } catch (const InvalidInput&) {
      return false;
    }
  }

  // Log at component k's initial mean of the points into out; throws ComputationError where it fails.
  void initial_tangents(int k, const MatrixXd& points, MatrixXd& out) const {
    if (tangents_at(means_[k], points, out)) return;
    throw ComputationError("fit_gmm: " + component_name(k) +
                           ": Log of the data at its initial mean fails in double precision (ellipsoids "
                           "of condition number from about 1e12 on); use better conditioned ellipsoids");
  }

  // mean <- Exp_mean(sum_i w_i Log_mean(x_i) / N_k), at most `steps` times, until the update is small or
  // the candidate is refused: keep(tangents at the candidate) is false or they cannot be computed
  // (tangents_at); `tangents` holds Log_mean of the points on entry and is kept at the final mean.
  template <class Keep>
  void iterate_mean(VectorXd& mean, const MatrixXd& points, const VectorXd& w, double nk, int steps,
                    MatrixXd& tangents, const Keep& keep) {
    for (int it = 0; it < steps; ++it) {
      step_.noalias() = tangents * w;
      step_ /= nk;
      if (step_.norm() <= opt_.mean_tolerance * std::max(1.0, mean.norm())) return;
      m_.exp(mean, step_, next_mean_);
      candidate_.resize(d_, points.cols());
      if (!tangents_at(next_mean_, points, candidate_) || !keep(candidate_)) return;
      mean.swap(next_mean_);
      tangents.swap(candidate_);
    }
  }

  const ProductManifold& m_;
  const MatrixXd& x_;
  const GmmFitOptions& opt_;
  int n_, k_, d_;
  std::vector<VectorXd> means_;
  std::vector<MatrixXd> covs_;
  VectorXd priors_;
  std::vector<MatrixXd> tangents_, trial_tangents_;  // at the means, and at a candidate's (adopt_if_better)
  std::vector<double> loadings_;                     // loading() of each component
  MatrixXd resp_, trial_resp_;
  VectorXd step_, next_mean_;          // a mean step and the candidate mean it gives
  MatrixXd candidate_;                 // the tangents at the candidate mean
  MatrixXd scatter_, candidate_cov_;   // the tangents' weighted scatter, its covariance
  TangentGaussian candidate_density_;  // N(0, candidate_cov_)
  double candidate_loading_ = 0.0;     // the loading of candidate_cov_
  VectorXd variances_;                 // candidate_cov_'s diagonal before loading
  VectorXd densities_;                 // log densities of the points (pointwise_q)
  MatrixXd floor_;                     // a covariance minus regularization I / 2
  Eigen::LLT<MatrixXd> floor_factor_;  // its Cholesky factor (keeps_regularization)
};

constexpr double kFirstOverrelaxation = 2.0, kMaxOverrelaxation = 1024.0;

void check_options(const GmmFitOptions& o) {
  if (o.components < 1)
    throw InvalidInput("fit_gmm: components is " + str(static_cast<long long>(o.components)) +
                       ", expected >= 1");
  if (!std::isfinite(o.regularization) || o.regularization < 0.0) {
    throw InvalidInput("fit_gmm: regularization is " + str(o.regularization) + ", expected finite and >= 0");
  }
  if (!std::isfinite(o.tolerance) || o.tolerance < 0.0) {
    throw InvalidInput("fit_gmm: tolerance is " + str(o.tolerance) + ", expected finite and >= 0");
  }
  if (o.max_iterations < 0 || o.mean_max_iterations < 1) {
    throw InvalidInput("fit_gmm: max_iterations must be >= 0 and mean_max_iterations >= 1");
  }
  if (!std::isfinite(o.mean_tolerance) || o.mean_tolerance < 0.0) {
    throw InvalidInput("fit_gmm: mean_tolerance is " + str(o.mean_tolerance) + ", expected finite and >= 0");
  }
}

}  // namespace

void validate(const Gmm& model) {
  const ProductManifold& m = model.manifold;
  const int k_count = model.components();
  if (k_count < 1) throw InvalidInput("Gmm: no components");
  if (static_cast<int>(model.means.size()) != k_count ||
      static_cast<int>(model.covariances.size()) != k_count) {
    throw InvalidInput("Gmm: " + str(static_cast<long long>(k_count)) + " priors but " +
                       str(static_cast<long long>(model.means.size())) + " means and " +
                       str(static_cast<long long>(model.covariances.size())) + " covariances");
  }
  if (!model.priors.allFinite() || (model.priors.array() < 0.0).any() ||
      std::abs(model.priors.sum() - 1.0) > 1e-9) {
    throw InvalidInput("Gmm: priors must be non-negative and sum to 1");
  }
  const int d = m.tangent_size();
  for (int k = 0; k < k_count; ++k) {
    const std::string what = "Gmm: component " + str(static_cast<long long>(k));
    MatrixXd mean = model.means[k];
    if (mean.rows() != m.point_size()) {
      throw InvalidInput(what + ": mean has length " + str(static_cast<long long>(mean.rows())) +
                         ", expected " + str(static_cast<long long>(m.point_size())));
    }
    check_points(m, mean, what + ": mean");
    const MatrixXd& c = model.covariances[k];
    if (c.rows() != d || c.cols() != d) {
      throw InvalidInput(what + ": covariance is " + str(static_cast<long long>(c.rows())) + "x" +
                         str(static_cast<long long>(c.cols())) + ", expected " +
                         str(static_cast<long long>(d)) + "x" + str(static_cast<long long>(d)));
    }
    try {
      const TangentGaussian g(c, what);
    } catch (const ComputationError& e) {
      throw InvalidInput(e.what());
    }
  }
}

GmmFitResult fit_gmm(const ProductManifold& manifold, const MatrixXd& points, const GmmFitOptions& options) {
  check_options(options);
  check_points(manifold, points, "fit_gmm");
  if (points.cols() < options.components) {
    throw InvalidInput("fit_gmm: " + str(static_cast<long long>(points.cols())) + " points for " +
                       str(static_cast<long long>(options.components)) +
                       " components; need at least as many points as components");
  }
  Em em(manifold, points, options);
  if (options.init == GmmInit::TimeBins) {
    em.init_time_bins();
  } else {
    em.init_kmeans(options.seed);
  }
  std::vector<double> history{em.e_step()};
  int iterations = 0, paper_iterations = 0;
  bool converged = false;
  bool paper_phase = true;            // see GmmFitOptions::overrelaxation
  double eta = kFirstOverrelaxation;  // the overrelaxation's step
  std::optional<Gmm> before;
  while (paper_phase ? paper_iterations < options.max_iterations
                     : iterations - paper_iterations < options.max_iterations) {
    if (paper_phase) {
      em.paper_m_step();
    } else {
      before = em.model();
      em.m_step();
    }
    double ll = em.e_step();
    if (!paper_phase) {
      bool better = false;
      try {
        Gmm trial = overrelax(*before, em.model(), eta);
        better = em.adopt_if_better(trial, ll);
      } catch (const InvalidInput&) {  // Log between ill-conditioned means failing in double precision
      }
      eta = better ? std::min(2.0 * eta, kMaxOverrelaxation) : kFirstOverrelaxation;
    }
    history.push_back(ll);
    ++iterations;
    if (paper_phase) ++paper_iterations;
    const double prev = history[history.size() - 2], cur = history.back();
    const bool within = options.tolerance > 0.0 &&
                        std::abs(cur - prev) <=
                            options.tolerance * std::max(std::abs(prev), static_cast<double>(points.cols()));
    if (paper_phase && options.overrelaxation && (within || paper_iterations == options.max_iterations)) {
      paper_phase = false;
    } else if (within) {
      converged = true;
      break;
    }
  }
  GmmFitResult result{em.model(), std::move(history), iterations, paper_iterations, converged, false, {}};
  const int d = manifold.tangent_size();
  for (int k = 0; k < result.model.components(); ++k) {
    const std::string name = component_name(k);
    if (em.loading(k) > 0.0) {
      result.warnings.push_back(name + ": variances raised by a fraction " + str(em.loading(k)) +
                                " to keep the covariance positive definite in double precision (its mean "
                                "is ill-conditioned)");
    }
    if (result.model.priors(k) == 0.0) {
      result.warnings.push_back(name + " received no data; its covariance is the regularization term");
      result.regularization_dominated = true;
      continue;
    }
    const double spread = result.model.covariances[k].trace() - d * options.regularization;
    if (spread <= d * options.regularization) {
      result.regularization_dominated = true;
      result.warnings.push_back(name + ": data spread (covariance trace " + str(spread) +
                                ") is not above the regularization (" + str(d * options.regularization) +
                                "); its covariance is dominated by the regularization term");
    }
  }
  return result;
}

double log_likelihood(const Gmm& model, const MatrixXd& points) {
  validate(model);
  check_points(model.manifold, points, "log_likelihood");
  if (points.cols() == 0) return 0.0;
  std::vector<MatrixXd> tangents(model.components(), MatrixXd(model.manifold.tangent_size(), points.cols()));
  for (int k = 0; k < model.components(); ++k)
    compute_tangents(model.manifold, model.means[k], points, tangents[k]);
  return mixture_log_likelihood(tangents, model.priors, model.covariances, nullptr);
}

int free_parameters(const Gmm& model) {
  const int d = model.manifold.tangent_size();
  return model.components() - 1 + model.components() * (d + d * (d + 1) / 2);
}

double bic(const Gmm& model, double log_likelihood, int n_points) {
  if (n_points < 1)
    throw InvalidInput("bic: n_points is " + str(static_cast<long long>(n_points)) + ", expected >= 1");
  return -2.0 * log_likelihood + free_parameters(model) * std::log(static_cast<double>(n_points));
}

GmmSelection fit_gmm_bic(const ProductManifold& manifold, const MatrixXd& points, int min_components,
                         int max_components, GmmFitOptions options) {
  if (min_components < 1 || max_components < min_components) {
    throw InvalidInput("fit_gmm_bic: component range [" + str(static_cast<long long>(min_components)) + ", " +
                       str(static_cast<long long>(max_components)) + "] is empty or starts below 1");
  }
  std::optional<GmmFitResult> best;
  double best_score = std::numeric_limits<double>::infinity();
  std::vector<int> ks;
  std::vector<double> scores;
  for (int k = min_components; k <= max_components; ++k) {
    options.components = k;
    GmmFitResult fit = fit_gmm(manifold, points, options);
    const double score = bic(fit.model, fit.log_likelihood.back(), static_cast<int>(points.cols()));
    ks.push_back(k);
    scores.push_back(score);
    if (!best || score < best_score) {
      best_score = score;
      best = std::move(fit);
    }
  }
  return GmmSelection{std::move(*best), std::move(ks), std::move(scores)};
}

}  // namespace manip::learning
