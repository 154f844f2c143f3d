#include "manip/formats/robot_spec.hpp"

#include "manip/error.hpp"

namespace manip::formats {

bool is_planar_spec(const std::string& spec) { return spec.rfind(kPlanarPrefix, 0) == 0; }

Robot load_robot(const std::string& spec, bool floating_base) {
  if (!is_planar_spec(spec)) return Robot::from_urdf_file(spec, floating_base);
  if (floating_base) throw ModelError(spec + ": a planar arm has no floating base");
  return parse_planar_chain(spec.substr(std::string(kPlanarPrefix).size()));
}

}  // namespace manip::formats
