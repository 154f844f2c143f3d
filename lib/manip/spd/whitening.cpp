#include "manip/spd/whitening.hpp"

#include <Eigen/Eigenvalues>

namespace manip::spd::detail {

void check_symmetric(MatrixRef m, const char* what) {
  if (m.rows() != m.cols() || m.rows() < 1 || m.rows() > kMaxSpdDim) {
    throw InvalidInput(std::string(what) + ": expected a square matrix of size 1..6, got " +
                       std::to_string(m.rows()) + "x" + std::to_string(m.cols()));
  }
  check_entries(m, what);
}

template <int N>
EigenDecomposition<N> eigen(const Square<N>& y) {
  const Eigen::SelfAdjointEigenSolver<Square<N>> solver(y);
  return {solver.eigenvalues(), solver.eigenvectors()};
}

template EigenDecomposition<3> eigen<3>(const Eigen::Matrix3d&);
template EigenDecomposition<6> eigen<6>(const Square<6>&);
template EigenDecomposition<Eigen::Dynamic> eigen<Eigen::Dynamic>(const SymMatrix&);

}  // namespace manip::spd::detail
