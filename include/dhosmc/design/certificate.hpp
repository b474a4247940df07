// Theorem 3 made computable: for a design (K, P), ϱ1, ϱ2, Δ and χ, the smallest γ1, γ2, γ3 with
//   𝒬 = [Π Pb PbK PbK P; bᵀP −ϱ2 0 0 0; (bK)ᵀP 0 −γ1I 0 0; (bK)ᵀP 0 0 −γ2I 0; P 0 0 0 −γ3I] ⪯ 0,
//   Π = AᵀP + PA + PbK + KᵀbᵀP + ϱ1(PG_r + G_rP)            (proof of Theorem 3),
// found by an SDP minimizing γ1 + γ2 + γ3, and the quantities of the proof built from them:
//   ξ = 1 + min{√q, q^{1/(2n)}},  q = (ϱ1 − ϱ2Δ²)/(4γ2);
//   α = (ϱ1 − ϱ2Δ²)/(4γ1) · min{zᵀ(PG+GP)z : zᵀPz = 1};
//   ρ_δ(s) = max{√(κ s²), (κ s²)^{1/(2(n−1))}},  κ = 6γ3λmax(P)/(ϱ1 − ϱ2Δ²);
//   ρ_V(s) = e^{1−χ}ξ^{χ+1} min{s, s^χ}, which needs e^{1−χ}ξ^{χ+1} < 1, i.e.
//   χ(1 − ln ξ) > 1 + ln ξ (notes §3: a lower bound χ > (1 + ln ξ)/(1 − ln ξ) when ln ξ < 1).
#pragma once

#include <optional>
#include <string>

#include "dhosmc/design/design_file.hpp"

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
  bool lmi_imp_Rn = false;     ///< X = P⁻¹, Y = KX satisfy (LMI_imp_Rn) (to 1e-7 relative)
  double lmi_X = 0, lmi_Upsilon = 0, lmi_Schur = 0;  ///< their min eigenvalues (see lmi_design)
  bool theorem1 = false;                             ///< lmi_imp_Rn && rho_condition
  bool theorem3 =
      false;  ///< Q_feasible && rho_condition && P, PG+GP ≻ 0 && rhoV_contracts && χ > 1
  std::string solver_status;
  double solver_time_s = 0;
};

/// Throws InputError for χ ≤ 1 or non-positive/non-finite parameters, or when ϱ1 ≤ ϱ2Δ²; a 𝒬
/// that is infeasible is reported (Q_feasible = false), not thrown.
Certificate certify(const Design& d, const CertificateOptions& options);

std::string certificate_to_json_string(const Certificate& c);
std::string certificate_summary(const Certificate& c);

}  // namespace dhosmc
