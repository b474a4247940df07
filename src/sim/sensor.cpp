#include "dhosmc/sim/sensor.hpp"
#include "dhosmc/error.hpp"
#include "dhosmc/input.hpp"

#include <cmath>
#include <string>

namespace dhosmc {

void validate(const SensorSpec& spec, int n) {
  const auto count = spec.quantization.size();
  if (count != 0 && count != n)
    throw InputError("sensor.quantization has " + std::to_string(count) + " entries, expected " +
                     std::to_string(n) + " (the plant order; 0 for an exact component)");
  for (int i = 0; i < count; ++i)
    checked_number(spec.quantization[i], "sensor.quantization[" + std::to_string(i) + "]",
                   NumberRange::non_negative());
}

void quantize(const SensorSpec& spec, StateVector& y) {
  for (int i = 0; i < spec.quantization.size(); ++i) {
    const double q = spec.quantization[i];
    if (!(q > 0.0)) continue;
    const double levels = y[i] / q;
    if (!(std::abs(levels) < 0x1.0p52)) continue;  // already on a grid this fine (or not finite)
    y[i] = q * std::round(levels);
  }
}

}  // namespace dhosmc
