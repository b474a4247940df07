// The one conversion between a design (design/design.hpp) and the controller it feeds: the
// controller spec keeps K, P and, as plain data, what else of the design Theorem 3 needs.
#pragma once

#include <string>

#include "dhosmc/control/factory.hpp"
#include "dhosmc/design/design.hpp"

namespace dhosmc {

/// spec.K, spec.P from `design`, and its provenance (`path`: the design file; "" for a design
/// handed over as data), so that the same design can be certified later (controller_design).
void use_design(ControllerSpec& spec, const Design& design, const std::string& path = "");

/// The design behind a controller of plant order n: the one use_design recorded, else K and P
/// inline (kind "inline") with ρ = decay_rate when positive (certify's homogeneous default).
Design controller_design(const ControllerSpec& spec, int n);

}  // namespace dhosmc
