// The sensor between the plant and the controllers ([sensor], issue 17): a per-component
// quantization (an encoder's resolution) of the measurement y = x + w, applied identically to
// every loop.
#pragma once

#include "dhosmc/model/chain.hpp"

namespace dhosmc {

/// Empty: exact measurements. Else n entries q_i ≥ 0 (0: component i exact).
struct SensorSpec {
  Vector quantization;
  bool identity() const { return quantization.size() == 0 || (quantization.array() == 0).all(); }
};

/// InputError naming sensor.quantization: a count other than 0 or n, an entry negative, NaN,
/// infinite or above the input bound.
void validate(const SensorSpec& spec, int n);

/// y_i ← q_i·round(y_i/q_i) for q_i > 0: the mid-tread quantizer (0 is a level), ties away from
/// zero. Where |y_i/q_i| ≥ 2⁵² the grid is no coarser than the doubles near y_i and y_i is left
/// as is (also ±inf, NaN). Allocates nothing.
void quantize(const SensorSpec& spec, StateVector& y);

}  // namespace dhosmc
