// Theorem 3 made computable: for a design (K, P), ϱ1, ϱ2, Δ and χ, the smallest γ1, γ2, γ3 with
//   𝒬 = [Π Pb PbK PbK P; bᵀP −ϱ2 0 0 0; (bK)ᵀP 0 −γ1I 0 0; (bK)ᵀP 0 0 −γ2I 0; P 0 0 0 −γ3I] ⪯ 0,
//   Π = AᵀP + PA + PbK + KᵀbᵀP + ϱ1(PG_r + G_rP)            (proof of Theorem 3),
// found by an SDP minimizing γ1 + γ2 + γ3, and the quantities of the proof built from them:
//   ξ = 1 + min{√q, q^{1/(2n)}},  q = (ϱ1 − ϱ2Δ²)/(4γ2);
//   α = (ϱ1 − ϱ2Δ²)/(4γ1) · min{zᵀ(PG+GP)z : zᵀPz = 1};
//   ρ_δ(s) = max{√(κ s²), (κ s²)^{1/(2(n−1))}},  κ = 6γ3λmax(P)/(ϱ1 − ϱ2Δ²) (when PG+GP ⪰ I;
//   otherwise 6γ3/((ϱ1 − ϱ2Δ²) min{zᵀ(PG+GP)z : zᵀPz = 1}));
//   ρ_V(s) = e^{1−χ}ξ^{χ+1} min{s, s^χ}, which needs e^{1−χ}ξ^{χ+1} < 1, i.e.
//   χ(1 − ln ξ) > 1 + ln ξ (docs/paper-facts.md §3: a lower bound χ > (1 + ln ξ)/(1 − ln ξ) when ln
//   ξ < 1).
//
// The asymptotic gains of the proof (rho_delta, rho_d, certified_ultimate_bound below) use
//   ξ_g = (1 + √q)^{1/n}  instead of the paper's ξ (the one reported as `xi`): the proof bounds
//   (D_r(a) − I)² by max{(a−1)², (a−1)^{2n}} I, which is false (a = 1.5, n = 2: the entry a² − 1
//   = 1.25 exceeds max{0.5, 0.25}); for a = V/V_y ∈ [1/ξ, ξ] the correct bound is (ξⁿ − 1)², so
//   (cond_B) needs ξⁿ − 1 ≤ √q. ξ_g ≤ ξ, so the flag `theorem3` (computed with ξ) implies that
//   ρ_V contracts with ξ_g as well.
#pragma once

#include <optional>
#include <string>

#include "dhosmc/design/design.hpp"

namespace dhosmc {

struct CertificateOptions {
  double chi = 1.1;
  /// Δ (bound on |d|); default: the design's Delta, else 1.
  std::optional<double> Delta;
  /// ϱ1, ϱ2; default: the design's. A homogeneous design has none: then ϱ1 = ρ/2 (half its decay
  /// rate, so Π = −(ρ/2)(PG+GP) ≺ 0) and ϱ2 = 1.25·bᵀP(−Π)⁻¹Pb (1.25 × the smallest value with
  /// [Π Pb; bᵀP −ϱ2] ⪯ 0, leaving room for finite γ's).
  std::optional<double> rho1, rho2;
};

struct Certificate {
  int n = 0;
  double chi = 0, rho1 = 0, rho2 = 0, Delta = 0;
  std::string rho_source;   ///< "design", "option" or "homogeneous default"
  bool Q_feasible = false;  ///< an SDP found γ's with 𝒬 ⪯ 0 (verified)
  double gamma1 = 0, gamma2 = 0, gamma3 = 0;
  double Q_max_eig = 0;  ///< λmax(𝒬) at the γ's (≤ ~0)
  double xi = 0, alpha = 0, kappa_delta = 0;
  double rhoV_factor = 0;       ///< e^{1−χ} ξ^{χ+1}
  double chi_min = 0;           ///< (1 + ln ξ)/(1 − ln ξ) (+inf if ln ξ ≥ 1)
  bool rhoV_contracts = false;  ///< rhoV_factor < 1
  // Hypotheses.
  bool P_positive = false, PG_positive = false;
  double PG_min_eig = 0;  ///< λmin(PG+GP); the proof of ξ uses PG+GP ⪰ I
  bool PG_at_least_identity = false;
  bool rho_condition = false;  ///< ϱ1 > ϱ2Δ² > 0
  /// X = P⁻¹, Y = KX satisfy (LMI_imp_Rn) strictly, certified (certify_lmi in lmi_design.hpp)
  bool lmi_imp_Rn = false;
  /// The certified margins of certify_lmi (≤ 0: not certified) in lmi_coordinates: the design's
  /// T, or the power-of-two diagonal scaling of P for a design without one.
  double lmi_X = 0, lmi_Upsilon = 0, lmi_Schur = 0, lmi_error_bound = 0;
  std::string lmi_coordinates;
  bool theorem1 = false;  ///< lmi_imp_Rn && rho_condition
  bool theorem3 =
      false;  ///< Q_feasible && rho_condition && P, PG+GP ≻ 0 && rhoV_contracts && χ > 1
  std::string solver_status;
  double solver_time_s = 0;
  // The asymptotic gains (when Q_feasible; +inf otherwise).
  double xi_gain = 0;           ///< ξ_g = (1 + √q)^{1/n} (see the top of this file)
  double rhoV_factor_gain = 0;  ///< e^{1−χ} ξ_g^{χ+1}
  double r_xi = 0;              ///< level_set_distance(P, ξ_g)
  double lambda_max_X = 0;      ///< λmax(P⁻¹): |x| ≤ √λmax(X) max{V, Vⁿ} on Q(V, x) = 0
  Matrix X;                     ///< P⁻¹ (when P ≻ 0 and Q_feasible)
  bool gains = false;           ///< Q_feasible && P, PG+GP ≻ 0 && rhoV_factor_gain < 1
};

/// Throws InputError for χ ≤ 1 or non-positive/non-finite parameters, or when ϱ1 ≤ ϱ2Δ²; a 𝒬
/// that is infeasible is reported (Q_feasible = false), not thrown.
Certificate certify(const Design& d, const CertificateOptions& options);

/// r_ξ: the Euclidean distance from the level set {V = 1} = {xᵀPx = 1} to {V = ξ} ∪ {V = 1/ξ},
/// ξ > 1. The sublevel sets {V ≤ c} = D_r(c){xᵀPx ≤ 1} are nested ellipsoids; for nested convex
/// sets C ⊂ C' the distance from ∂C to ∂C' is min over unit u of h_C'(u) − h_C(u) (support
/// functions; C + B_r ⊂ C' ⟺ h_C + r ≤ h_C'), here h_{D(c)E}(u) = √(uᵀD_r(c)XD_r(c)u), X = P⁻¹.
/// Computed numerically: that difference (written without cancellation) at 2048·n quasi-random
/// unit vectors, the 12 best refined by projected gradient descent to a local minimum. It is the
/// value of the gap at a point, so ≥ the true distance by the optimization error only (tested
/// against brute force, tests/design/certificate_gains_test.cpp). Throws InputError for ξ ≤ 1 or
/// P not ≻ 0.
double level_set_distance(const Matrix& P, double xi);

/// The mismatched-perturbation gain of the proof: ρ_δ(s) = max{√(κ s²), (κ s²)^{1/(2(n−1))}}
/// with κ = kappa_delta (0 for n = 1, where δ = 0). +inf unless c.Q_feasible.
double rho_delta(const Certificate& c, double s);

/// The noise gain of (eq. rho_d), made explicit: V ≥ ρ_d(s) guarantees, for every x with V(x) = V
/// and |w| ≤ s, V(x + w) ∈ [V/ξ_g, ξ_g V] and |w| ≤ √α min{V/ξ_g, (V/ξ_g)ⁿ}:
///   ρ_d(s) = max{s/r, (s/r)^{1/n}, ξ_g s/√α, ξ_g (s/√α)^{1/n}},  r = r_xi.
/// (V(x + w) = V·V(x̂ + D_r(1/V)w) with V(x̂) = 1 and |D_r(1/V)w| ≤ max{V⁻¹, V⁻ⁿ}|w| ≤ r.)
double rho_d(const Certificate& c, double s);

/// Theorem 3's certified ultimate bound for sup_t |w(t)| ≤ w_sup, sup_t |δ(t)| ≤ delta_sup (and
/// |d| ≤ c.Delta): limsup V(x(t)) ≤ V = max{ρ_d(w_sup), ρ_δ(delta_sup)} and limsup |x(t)| ≤ x =
/// max{|x| : V(x) ≤ V} = √λmax(D_r(V) X D_r(V)) (≤ x_proof = √λmax(X) max{V, Vⁿ}). All +inf
/// unless c.gains.
struct UltimateBound {
  double V = 0, x = 0, x_proof = 0;
};
UltimateBound certified_ultimate_bound(const Certificate& c, double w_sup, double delta_sup);

/// The largest t with AᵀP + PA + PbK + KᵀbᵀP + t(PG_r + G_rP) ⪯ 0 (the ILF's decay rate: ρ for
/// the homogeneous design); ≤ 0 when there is none. For a design with neither ρ nor ϱ1, ϱ2
/// (inline K, P), `rho = decay_rate(d)` makes certify() use its homogeneous default.
double decay_rate(const Design& d);

std::string certificate_summary(const Certificate& c);

}  // namespace dhosmc
