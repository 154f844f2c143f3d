#pragma once
// Product manifolds of Euclidean and SPD factors, e.g. "time x SPD" or "position x SPD", the data of the
// GMM/GMR of Eq:tensorPDFmanifold. A point is one flat coordinate vector (a Euclidean factor of dimension n
// takes n entries, an SPD factor of size D takes its D*D entries column-major); a tangent vector is one
// flat vector (n entries, then D(D+1)/2 Mandel coordinates). Log, Exp and transport act factor by factor.

#include <vector>

#include "manip/spd/types.hpp"

namespace manip::spd {

struct Factor {
  enum class Kind { Euclidean, Spd };
  Kind kind;
  int dim;  ///< n for a Euclidean factor, D for an SPD factor (D x D matrices)

  static Factor euclidean(int n) { return {Kind::Euclidean, n}; }
  static Factor spd(int d) { return {Kind::Spd, d}; }
  int point_size() const { return kind == Kind::Spd ? dim * dim : dim; }
  int tangent_size() const { return kind == Kind::Spd ? dim * (dim + 1) / 2 : dim; }
  bool operator==(const Factor&) const = default;
};

class ProductManifold {
 public:
  /// Throws InvalidInput for an empty list, a non-positive dimension or an SPD factor with D > 6.
  explicit ProductManifold(std::vector<Factor> factors);

  const std::vector<Factor>& factors() const { return factors_; }
  int point_size() const { return point_size_; }
  int tangent_size() const { return tangent_size_; }
  /// Offsets of factor i in a point and in a tangent vector.
  int point_offset(int i) const { return point_offsets_[i]; }
  int tangent_offset(int i) const { return tangent_offsets_[i]; }

  /// out = Log_base(x), factor by factor (x - base for Euclidean factors, Eq:SPDmaps for SPD ones).
  void log(VectorRef base, VectorRef x, Eigen::Ref<Eigen::VectorXd> out) const;
  /// Column i of out (tangent_size x N) = Log_base(column i of points (point_size x N)), each SPD factor of
  /// base factorised once (spd::Chart), the same values as log(). The points must be validated already
  /// (finite, SPD factors symmetric; e.g. once at data entry): only positive definiteness is rechecked.
  void log_many(VectorRef base, const Eigen::MatrixXd& points, Eigen::Ref<Eigen::MatrixXd> out) const;
  /// out = Exp_base(u).
  void exp(VectorRef base, VectorRef u, Eigen::Ref<Eigen::VectorXd> out) const;
  /// out = transport of u from T_from to T_to (identity on Euclidean factors, Eq:spdPT on SPD ones).
  void transport(VectorRef from, VectorRef to, VectorRef u, Eigen::Ref<Eigen::VectorXd> out) const;
  /// Block-diagonal matrix of the transport in tangent coordinates; a covariance moves as T C T^T.
  Eigen::MatrixXd transport_matrix(VectorRef from, VectorRef to) const;
  /// Squared Riemannian distance between two points (sum over factors).
  double distance_squared(VectorRef a, VectorRef b) const;

  /// The SPD matrix of factor i of point p; throws InvalidInput if factor i is not SPD.
  SymMatrix spd_part(VectorRef p, int i) const;
  /// Writes the SPD matrix s into factor i of point p.
  void set_spd_part(Eigen::Ref<Eigen::VectorXd> p, int i, MatrixRef s) const;

 private:
  std::vector<Factor> factors_;
  std::vector<int> point_offsets_, tangent_offsets_;
  int point_size_ = 0, tangent_size_ = 0;
};

}  // namespace manip::spd
