// The consistent (fully implicit) discretization of the ILF laws, `discretization =
// "consistent"` (Polyakov, Efimov & Brogliato 2019: the implicit Euler step of the homogeneous
// closed loop). At a sample y_k with step h it computes the control that the implicit step
//   x̂ = y_k + h (A x̂ + b K D_r(V(x̂)⁻¹) x̂)                                   (I)
// applies at x̂ = x̂_{k+1}, with the homogeneous norm V taken at x̂ itself, not at y_k (the
// semi-implicit law freezes V = V(y_k)). With x̂ = D_r(s) z and A D_r(s) = s⁻¹ D_r(s) A,
// b = s⁻¹ D_r(s) b, (I) is one scalar equation for the unknown s = V(x̂):
//   ‖z(s)‖_P = 1,   z(s) = (I − (h/s) A_K)⁻¹ D_r(s⁻¹) y_k,   A_K = A + bK,          (C)
// and then u = K z(s) = K_h (I − h(A + bK_h))⁻¹ y_k with K_h = K D_r(s⁻¹): the semi-implicit
// feedback at λ = s. The laws' clamps apply to s as they apply to V (λ = clamp(s, v_min, v_max)
// for the ILF HOSMC, λ = Ψ = max(s, e^{1−χ} min(M, M^χ), psi_min) for the delayed one; M stays the
// window maximum of the measured V_y), so u is always the semi-implicit feedback at λ.
// What it preserves: for P A_K + A_Kᵀ P ≺ 0, (I − τ A_K)⁻¹ contracts the P-norm, so s < V(y_k):
// V decreases at every step, by about ρh while V ≫ h for a design with dV/dt = −ρ, then
// superlinearly (order n/(n−1)), so the disturbance-free discrete loop x_{k+1} = x̂ is at 0 to
// rounding after about V(x_0)/(ρh) steps, the continuous settling time; h → 0 gives s → V(y_k)
// and the continuous law.
#pragma once

#include "dhosmc/fixed/kernels.hpp"
#include "dhosmc/model/chain.hpp"

namespace dhosmc {

/// The solve of (C) at one sample: s, its check and its cost.
struct ConsistentSolve {
  double V = 0.0;         ///< s = V(x̂_{k+1}) (0 when y = 0)
  double residual = 0.0;  ///< | ‖z(s)‖²_P − 1 |, recomputed at the returned s
  int evaluations = 0;    ///< of ‖z(·)‖_P
  bool ok = true;         ///< residual within kConsistentTolerance (else s is the fallback V_y)
};

/// Accepted |‖z(s)‖²_P − 1| at the returned s (the quadratic form's rounding for cond(P) ≲ 1e5).
inline constexpr double kConsistentTolerance = 1e-10;

/// Solver of (C) for one design (K, P) and step h; holds references, allocates nothing.
class ConsistentLaw {
 public:
  /// K: 1×n stabilizing gain (all K_i < 0 for A_K Hurwitz, which keeps I − τA_K invertible);
  /// P: the norm's matrix; h > 0. Checked by the controllers that own them.
  /// h is read at each solve (the owner's sampling step, set after construction).
  ConsistentLaw(const StateVector& K, const StateMatrix& P, const double& h)
      : K_(K), P_(P), h_(h) {}
  /// s solving (C) for the sample y with V_y = V(y) > 0 the measured norm (the bracket's start).
  /// y = 0 (V_y = 0): s = 0. No root down to V_y 2⁻²⁰⁰ (y along b: x̂ = 0, the step reaches the
  /// origin): that lowest s, whose K z(s) is the limit u = −y_n/h. If the solve cannot certify a
  /// root (non-finite values, no sign change upwards, residual above tolerance), returns ok =
  /// false and s = V_y (the semi-implicit law), which the controllers flag.
  ConsistentSolve solve(const double* y, double V_y) const;
  /// ‖z(s)‖²_P − 1 of (C) (+inf when z overflows: s too small). For tests and the solve.
  double residual(const double* y, double s) const;
  /// u = K z(λ) = K_h (I − h(A + bK_h))⁻¹ y, K_h = K D_r(λ⁻¹): the semi-implicit feedback at λ,
  /// by the resolvent that does not cancel for h ≫ λ; 0 for λ = 0, NaN if z overflows.
  double feedback(const double* y, double lambda) const;
  double step() const { return h_; }

 private:
  const StateVector& K_;
  const StateMatrix& P_;
  const double& h_;
};

namespace detail {
/// The ILF HOSMC's step given V = V_y(y_k) (hosmc_step_with_norm of fixed/kernel.h with s of (C)
/// for V in λ = clamp(·, v_min, v_max)); an uncertified solve is flagged NORM_LIMIT.
unsigned consistent_hosmc_step(const fixed::kernel_double::ilf_params& p,
                               fixed::kernel_double::ilf_state& s, const ConsistentLaw& law,
                               double t, const double* y, double V, double* u, unsigned status);
/// The delayed HOSMC's step (delayed_step_with_norm of fixed/kernel.h with s for V in Ψ; the
/// window keeps the measured V).
unsigned consistent_delayed_step(const fixed::kernel_double::ilf_params& p,
                                 fixed::kernel_double::ilf_state& s, const ConsistentLaw& law,
                                 double t, const double* y, double V, int bins, double* u,
                                 fixed::kernel_double::step_info* info, unsigned status);
}  // namespace detail

}  // namespace dhosmc
