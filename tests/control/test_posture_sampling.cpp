// Posture sampling of the posture search (lib/manip/control/posture_sampling.hpp): uniform samples within
// the limits and their value for the standard's seed (std::mt19937_64 is fixed by the standard), the
// grid's size, order and corners, the box around a posture clamped into the limits, and the refusals.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "manip/control/posture_sampling.hpp"
#include "manip/error.hpp"

namespace manip::control {
namespace {

using Kind = PostureSampling::Kind;

JointLimits box(const Eigen::VectorXd& lower, const Eigen::VectorXd& upper) {
  JointLimits limits;
  limits.lower = lower;
  limits.upper = upper;
  return limits;
}

const JointLimits kLimits = box(Eigen::Vector3d(-1.0, 0.0, -3.0), Eigen::Vector3d(1.0, 0.5, 2.0));

TEST(PostureSampling, UniformSamplesLieWithinTheLimitsAndFollowTheSeed) {
  const auto a = sample_postures({Kind::Uniform, 500, 0.0, 7}, kLimits, {});
  ASSERT_EQ(a.size(), 500u);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& q : a) {
    ASSERT_EQ(q.size(), 3);
    EXPECT_TRUE((q.array() >= kLimits.lower.array()).all() && (q.array() < kLimits.upper.array()).all()) << q;
    mean += q / 500.0;
  }
  // The mean of 500 uniform samples is within 4 standard errors (width / sqrt(12 * 500)) of the middle.
  const Eigen::Vector3d middle = 0.5 * (kLimits.lower + kLimits.upper);
  const Eigen::Vector3d error = (kLimits.upper - kLimits.lower) / std::sqrt(12.0 * 500.0);
  EXPECT_TRUE(((mean - middle).array().abs() < 4.0 * error.array()).all()) << mean;
  EXPECT_EQ(sample_postures({Kind::Uniform, 500, 0.0, 7}, kLimits, {}), a);
  EXPECT_NE(sample_postures({Kind::Uniform, 500, 0.0, 8}, kLimits, {}), a);
}

TEST(PostureSampling, UniformValueOfTheStandardSeed) {
  // The first output of std::mt19937_64 seeded 5489 is 14514284786278117030 ([rand.predef] fixes its
  // 10000th); its top 53 bits as a fraction place joint 0 at lower + fraction * (upper - lower).
  const double fraction = static_cast<double>(14514284786278117030ull >> 11) * 0x1.0p-53;
  const auto q = sample_postures({Kind::Uniform, 1, 0.0, 5489}, kLimits, {});
  EXPECT_EQ(q.front()(0), -1.0 + fraction * 2.0);
}

TEST(PostureSampling, GridHasCountToTheNPosturesFromLimitToLimitLastJointFastest) {
  const auto g = sample_postures({Kind::Grid, 3, 0.0, 0}, kLimits, {});
  ASSERT_EQ(g.size(), 27u);
  EXPECT_EQ(g.front(), kLimits.lower);
  EXPECT_EQ(g.back(), kLimits.upper);
  EXPECT_EQ(g[1], Eigen::Vector3d(-1.0, 0.0, -0.5));  // the last joint moves first
  EXPECT_EQ(g[3], Eigen::Vector3d(-1.0, 0.25, -3.0));
  EXPECT_EQ(g[9], Eigen::Vector3d(0.0, 0.0, -3.0));
  const auto one = sample_postures({Kind::Grid, 1, 0.0, 0}, kLimits, {});
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(one.front(), Eigen::Vector3d(0.0, 0.25, -0.5));
}

TEST(PostureSampling, AroundStaysInTheBoxAndTheLimits) {
  const Eigen::Vector3d center(0.9, 0.25, 0.0);
  const auto a = sample_postures({Kind::Around, 300, 0.2, 3}, kLimits, center);
  ASSERT_EQ(a.size(), 300u);
  bool clamped = false;
  for (const auto& q : a) {
    EXPECT_LE((q - center).cwiseAbs().maxCoeff(), 0.2 + 1e-15) << q;
    EXPECT_LE(q(0), 1.0);
    clamped = clamped || q(0) == 1.0;
  }
  EXPECT_TRUE(clamped) << "joint 0 passes its upper limit 1 in about half the samples";
  // Without limits (a planar arm), no clamping; spread 0 repeats the center.
  const auto free = sample_postures({Kind::Around, 4, 0.0, 3}, {}, center);
  for (const auto& q : free) EXPECT_EQ(q, Eigen::VectorXd(center));
}

TEST(PostureSampling, RefusesWhatItCannotSample) {
  const auto message = [](const PostureSampling& s, const JointLimits& limits, const Eigen::VectorXd& c) {
    try {
      sample_postures(s, limits, c);
    } catch (const InvalidInput& e) {
      return std::string(e.what());
    }
    return std::string("nothing thrown");
  };
  EXPECT_EQ(message({Kind::Uniform, 0, 0.0, 0}, kLimits, {}),
            "posture sampling: expected a count >= 1, got 0");
  EXPECT_EQ(message({Kind::Uniform, 5, 0.0, 0}, {}, {}),
            "posture sampling within the joint limits: the robot has no position limits");
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(message({Kind::Grid, 5, 0.0, 0}, box(Eigen::Vector2d(0, -inf), Eigen::Vector2d(1, 1)), {}),
            "posture sampling within the joint limits: joint 1 has no finite position limits");
  EXPECT_EQ(message({Kind::Grid, 11, 0.0, 0}, box(Eigen::VectorXd::Zero(6), Eigen::VectorXd::Ones(6)), {}),
            "posture sampling on a grid: 11^6 postures, more than 10^6");
  EXPECT_EQ(message({Kind::Around, 5, -0.1, 0}, kLimits, Eigen::Vector3d::Zero()),
            "posture sampling around a posture: expected a spread >= 0");
  EXPECT_EQ(message({Kind::Around, 5, 0.1, 0}, kLimits, Eigen::Vector2d::Zero()),
            "posture sampling around a posture: 2 joints, but the limits have 3");
}

}  // namespace
}  // namespace manip::control
