// libFuzzer target: the URDF loader (urdfdom's parser and our tree construction) either returns a robot
// whose bodies are in topological order (each parent before its child, body 0 the root) with one joint per
// moving body, or throws manip::Error; anything else (another exception, a crash, unbounded recursion, a
// sanitizer report) is a bug. urdfdom's own console output is silenced.

#include <console_bridge/console.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "manip/error.hpp"
#include "manip/kinematics/robot.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const bool quiet = [] {
    console_bridge::setLogLevel(console_bridge::CONSOLE_BRIDGE_LOG_NONE);
    return true;
  }();
  (void)quiet;
  const std::string xml(reinterpret_cast<const char*>(data), size);
  try {
    const manip::Robot robot = manip::Robot::from_urdf_string(xml, false, "fuzz.urdf");
    if (robot.num_bodies() < 1 || robot.body(0).parent >= 0) std::abort();
    for (int i = 1; i < robot.num_bodies(); ++i) {
      if (robot.body(i).parent < 0 || robot.body(i).parent >= i) std::abort();
    }
    for (int j = 0; j < robot.num_joints(); ++j) {
      if (robot.joint_body(j) < 1 || robot.joint_body(j) >= robot.num_bodies()) std::abort();
    }
  } catch (const manip::Error&) {
  }
  return 0;
}
