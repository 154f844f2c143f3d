#include "manip/spd/chart.hpp"

#include <cmath>
#include <string>

#include "manip/error.hpp"
#include "manip/spd/whitening.hpp"

namespace manip::spd {

using detail::Size;
using detail::Square;
using detail::with_size;

namespace {

void require_size(MatrixRef x, int d, const char* what) {
  if (x.rows() != d || x.cols() != d) {
    throw InvalidInput(std::string(what) + ": expected a " + std::to_string(d) + "x" + std::to_string(d) +
                       " matrix, got " + std::to_string(x.rows()) + "x" + std::to_string(x.cols()));
  }
}

// Mandel coordinates of Log_base(x) = A log(A^-1 x A^-T) A^T into out (Eq:SPDmaps, Eq:MandelVector).
template <int N>
void log_mandel_at(const Square<N>& a, MatrixRef x, double* out) {
  const Square<N> log_y =
      detail::function_of<N>(detail::whiten<N>(a, x), detail::Log{}, "spd::Chart::log_mandel: point");
  detail::to_mandel<N>(detail::unwhiten<N>(a, log_y), out);
}

}  // namespace

Chart::Chart(MatrixRef base) { reset(base); }

void Chart::reset(MatrixRef base) {
  with_size(base.rows(),
            [&]<int N>(Size<N>) { factor_ = detail::Whitener<N>(base, "spd::Chart: base").factor(); });
}

SymMatrix Chart::log(MatrixRef x) const {
  detail::check_symmetric(x, "spd::Chart::log: point");
  require_size(x, dim(), "spd::Chart::log");
  return with_size(dim(), [&]<int N>(Size<N>) -> SymMatrix {
    const Square<N> a = detail::view<N>(factor_);
    return detail::unwhiten<N>(
        a, detail::function_of<N>(detail::whiten<N>(a, x), detail::Log{}, "spd::Chart::log: point"));
  });
}

SymMatrix Chart::exp(MatrixRef u) const {
  detail::check_symmetric(u, "spd::Chart::exp: tangent vector");
  require_size(u, dim(), "spd::Chart::exp");
  return with_size(dim(), [&]<int N>(Size<N>) -> SymMatrix {
    const Square<N> a = detail::view<N>(factor_);
    return detail::unwhiten<N>(a, detail::function_of<N>(detail::whiten<N>(a, u), detail::Exp{}, nullptr));
  });
}

void Chart::log_mandel(MatrixRef x, Eigen::Ref<Eigen::VectorXd> out) const {
  with_size(dim(), [&]<int N>(Size<N>) { log_mandel_at<N>(detail::view<N>(factor_), x, out.data()); });
}

void Chart::log_mandel_many(MatrixRef points, Eigen::Ref<Eigen::MatrixXd> out) const {
  const int d = dim();
  with_size(d, [&]<int N>(Size<N>) {
    const Square<N> a = detail::view<N>(factor_);
    for (Eigen::Index j = 0; j < points.cols(); ++j) {
      log_mandel_at<N>(a, Eigen::Map<const Eigen::MatrixXd>(points.col(j).data(), d, d), out.col(j).data());
    }
  });
}

void Chart::exp_mandel(VectorRef v, Eigen::Ref<Eigen::MatrixXd> out) const {
  with_size(dim(), [&]<int N>(Size<N>) {
    const Square<N> a = detail::view<N>(factor_);
    const Square<N> u = detail::from_mandel<N>(v.data(), dim());
    out = detail::unwhiten<N>(a, detail::function_of<N>(detail::whiten<N>(a, u), detail::Exp{}, nullptr));
  });
}

void Chart::log_and_transport(MatrixRef x, VectorRef u, Eigen::Ref<Eigen::VectorXd> out,
                              SymMatrix& factor) const {
  with_size(dim(), [&]<int N>(Size<N>) {
    const Square<N> a = detail::view<N>(factor_);
    const auto e = detail::eigen<N>(detail::whiten<N>(a, x));
    detail::require_positive(e, "spd::Chart::log_and_transport: point");
    const Square<N> root_inverse = detail::apply(e, [](double l) { return 1.0 / std::sqrt(l); });
    const Square<N> v = detail::whiten<N>(a, detail::from_mandel<N>(u.data(), dim()));
    const Square<N> sum = detail::apply(e, detail::Log{}) + root_inverse * v * root_inverse;
    detail::to_mandel<N>(detail::unwhiten<N>(a, sum), out.data());
    const Square<N> a_root = a * root_inverse;
    // E = A Y^-1/2 A^-1 = (A^-T (A Y^-1/2)^T)^T
    factor = a.template triangularView<Eigen::Lower>().transpose().solve(a_root.transpose()).transpose();
  });
}

}  // namespace manip::spd
