#include "manip/learning/gmr.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <utility>

#include "manip/error.hpp"
#include "manip/learning/gmr_jacobian.hpp"
#include "manip/spd/geometry.hpp"
#include "manip/spd/mandel.hpp"

namespace manip::learning {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using spd::Factor;
using spd::ProductManifold;

namespace {

using ConstSquare = Eigen::Map<const MatrixXd>;

// Components whose responsibility h_k is below this contribute nothing measurable and are skipped.
constexpr double kNegligibleResponsibility = 1e-14;
// Gmr::extrapolate_step: the cosine above which two successive steps count as aligned, and the largest
// ratio r extrapolated (a step of at most 1 / (1 - r) = 10 times the update).
constexpr double kAligned = 0.99;
constexpr double kMaxRatio = 0.9;
// Gmr::regress: halvings of a step whose residual is not smaller before the iteration counts as stalled,
// and the rounding floor of the residual, this many times machine epsilon times the largest condition of
// the estimate and of the active components' means (the Log's relative accuracy, Chart::log_and_transport).
constexpr int kMaxHalvings = 30;
constexpr double kRounding = 16.0 * std::numeric_limits<double>::epsilon();
// Gmr::newton_step and its line search: the Jacobian's reciprocal condition below which it counts as
// singular, the fraction of the residual norm's predicted decrease that a step must achieve (Armijo's
// rule: along the Newton direction the norm falls at rate norm per unit step), and its halvings before the
// iteration falls back to the fixed-point step.
constexpr double kSingular = 1e3 * std::numeric_limits<double>::epsilon();
constexpr double kNewtonSufficientDecrease = 1e-4;
constexpr int kNewtonHalvings = 8;
// Gmr::solve: the fixed-point step's residual ratio above which (or a shortened step) the query goes on
// with Newton steps. Well-conditioned queries contract by 1e-2 or more per step and never compute the
// Jacobian (which tripled their time).
constexpr double kSlow = 0.5;
// Gmr::follow_homotopy: the first increment of the homotopy parameter, the smallest before it gives up,
// and the iterations allowed to each increment.
constexpr double kHomotopyStep = 0.25;
constexpr double kMinHomotopyStep = 1.0 / 1024.0;
constexpr int kHomotopyIterations = 10;
// Gmr::regress: the iterations from the most responsible component's mean before the continuation.
constexpr int kDirectIterations = 20;

// The condition number of an SPD matrix (2-norm), from its eigenvalues; allocates nothing.
double condition(MatrixRef x) {
  const Eigen::SelfAdjointEigenSolver<SymMatrix> eigen(SymMatrix(x), Eigen::EigenvaluesOnly);
  return eigen.eigenvalues().maxCoeff() / eigen.eigenvalues().minCoeff();
}

std::vector<int> validated_outputs(const Gmm& model, const std::vector<int>& inputs) {
  validate(model);
  return output_factors(model.manifold, inputs);
}

// Indices of the listed factors' entries in a flat point (tangent = false) or tangent vector (tangent =
// true).
std::vector<int> entries(const ProductManifold& m, const std::vector<int>& factors, bool tangent) {
  std::vector<int> idx;
  for (int f : factors) {
    const Factor& fac = m.factors()[f];
    const int offset = tangent ? m.tangent_offset(f) : m.point_offset(f);
    const int size = tangent ? fac.tangent_size() : fac.point_size();
    for (int i = 0; i < size; ++i) idx.push_back(offset + i);
  }
  return idx;
}

// Row (i, j) of a Mandel coordinate and its scale s: 1 on the diagonal, sqrt2 off it (Eq:MandelVector).
struct MandelEntry {
  int i, j;
  double s;
};
using MandelTable = std::array<MandelEntry, kMaxMandelDim>;

constexpr MandelTable mandel_table(int d) {
  MandelTable t{};
  for (int r = 0; r < mandel::size(d); ++r) {
    const auto [i, j] = mandel::index(d, r);
    t[r] = {i, j, i == j ? 1.0 : std::numbers::sqrt2};
  }
  return t;
}

// Mandel matrix of U -> E U E^T (Eq:MandelVector) in closed form, the entries of mandel::matrix_of for this
// map: T(r, c) = s_r s_c (E_ia E_jb + E_ib E_ja) / 2 for r = (i, j), c = (a, b). D > 0: for D x D factors
// on fixed-size types, the table built at compile time; D = Eigen::Dynamic: any size.
template <int D>
void congruence_matrix(const SymMatrix& e, Eigen::Ref<MatrixXd> out) {
  constexpr bool kAny = D == Eigen::Dynamic;
  constexpr int kN = kAny ? Eigen::Dynamic : mandel::size(D), kMaxD = kAny ? kMaxSpdDim : D,
                kMaxN = kAny ? kMaxMandelDim : kN;
  static constexpr MandelTable kFixed = mandel_table(kAny ? 1 : D);
  const int d = kAny ? static_cast<int>(e.rows()) : D, n = mandel::size(d);
  MandelTable runtime;
  const MandelEntry* index = kFixed.data();
  if constexpr (kAny) index = (runtime = mandel_table(d)).data();
  const Eigen::Map<const Eigen::Matrix<double, D, D, 0, kMaxD, kMaxD>> f(e.data(), d, d);
  Eigen::Matrix<double, kN, kN, 0, kMaxN, kMaxN> t(n, n);
  for (int c = 0; c < n; ++c) {
    for (int r = 0; r < n; ++r) {
      const MandelEntry row = index[r], col = index[c];
      t(r, c) = 0.5 * row.s * col.s * (f(row.i, col.i) * f(row.j, col.j) + f(row.i, col.j) * f(row.j, col.i));
    }
  }
  out = t;
}

// cov += h (T C T^T + delta delta^T) for n x n matrices (n = cov.rows(), M = n or Eigen::Dynamic), on
// fixed-size types for the output sizes of one 2x2 or 3x3 SPD factor.
template <int M>
void add_component(double h, const MatrixXd& t, const MatrixXd& c, const double* delta, MatrixXd& work,
                   MatrixXd& cov) {
  using Square = Eigen::Matrix<double, M, M>;
  const Eigen::Index n = cov.rows();
  const Eigen::Map<const Square> tm(t.data(), n, n), cm(c.data(), n, n);
  const Eigen::Map<const Eigen::Matrix<double, M, 1>> dm(delta, n);
  Eigen::Map<Square> wm(work.data(), n, n), covm(cov.data(), n, n);
  wm.noalias() = tm * cm;
  covm.noalias() += h * wm * tm.transpose();
  covm.noalias() += h * dm * dm.transpose();
}

}  // namespace

std::vector<int> output_factors(const ProductManifold& m, const std::vector<int>& inputs) {
  const int f_count = static_cast<int>(m.factors().size());
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    if (inputs[i] < 0 || inputs[i] >= f_count || (i > 0 && inputs[i] <= inputs[i - 1])) {
      throw InvalidInput("Gmr: input factor indices must be strictly increasing in [0, " +
                         std::to_string(f_count) + "); got " + std::to_string(inputs[i]) + " at position " +
                         std::to_string(i));
    }
  }
  if (inputs.empty()) throw InvalidInput("Gmr: no input factor");
  std::vector<int> outputs;
  for (int f = 0, j = 0; f < f_count; ++f) {
    if (j < static_cast<int>(inputs.size()) && inputs[j] == f) {
      ++j;
    } else {
      outputs.push_back(f);
    }
  }
  if (outputs.empty()) throw InvalidInput("Gmr: every factor is an input; no output factor is left");
  return outputs;
}

ProductManifold sub_manifold(const ProductManifold& m, const std::vector<int>& factors) {
  std::vector<Factor> selected;
  for (int f : factors) {
    if (f < 0 || f >= static_cast<int>(m.factors().size())) {
      throw InvalidInput("sub_manifold: factor index " + std::to_string(f) + " out of range [0, " +
                         std::to_string(m.factors().size()) + ")");
    }
    selected.push_back(m.factors()[f]);
  }
  if (selected.empty()) throw InvalidInput("sub_manifold: no factor selected");
  return ProductManifold(std::move(selected));
}

Gmr::Gmr(const Gmm& model, std::vector<int> input_factors, const GmrOptions& options)
    : input_factors_(std::move(input_factors)),
      output_factors_(validated_outputs(model, input_factors_)),
      input_manifold_(sub_manifold(model.manifold, input_factors_)),
      output_manifold_(sub_manifold(model.manifold, output_factors_)),
      options_(options) {
  if (options_.max_iterations < 0 || !std::isfinite(options_.tolerance) || options_.tolerance < 0.0) {
    throw InvalidInput("Gmr: max_iterations must be >= 0 and tolerance finite and >= 0");
  }
  const ProductManifold& m = model.manifold;
  const std::vector<int> pin = entries(m, input_factors_, false), pout = entries(m, output_factors_, false);
  const std::vector<int> tin = entries(m, input_factors_, true), tout = entries(m, output_factors_, true);
  const int k_count = model.components();
  for (int k = 0; k < k_count; ++k) {
    const MatrixXd& s = model.covariances[k];
    const MatrixXd s_ii = s(tin, tin), s_io = s(tin, tout), s_oo = s(tout, tout);
    Component c;
    c.mean_in = model.means[k](pin);
    c.mean_out = model.means[k](pout);
    c.input_density = TangentGaussian(s_ii, "Gmr: input covariance of component " + std::to_string(k));
    c.regression = Eigen::LLT<MatrixXd>(s_ii).solve(s_io).transpose();
    c.conditional = s_oo - c.regression * s_io;
    c.conditional = 0.5 * (c.conditional + c.conditional.transpose()).eval();
    c.log_prior =
        model.priors(k) > 0.0 ? std::log(model.priors(k)) : -std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < output_factors_.size(); ++i) {
      const Factor& f = m.factors()[output_factors_[i]];
      if (f.kind == Factor::Kind::Spd)
        c.condition = std::max(
            c.condition,
            condition(ConstSquare(model.means[k].data() + m.point_offset(output_factors_[i]), f.dim, f.dim)));
    }
    components_.push_back(std::move(c));
  }
  const int d_in = input_manifold_.tangent_size(), d_out = output_manifold_.tangent_size();
  prediction_.mean = VectorXd::Zero(output_manifold_.point_size());
  prediction_.covariance = MatrixXd::Zero(d_out, d_out);
  prediction_.responsibilities = VectorXd::Zero(k_count);
  log_h_ = VectorXd::Zero(k_count);
  v_ = VectorXd::Zero(d_in);
  work_ = VectorXd::Zero(d_in);
  step_ = VectorXd::Zero(d_out);
  direction_ = VectorXd::Zero(d_out);
  previous_step_ = VectorXd::Zero(d_out);
  last_residual_ = VectorXd::Zero(d_out);
  root_ = VectorXd::Zero(output_manifold_.point_size());
  stalled_ = VectorXd::Zero(output_manifold_.point_size());
  next_ = VectorXd::Zero(output_manifold_.point_size());
  b_ = MatrixXd::Zero(d_out, k_count);
  delta_ = MatrixXd::Zero(d_out, k_count);
  transport_ = MatrixXd::Zero(d_out, d_out);
  product_ = MatrixXd::Zero(d_out, d_out);
  for (const Factor& f : output_manifold_.factors()) spd_outputs_ += f.kind == Factor::Kind::Spd ? 1 : 0;
  active_.assign(static_cast<std::size_t>(k_count), 0);
  for (const Factor& f : output_manifold_.factors()) {
    if (f.kind != Factor::Kind::Spd) continue;
    points_.push_back(MatrixXd::Zero(f.point_size(), k_count));
    tangents_.push_back(MatrixXd::Zero(f.tangent_size(), k_count));
    updates_.push_back(MatrixXd::Zero(f.tangent_size(), k_count));
  }
  roots_.assign(static_cast<std::size_t>(k_count * spd_outputs_), SymMatrix::Identity(1, 1));
  estimate_charts_.resize(static_cast<std::size_t>(spd_outputs_));
}

void Gmr::update_delta(VectorRef mean) {
  const ProductManifold& m = output_manifold_;
  const int k_count = static_cast<int>(components_.size());
  for (int i = 0, j = 0; i < static_cast<int>(m.factors().size()); ++i) {
    const Factor& f = m.factors()[i];
    const int p = m.point_offset(i), t = m.tangent_offset(i), n = f.tangent_size();
    if (f.kind == Factor::Kind::Euclidean) {
      for (int a = 0; a < active_count_; ++a) {
        const int k = active_[a];
        delta_.col(k).segment(t, n) =
            components_[k].mean_out.segment(p, n) - mean.segment(p, n) + homotopy_ * b_.col(k).segment(t, n);
      }
      continue;
    }
    estimate_charts_[j].log_and_transport_many(points_[j].leftCols(active_count_),
                                               tangents_[j].leftCols(active_count_), updates_[j],
                                               &roots_[j * k_count]);
    for (int a = 0; a < active_count_; ++a) delta_.col(active_[a]).segment(t, n) = updates_[j].col(a);
    ++j;
  }
}

void Gmr::exp_step(VectorRef mean) {
  const ProductManifold& m = output_manifold_;
  for (int i = 0, j = 0; i < static_cast<int>(m.factors().size()); ++i) {
    const Factor& f = m.factors()[i];
    const int p = m.point_offset(i), t = m.tangent_offset(i), n = f.tangent_size();
    if (f.kind == Factor::Kind::Euclidean) {
      next_.segment(p, n) = mean.segment(p, n) + direction_.segment(t, n);
    } else {
      estimate_charts_[j++].advance(direction_.segment(t, n),
                                    Eigen::Map<MatrixXd>(next_.data() + p, f.dim, f.dim));
    }
  }
}

void Gmr::reset_charts(VectorRef mean) {
  const ProductManifold& m = output_manifold_;
  for (int i = 0, j = 0; i < static_cast<int>(m.factors().size()); ++i) {
    const Factor& f = m.factors()[i];
    if (f.kind == Factor::Kind::Spd)
      estimate_charts_[j++].reset(ConstSquare(mean.data() + m.point_offset(i), f.dim, f.dim));
  }
}

void Gmr::residual(VectorRef mean) {
  step_.setZero();
  update_delta(mean);
  const VectorXd& h = prediction_.responsibilities;
  for (int a = 0; a < active_count_; ++a) step_ += h(active_[a]) * delta_.col(active_[a]);
}

std::pair<double, double> Gmr::residual_norm(VectorRef mean, bool with_floor) const {
  const ProductManifold& m = output_manifold_;
  double squared = 0.0, floor = 0.0, components = 1.0;
  if (with_floor) {
    for (int a = 0; a < active_count_; ++a)
      components = std::max(components, components_[active_[a]].condition);
  }
  for (int i = 0, j = 0; i < static_cast<int>(m.factors().size()); ++i) {
    const Factor& f = m.factors()[i];
    const int p = m.point_offset(i), t = m.tangent_offset(i), n = f.tangent_size();
    if (f.kind == Factor::Kind::Euclidean) {
      squared += step_.segment(t, n).squaredNorm() / std::max(1.0, mean.segment(p, n).squaredNorm());
      continue;
    }
    // The affine-invariant norm at the estimate: |A^-1 U A^-T|_F for the base A A^T.
    const SymMatrix& a = estimate_charts_[j++].factor();
    SymMatrix w = a.triangularView<Eigen::Lower>().solve(mandel::mat(step_.segment(t, n)));
    w = a.triangularView<Eigen::Lower>().solve(w.transpose()).eval();
    squared += w.squaredNorm();
    if (with_floor)
      floor = std::max(
          floor, kRounding * std::max(condition(ConstSquare(mean.data() + p, f.dim, f.dim)), components));
  }
  return {std::sqrt(squared), floor};
}

double Gmr::extrapolate_step() {
  const bool first = prediction_.iterations == 0;
  const double pp = previous_step_.squaredNorm(), dot = previous_step_.dot(step_), r = dot / pp;
  previous_step_ = step_;
  const double damping = std::min(1.0, taken_);
  const bool aligned =
      !first && dot >= kAligned * std::sqrt(pp * step_.squaredNorm()) && r > 0.0 && r <= kMaxRatio;
  const double multiplier = aligned ? damping / (1.0 - r) : std::min(1.0, 2.0 * damping);
  direction_ = multiplier * step_;
  return multiplier;
}

bool Gmr::solve(VectorXd& mean, int limit) {
  for (;;) {
    const double norm = residual_norm(mean, false).first;
    if (norm <= options_.tolerance || norm <= residual_norm(mean, true).second) return true;
    if (prediction_.iterations >= limit) return false;
    double multiplier = 1.0;
    bool decreased = false;
    if (newton_ && newton_step()) {
      last_residual_ = step_;
      decreased = line_search(mean, norm, kNewtonSufficientDecrease, kNewtonHalvings, multiplier) < norm;
      if (decreased) {
        previous_step_ = last_residual_;
      } else {  // back to the estimate for the fixed-point step
        reset_charts(mean);
        residual(mean);
      }
    }
    if (!decreased) {
      multiplier = extrapolate_step();
      const double update = multiplier;
      const double end = line_search(mean, norm, 0.0, kMaxHalvings, multiplier);
      decreased = end < norm;
      if (decreased) {
        newton_ = newton_ || multiplier < update || end > kSlow * norm;
        taken_ = multiplier;
      }
    }
    if (!decreased) return false;  // stalled above the tolerance
    mean.swap(next_);
    ++prediction_.iterations;
  }
}

bool Gmr::follow_homotopy(VectorXd& mean) {
  double s = 0.0, increment = kHomotopyStep;
  newton_ = true;
  set_homotopy(0.0);
  reset_charts(mean);
  residual(mean);
  if (!solve(mean, options_.max_iterations)) return false;
  while (s < 1.0 && increment >= kMinHomotopyStep && prediction_.iterations < options_.max_iterations) {
    const double next = std::min(1.0, s + increment);
    root_ = mean;
    set_homotopy(next);
    reset_charts(mean);
    residual(mean);
    if (solve(mean, std::min(options_.max_iterations, prediction_.iterations + kHomotopyIterations))) {
      s = next;
      increment *= 2.0;
    } else {
      mean = root_;
      increment *= 0.5;
    }
  }
  return s == 1.0;
}

void Gmr::set_homotopy(double s) {
  homotopy_ = s;
  for (std::size_t i = 0, j = 0; i < output_manifold_.factors().size(); ++i) {
    const Factor& f = output_manifold_.factors()[i];
    if (f.kind != Factor::Kind::Spd) continue;
    const int t = output_manifold_.tangent_offset(static_cast<int>(i));
    for (int a = 0; a < active_count_; ++a)
      tangents_[j].col(a) = s * b_.col(active_[a]).segment(t, f.tangent_size());
    ++j;
  }
}

bool Gmr::newton_step() {
  const ProductManifold& m = output_manifold_;
  const VectorXd& h = prediction_.responsibilities;
  const int k_count = static_cast<int>(components_.size());
  double weight = 0.0;
  for (int a = 0; a < active_count_; ++a) weight += h(active_[a]);
  for (int i = 0, j = 0; i < static_cast<int>(m.factors().size()); ++i) {
    const Factor& f = m.factors()[i];
    const int t = m.tangent_offset(i), n = f.tangent_size();
    if (f.kind == Factor::Kind::Euclidean) {  // r = sum_k h_k (mu_k + b_k) - weight x: linear in x
      direction_.segment(t, n) = step_.segment(t, n) / weight;
      continue;
    }
    // In coordinates whitened at the estimate (gmr_jacobian.hpp): J w = -A^-1 r A^-T, direction A w A^T.
    const auto a = estimate_charts_[j].factor().triangularView<Eigen::Lower>();
    jacobian_.setZero(n, n);
    for (int c = 0; c < active_count_; ++c) {
      whitened_ = a.solve(mandel::mat(tangents_[j].col(c)));
      whitened_ = a.solve(whitened_.transpose()).eval();
      add_update_jacobian(roots_[j * k_count + c], whitened_, h(active_[c]), jacobian_);
    }
    lu_.compute(jacobian_);
    if (!(lu_.rcond() > kSingular)) return false;
    whitened_ = a.solve(mandel::mat(step_.segment(t, n)));
    whitened_ = a.solve(whitened_.transpose()).eval();
    solution_ = lu_.solve(-mandel::vec(whitened_));
    whitened_ = mandel::mat(solution_);
    whitened_ = (a * whitened_).eval();
    whitened_ = (whitened_ * a.transpose()).eval();
    direction_.segment(t, n) = mandel::vec(whitened_);
    ++j;
  }
  return direction_.allFinite();
}

double Gmr::line_search(VectorRef mean, double norm, double sufficient, int halvings, double& multiplier) {
  for (int halving = 0; halving <= halvings; ++halving) {
    const double fraction = std::ldexp(1.0, -halving);
    if (halving > 0) {
      direction_ *= 0.5;
      reset_charts(mean);
    }
    try {  // an end whose Exp, or a component's Log at it, is not numerically SPD: no decrease
      exp_step(mean);
      residual(next_);
    } catch (const Error&) {
      continue;
    }
    const double end = residual_norm(next_, false).first;
    if (end < (1.0 - sufficient * fraction) * norm) {
      multiplier *= fraction;
      return end;
    }
  }
  return std::numeric_limits<double>::infinity();
}

void Gmr::output_transport_matrix(int a) {
  transport_.setIdentity();
  const ProductManifold& m = output_manifold_;
  for (int i = 0, j = 0; i < static_cast<int>(m.factors().size()); ++i) {
    const Factor& f = m.factors()[i];
    if (f.kind != Factor::Kind::Spd) continue;
    estimate_charts_[j].transport_factor(roots_[j * components_.size() + a], factor_);
    ++j;
    const int t = m.tangent_offset(i);
    const auto congruence = f.dim == 2   ? congruence_matrix<2>
                            : f.dim == 3 ? congruence_matrix<3>
                                         : congruence_matrix<Eigen::Dynamic>;
    congruence(factor_, transport_.block(t, t, f.tangent_size(), f.tangent_size()));
  }
}

const GmrPrediction& Gmr::regress(VectorRef input) {
  if (input.size() != input_manifold_.point_size()) {
    throw InvalidInput("Gmr::regress: input has length " + std::to_string(input.size()) + ", expected " +
                       std::to_string(input_manifold_.point_size()));
  }
  if (!input.allFinite()) throw InvalidInput("Gmr::regress: input has a non-finite entry");
  for (std::size_t i = 0; i < input_manifold_.factors().size(); ++i) {
    const Factor& f = input_manifold_.factors()[i];
    if (f.kind == Factor::Kind::Spd &&
        !spd::is_spd(
            ConstSquare(input.data() + input_manifold_.point_offset(static_cast<int>(i)), f.dim, f.dim))) {
      throw InvalidInput("Gmr::regress: input factor " + std::to_string(input_factors_[i]) +
                         " is not a symmetric positive definite matrix");
    }
  }
  const int k_count = static_cast<int>(components_.size());
  // Eq:SPD_h, and the input part S_OI S_II^-1 Log_{Xi_II,k}(X_II) of Eq:SPD_GMRmeanParam.
  for (int k = 0; k < k_count; ++k) {
    const Component& c = components_[k];
    input_manifold_.log(c.mean_in, input, v_);
    log_h_(k) = c.log_prior + c.input_density.log_density(v_, work_);
    b_.col(k).noalias() = c.regression.lazyProduct(v_);  // coefficient-wise: small, often 1 column
  }
  VectorXd& h = prediction_.responsibilities;
  h = (log_h_.array() - log_sum_exp(log_h_)).exp();
  active_count_ = 0;
  for (int k = 0; k < k_count; ++k) {
    if (h(k) >= kNegligibleResponsibility) active_[active_count_++] = k;
  }
  for (int i = 0, j = 0; i < static_cast<int>(output_manifold_.factors().size()); ++i) {
    const Factor& f = output_manifold_.factors()[i];
    if (f.kind != Factor::Kind::Spd) continue;
    const int p = output_manifold_.point_offset(i);
    for (int a = 0; a < active_count_; ++a)
      points_[j].col(a) = components_[active_[a]].mean_out.segment(p, f.point_size());
    ++j;
  }
  VectorXd& mean = prediction_.mean;
  Eigen::Index start = 0;
  h.maxCoeff(&start);
  mean = components_[start].mean_out;
  // Eq:SPD_GMRmeanParam and Eq:SPD_GMRmean from the most responsible component's mean (solve: fixed-point
  // steps, Newton steps once those contract slowly); where
  // that stalls, by continuation from the weighted Karcher mean (follow_homotopy).
  prediction_.iterations = 0;
  taken_ = 1.0;
  newton_ = false;
  set_homotopy(1.0);
  reset_charts(mean);
  residual(mean);
  prediction_.converged = solve(mean, std::min(options_.max_iterations, kDirectIterations));
  if (!prediction_.converged && prediction_.iterations < options_.max_iterations) {
    stalled_ = mean;
    mean = components_[start].mean_out;
    prediction_.converged = follow_homotopy(mean);
    if (!prediction_.converged) mean = stalled_;
    set_homotopy(1.0);
    reset_charts(mean);
    residual(mean);
  }
  // Eq:SPD_GMRcov with the conditional covariances transported to the estimate (Eq:SPD_GMRpt).
  MatrixXd& cov = prediction_.covariance;
  cov.setZero();
  const auto add = cov.rows() == 3   ? add_component<3>
                   : cov.rows() == 6 ? add_component<6>
                                     : add_component<Eigen::Dynamic>;
  for (int a = 0; a < active_count_; ++a) {
    const int k = active_[a];
    output_transport_matrix(a);
    add(h(k), transport_, components_[k].conditional, delta_.col(k).data(), product_, cov);
  }
  cov.noalias() -= step_ * step_.transpose();
  product_ = cov.transpose();
  cov = 0.5 * (cov + product_);
  return prediction_;
}

}  // namespace manip::learning
