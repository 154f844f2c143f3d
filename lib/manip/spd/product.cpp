#include "manip/spd/product.hpp"

#include <string>

#include "manip/error.hpp"
#include "manip/spd/chart.hpp"
#include "manip/spd/geometry.hpp"
#include "manip/spd/mandel.hpp"

namespace manip::spd {

namespace {

using ConstSquare = Eigen::Map<const Eigen::MatrixXd>;

}  // namespace

ProductManifold::ProductManifold(std::vector<Factor> factors) : factors_(std::move(factors)) {
  if (factors_.empty()) throw InvalidInput("ProductManifold: no factors");
  for (std::size_t i = 0; i < factors_.size(); ++i) {
    const Factor& f = factors_[i];
    if (f.dim < 1 || (f.kind == Factor::Kind::Spd && f.dim > kMaxSpdDim)) {
      throw InvalidInput("ProductManifold: factor " + std::to_string(i) + " has dimension " +
                         std::to_string(f.dim) + "; expected >= 1 (and <= 6 for an SPD factor)");
    }
    point_offsets_.push_back(point_size_);
    tangent_offsets_.push_back(tangent_size_);
    point_size_ += f.point_size();
    tangent_size_ += f.tangent_size();
  }
}

namespace {

void require_size(Eigen::Index got, int expected, const char* what) {
  if (got != expected) {
    throw InvalidInput(std::string("ProductManifold::") + what + ": vector of length " + std::to_string(got) +
                       ", expected " + std::to_string(expected));
  }
}

}  // namespace

void ProductManifold::log(VectorRef base, VectorRef x, Eigen::Ref<Eigen::VectorXd> out) const {
  require_size(base.size(), point_size_, "log: base");
  require_size(x.size(), point_size_, "log: point");
  require_size(out.size(), tangent_size_, "log: output");
  for (std::size_t i = 0; i < factors_.size(); ++i) {
    const Factor& f = factors_[i];
    const int p = point_offsets_[i], t = tangent_offsets_[i];
    if (f.kind == Factor::Kind::Euclidean) {
      out.segment(t, f.dim) = x.segment(p, f.dim) - base.segment(p, f.dim);
    } else {
      const ConstSquare b(base.data() + p, f.dim, f.dim), m(x.data() + p, f.dim, f.dim);
      out.segment(t, f.tangent_size()) = mandel::vec(spd::log(b, m));
    }
  }
}

void ProductManifold::log_many(VectorRef base, const Eigen::MatrixXd& points,
                               Eigen::Ref<Eigen::MatrixXd> out) const {
  require_size(base.size(), point_size_, "log_many: base");
  require_size(points.rows(), point_size_, "log_many: points");
  require_size(out.rows(), tangent_size_, "log_many: output rows");
  require_size(out.cols(), static_cast<int>(points.cols()), "log_many: output columns");
  for (std::size_t i = 0; i < factors_.size(); ++i) {
    const Factor& f = factors_[i];
    const int p = point_offsets_[i], t = tangent_offsets_[i];
    if (f.kind == Factor::Kind::Euclidean) {
      for (int r = 0; r < f.dim; ++r) out.row(t + r) = points.row(p + r).array() - base(p + r);
    } else {
      Chart(ConstSquare(base.data() + p, f.dim, f.dim))
          .log_mandel_many(points.middleRows(p, f.point_size()), out.middleRows(t, f.tangent_size()));
    }
  }
}

void ProductManifold::exp(VectorRef base, VectorRef u, Eigen::Ref<Eigen::VectorXd> out) const {
  require_size(base.size(), point_size_, "exp: base");
  require_size(u.size(), tangent_size_, "exp: tangent vector");
  require_size(out.size(), point_size_, "exp: output");
  for (std::size_t i = 0; i < factors_.size(); ++i) {
    const Factor& f = factors_[i];
    const int p = point_offsets_[i], t = tangent_offsets_[i];
    if (f.kind == Factor::Kind::Euclidean) {
      out.segment(p, f.dim) = base.segment(p, f.dim) + u.segment(t, f.dim);
    } else {
      const ConstSquare b(base.data() + p, f.dim, f.dim);
      const SymMatrix m = spd::exp(b, mandel::mat(u.segment(t, f.tangent_size())));
      out.segment(p, f.point_size()) = m.reshaped();
    }
  }
}

void ProductManifold::transport(VectorRef from, VectorRef to, VectorRef u,
                                Eigen::Ref<Eigen::VectorXd> out) const {
  require_size(from.size(), point_size_, "transport: start point");
  require_size(to.size(), point_size_, "transport: end point");
  require_size(u.size(), tangent_size_, "transport: tangent vector");
  require_size(out.size(), tangent_size_, "transport: output");
  for (std::size_t i = 0; i < factors_.size(); ++i) {
    const Factor& f = factors_[i];
    const int p = point_offsets_[i], t = tangent_offsets_[i];
    if (f.kind == Factor::Kind::Euclidean) {
      out.segment(t, f.dim) = u.segment(t, f.dim);
    } else {
      const ConstSquare a(from.data() + p, f.dim, f.dim), b(to.data() + p, f.dim, f.dim);
      out.segment(t, f.tangent_size()) =
          mandel::vec(spd::transport(a, b, mandel::mat(u.segment(t, f.tangent_size()))));
    }
  }
}

Eigen::MatrixXd ProductManifold::transport_matrix(VectorRef from, VectorRef to) const {
  require_size(from.size(), point_size_, "transport_matrix: start point");
  require_size(to.size(), point_size_, "transport_matrix: end point");
  Eigen::MatrixXd t = Eigen::MatrixXd::Zero(tangent_size_, tangent_size_);
  for (std::size_t i = 0; i < factors_.size(); ++i) {
    const Factor& f = factors_[i];
    const int p = point_offsets_[i], o = tangent_offsets_[i];
    if (f.kind == Factor::Kind::Euclidean) {
      t.block(o, o, f.dim, f.dim).setIdentity();
    } else {
      const ConstSquare a(from.data() + p, f.dim, f.dim), b(to.data() + p, f.dim, f.dim);
      t.block(o, o, f.tangent_size(), f.tangent_size()) = spd::transport_mandel(a, b);
    }
  }
  return t;
}

double ProductManifold::distance_squared(VectorRef a, VectorRef b) const {
  require_size(a.size(), point_size_, "distance_squared: first point");
  require_size(b.size(), point_size_, "distance_squared: second point");
  double sum = 0.0;
  for (std::size_t i = 0; i < factors_.size(); ++i) {
    const Factor& f = factors_[i];
    const int p = point_offsets_[i];
    if (f.kind == Factor::Kind::Euclidean) {
      sum += (a.segment(p, f.dim) - b.segment(p, f.dim)).squaredNorm();
    } else {
      const double d =
          spd::distance(ConstSquare(a.data() + p, f.dim, f.dim), ConstSquare(b.data() + p, f.dim, f.dim));
      sum += d * d;
    }
  }
  return sum;
}

SymMatrix ProductManifold::spd_part(VectorRef p, int i) const {
  require_size(p.size(), point_size_, "spd_part: point");
  if (i < 0 || i >= static_cast<int>(factors_.size()) || factors_[i].kind != Factor::Kind::Spd) {
    throw InvalidInput("ProductManifold::spd_part: factor " + std::to_string(i) + " is not an SPD factor");
  }
  const int d = factors_[i].dim;
  return ConstSquare(p.data() + point_offsets_[i], d, d);
}

void ProductManifold::set_spd_part(Eigen::Ref<Eigen::VectorXd> p, int i, MatrixRef s) const {
  require_size(p.size(), point_size_, "set_spd_part: point");
  if (i < 0 || i >= static_cast<int>(factors_.size()) || factors_[i].kind != Factor::Kind::Spd) {
    throw InvalidInput("ProductManifold::set_spd_part: factor " + std::to_string(i) +
                       " is not an SPD factor");
  }
  const int d = factors_[i].dim;
  if (s.rows() != d || s.cols() != d) {
    throw InvalidInput("ProductManifold::set_spd_part: expected a " + std::to_string(d) + "x" +
                       std::to_string(d) + " matrix");
  }
  p.segment(point_offsets_[i], d * d) = s.reshaped();
}

}  // namespace manip::spd
