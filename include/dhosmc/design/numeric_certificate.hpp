// A computed ISS certificate for the ILF HOSMC (Theorem 1, with V_min) and the delayed HOSMC
// (Theorem 2) of a design (K, P), continuous-time loop ẋ = Ax + b(u + d) + δ, y = x + w
// (docs/certificate.md has the argument and its assumptions).
//
// On the level set V(x) = r write x = D_r(r) z, zᵀPz = 1. Implicit differentiation of eq. (Q):
//   dV/dt = N / zᵀ(HP + PH)z,  H = diag(n, …, 1),
//   N = 2zᵀP[Az + b(u + d) + ε],  ε = r D_r(r⁻¹) δ  (|ε_i| ≤ r^{i−n} δ̄_i),
//   u = K D_r(Ψ⁻¹) y = K D_r(ρ) ẑ,  y = x + w = D_r(r) D_r(v) ẑ,  ẑᵀPẑ = 1,
//   v = V(y)/r = V(z + ω),  ω = D_r(r⁻¹) w  (|ω_i| ≤ r^{−(n−i+1)} w̄_i),  ρ = V(y)/Ψ ∈ (0, 1].
// The ILF law has Ψ = max(V(y), V_min): ρ = min(1, v/f), f = V_min/r. The delayed law has
// Ψ = max(V(y), e^{1−χ} min(M, M^χ)); at a time when V(x) = r and V(x) ≤ q r over the window
// (Razumikhin), M ≤ U(qr) = qr·ū(qr), ū(s) = sup{V(z + D_r(s⁻¹)w) : V(z) ≤ 1}, so again
// ρ ∈ [min(1, v/f), 1] with f ≤ e^{1−χ} q ū(qr).
// Every bound (ω̄, ε̄, f) decreases with r, so one branch and bound with the bounds of r_k (and f
// free in [0, f(r_k)]) proves N < 0 on every level r ≥ r_k at once. r* is the smallest such r_k
// found by bisection; the answer itself is the run of the branch and bound that certified it.
#pragma once

#include <string>

#include "dhosmc/model/chain.hpp"

namespace dhosmc {

enum class NumericController { kHosmc, kDelayedHosmc };

/// The analysis norm W = V_{P_a} on whose level sets the certificate is computed (the controller
/// keeps V = V_P): P_a = P, a given P_a, or one chosen by a sampled proxy (docs/certificate.md,
/// "An analysis norm"), falling back to P when P's proxy is at least as good.
enum class AnalysisNorm { kDesign, kGiven, kOptimized };

struct NumericCertificateOptions {
  NumericController controller = NumericController::kHosmc;
  double v_min = 0.0;  ///< ILF: Ψ = max(V(y), v_min), ≥ 0
  double chi = 0.0;    ///< delayed: χ > 1
  double eta = 0.0;    ///< delayed: η > 0 (the bound does not depend on it; validated only)
  /// Razumikhin factor q ≥ 1 of the delayed law's attraction argument (0: e^{(χ−1)/2}, so the
  /// floor e^{1−χ} q ū of Ψ/r tends to e^{(1−χ)/2} < 1 at large r and ρ = 1 there); q = 1 proves
  /// invariance only.
  double q = 0.0;
  /// Per-component bounds |w_i| ≤ w_sup_i, |δ_i| ≤ delta_sup_i (a box; a Euclidean ball of
  /// radius s is inside the box with every entry s), |d| ≤ d_sup. Sizes n.
  Vector w_sup, delta_sup;
  double d_sup = 0.0;
  double r_max = 1e6;       ///< no r* above this: not certified
  double rel_tol = 0.02;    ///< bisection in r stops at r_hi/r_lo ≤ 1 + rel_tol
  long box_budget = 50000;  ///< boxes per branch and bound before giving up at that r
  int samples = 4000;       ///< points z of the sampled lower bound (each with 2ⁿ + 8 w's)
  unsigned seed = 1;
  AnalysisNorm analysis = AnalysisNorm::kDesign;
  Matrix P_a;  ///< kGiven: P_a ≻ 0 with HP_a + P_aH ≻ 0 (HomogeneousNorm's checks)
  int optimize_evaluations = 600;  ///< kOptimized: proxy evaluations of each NLopt stage
  int optimize_samples = 300;      ///< kOptimized: points z of the proxy (fixed, from seed)
  /// Only the branch and bound at r_max: certified means every level ≥ r_max is decreasing
  /// (r* = r_max); no search below it, no sampled lower level (the sampled-data certificate's
  /// outer steps need only that decision).
  bool level_only = false;
};

struct NumericCertificate {
  bool certified = false;
  std::string reason;  ///< why not certified (empty when certified)
  int n = 0;
  double r_star = 0;      ///< limsup V ≤ r* (every level r ≥ r* certified decreasing)
  double r_lower = 0;     ///< a level r < r* at which a sampled point gives N ≥ 0 (0: none found)
  double gap = 0;         ///< r_star / r_lower (+inf when r_lower = 0)
  Vector x_max;           ///< max |x_i| on {V ≤ r*} = r*^{n−i+1} √((P⁻¹)_ii)
  double x_norm_max = 0;  ///< max |x| (Euclidean) on {V ≤ r*} = √λmax(D(r*) P⁻¹ D(r*))
  double N_upper = 0;     ///< certified upper bound of sup N at r* (< 0)
  double N_sampled = 0;   ///< sampled max of N at r* (≤ N_upper)
  double floor_bound = 0;  ///< f at r*: V_min/r* (ILF) or e^{1−χ} q ū(q r*) (delayed)
  double u_bar = 0;        ///< delayed: ū(q r*)
  double q = 0;
  long boxes = 0;        ///< boxes of the branch and bound at r*
  long boxes_total = 0;  ///< over the whole search
  int bb_runs = 0;       ///< branch-and-bound runs of the search
  double seconds = 0;
  /// The analysis norm W = V_{P_a} of r*, x_max, N: "design" (P_a = P), "given" or "optimized".
  std::string analysis = "design";
  Matrix P_a;
  /// Sampled max of dW/dt on {W = r} as r → ∞ (ω = ε = 0, the floor free, d = ±d̄) for P_a and
  /// for P: < 0 is necessary for any certificate; the proxy's ultimate max |x| for both.
  double margin_sampled = 0, margin_design = 0;
  double proxy_x = 0, proxy_x_design = 0;
  int optimize_evaluations = 0;  ///< proxy evaluations spent choosing P_a
  double optimize_seconds = 0;
};

/// Throws InputError (message naming the parameter) on sizes, P (HomogeneousNorm's checks),
/// negative or non-finite sups, v_min < 0, χ ≤ 1 or η ≤ 0 (delayed); a loop that cannot be
/// certified is returned with certified = false and the reason.
NumericCertificate numeric_certificate(const Vector& K, const Matrix& P,
                                       const NumericCertificateOptions& options);

std::string numeric_certificate_summary(const NumericCertificate& c);

/// The pieces, exposed for their tests.
namespace numeric_certificate_detail {

struct Range {
  double lo = 0, hi = 0;
};

/// A rigorous enclosure of V over the box [lo, hi] (0 ∉ box needed for lo > 0): bisection in s
/// of the interval Q(s, box), using V(y) ≤ s ⟺ Q(s, y) ≤ 0.
Range enclose_norm(const Matrix& P, const Vector& lo, const Vector& hi);

/// A rigorous upper bound of ū = sup{V(z + ω) : V(z) ≤ 1, |ω_i| ≤ omega_i}: the smallest s found
/// with {V ≤ 1} + box ⊂ {V ≤ s}, checked on support functions by branch and bound.
double sum_norm_sup(const Matrix& P, const Vector& omega);
/// The same over {V_{P_a} ≤ 1} + box: sup{V_P(z + ω) : zᵀP_a z ≤ 1, |ω_i| ≤ omega_i} (upper
/// bound), and a lower bound of inf{V_P(z + ω) : zᵀP_a z = 1} (0 when none found).
double sum_norm_sup(const Matrix& P, const Matrix& P_a, const Vector& omega);
double sum_norm_inf(const Matrix& P, const Matrix& P_a, const Vector& omega);

/// The analysis path's numerator on {W = r} at z (zᵀP_a z = 1) for the point (ω, σ = Ψ/r):
/// N = 2zᵀP_a[Az + b(K D(σ⁻¹)(z + ω) + d) + ε] with the worst d and ε (double arithmetic), and
/// the upper end of its interval enclosure over a box of z = T t, σ, ω in its box, where T is
/// `coordinates_a` (TᵀP_aT ≈ I).
double numerator_point_a(const Vector& K, const Matrix& P_a, const Vector& z, const Vector& omega,
                         double sigma, const Vector& eps_bar, double d_bar);
Matrix coordinates_a(const Vector& K, const Matrix& P, const Matrix& P_a);
double numerator_upper_a(const Vector& K, const Matrix& P, const Matrix& P_a, const Vector& t_lo,
                         const Vector& t_hi, double sigma_lo, double sigma_hi,
                         const Vector& omega_bar, const Vector& eps_bar, double d_bar);
/// The centred (mean-value) form the branch and bound uses where the plain one fails, over the
/// box of t after the contraction (σ ∈ [v, max(v, f)], f ∈ [0, f_hi], v = V_P(z + ω)); −inf when
/// the box holds no point of W's sphere, +inf when a piece cannot be enclosed.
double numerator_upper_a_centred(const Vector& K, const Matrix& P, const Matrix& P_a,
                                 const Vector& t_lo, const Vector& t_hi, const Vector& omega_bar,
                                 const Vector& eps_bar, double d_bar, double f_hi);

/// The same in the branch and bound's default coordinates of the analysis path: ẑ = T t on V_P's
/// unit sphere (TᵀPT ≈ I), z = D(v)ẑ − ω on W's (the box's t are ẑ's coordinates).
Matrix coordinates_a_hat(const Vector& K, const Matrix& P, const Matrix& P_a);
double numerator_upper_a_hat(const Vector& K, const Matrix& P, const Matrix& P_a,
                             const Vector& t_lo, const Vector& t_hi, const Vector& omega_bar,
                             const Vector& eps_bar, double d_bar, double f_hi);
/// The same over a sub-box [omega_lo, omega_hi] of ω's box (the branch and bound splits ω; the
/// level's ω̄ = omega_bar sets v's range). planted_bug (tests only): the form that carries ω in
/// the mean value without its ∇_ω term — not an upper bound, for the tests to catch.
double numerator_upper_a_hat(const Vector& K, const Matrix& P, const Matrix& P_a,
                             const Vector& t_lo, const Vector& t_hi, const Vector& omega_lo,
                             const Vector& omega_hi, const Vector& omega_bar, const Vector& eps_bar,
                             double d_bar, double f_hi, bool planted_bug = false);

/// The coordinates z = T t of the branch and bound (TᵀPT ≈ I, Tᵀ(PA_cl + A_clᵀP)T ≈ diagonal).
Matrix coordinates(const Vector& K, const Matrix& P);
/// Upper end of the interval enclosure of N = 2zᵀP[Az + b(K D(ρ)ẑ + d) + ε] maximised over
/// |d| ≤ d̄, |ε_i| ≤ ε̄_i, for z = T t, ẑ = z + Δ with t, Δ, ρ in the given boxes.
double numerator_upper(const Vector& K, const Matrix& P, const Vector& t_lo, const Vector& t_hi,
                       const Vector& D_lo, const Vector& D_hi, double rho_lo, double rho_hi,
                       const Vector& eps_bar, double d_bar);
/// N at a point from its definition (double arithmetic), the worst d and ε.
double numerator_point(const Vector& K, const Matrix& P, const Vector& z, const Vector& zh,
                       double rho, const Vector& eps_bar, double d_bar);

}  // namespace numeric_certificate_detail

}  // namespace dhosmc
