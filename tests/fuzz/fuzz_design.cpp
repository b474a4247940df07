// libFuzzer: design JSON files, then the norm of the design read.
#include <cstdint>
#include <stdexcept>
#include <string>

#include "dhosmc/error.hpp"
#include "dhosmc/io/design_file.hpp"
#include "dhosmc/model/homogeneous_norm.hpp"

using namespace dhosmc;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const Design d = design_from_json_string(text, "fuzz.json");
    const HomogeneousNorm V(d.P);
    (void)V(Vector::Ones(d.n));
  } catch (const InputError&) {  // malformed file or inadmissible P: reported
  }
  return 0;
}
