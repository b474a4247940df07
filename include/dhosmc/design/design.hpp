// A controller design: K, P and how they were obtained (the data design feeds control with; its
// JSON file format is io/design_file.hpp).
#pragma once

#include <map>
#include <optional>
#include <string>

#include "dhosmc/design/homogeneous_design.hpp"
#include "dhosmc/model/chain.hpp"

namespace dhosmc {

struct SolverInfo {
  std::string status;  ///< e.g. "solved", "partial accuracy"
  int code = 0;        ///< CSDP return code
  double time_s = 0;   ///< wall time of the solve
};

struct Design {
  std::string kind;  ///< "homogeneous" or "lmi"
  int n = 0;
  Vector K;  ///< length n
  Matrix P;  ///< n×n
  std::optional<Matrix> X;
  std::optional<Vector> Y;
  std::optional<Matrix> T;  ///< coordinates of the LMI certificate (lmi_design.hpp)
  std::optional<double> rho, rho1, rho2, Delta;
  std::optional<std::string> objective;
  std::map<std::string, double> margins;
  std::optional<std::string> certificate;  ///< what "margins" certify, in words
  std::optional<SolverInfo> solver;
};

/// The homogeneous design as a Design (kind "homogeneous", with X, Y = KX and rho).
Design to_design(const HomogeneousDesign& h);

}  // namespace dhosmc
