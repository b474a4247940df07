// ILF HOSMC of Theorem 1, eq. (HOSM_ctrl): u = K D_r(V_c⁻¹) y with V_c = max(v_min, min(v_max,
// V_y)), and what it shares with the delayed HOSMC (delayed_hosmc.hpp): the gains, the
// discretizations and the feedback u = K D_r(λ⁻¹) y.
#pragma once

#include <limits>
#include <string>
#include <string_view>

#include "dhosmc/control/consistent_discretization.hpp"
#include "dhosmc/control/controller.hpp"
#include "dhosmc/fixed/kernels.hpp"
#include "dhosmc/fixed/status.hpp"
#include "dhosmc/model/homogeneous_norm.hpp"

namespace dhosmc {

/// Gains of an ILF controller: K = Y X⁻¹ (1×n) and P = X⁻¹ (Theorem 1), as plain data.
struct IlfGains {
  Vector K;
  Matrix P;
};

/// How u is computed from K_h = K D_r(λ⁻¹) at a sample (λ = V_c or Ψ).
enum class IlfDiscretization {
  kExplicit,      ///< u = K_h y (the continuous law sampled)
  kSemiImplicit,  ///< u = K_h (I − h(A + bK_h))⁻¹ y (Polyakov, Efimov & Brogliato 2019)
  kConsistent,    ///< the same with λ from V(x̂_{k+1}) solved implicitly
                  ///< (consistent_discretization.hpp)
};

struct HosmcParams {
  IlfGains gains;
  double v_min = 0.0;  ///< clamp of the norm used in the control (toolbox: V_min)
  double v_max = std::numeric_limits<double>::infinity();
  NormOptions norm;
  IlfDiscretization discretization = IlfDiscretization::kExplicit;
  /// Saturation |u| ≤ u_max > 0 of the actuator the controller drives (inf: none).
  double u_max = std::numeric_limits<double>::infinity();
  double step = 0.0;  ///< sampling step h > 0, required by kSemiImplicit and kConsistent
  /// A non-finite y (a lost measurement): the last u, or u = 0; flagged NONFINITE either way.
  fixed::OnNonFinite on_nonfinite = fixed::OnNonFinite::kHold;
};

/// The law's arithmetic is the fixed-size core's (fixed/kernel.h), on this class's storage; the
/// norm is HomogeneousNorm's. A non-finite y gives the last u (or 0: on_nonfinite), flagged
/// (ControlSample::status).
class Hosmc final : public Controller {
 public:
  /// Throws InputError on sizes, P (see HomogeneousNorm), or v_min > v_max.
  explicit Hosmc(const HosmcParams& params);
  Hosmc(const Hosmc&) = delete;  // p_ points into this object
  Hosmc& operator=(const Hosmc&) = delete;
  ControlSample step(double t, const Eigen::Ref<const Vector>& y) override;
  void reset() override;
  int order() const override { return norm_.order(); }
  std::string_view kind() const override { return "hosmc"; }
  const HomogeneousNorm& norm() const { return norm_; }

 protected:
  NormRequest norm_request() const override { return {&norm_, s_.last_V}; }
  ControlSample step_with_norm(double t, const Eigen::Ref<const Vector>& y, double V) override;

 private:
  HomogeneousNorm norm_;
  StateVector K_;
  fixed::kernel_double::ilf_params p_{};
  fixed::kernel_double::ilf_state s_{};  // warm start, last u
  bool consistent_ = false;
  ConsistentLaw law_{K_, norm_.P(), p_.step};
};

namespace detail {
/// The ControlSample of a kernel step.
ControlSample control_sample(double u, double V, double lambda, unsigned status);
}  // namespace detail

/// u = K D_r(λ⁻¹) y, robust for any λ > 0; 0 when λ = 0 (y = 0 on the window).
inline double ilf_feedback(const StateVector& K, double lambda, const Eigen::Ref<const Vector>& y) {
  return fixed::kernel::feedback(static_cast<int>(K.size()), K.data(), lambda, y.data());
}

/// Semi-implicit u = K_h (I − h(A + bK_h))⁻¹ y with K_h = K D_r(λ⁻¹): the control that the
/// implicit Euler step of ẋ = (A + bK_h)x would apply at x_{k+1}. A is a shift and b = e_n, so
/// z = (I − h(A + bK_h))⁻¹ y is solved in O(n): z_i = y_i + h z_{i+1} (i < n) and the last row.
/// 0 when λ = 0; falls back to ilf_feedback if 1 − h Σ_j K_h,j h^{n−1−j} is not > 0 (never for
/// K ≤ 0) or K_h overflows.
inline double semi_implicit_feedback(const StateVector& K, double lambda, double h,
                                     const Eigen::Ref<const Vector>& y) {
  return fixed::kernel::semi_implicit_feedback(static_cast<int>(K.size()), K.data(), lambda, h,
                                               y.data());
}

/// Parses "explicit" | "semi-implicit" | "consistent"; throws InputError otherwise.
IlfDiscretization parse_ilf_discretization(const std::string& s);

}  // namespace dhosmc
