// The JSON form of a Theorem 3 certificate (design/certificate.hpp), as `dhosmc certify` writes
// it and Python's certify() returns it: the certificate's numbers (null where infinite or
// undefined), its hypotheses with their margins, and optionally the ultimate bound for given
// sup|w|, sup|δ|.
#pragma once

#include <string>

#include "dhosmc/design/certificate.hpp"

namespace dhosmc {

std::string certificate_to_json_string(const Certificate& c);
/// The same with "ultimate_bound": {w_sup, delta_sup, rho_d, rho_delta, V, x, x_proof} for the
/// given sup|w|, sup|δ| (finite, ≥ 0).
std::string certificate_to_json_string(const Certificate& c, double w_sup, double delta_sup);

}  // namespace dhosmc
