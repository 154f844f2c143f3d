// A GMR query allocates nothing after construction (GUIDE sections 3 and 7), counted by the replaced
// allocator of counting_allocator.hpp.

#include <gtest/gtest.h>

#include <random>

#include "counting_allocator.hpp"
#include "learning_data.hpp"
#include "manip/learning/gmm.hpp"
#include "manip/learning/gmr.hpp"

namespace manip::learning {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using spd::Factor;
using spd::ProductManifold;

TEST(AllocationCounter, SeesOperatorNewAndEigenAllocations) {
  if (!manip::testing::kCountsAllocations) GTEST_SKIP() << "sanitizer build: malloc is the sanitizer's";
  int* volatile p = nullptr;
  EXPECT_GE(manip::testing::count_allocations([&] {
              p = new int(3);
              delete p;
            }),
            1);
  EXPECT_GE(manip::testing::count_allocations([] {
              VectorXd v(100);
              v.setZero();
            }),
            1);
}

TEST(Gmr, QueryAllocatesNothing) {
  if (!manip::testing::kCountsAllocations) GTEST_SKIP() << "sanitizer build: malloc is the sanitizer's";
  std::mt19937 rng(3);
  GmmFitOptions options;
  options.components = 5;
  for (int d : {2, 3}) {
    const ProductManifold m({Factor::euclidean(1), Factor::spd(d)});
    const Gmm model = fit_gmm(m, testing::ellipsoid_demos(4, 100, d, rng), options).model;
    Gmr time_driven(model, {0});
    Gmr spd_input(model, {1});
    VectorXd t(1);
    const VectorXd x = model.means[2].tail(d * d);
    t(0) = 0.1;
    time_driven.regress(t);
    spd_input.regress(x);
    const long count = manip::testing::count_allocations([&] {
      for (double s : {0.37, 1.5, -0.2}) {
        t(0) = s;
        time_driven.regress(t);
      }
      spd_input.regress(x);
    });
    EXPECT_EQ(count, 0) << "D = " << d;
  }
}

}  // namespace
}  // namespace manip::learning
