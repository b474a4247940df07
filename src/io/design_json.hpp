// Local reader of design JSON files ({"n": …, "K": […], "P": [[…], …]}) for the scenario key
// `design`. To be replaced by the shared read_design_file of dhosmc/design/design_file.hpp.
#pragma once

#include <string>

#include "dhosmc/model/chain.hpp"

namespace dhosmc {

struct DesignGains {
  Vector K;
  Matrix P;
};

/// Reads K and P of a design of order `expected_order`; throws InputError naming the file.
DesignGains read_design_json(const std::string& path, int expected_order);

}  // namespace dhosmc
