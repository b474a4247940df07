// The JSON form of a Theorem 3 certificate (design/certificate.hpp), as `dhosmc certify` writes
// it and Python's certify() returns it: the certificate's numbers (null where infinite or
// undefined), its hypotheses with their margins, and optionally the ultimate bound for given
// sup|w|, sup|δ|.
#pragma once

#include <cmath>
#include <string>

#include "dhosmc/design/certificate.hpp"

namespace dhosmc {

/// control_bound: the design's a-priori |u| bound √(K P⁻¹ Kᵀ) (design/plant_transform.hpp), written
/// as "control_bound" when finite (NaN: left out).
std::string certificate_to_json_string(const Certificate& c, double control_bound = NAN);
/// The same with "ultimate_bound": {w_sup, delta_sup, rho_d, rho_delta, V, x, x_proof} for the
/// given sup|w|, sup|δ| (finite, ≥ 0).
std::string certificate_to_json_string(const Certificate& c, double w_sup, double delta_sup,
                                       double control_bound = NAN);

}  // namespace dhosmc
