// libFuzzer: signal expressions (muparser) with rand()/randn(), evaluated over time.
#include <cstdint>
#include <stdexcept>
#include <string>

#include "dhosmc/sim/signals.hpp"

using namespace dhosmc;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  SignalSpec spec;
  spec.d = text;
  spec.w = {text, "0.1*rand()"};
  try {
    SignalGenerator g(spec, 2, 1);
    StateVector delta, w;
    double d;
    for (int k = 0; k < 64; ++k) {
      g.disturbances(0.01 * k, d, delta);
      g.noise(w);
    }
  } catch (const std::invalid_argument&) {  // parse error, unknown name: reported
  }
  return 0;
}
