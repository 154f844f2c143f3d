#pragma once
// Numerical predicates the readers share (internal to manip_formats). Tolerances are
// relative to the largest entry, so that values rounded by a text round-trip still pass.

#include <Eigen/Core>
#include <string>

namespace manip::formats {

/// |a - a^T| <= 1e-9 max(1, max |a_ij|) entrywise; a must be square.
bool is_symmetric(const Eigen::MatrixXd& a);
/// Symmetric and no eigenvalue below -1e-9 times the largest magnitude (a covariance up to rounding).
bool is_covariance(const Eigen::MatrixXd& a);
/// Symmetric and positive definite (Cholesky succeeds).
bool is_positive_definite(const Eigen::MatrixXd& a);

}  // namespace manip::formats
