#include "manip/spd/geometry.hpp"

#include <cmath>
#include <string>

#include "manip/error.hpp"
#include "manip/spd/mandel.hpp"
#include "manip/spd/whitening.hpp"

namespace manip::spd {

using detail::Size;
using detail::Whitener;
using detail::with_size;

void require_spd(MatrixRef s, const char* what) {
  with_size(s.rows(), [&]<int N>(Size<N>) { Whitener<N>(s, what); });
}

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

// The checks every map of a base and a second matrix starts with, in this order: the base is SPD, the
// second matrix symmetric, both of one size. Returns the base's Whitener.
template <int N>
Whitener<N> whitener(MatrixRef base, MatrixRef other, const char* base_what, const char* other_what,
                     const char* what) {
  Whitener<N> w(base, base_what);
  detail::check_symmetric<N>(other, other_what);
  require_same_size(base, other, what);
  return w;
}

// f(l) applied to base^-1/2 x base^-1/2 in the whitened coordinates, x an SPD point.
template <int N, class F>
SymMatrix map_point(MatrixRef base, MatrixRef x, const char* base_what, const char* x_what, const char* what,
                    F f) {
  const auto w = whitener<N>(base, x, base_what, x_what, what);
  return w.unwhiten(detail::function_of<N>(w.whiten(x), f, x_what));
}

}  // namespace

SymMatrix log(MatrixRef base, MatrixRef x) {
  return with_size(base.rows(), [&]<int N>(Size<N>) {
    return map_point<N>(base, x, "spd::log: base", "spd::log: point", "spd::log", detail::Log{});
  });
}

SymMatrix exp(MatrixRef base, MatrixRef u) {
  return with_size(base.rows(), [&]<int N>(Size<N>) -> SymMatrix {
    const auto w = whitener<N>(base, u, "spd::exp: base", "spd::exp: tangent vector", "spd::exp");
    return w.unwhiten(detail::function_of<N>(w.whiten(u), detail::Exp{}, nullptr));
  });
}

double distance(MatrixRef a, MatrixRef b) {
  return with_size(a.rows(), [&]<int N>(Size<N>) {
    const auto w =
        whitener<N>(a, b, "spd::distance: first point", "spd::distance: second point", "spd::distance");
    const auto e = detail::eigen<N>(w.whiten(b));
    detail::require_positive(e, "spd::distance: second point");
    return std::sqrt(e.values.array().log().square().sum());
  });
}

double inner(MatrixRef base, MatrixRef u, MatrixRef v) {
  return with_size(base.rows(), [&]<int N>(Size<N>) {
    const Whitener<N> w(base, "spd::inner: base");
    detail::check_symmetric<N>(u, "spd::inner: first tangent vector");
    detail::check_symmetric<N>(v, "spd::inner: second tangent vector");
    require_same_size(base, u, "spd::inner");
    require_same_size(base, v, "spd::inner");
    return w.whiten(u).cwiseProduct(w.whiten(v)).sum();
  });
}

double norm(MatrixRef base, MatrixRef u) {
  return with_size(base.rows(), [&]<int N>(Size<N>) {
    return whitener<N>(base, u, "spd::norm: base", "spd::norm: tangent vector", "spd::norm").whiten(u).norm();
  });
}

SymMatrix geodesic(MatrixRef a, MatrixRef b, double t) {
  if (!std::isfinite(t)) throw InvalidInput("spd::geodesic: parameter t is not finite");
  return with_size(a.rows(), [&]<int N>(Size<N>) {
    return map_point<N>(a, b, "spd::geodesic: start", "spd::geodesic: end", "spd::geodesic",
                        detail::Power{t});
  });
}

namespace {

// Transport from `from` = A A^T to `to` in the coordinates whitened by A: with Y = A^-1 to A^-T,
// E = A Y^(1/2) A^-1, so E u E^T = A Y^(1/2) (A^-1 u A^-T) Y^(1/2) A^T. Evaluating it in this order
// avoids forming E, whose entries cancel badly when `from` is ill-conditioned.
template <int N>
class Transporter {
 public:
  Transporter(MatrixRef from, MatrixRef to)
      : w_(whitener<N>(from, to, "spd::transport: start point", "spd::transport: end point",
                       "spd::transport")) {
    root_ = detail::function_of<N>(w_.whiten(to), detail::Sqrt{}, "spd::transport: end point");
  }
  detail::Square<N> operator()(MatrixRef u) const { return w_.unwhiten(root_ * w_.whiten(u) * root_); }
  detail::Square<N> factor() const {
    const detail::Square<N> a_root = w_.factor() * root_;
    return w_.llt().matrixU().solve(a_root.transpose()).transpose();  // a_root A^-1 = (A^-T a_root^T)^T
  }

 private:
  Whitener<N> w_;
  detail::Square<N> root_;
};

}  // namespace

SymMatrix transport_factor(MatrixRef from, MatrixRef to) {
  return with_size(from.rows(),
                   [&]<int N>(Size<N>) -> SymMatrix { return Transporter<N>(from, to).factor(); });
}

SymMatrix transport(MatrixRef from, MatrixRef to, MatrixRef u) {
  detail::check_symmetric(u, "spd::transport: tangent vector");
  require_same_size(from, u, "spd::transport");
  return with_size(from.rows(), [&]<int N>(Size<N>) -> SymMatrix { return Transporter<N>(from, to)(u); });
}

MandelMatrix transport_mandel(MatrixRef from, MatrixRef to) {
  return with_size(from.rows(), [&]<int N>(Size<N>) {
    const Transporter<N> t(from, to);
    return mandel::matrix_of(static_cast<int>(from.rows()), [&](const SymMatrix& u) { return t(u); });
  });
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

namespace {

// f of a symmetric matrix s (SPD if `spd`).
template <class F>
SymMatrix sym_function(MatrixRef s, const char* what, bool spd, F f) {
  detail::check_symmetric(s, what);
  return with_size(s.rows(), [&]<int N>(Size<N>) -> SymMatrix {
    return detail::function_of<N>(detail::view<N>(s), f, spd ? what : nullptr);
  });
}

}  // namespace

SymMatrix sym_log(MatrixRef s) { return sym_function(s, "spd::sym_log", true, detail::Log{}); }

SymMatrix sym_exp(MatrixRef u) { return sym_function(u, "spd::sym_exp", false, detail::Exp{}); }

SymMatrix sym_sqrt(MatrixRef s) { return sym_pow(s, 0.5); }

SymMatrix sym_pow(MatrixRef s, double p) { return sym_function(s, "spd::sym_pow", true, detail::Power{p}); }

}  // namespace manip::spd
