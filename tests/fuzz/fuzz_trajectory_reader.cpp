// libFuzzer target: the trajectory-file reader, given any bytes as a file, either returns a trajectory
// that passes the format's validation and survives a write and read back unchanged in shape, or throws
// manip::Error; anything else (another exception, a crash, a sanitizer report, a leak) is a bug, in our
// reader or in the HDF5 library under it. The input goes to a file because the reader takes a path.

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "manip/error.hpp"
#include "manip/formats/trajectory_file.hpp"

namespace {

std::filesystem::path scratch(const char* name) {
  return std::filesystem::temp_directory_path() / ("manip-fuzz-" + std::to_string(::getpid()) + "-" + name);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::filesystem::path input = scratch("in.h5"), output = scratch("out.h5");
  {
    std::ofstream out(input, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  try {
    const manip::formats::Trajectory trajectory = manip::formats::read_trajectory(input);
    manip::formats::validate(trajectory, "fuzz.h5");
    manip::formats::write_trajectory(output, trajectory);
    const manip::formats::Trajectory back = manip::formats::read_trajectory(output);
    if (back.runs.size() != trajectory.runs.size() || !(back.meta == trajectory.meta)) std::abort();
    for (std::size_t i = 0; i < back.runs.size(); ++i) {
      if (back.runs[i].t != trajectory.runs[i].t) std::abort();
    }
  } catch (const manip::Error&) {
  }
  return 0;
}
