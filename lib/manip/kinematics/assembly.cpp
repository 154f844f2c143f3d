#include "manip/kinematics/assembly.hpp"

#include <set>

#include "manip/error.hpp"

namespace manip {

Robot assemble(const std::vector<Placement>& placements) {
  if (placements.empty()) throw InvalidInput("assembly: expected at least one robot");
  std::vector<Body> bodies(1);
  bodies[0].name = "world";
  std::set<std::string> names;
  std::string source;
  for (const Placement& p : placements) {
    if (p.robot == nullptr) throw InvalidInput("assembly: robot '" + p.name + "' has no model");
    if (p.name.empty() || p.name.find('/') != std::string::npos || !names.insert(p.name).second)
      throw InvalidInput("assembly: expected distinct robot names without '/', got '" + p.name + "'");
    if (p.robot->body(0).is_virtual)
      throw InvalidInput("assembly: robot '" + p.name + "' has a floating base; a placed robot is fixed");
    const int offset = static_cast<int>(bodies.size());
    for (const Body& original : p.robot->bodies()) {
      Body b = original;
      b.name = p.name + "/" + b.name;
      if (b.parent < 0) {
        b.parent = 0;
        b.joint_name = p.name + "/base";
        b.placement = p.base;
        b.type = JointType::Fixed;
      } else {
        b.parent += offset;
        b.joint_name = p.name + "/" + b.joint_name;
      }
      if (!b.mimic.joint.empty()) b.mimic.joint = p.name + "/" + b.mimic.joint;
      bodies.push_back(std::move(b));
    }
    source += (source.empty() ? "" : " + ") + p.name + ": " + p.robot->source();
  }
  return Robot(std::move(bodies), false, source);
}

}  // namespace manip
