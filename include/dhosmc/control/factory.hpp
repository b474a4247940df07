// Controllers described as plain data (what a scenario file holds) and built from it.
#pragma once

#include <limits>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "dhosmc/control/controller.hpp"
#include "dhosmc/model/homogeneous_norm.hpp"

namespace dhosmc {

struct ControllerSpec {
  std::string name;  ///< label of the output files
  std::string kind;  ///< one of controller_kinds()
  Vector K;          ///< gains (hosmc, delayed-hosmc, linear)
  Matrix P;          ///< ILF matrix (hosmc, delayed-hosmc)
  double v_min = 0.0, v_max = std::numeric_limits<double>::infinity();  ///< hosmc
  double chi = 1.1, eta = 0.1;                                          ///< delayed-hosmc
  double k = 1.0;  ///< smc amplitude
  Vector c;        ///< smc sliding vector
  NormOptions norm;
};

/// "hosmc", "delayed-hosmc", "linear", "smc".
const std::vector<std::string>& controller_kinds();

/// Builds the controller for sampling step h. Throws std::invalid_argument whose message starts
/// with the offending parameter's name (e.g. "chi must be > 1").
std::unique_ptr<Controller> make_controller(const ControllerSpec& spec, double step);

}  // namespace dhosmc
