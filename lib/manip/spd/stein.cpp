#include "manip/spd/stein.hpp"

#include <string>

#include "manip/error.hpp"
#include "manip/spd/whitening.hpp"

namespace manip::spd {

namespace {

double log_det(const detail::Whitener<>& w) {
  return 2.0 * w.llt().matrixLLT().diagonal().array().log().sum();
}

void require_same_size(MatrixRef a, MatrixRef b, const char* what) {
  if (a.rows() != b.rows()) throw InvalidInput(std::string(what) + ": matrices of different sizes");
}

}  // namespace

double stein_divergence(MatrixRef a, MatrixRef b) {
  const detail::Whitener<> wa(a, "spd::stein_divergence: first point");
  const detail::Whitener<> wb(b, "spd::stein_divergence: second point");
  require_same_size(a, b, "spd::stein_divergence");
  const detail::Whitener<> wm(0.5 * (a + b), "spd::stein_divergence: midpoint");
  return log_det(wm) - 0.5 * (log_det(wa) + log_det(wb));
}

SymMatrix stein_gradient(MatrixRef a, MatrixRef b) {
  const detail::Whitener<> wa(a, "spd::stein_gradient: first point");
  const detail::Whitener<> wb(b, "spd::stein_gradient: second point");
  require_same_size(a, b, "spd::stein_gradient");
  const detail::Whitener<> wm(0.5 * (a + b), "spd::stein_gradient: midpoint");
  const auto identity = SymMatrix::Identity(a.rows(), a.rows());
  SymMatrix g = 0.5 * (wm.llt().solve(identity) - wa.llt().solve(identity));
  return 0.5 * (g + g.transpose());
}

}  // namespace manip::spd
