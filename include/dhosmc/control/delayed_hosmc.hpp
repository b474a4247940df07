// The delayed HOSMC of Theorem 2, eq. (u): u = K D_r(Ψ⁻¹) y with Ψ of eq. (Psi), M the maximum
// of V_y over the last η seconds.
#pragma once

#include <cstddef>
#include <limits>
#include <string_view>

#include "dhosmc/control/controller.hpp"
#include "dhosmc/control/hosmc.hpp"
#include "dhosmc/control/window_max.hpp"
#include "dhosmc/model/homogeneous_norm.hpp"

namespace dhosmc {

struct DelayedHosmcParams {
  IlfGains gains;
  double chi = 1.1;  ///< χ > 1
  double eta = 0.1;  ///< η > 0, a multiple of the sampling step
  NormOptions norm;
  IlfDiscretization discretization = IlfDiscretization::kExplicit;
  /// Floor on Ψ ≥ 0, Ψ ← max(Ψ, psi_min): without it, noise-free sampled runs drive Ψ towards 0,
  /// K D_r(Ψ⁻¹) grows without bound and the chattering grows as h shrinks (a deployment safeguard,
  /// not in the paper; 0: none).
  double psi_min = 0.0;
  /// Saturation |u| ≤ u_max > 0 of the actuator the controller drives (inf: none).
  double u_max = std::numeric_limits<double>::infinity();
  double step = 0.0;  ///< sampling step h > 0: the window holds η/h + 1 samples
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
  const HomogeneousNorm& norm() const { return norm_; }
  double chi() const { return chi_; }
  double eta() const { return eta_; }
  std::size_t window_length() const { return window_.length(); }

 protected:
  NormRequest norm_request() const override { return {&norm_, last_V_}; }
  ControlSample step_with_norm(double t, const Eigen::Ref<const Vector>& y, double V) override;

 private:
  HomogeneousNorm norm_;
  StateVector K_;
  double chi_, eta_, psi_min_, u_max_;
  IlfDiscretization disc_;
  double h_;
  SlidingWindowMax window_;
  double last_V_ = 0.0;
  double last_M_ = -1.0, last_floor_ = 0.0;  // M changes rarely: e^{1−χ} min(M, M^χ) is cached
};

}  // namespace dhosmc
