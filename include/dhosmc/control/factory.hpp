// Controllers described as plain data (what a scenario file holds) and built from it.
#pragma once

#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "dhosmc/control/controller.hpp"
#include "dhosmc/model/homogeneous_norm.hpp"

namespace dhosmc {

/// [controller.observer]: Levant's differentiator on y_1 in place of the measured y.
struct ObserverSpec {
  std::string kind;                       ///< "" (none: the controller uses y) or "levant"
  int order = 0;                          ///< differentiator order k ≥ n − 1 (0: n − 1)
  double L = 1.0;                         ///< bound of the unknown part of y_1^{(k+1)}
  std::string discretization = "taylor";  ///< "explicit" | "taylor"
  Vector lambda;                          ///< recursive λ_0 … λ_k (empty: 1.1, 1.5, 2, 3, 5, 8)
};

/// The design file that supplied a controller's K and P (its `design` key), and what of the
/// design Theorem 3's certificate needs besides them: plain data, so that control includes no
/// design header (the sweep's certificate curves rebuild the Design from it).
struct DesignProvenance {
  std::string path;                         ///< the file as read ("": K and P were given inline)
  std::string kind;                         ///< "homogeneous" | "lmi"
  std::optional<Matrix> T;                  ///< coordinates of the LMI certificate
  std::optional<double> rho;                ///< ρ of the homogeneous design
  std::optional<double> rho1, rho2, Delta;  ///< ϱ1, ϱ2, Δ of (LMI_imp_Rn)
};

struct ControllerSpec {
  std::string name;  ///< label of the output files
  std::string kind;  ///< one of controller_kinds()
  Vector K;          ///< gains (hosmc, delayed-hosmc, linear)
  Matrix P;          ///< ILF matrix (hosmc, delayed-hosmc)
  double v_min = 0.0, v_max = std::numeric_limits<double>::infinity();  ///< hosmc
  double chi = 1.1, eta = 0.1;                                          ///< delayed-hosmc
  double k = 1.0;                                                       ///< smc amplitude
  Vector c;  ///< smc, super-twisting sliding vector
  NormOptions norm;
  std::string discretization = "explicit";  ///< hosmc, delayed-hosmc: "explicit" | "semi-implicit"
  double L = 1.0, k1 = 0.0, k2 = 0.0;       ///< super-twisting (k1, k2 = 0: defaults)
  double r1 = 5.0, r2 = 3.0;                ///< twisting
  double alpha = 0.0;                       ///< quasi-continuous amplitude (required)
  Vector betas;                             ///< quasi-continuous β (empty: published defaults)
  ObserverSpec observer;
  DesignProvenance design;  ///< hosmc, delayed-hosmc with a `design` file
};

/// "hosmc", "delayed-hosmc", "linear", "smc", "super-twisting", "twisting", "quasi-continuous".
const std::vector<std::string>& controller_kinds();

/// Whether `kind` accepts an observer (state-feedback laws; not smc, super-twisting, whose σ = cᵀy
/// is a measured output of relative degree one).
bool accepts_observer(const std::string& kind);

/// Builds the controller for sampling step h and plant order n (0: unknown; quasi-continuous then
/// takes r = betas.size() + 1). Throws InputError whose message starts with the
/// offending parameter's name (e.g. "chi must be > 1").
std::unique_ptr<Controller> make_controller(const ControllerSpec& spec, double step, int n = 0);

}  // namespace dhosmc
