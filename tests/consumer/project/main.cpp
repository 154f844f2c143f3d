// A user's program linking the installed toolkit: the distance between I and e*I in 1-D is 1.
#include <Eigen/Core>
#include <cmath>
#include <cstdio>
#include <manip/spd/geometry.hpp>

int main() {
  const Eigen::Matrix<double, 1, 1> a(1.0), b(std::exp(1.0));
  std::printf("distance %f\n", manip::spd::distance(a, b));
}
