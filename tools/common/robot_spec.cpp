#include "common/robot_spec.hpp"

#include <string_view>

namespace manip::tool {

Robot load_robot(const std::string& spec) {
  constexpr std::string_view kPlanar = "planar:";
  if (spec.rfind(kPlanar, 0) == 0) return parse_planar_chain(std::string_view(spec).substr(kPlanar.size()));
  return Robot::from_urdf_file(spec);
}

}  // namespace manip::tool
