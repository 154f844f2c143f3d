#include <gtest/gtest.h>

#include "manip/error.hpp"
#include "manip/spd/geometry.hpp"
#include "manip/spd/mandel.hpp"
#include "manip/spd/product.hpp"
#include "random_spd.hpp"

namespace manip::spd {
namespace {

TEST(ProductManifold, TimeTimesSpdLayoutLogExpTransport) {
  std::mt19937 rng(43);
  const ProductManifold m({Factor::euclidean(1), Factor::spd(3)});
  EXPECT_EQ(m.point_size(), 10);
  EXPECT_EQ(m.tangent_size(), 7);
  Eigen::VectorXd a(10), b(10);
  a(0) = 0.5;
  b(0) = 2.0;
  const Eigen::MatrixXd sa = manip::testing::random_spd(rng, 3, 30.0),
                        sb = manip::testing::random_spd(rng, 3, 30.0);
  m.set_spd_part(a, 1, sa);
  m.set_spd_part(b, 1, sb);
  Eigen::VectorXd u(7), back(10), moved(7);
  m.log(a, b, u);
  EXPECT_DOUBLE_EQ(u(0), 1.5);
  EXPECT_LT((u.tail(6) - mandel::vec(spd::log(sa, sb))).norm(), 1e-12);
  m.exp(a, u, back);
  EXPECT_LT((back - b).norm(), 1e-9 * b.norm());
  EXPECT_NEAR(m.distance_squared(a, b), 1.5 * 1.5 + std::pow(distance(sa, sb), 2), 1e-9);
  m.transport(a, b, u, moved);
  EXPECT_LT((m.transport_matrix(a, b) * u - moved).norm(), 1e-10 * u.norm());
  EXPECT_DOUBLE_EQ(moved(0), u(0));
  EXPECT_LT((m.spd_part(b, 1) - sb).norm(), 1e-15);
}

TEST(ProductManifold, BadShapesAreErrors) {
  EXPECT_THROW(ProductManifold({}), InvalidInput);
  EXPECT_THROW(ProductManifold({Factor::spd(7)}), InvalidInput);
  const ProductManifold m({Factor::euclidean(2), Factor::spd(2)});
  Eigen::VectorXd p = Eigen::VectorXd::Zero(6), out(5);
  EXPECT_THROW(m.log(p, Eigen::VectorXd::Zero(5), out), InvalidInput);
  EXPECT_THROW(m.spd_part(p, 0), InvalidInput);
  p.tail(4) << 1, 0, 0, 1;
  Eigen::VectorXd q = p;
  q.tail(4) << 1, 0, 0, -1;
  EXPECT_THROW(m.log(p, q, out), InvalidInput);
}

}  // namespace
}  // namespace manip::spd
