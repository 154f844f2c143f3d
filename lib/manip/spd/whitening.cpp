#include "manip/spd/whitening.hpp"

namespace manip::spd::detail {

void check_symmetric(MatrixRef m, const char* what) {
  if (m.rows() != m.cols() || m.rows() < 1 || m.rows() > kMaxSpdDim) {
    throw InvalidInput(std::string(what) + ": expected a square matrix of size 1..6, got " +
                       std::to_string(m.rows()) + "x" + std::to_string(m.cols()));
  }
  check_entries(m, what);
}

}  // namespace manip::spd::detail
