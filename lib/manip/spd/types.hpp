#pragma once
// Matrix types of the SPD module. Manipulability ellipsoids are at most 6x6 (a full twist or wrench),
// so SPD points are fixed-max-size Eigen matrices: no heap allocation (GUIDE section 7).

#include <Eigen/Core>

namespace manip {

inline constexpr int kMaxSpdDim = 6;
inline constexpr int kMaxMandelDim = kMaxSpdDim * (kMaxSpdDim + 1) / 2;  // 21

/// A symmetric (tangent vector) or SPD (point) matrix, D <= 6.
using SymMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxSpdDim, kMaxSpdDim>;
/// A symmetric matrix in Mandel coordinates (Eq:MandelVector), length D(D+1)/2 <= 21.
using MandelVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxMandelDim, 1>;
/// A linear map on symmetric matrices (a 4th-order tensor) in Mandel coordinates, D~ x D~.
using MandelMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxMandelDim, kMaxMandelDim>;
/// Read-only view of any column-major double matrix (MatrixXd, SymMatrix, Matrix3d, blocks...).
using MatrixRef = Eigen::Ref<const Eigen::MatrixXd>;
/// Read-only view of any double column vector.
using VectorRef = Eigen::Ref<const Eigen::VectorXd>;

}  // namespace manip
