#include "manip/spd/geometry.hpp"

#include <cmath>
#include <string>

#include "manip/error.hpp"
#include "manip/spd/mandel.hpp"
#include "manip/spd/whitening.hpp"

namespace manip::spd {

using detail::Whitener;

void require_spd(MatrixRef s, const char* what) { Whitener(s, what); }

void require_symmetric(MatrixRef u, const char* what) { detail::check_symmetric(u, what); }

bool is_spd(MatrixRef s) {
  try {
    require_spd(s, "");
    return true;
  } catch (const InvalidInput&) {
    return false;
  }
}

namespace {

void require_same_size(MatrixRef a, MatrixRef b, const char* what) {
  if (a.rows() != b.rows()) {
    throw InvalidInput(std::string(what) + ": matrices of different sizes " + std::to_string(a.rows()) + "x" +
                       std::to_string(a.rows()) + " and " + std::to_string(b.rows()) + "x" +
                       std::to_string(b.rows()));
  }
}

}  // namespace

SymMatrix log(MatrixRef base, MatrixRef x) {
  const Whitener w(base, "spd::log: base");
  detail::check_symmetric(x, "spd::log: point");
  require_same_size(base, x, "spd::log");
  const auto e = detail::eigen(w.whiten(x));
  detail::require_positive(e, "spd::log: point");
  return w.unwhiten(detail::apply(e, [](double l) { return std::log(l); }));
}

SymMatrix exp(MatrixRef base, MatrixRef u) {
  const Whitener w(base, "spd::exp: base");
  detail::check_symmetric(u, "spd::exp: tangent vector");
  require_same_size(base, u, "spd::exp");
  const auto e = detail::eigen(w.whiten(u));
  return w.unwhiten(detail::apply(e, [](double l) { return std::exp(l); }));
}

double distance(MatrixRef a, MatrixRef b) {
  const Whitener w(a, "spd::distance: first point");
  detail::check_symmetric(b, "spd::distance: second point");
  require_same_size(a, b, "spd::distance");
  const auto e = detail::eigen(w.whiten(b));
  detail::require_positive(e, "spd::distance: second point");
  return std::sqrt(e.values.array().log().square().sum());
}

double inner(MatrixRef base, MatrixRef u, MatrixRef v) {
  const Whitener w(base, "spd::inner: base");
  detail::check_symmetric(u, "spd::inner: first tangent vector");
  detail::check_symmetric(v, "spd::inner: second tangent vector");
  require_same_size(base, u, "spd::inner");
  require_same_size(base, v, "spd::inner");
  return w.whiten(u).cwiseProduct(w.whiten(v)).sum();
}

double norm(MatrixRef base, MatrixRef u) {
  const Whitener w(base, "spd::norm: base");
  detail::check_symmetric(u, "spd::norm: tangent vector");
  require_same_size(base, u, "spd::norm");
  return w.whiten(u).norm();
}

SymMatrix geodesic(MatrixRef a, MatrixRef b, double t) {
  if (!std::isfinite(t)) throw InvalidInput("spd::geodesic: parameter t is not finite");
  const Whitener w(a, "spd::geodesic: start");
  detail::check_symmetric(b, "spd::geodesic: end");
  require_same_size(a, b, "spd::geodesic");
  const auto e = detail::eigen(w.whiten(b));
  detail::require_positive(e, "spd::geodesic: end");
  return w.unwhiten(detail::apply(e, [t](double l) { return std::pow(l, t); }));
}

namespace {

// Transport from `from` = A A^T to `to` in the coordinates whitened by A: with Y = A^-1 to A^-T,
// E = A Y^(1/2) A^-1, so E u E^T = A Y^(1/2) (A^-1 u A^-T) Y^(1/2) A^T. Evaluating it in this order
// avoids forming E, whose entries cancel badly when `from` is ill-conditioned.
class Transporter {
 public:
  Transporter(MatrixRef from, MatrixRef to) : w_(from, "spd::transport: start point") {
    detail::check_symmetric(to, "spd::transport: end point");
    require_same_size(from, to, "spd::transport");
    const auto e = detail::eigen(w_.whiten(to));
    detail::require_positive(e, "spd::transport: end point");
    root_ = detail::apply(e, [](double l) { return std::sqrt(l); });
  }
  SymMatrix operator()(MatrixRef u) const { return w_.unwhiten(root_ * w_.whiten(u) * root_); }
  SymMatrix factor() const {
    const SymMatrix a_root = w_.llt().matrixL() * root_;
    return w_.llt().matrixU().solve(a_root.transpose()).transpose();  // a_root A^-1 = (A^-T a_root^T)^T
  }

 private:
  detail::Whitener w_;
  SymMatrix root_;
};

}  // namespace

SymMatrix transport_factor(MatrixRef from, MatrixRef to) { return Transporter(from, to).factor(); }

SymMatrix transport(MatrixRef from, MatrixRef to, MatrixRef u) {
  detail::check_symmetric(u, "spd::transport: tangent vector");
  require_same_size(from, u, "spd::transport");
  return Transporter(from, to)(u);
}

MandelMatrix transport_mandel(MatrixRef from, MatrixRef to) {
  const Transporter t(from, to);
  return mandel::matrix_of(static_cast<int>(from.rows()), t);
}

MandelMatrix transport_covariance(MatrixRef from, MatrixRef to, MatrixRef cov) {
  const int n = mandel::size(static_cast<int>(from.rows()));
  if (cov.rows() != n || cov.cols() != n) {
    throw InvalidInput("spd::transport_covariance: expected a " + std::to_string(n) + "x" +
                       std::to_string(n) + " Mandel covariance, got " + std::to_string(cov.rows()) + "x" +
                       std::to_string(cov.cols()));
  }
  if (!cov.allFinite()) throw InvalidInput("spd::transport_covariance: covariance has a non-finite entry");
  const MandelMatrix t = transport_mandel(from, to);
  MandelMatrix out = t * cov * t.transpose();
  return 0.5 * (out + out.transpose());
}

SymMatrix sym_log(MatrixRef s) {
  detail::check_symmetric(s, "spd::sym_log");
  const auto e = detail::eigen(s);
  detail::require_positive(e, "spd::sym_log");
  return detail::apply(e, [](double l) { return std::log(l); });
}

SymMatrix sym_exp(MatrixRef u) {
  detail::check_symmetric(u, "spd::sym_exp");
  return detail::apply(detail::eigen(u), [](double l) { return std::exp(l); });
}

SymMatrix sym_sqrt(MatrixRef s) { return sym_pow(s, 0.5); }

SymMatrix sym_pow(MatrixRef s, double p) {
  detail::check_symmetric(s, "spd::sym_pow");
  const auto e = detail::eigen(s);
  detail::require_positive(e, "spd::sym_pow");
  return detail::apply(e, [p](double l) { return std::pow(l, p); });
}

}  // namespace manip::spd
