// ILF HOSMC of Theorem 1, eq. (HOSM_ctrl): u = K D_r(V_c⁻¹) y with V_c = max(v_min, min(v_max,
// V_y)), and the delayed HOSMC of Theorem 2, eq. (u): u = K D_r(Ψ⁻¹) y with Ψ of eq. (Psi).
#pragma once

#include <limits>
#include <string>

#include "dhosmc/control/controller.hpp"
#include "dhosmc/control/window_max.hpp"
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
};

struct HosmcParams {
  IlfGains gains;
  double v_min = 0.0;  ///< clamp of the norm used in the control (toolbox: V_min)
  double v_max = std::numeric_limits<double>::infinity();
  NormOptions norm;
  IlfDiscretization discretization = IlfDiscretization::kExplicit;
  double step = 0.0;  ///< sampling step h > 0, required by kSemiImplicit
};

class Hosmc final : public Controller {
 public:
  /// Throws InputError on sizes, P (see HomogeneousNorm), or v_min > v_max.
  explicit Hosmc(const HosmcParams& params);
  ControlSample step(double t, const Eigen::Ref<const Vector>& y) override;
  void reset() override { last_V_ = 0.0; }
  int order() const override { return norm_.order(); }
  std::string_view kind() const override { return "hosmc"; }
  NormRequest norm_request() const override { return {&norm_, last_V_}; }
  ControlSample step_with_norm(double t, const Eigen::Ref<const Vector>& y, double V) override;
  const HomogeneousNorm& norm() const { return norm_; }

 private:
  HomogeneousNorm norm_;
  StateVector K_;
  double v_min_, v_max_;
  IlfDiscretization disc_;
  double h_;
  double last_V_ = 0.0;  // warm start
};

struct DelayedHosmcParams {
  IlfGains gains;
  double chi = 1.1;   ///< χ > 1
  double eta = 0.1;   ///< η > 0, a multiple of the sampling step
  double step = 0.0;  ///< sampling step h > 0: the window holds η/h + 1 samples
  NormOptions norm;
  IlfDiscretization discretization = IlfDiscretization::kExplicit;
};

/// Ψ = max[V, e^{1−χ} min(M, M^χ)] with M the window maximum, eq. (Psi).
double delayed_psi(double V, double M, double chi);

class DelayedHosmc final : public Controller {
 public:
  /// Throws InputError on χ ≤ 1, η ≤ 0, step ≤ 0, η not a multiple of step, sizes, P.
  explicit DelayedHosmc(const DelayedHosmcParams& params);
  ControlSample step(double t, const Eigen::Ref<const Vector>& y) override;
  void reset() override;
  int order() const override { return norm_.order(); }
  std::string_view kind() const override { return "delayed-hosmc"; }
  NormRequest norm_request() const override { return {&norm_, last_V_}; }
  ControlSample step_with_norm(double t, const Eigen::Ref<const Vector>& y, double V) override;
  const HomogeneousNorm& norm() const { return norm_; }
  double chi() const { return chi_; }
  double eta() const { return eta_; }
  std::size_t window_length() const { return window_.length(); }

 private:
  HomogeneousNorm norm_;
  StateVector K_;
  double chi_, eta_;
  IlfDiscretization disc_;
  double h_;
  SlidingWindowMax window_;
  double last_V_ = 0.0;
  double last_M_ = -1.0, last_floor_ = 0.0;  // M changes rarely: e^{1−χ} min(M, M^χ) is cached
};

/// u = K D_r(λ⁻¹) y, robust for any λ > 0; 0 when λ = 0 (y = 0 on the window).
double ilf_feedback(const StateVector& K, double lambda, const Eigen::Ref<const Vector>& y);

/// Semi-implicit u = K_h (I − h(A + bK_h))⁻¹ y with K_h = K D_r(λ⁻¹): the control that the
/// implicit Euler step of ẋ = (A + bK_h)x would apply at x_{k+1}. A is a shift and b = e_n, so
/// z = (I − h(A + bK_h))⁻¹ y is solved in O(n): z_i = y_i + h z_{i+1} (i < n) and the last row.
/// 0 when λ = 0; falls back to ilf_feedback if 1 − h Σ_j K_h,j h^{n−1−j} is not > 0 (never for
/// K ≤ 0) or K_h overflows.
double semi_implicit_feedback(const StateVector& K, double lambda, double h,
                              const Eigen::Ref<const Vector>& y);

/// Parses "explicit" | "semi-implicit"; throws InputError otherwise.
IlfDiscretization parse_ilf_discretization(const std::string& s);

}  // namespace dhosmc
