#pragma once
// Numbers in messages and settings: the shortest text that reads back as the same double ("0.02", not
// "0.020000"), and comma-separated lists of them (the form the tools' list options take).

#include <Eigen/Core>
#include <charconv>
#include <string>

namespace manip {

/// Shortest text that reads back as x.
inline std::string number_text(double x) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, x);
  return std::string(buffer, result.ptr);
}

/// "a,b,c" of number_text of each entry.
inline std::string list_text(const Eigen::Ref<const Eigen::VectorXd>& v) {
  std::string text;
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    if (i > 0) text += ',';
    text += number_text(v(i));
  }
  return text;
}

}  // namespace manip
