// The numeric ISS certificate of the sampled ILF and delayed HOSMC loops (explicit Euler at step
// h, u held, as the simulator's method = "euler"): the Euler loop as the continuous loop plus
// bounded perturbations (docs/certificate.md, "Sampled data").
//
// With x(τ) = x_k + (τ − t_k) f_k on [t_k, t_k + h], f_k = A x_k + b(u_k + d_k) + δ_k and
// u_k = u(x_k + w_k), the interpolant solves ẋ = Ax + b(u(x + w_k) + d_k + e) + δ_k + δ_h with
//   e   = u(x_k + w_k) − u(x(τ) + w_k)          (matched),
//   δ_h = −(τ − t_k) A f_k                      (mismatched, δ_h,n = 0).
// At a time with V(x(τ)) = r, |x_i| ≤ r^{n−i+1} c_i (c_i² = (P⁻¹)_ii), |u| ≤ U = Σ|K_i| c_i,
// |f_i| ≤ F_i (F_n = U + d̄ + δ̄_n, F_i = r^{n−i} c_{i+1} + h F_{i+1} + δ̄_i), so
// |δ_h,i| ≤ h F_{i+1} and, by the mean value theorem along the segment x(τ) + w_k → x_k + w_k on
// which V(y) ≥ s_lo = r·v_lo (v_lo a certified lower bound of V(z + ω) over zᵀPz = 1 and
// |ω_i| ≤ r^{−(n−i+1)}(w̄_i + h F_i)), |e| ≤ d̄_h(r) = Σ_i G_i s_lo^{−(n−i+1)} h F_i with
// ∂u/∂y_i = s^{−(n−i+1)}[K_i − (KHζ) ∂_iV(ζ)], |that bracket| ≤ G_i = |K_i| + 2κ√P_ii/λ
// (κ = √(KH P⁻¹ HKᵀ), λ = min ζᵀ(HP + PH)ζ on ζᵀPζ = 1; the floor region V(y) ≤ V_min has
// ∂u/∂y_i = K_i V_min^{−(n−i+1)}, within the same bound as s_lo ≤ V(y) ≤ V_min there).
// d̄_h(r) and r^{i−n} δ̄_h,i(r) decrease in r, so the continuous certificate with d̄ + d̄_h(r) and
// δ̄ + δ̄_h(r) proves every level ≥ r decreasing as soon as its r* ≤ r: r*_h is the smallest such r
// (outer bisection), a bound on limsup V(x_k) over the samples.
//
// The delayed law holds u_k = K D(Ψ_k⁻¹) y_k, Ψ_k = max(V(y_k), F_k), F_k = e^{1−χ} min(M_k, M_k^χ)
// over the window's η/h + 1 samples y_j = x(t_j) + w_j, points of the interpolant's y: at τ ∈
// [t_k, t_k + h), M_k ≤ max V(y(s)) over s ∈ [τ − η − h, τ], so the continuous Razumikhin bound
// (independent of η) holds with the window η + h. With the floor frozen, u(τ) = K D(max(V(y(τ)),
// F_k)⁻¹) y(τ) has Ψ(τ)/r in the continuous certificate's relaxation [v, max(v, f)], and
// e = u_k − u(τ) is the ILF law's (V_min = F_k) difference on one segment: the same d̄_h(r) (in the
// floor region the gain is |K_i| F_k^{−(n−i+1)} ≤ |K_i| s_lo^{−(n−i+1)}, as F_k > V(y) ≥ s_lo).
#pragma once

#include <string>

#include "dhosmc/design/numeric_certificate.hpp"

namespace dhosmc {

/// The constants of the sampling perturbation (rigorous upper bounds, lower for lambda).
struct SampledConstants {
  int n = 0;
  Vector c;      ///< c_i ≥ √((P⁻¹)_ii)
  Vector G;      ///< G_i ≥ sup |∂u/∂y_i| · s^{n−i+1}
  double U = 0;  ///< ≥ sup |u|
  double kappa = 0, lambda = 0;
};

/// Throws InputError for sizes, P not ≻ 0, HP + PH not ≻ 0 relative to P (λ ≤ 0).
SampledConstants sampled_constants(const Vector& K, const Matrix& P);

/// The extra perturbation at level r for step h.
struct SampledDeviation {
  bool finite = false;  ///< false when no positive v_lo is certified at r (the box is too big)
  double v_lo = 0;      ///< V(y)/r ≥ v_lo on the segment
  double d_extra = 0;   ///< d̄_h(r)
  Vector delta_extra;   ///< δ̄_h,i(r) (δ̄_h,n = 0)
  Vector F;             ///< F_i(r) ≥ |f_i|
};

SampledDeviation sampled_deviation(const Matrix& P, const SampledConstants& k, const Vector& w_sup,
                                   const Vector& delta_sup, double d_sup, double h, double r);

struct SampledCertificate {
  bool certified = false;
  std::string reason;
  double h = 0;
  double r_star = 0;           ///< limsup V(x_k) ≤ r_star (every level ≥ r_star decreasing)
  double r_continuous = 0;     ///< the continuous certificate's r* (h = 0), for comparison
  Vector x_max;                ///< max |x_i| on {V ≤ r_star}
  double x_norm_max = 0;       ///< max |x| on {V ≤ r_star}
  SampledDeviation deviation;  ///< at r_star
  long boxes = 0;              ///< of the branch and bound that certified r_star (extra sups)
  double N_upper = 0;          ///< its certified sup N at r_star (< 0)
  int outer_runs = 0;
  double seconds = 0;
  NumericController controller = NumericController::kHosmc;
  /// Delayed law: the Razumikhin factor q, the floor bound f ≥ F_k/r and ū(q r*_h) of the run at
  /// r*_h, and the window η + h in time that the Razumikhin argument covers.
  double q = 0, floor_bound = 0, u_bar = 0, window = 0;
};

/// ILF HOSMC (kHosmc) or delayed HOSMC (kDelayedHosmc: h must divide η, the simulator's window
/// rule, else InputError naming step), h > 0. Bisection in log r to rel_tol between the
/// continuous r* and options.r_max; options go to each numeric_certificate (its r_max is raised
/// to options.r_max).
SampledCertificate sampled_certificate(const Vector& K, const Matrix& P,
                                       const NumericCertificateOptions& options, double h,
                                       double rel_tol = 0.05);

std::string sampled_certificate_summary(const SampledCertificate& c);

}  // namespace dhosmc
