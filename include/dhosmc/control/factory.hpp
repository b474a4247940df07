// Controllers described as plain data (what a scenario file holds) and built from it.
#pragma once

#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "dhosmc/control/controller.hpp"
#include "dhosmc/control/controller_parameters.hpp"
#include "dhosmc/control/differentiator.hpp"
#include "dhosmc/control/hosmc.hpp"
#include "dhosmc/model/homogeneous_norm.hpp"

namespace dhosmc {

/// [controller.observer]: Levant's differentiator on y_1 in place of the measured y. The keys and
/// their checks: controller_parameters() (observer.*).
struct ObserverSpec {
  ObserverKind kind = ObserverKind::kNone;  ///< none: the controller uses y
  int order = 0;                            ///< differentiator order k ≥ n − 1 (0: n − 1)
  double L = 1.0;                           ///< bound of the unknown part of y_1^{(k+1)}
  DifferentiatorDiscretization discretization = DifferentiatorDiscretization::kTaylor;
  Vector lambda;  ///< recursive λ_0 … λ_k (empty: 1.1, 1.5, 2, 3, 5, 8)
};

/// The design that supplied a controller's K and P (its `design` key), and what of the design
/// Theorem 3's certificate needs besides them: plain data, so that control includes no design
/// header (analysis/controller_design.hpp converts both ways).
struct DesignProvenance {
  std::string path;                         ///< the design file ("": handed over as data)
  std::string kind;                         ///< "homogeneous" | "lmi"; "": K and P inline
  std::optional<Matrix> T;                  ///< coordinates of the LMI certificate
  std::optional<double> rho;                ///< ρ of the homogeneous design
  std::optional<double> rho1, rho2, Delta;  ///< ϱ1, ϱ2, Δ of (LMI_imp_Rn)
};

/// A [[controller]] table as data; the keys and their checks: controller_parameters().
struct ControllerSpec {
  std::string name;  ///< label of the output files
  ControllerKind kind = ControllerKind::kHosmc;
  Vector K;  ///< gains (hosmc, delayed-hosmc, linear)
  Matrix P;  ///< ILF matrix (hosmc, delayed-hosmc)
  double v_min = 0.0, v_max = std::numeric_limits<double>::infinity();  ///< hosmc
  double chi = 1.1, eta = 0.1;                                          ///< delayed-hosmc
  double psi_min = 0.0;                                                 ///< delayed-hosmc
  double u_max = std::numeric_limits<double>::infinity();               ///< hosmc, delayed-hosmc
  fixed::OnNonFinite on_nonfinite = fixed::OnNonFinite::kHold;          ///< hosmc, delayed-hosmc
  double k = 1.0;                                                       ///< smc amplitude
  Vector c;  ///< smc, super-twisting sliding vector
  NormOptions norm;
  IlfDiscretization discretization = IlfDiscretization::kExplicit;  ///< hosmc, delayed-hosmc
  double L = 1.0, k1 = 0.0, k2 = 0.0;  ///< super-twisting (k1, k2 = 0: defaults)
  double r1 = 5.0, r2 = 3.0;           ///< twisting
  double alpha = 0.0;                  ///< quasi-continuous amplitude (required)
  Vector betas;                        ///< quasi-continuous β (empty: published defaults)
  ObserverSpec observer;
  DesignProvenance design;  ///< hosmc, delayed-hosmc with a `design` file
  /// The kind the scenario named when it was resolved into this one at load ("lqr": a linear
  /// law), with the weights it was solved with; "" otherwise. Outputs report it (kind_name).
  std::string resolved_from;
  Matrix lqr_Q;
  double lqr_R = 0.0;
};

/// The kind outputs report: resolved_from if set ("lqr"), else to_string(kind).
inline std::string kind_name(const ControllerSpec& c) {
  return c.resolved_from.empty() ? std::string(to_string(c.kind)) : c.resolved_from;
}

/// "hosmc", "delayed-hosmc", "linear", "smc", "super-twisting", "twisting", "quasi-continuous".
const std::vector<std::string>& controller_kinds();

/// Builds the controller for sampling step h and plant order n (0: unknown; quasi-continuous then
/// takes r = betas.size() + 1). Throws InputError whose message starts with the
/// offending parameter's name (e.g. "chi must be > 1").
std::unique_ptr<Controller> make_controller(const ControllerSpec& spec, double step, int n = 0);

/// A controller from keyword parameters, as the bindings take them (Python keyword arguments, an
/// Octave struct): the keys of controller_parameters(), observer options as "observer.<key>",
/// plus "step" (the sampling step h) and "n" (the plant order) that a scenario has elsewhere.
/// The front-end converts each value by the parameter's type (parameter() says which); the
/// checks and messages are the builder's, hence the same in every front-end.
class ControllerBuilder {
 public:
  /// InputError for an unknown kind (naming the nearest).
  explicit ControllerBuilder(const std::string& kind);
  /// The parameter `key` names; InputError if it is unknown (naming the nearest key) or does
  /// not apply to the kind. "step" and "n" are described as a number and an integer.
  const ControllerParameter& parameter(const std::string& key) const;
  /// Checks and stores a value of `key` (not a kDesign key: the front-end applies a design to
  /// spec() itself and calls given("design")).
  void set(const std::string& key, const ParameterValue& value);
  /// Records that `key` was given (set() does it).
  void given(const std::string& key) { given_.push_back(key); }
  ControllerSpec& spec() { return spec_; }
  int order() const { return n_; }
  /// The controller: InputError if design and K/P are both given, a required key is missing,
  /// or the factory refuses the parameters (its message prefixed with the kind).
  std::unique_ptr<Controller> build() const;

 private:
  std::string kind_;
  ControllerSpec spec_;
  double step_ = 0.0;
  int n_ = 0;
  std::vector<std::string> given_;
};

}  // namespace dhosmc
