// libFuzzer target: the model JSON reader either returns a model that passes validation or throws
// manip::Error; anything else (another exception, a crash, a sanitizer report) is a bug.

#include <cstddef>
#include <cstdint>
#include <string_view>

#include "manip/error.hpp"
#include "manip/formats/model_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const manip::formats::GmmModel model = manip::formats::parse_model(text, "fuzz.json");
    manip::formats::validate(model, "fuzz.json");
    // What we read, we can write and read back.
    manip::formats::parse_model(manip::formats::format_model(model), "fuzz.json");
  } catch (const manip::Error&) {
  }
  return 0;
}
