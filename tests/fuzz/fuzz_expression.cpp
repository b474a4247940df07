// libFuzzer: signal expressions (muparser) with rand()/randn(), evaluated over time.
#include <cstdint>
#include <stdexcept>
#include <string>

#include "dhosmc/error.hpp"
#include "dhosmc/sim/signals.hpp"

using namespace dhosmc;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // "let\nexpression" or an expression alone: the let names are fuzzed too (_pi, sin, t).
  const std::string input(reinterpret_cast<const char*>(data), size);
  const auto nl = input.find('\n');
  const std::string text = nl == std::string::npos ? input : input.substr(nl + 1);
  SignalSpec spec;
  if (nl != std::string::npos) spec.let = {input.substr(0, nl)};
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
  } catch (const dhosmc::InputError&) {  // parse error, unknown or taken name: reported
  }
  return 0;
}
