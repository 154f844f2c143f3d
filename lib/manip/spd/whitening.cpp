#include "manip/spd/whitening.hpp"

#include <string>

#include "manip/error.hpp"

namespace manip::spd::detail {

void check_symmetric(MatrixRef m, const char* what) {
  if (m.rows() != m.cols() || m.rows() < 1 || m.rows() > kMaxSpdDim) {
    throw InvalidInput(std::string(what) + ": expected a square matrix of size 1..6, got " +
                       std::to_string(m.rows()) + "x" + std::to_string(m.cols()));
  }
  if (!m.allFinite()) throw InvalidInput(std::string(what) + ": has a non-finite entry");
  const double scale = m.cwiseAbs().maxCoeff();
  if ((m - m.transpose()).cwiseAbs().maxCoeff() > 1e-9 * scale) {
    throw InvalidInput(std::string(what) + ": not symmetric");
  }
}

Whitener::Whitener(MatrixRef base, const char* what) {
  check_symmetric(base, what);
  llt_.compute(base);
  if (llt_.info() != Eigen::Success || !(llt_.matrixLLT().diagonal().array() > 0.0).all()) {
    throw InvalidInput(std::string(what) + ": not symmetric positive definite");
  }
}

SymMatrix Whitener::whiten(MatrixRef x) const {
  SymMatrix y = llt_.matrixL().solve(x);
  y = llt_.matrixL().solve(y.transpose()).eval();
  return 0.5 * (y + y.transpose());
}

SymMatrix Whitener::unwhiten(MatrixRef y) const {
  SymMatrix ay = llt_.matrixL() * y;
  SymMatrix x = ay * llt_.matrixL().transpose();
  return 0.5 * (x + x.transpose());
}

EigenDecomposition eigen(const SymMatrix& y) {
  EigenDecomposition e;
  if (y.rows() == 2) {
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> solver;
    solver.computeDirect(Eigen::Matrix2d(y));
    e.values = solver.eigenvalues();
    e.vectors = solver.eigenvectors();
  } else {
    Eigen::SelfAdjointEigenSolver<SymMatrix> solver(y);
    e.values = solver.eigenvalues();
    e.vectors = solver.eigenvectors();
  }
  return e;
}

void require_positive(const EigenDecomposition& e, const char* what) {
  if (!(e.values.array() > 0.0).all()) {
    throw InvalidInput(std::string(what) + ": not symmetric positive definite");
  }
}

}  // namespace manip::spd::detail
