#pragma once
// Initial postures for a posture search (paper, Discussion: tracking is local, and "the robot may achieve a
// better tracking performance if it is allowed to look for other initial postures"): uniform within the
// joint limits (seeded), a grid over them, or a box around a given posture. Deterministic on every
// platform for a seed (std::mt19937_64, whose sequence the standard fixes, turned into 53-bit fractions by
// hand: std::uniform_real_distribution is implementation-defined), so the shards of a sweep on different
// machines sample the same batch.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "manip/control/state.hpp"

namespace manip::control {

struct PostureSampling {
  enum class Kind { Uniform, Grid, Around };
  Kind kind = Kind::Uniform;
  int count = 1;        ///< Uniform, Around: postures; Grid: values per joint (count^n postures)
  double spread = 0.0;  ///< Around: half-width of the box per joint, rad or m
  std::uint64_t seed = 0;
};

/// The sampled postures (n entries each, n = the limits' size, or center's for Around without limits):
/// - Uniform: `count` postures, joint i uniform in [lower_i, upper_i];
/// - Grid: count^n postures, `count` evenly spaced values per joint from lower_i to upper_i (the midpoint
///   for count = 1), the last joint varying fastest;
/// - Around: `count` postures center + u, u_i uniform in [-spread, spread], clamped into the limits
///   (when given).
/// Throws InvalidInput for count < 1, a negative or non-finite spread, Uniform or Grid without finite
/// position limits on every joint (naming the joint index), a Grid of more than 10^6 postures, or a
/// center of another size than the limits.
std::vector<Eigen::VectorXd> sample_postures(const PostureSampling& sampling, const JointLimits& limits,
                                             const Eigen::VectorXd& center);

}  // namespace manip::control
