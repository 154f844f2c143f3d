#include "manip/control/posture_sampling.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <string>

#include "manip/error.hpp"

namespace manip::control {

namespace {

// A fraction in [0, 1) from the top 53 bits of one draw.
double fraction(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

}  // namespace

std::vector<Eigen::VectorXd> sample_postures(const PostureSampling& s, const JointLimits& limits,
                                             const Eigen::VectorXd& center) {
  using Kind = PostureSampling::Kind;
  if (s.count < 1)
    throw InvalidInput("posture sampling: expected a count >= 1, got " + std::to_string(s.count));
  const bool bounded = limits.lower.size() > 0;
  if (s.kind == Kind::Around) {
    if (!(s.spread >= 0.0) || !std::isfinite(s.spread))
      throw InvalidInput("posture sampling around a posture: expected a spread >= 0");
    if (bounded && center.size() != limits.lower.size())
      throw InvalidInput("posture sampling around a posture: " + std::to_string(center.size()) +
                         " joints, but the limits have " + std::to_string(limits.lower.size()));
  } else {
    if (!bounded)
      throw InvalidInput("posture sampling within the joint limits: the robot has no position limits");
    for (Eigen::Index i = 0; i < limits.lower.size(); ++i)
      if (!std::isfinite(limits.lower(i)) || !std::isfinite(limits.upper(i)))
        throw InvalidInput("posture sampling within the joint limits: joint " + std::to_string(i) +
                           " has no finite position limits");
  }
  std::mt19937_64 rng(s.seed);
  std::vector<Eigen::VectorXd> postures;
  if (s.kind == Kind::Grid) {
    const auto n = limits.lower.size();
    double total = std::pow(static_cast<double>(s.count), static_cast<double>(n));
    if (total > 1e6)
      throw InvalidInput("posture sampling on a grid: " + std::to_string(s.count) + "^" + std::to_string(n) +
                         " postures, more than 10^6");
    const auto value = [&](Eigen::Index i, int k) {
      if (s.count == 1) return 0.5 * (limits.lower(i) + limits.upper(i));
      return limits.lower(i) + (limits.upper(i) - limits.lower(i)) * k / (s.count - 1);
    };
    Eigen::VectorXi index = Eigen::VectorXi::Zero(n);
    for (auto p = static_cast<long>(total); p > 0; --p) {
      Eigen::VectorXd q(n);
      for (Eigen::Index i = 0; i < n; ++i) q(i) = value(i, index(i));
      postures.push_back(q);
      for (Eigen::Index i = n - 1; i >= 0 && ++index(i) == s.count; --i) index(i) = 0;
    }
    return postures;
  }
  for (int k = 0; k < s.count; ++k) {
    const Eigen::Index n = s.kind == Kind::Uniform ? limits.lower.size() : center.size();
    Eigen::VectorXd q(n);
    for (Eigen::Index i = 0; i < n; ++i) {
      const double u = fraction(rng);
      if (s.kind == Kind::Uniform) {
        q(i) = limits.lower(i) + u * (limits.upper(i) - limits.lower(i));
      } else {
        q(i) = center(i) + (2.0 * u - 1.0) * s.spread;
        if (bounded) q(i) = std::clamp(q(i), limits.lower(i), limits.upper(i));
      }
    }
    postures.push_back(q);
  }
  return postures;
}

}  // namespace manip::control
