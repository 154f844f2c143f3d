#include "manip/formats/robot_spec.hpp"

#include "manip/error.hpp"

namespace manip::formats {

bool is_planar_spec(const std::string& spec) { return spec.rfind(kPlanarPrefix, 0) == 0; }

Robot load_robot(const std::string& spec, bool floating_base) {
  if (!is_planar_spec(spec)) return Robot::from_urdf_file(spec, floating_base);
  if (floating_base) throw ModelError(spec + ": a planar arm has no floating base");
  return parse_planar_chain(spec.substr(std::string(kPlanarPrefix).size()));
}

std::string tip_or_only_leaf(const Robot& robot, const std::string& spec, const std::string& tip) {
  if (!tip.empty()) return tip;
  const std::vector<int>& leaves = robot.leaves();
  if (leaves.size() == 1) return robot.body(leaves.front()).name;
  std::string names;
  for (const int b : leaves) names += (names.empty() ? "" : ", ") + robot.body(b).name;
  throw InvalidInput("--tip is required: " + spec + " has several leaves (" + names + ")");
}

}  // namespace manip::formats
