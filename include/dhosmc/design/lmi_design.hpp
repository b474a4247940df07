// The LMI design of Theorem 1 (Polyakov 2016), eq. (LMI_imp_Rn):
//   X ≻ 0,  [Υ b; bᵀ −ϱ2] ⪯ 0,  [XG_r + G_rX, X; X, I] ⪰ 0,
//   Υ = XAᵀ + AX + Yᵀbᵀ + bY + ϱ1(XG_r + G_rX),   ϱ1 > ϱ2Δ² > 0,
// giving K = YX⁻¹ and P = X⁻¹ (dV/dt ≤ −(ϱ1 − ϱ2Δ²) for |d| ≤ Δ).
//
// Scaling: the problem is posed in X̃, Ỹ with X = D X̃ D, Y = Ỹ D, D = D_r(c) (an exact change
// of variables; each LMI is multiplied by diag(D⁻¹, ·) on both sides):
//   X̃ ⪰ εI,  [c⁻¹(X̃Aᵀ + AX̃ + Ỹᵀbᵀ + bỸ) + ϱ1(X̃G + GX̃), c⁻¹b; c⁻¹bᵀ, −ϱ2] ⪯ 0,
//   [X̃G + GX̃, X̃D; DX̃, I] ⪰ 0.
// c = 1 is tried first, then smaller c until the result verifies in the original variables.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "dhosmc/design/design_file.hpp"
#include "dhosmc/model/chain.hpp"

namespace dhosmc {

/// What the LMI solution optimizes (the LMIs alone leave X and Y free, and gains can grow).
enum class LmiObjective {
  /// Default: minimize tr(W̃) + t with W̃ ⪰ X̃⁻¹ ([W̃ I; I X̃] ⪰ 0) and t ≥ |Ỹ|² ([t Ỹ; Ỹᵀ I] ⪰ 0):
  /// keeps both P (through X̃⁻¹) and Y small, hence |K| ≤ |Y||P| moderate.
  kBalanced,
  kTrace,        ///< minimize tr(W̃), W̃ ⪰ X̃⁻¹ (small P, Y unconstrained)
  kGain,         ///< minimize t ≥ |Ỹ|² (small Y)
  kFeasibility,  ///< no objective (CSDP's central point)
};
const char* to_string(LmiObjective o);
/// "balanced" | "trace" | "gain" | "feasibility"; throws InputError otherwise.
LmiObjective parse_lmi_objective(const std::string& s);

struct LmiOptions {
  LmiObjective objective = LmiObjective::kBalanced;
  double margin = 1e-6;  ///< ε of X̃ ⪰ εI (the strict X ≻ 0)
  /// Strict margin of the scaled [Υ b; bᵀ −ϱ2] ⪯ −εI: Theorem 3's 𝒬 ⪯ 0 needs slack here (with
  /// equality no finite γ1, γ2, γ3 exist).
  double upsilon_margin = 1e-3;
  /// Scalings c tried in turn (D = D_r(c)); the first verified result is returned.
  std::vector<double> scalings = {1.0, 0.5, 0.3, 0.2, 0.1, 0.05, 0.02, 0.01};
};

struct LmiDesign {
  int n = 0;
  double rho1 = 0, rho2 = 0, Delta = 0;
  double scaling = 1;  ///< the c that succeeded
  LmiObjective objective = LmiObjective::kBalanced;
  Matrix X, P;  ///< P = X⁻¹
  Vector Y, K;  ///< K = YX⁻¹ (as column vectors of length n)
  /// Verified smallest eigenvalues in the original variables: "X" (λmin X), "Upsilon" (λmin of
  /// −[Υ b; bᵀ −ϱ2]), "Schur" (λmin [XG+GX X; X I]), "PG+GP".
  std::map<std::string, double> margins;
  SolverInfo solver;
};

/// Throws InputError for bad parameters (n outside 1..kMaxOrder, non-positive or non-finite ϱ1,
/// ϱ2, Δ, ϱ1 ≤ ϱ2Δ²) and NumericalError if no scaling gives a verified solution.
LmiDesign design_lmi(int n, double rho1, double rho2, double Delta, const LmiOptions& options = {});

/// Eigen check of (LMI_imp_Rn) for given X, Y (original variables): the margins map above.
std::map<std::string, double> lmi_margins(const Matrix& X, const Vector& Y, double rho1,
                                          double rho2);

Design to_design(const LmiDesign& d);

}  // namespace dhosmc
