// libFuzzer target: the CSV importer either returns a valid run (t strictly increasing, q finite, one column
// per named joint) or throws manip::Error; anything else (another exception, a crash, a sanitizer report) is
// a bug.

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "manip/error.hpp"
#include "manip/formats/csv_import.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const manip::formats::Run run = manip::formats::parse_demonstration_csv(text, "fuzz.csv");
    const bool ok =
        run.q && run.q->rows() == run.t.size() && run.t.size() > 0 && run.q->allFinite() &&
        static_cast<std::size_t>(run.q->cols()) == run.meta.joint_names.size() &&
        (run.t.size() < 2 || (run.t.tail(run.t.size() - 1) - run.t.head(run.t.size() - 1)).minCoeff() > 0);
    if (!ok) std::abort();
  } catch (const manip::Error&) {
  }
  return 0;
}
