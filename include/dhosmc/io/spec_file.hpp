// The JSON of `dhosmc design spec` (and Python's design_spec): a design file (io/design_file.hpp;
// with a linear plant its "plant" block) plus a "spec" block with the specification, the
// binding one and what the chosen design achieves (docs/design.md lists every key).
#pragma once

#include <string>

#include "dhosmc/design/spec_design.hpp"

namespace dhosmc {

std::string spec_to_json_string(const Specification& s, const SpecOptions& o, const SpecDesign& r);

}  // namespace dhosmc
