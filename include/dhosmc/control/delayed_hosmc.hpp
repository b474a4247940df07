// The delayed HOSMC of Theorem 2, eq. (u): u = K D_r(Ψ⁻¹) y with Ψ of eq. (Psi), M the maximum
// of V_y over the last η seconds.
#pragma once

#include <cstddef>
#include <limits>
#include <string_view>
#include <vector>

#include "dhosmc/control/controller.hpp"
#include "dhosmc/control/hosmc.hpp"
#include "dhosmc/fixed/kernels.hpp"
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
  /// A non-finite y: the last u, or u = 0; flagged either way (a rejected time always holds).
  fixed::OnNonFinite on_nonfinite = fixed::OnNonFinite::kHold;
};

/// Ψ = max[V, e^{1−χ} min(M, M^χ)] with M the window maximum, eq. (Psi).
double delayed_psi(double V, double M, double chi);

/// The law's arithmetic, Ψ and the delay window in time are the fixed-size core's (fixed/kernel.h:
/// a sample ½h … 1.5h after the last one is the next; earlier joins its bin; later holds the last
/// V over the missed bins; a t not after the last sample is rejected), on this class's storage;
/// the norm is HomogeneousNorm's. A rejected time gives the last u, a non-finite y the last u or 0
/// (on_nonfinite), flagged (ControlSample::status).
class DelayedHosmc final : public Controller {
 public:
  /// Throws InputError on χ ≤ 1, η ≤ 0, step ≤ 0, η not a multiple of step, sizes, P.
  explicit DelayedHosmc(const DelayedHosmcParams& params);
  DelayedHosmc(const DelayedHosmc&) = delete;  // p_, s_ point into this object
  DelayedHosmc& operator=(const DelayedHosmc&) = delete;
  ControlSample step(double t, const Eigen::Ref<const Vector>& y) override;
  void reset() override;
  int order() const override { return norm_.order(); }
  std::string_view kind() const override { return "delayed-hosmc"; }
  const HomogeneousNorm& norm() const { return norm_; }
  double chi() const { return p_.chi; }
  double eta() const { return eta_; }
  const StateVector& K() const { return K_; }
  std::size_t window_length() const { return ring_.size(); }

 protected:
  NormRequest norm_request() const override { return {&norm_, s_.last_V}; }
  ControlSample step_with_norm(double t, const Eigen::Ref<const Vector>& y, double V) override;

 private:
  HomogeneousNorm norm_;
  StateVector K_;
  double eta_;
  std::vector<double> ring_;  // the window's η/h + 1 values
  fixed::kernel_double::ilf_params p_{};
  fixed::kernel_double::ilf_state s_{};
  bool consistent_ = false;
  ConsistentLaw law_{K_, norm_.P(), p_.step};
};

}  // namespace dhosmc
