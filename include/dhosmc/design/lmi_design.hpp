// The LMI design of Theorem 1 (Polyakov 2016), eq. (LMI_imp_Rn):
//   X ≻ 0,  [Υ b; bᵀ −ϱ2] ⪯ 0,  [XG_r + G_rX, X; X, I] ⪰ 0,
//   Υ = XAᵀ + AX + Yᵀbᵀ + bY + ϱ1(XG_r + G_rX),   ϱ1 > ϱ2Δ² > 0,
// giving K = YX⁻¹ and P = X⁻¹ (dV/dt ≤ −(ϱ1 − ϱ2Δ²) for |d| ≤ Δ).
//
// Coordinates: every feasible X has λmin(X) ≤ 2/(ϱ1ⁿ⁻¹n!)² (cond X reaches 10²⁹ at n = 12), so
// from n ≈ 8 no check in the original variables can certify anything in double. The problem is
// posed in X̃, Ỹ with X = T X̃ Tᵀ, Y = Ỹ Tᵀ (an exact change of variables; each LMI multiplied
// by diag(T⁻¹, 1), diag(T⁻¹, I) on the left and its transpose on the right):
//   X̃ ⪰ εI,  [X̃Ãᵀ + ÃX̃ + Ỹᵀb̃ᵀ + b̃Ỹ + ϱ1(X̃G̃ᵀ + G̃X̃), b̃; b̃ᵀ, −ϱ2] ⪯ −εI,
//   [X̃G̃ᵀ + G̃X̃, X̃Tᵀ; TX̃, I] ⪰ εI,      Ã = T⁻¹AT, G̃ = T⁻¹G_rT, b̃ = T⁻¹b.
// First T = D_r(c) (a diagonal scaling, c from LmiOptions::scalings; a rough solve), then T ← T V
// Λ^{1/2} from the eigen-decomposition X̃ = VΛVᵀ of the previous solution (so that the next X̃ is ≈
// I).
//
// Certificate (what "verified" means): with X = P⁻¹, Y = KX the LMIs are equivalent to
//   P ≻ 0,  PG_r + G_rP − I ⪰ 0,  [Π̂ Pb; bᵀP −ϱ2] ⪯ 0,  Π̂ = (A + bK)ᵀP + P(A + bK) + ϱ1(PG_r +
//   G_rP)
// (congruence by diag(P, 1) and diag(P, P); no inverse needed). They are checked for the K, P
// written (their double values), after the congruence by T: the entries of TᵀMT are computed in
// binary128 with a rigorous bound on their error, and a margin counts only above that bound.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "dhosmc/design/design.hpp"
#include "dhosmc/model/chain.hpp"

namespace dhosmc {

/// What the LMI solution optimizes (the LMIs alone leave X and Y free, and gains can grow).
enum class LmiObjective {
  /// Default: minimize tr(W̃) + t with W̃ ⪰ X̃⁻¹ ([W̃ I; I X̃] ⪰ 0) and t ≥ |Ỹ|² ([t Ỹ; Ỹᵀ I] ⪰ 0):
  /// keeps both P (through X̃⁻¹) and Y small, hence |K| ≤ |Y||P| moderate (in the solver's
  /// coordinates X̃, Ỹ).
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
  double upsilon_margin = 3e-2;
  /// Strict margin of the scaled [XG+GX, X; X, I] ⪰ εI: without it the solver returns points on
  /// its boundary, which rounding puts on either side.
  double schur_margin = 1e-2;
  /// The first solve's T = D_r(c), c = factor·c₀ with c₀ = (ϱ1ⁿ⁻¹n!)^(−1/n) (the scaling that
  /// makes the bound 2/(ϱ1ⁿ⁻¹n!)² on X₁₁ the bound 2 on X̃₁₁); these factors are tried in turn.
  std::vector<double> scalings = {1.0, 0.5, 2.0, 0.25, 4.0};
  /// Congruence rounds after the first solve (T ← T V Λ^{1/2}); stops early once X̃ is
  /// well-conditioned and the certificate holds.
  int rounds = 3;
  /// CPU-time limit of each CSDP run (it runs in a child process, see sdp::SolverOptions) and of
  /// the whole design (this process and the CSDP children); exceeding it is a numerical failure.
  double solve_time_limit_s = 0.4;
  double time_limit_s = 0.95;
  /// A-priori control bound U > 0 to impose, or 0 (default: no such LMI, the SDP unchanged). With
  /// U, [1, Ỹ/U; Ỹᵀ/U, X̃] ⪰ εI (ε = margin; after the rough solve) is added: by the congruence
  /// diag(U, I) and Schur, √(K P⁻¹ Kᵀ) = √(Y X⁻¹ Yᵀ) = √(Ỹ X̃⁻¹ Ỹᵀ) ≤ U (K = Y X⁻¹, X = T X̃ Tᵀ,
  /// Y = Ỹ Tᵀ), so the ILF law's |u| ≤ U (design/plant_transform.hpp, ilf_control_bound).
  /// design_lmi then also refuses a design whose bound recomputed from K, P exceeds U (1 + 1e-8).
  double control_bound = 0;
};

/// The certified margins of (LMI_imp_Rn) for K, P in the coordinates x = Tz (see the top):
/// the smallest eigenvalues of TᵀPT, Tᵀ(PG+GP−I)T, −diag(T,1)ᵀ[Π̂ Pb; bᵀP −ϱ2]diag(T,1) and
/// Tᵀ(PG+GP)T, each after subtracting error_bound (a bound on the error of the computed
/// eigenvalues). ok: all four > 0 (then the LMIs hold exactly for X = P⁻¹, Y = KX).
struct LmiCertificate {
  bool ok = false;
  double X = 0, Schur = 0, Upsilon = 0, PG = 0;
  double error_bound = 0;
  std::string failure;  ///< which margin failed (empty if ok)
};
LmiCertificate certify_lmi(const Vector& K, const Matrix& P, const Matrix& T, double rho1,
                           double rho2);
/// The diagonal T = diag(2^{−round(log2(P_ii)/2)}) (exact in floating point): the coordinates
/// used for a design without its own.
Matrix power_of_two_scaling(const Matrix& P);

struct LmiDesign {
  int n = 0;
  double rho1 = 0, rho2 = 0, Delta = 0;
  double scaling = 1;  ///< the c of the first solve (T = D_r(c))
  int rounds = 0;      ///< congruence rounds used after the first solve
  LmiObjective objective = LmiObjective::kBalanced;
  Matrix X, P;  ///< P = T⁻ᵀX̃⁻¹T⁻¹; X = TX̃Tᵀ (rounded, for information: P is what is certified)
  Vector Y, K;  ///< K = ỸX̃⁻¹T⁻¹; Y = ỸTᵀ (as column vectors of length n)
  Matrix T;     ///< the certificate's coordinates x = Tz
  /// Certified margins (LmiCertificate) in the coordinates T: "X", "Upsilon", "Schur", "PG+GP",
  /// and their "error_bound".
  std::map<std::string, double> margins;
  SolverInfo solver;  ///< the last CSDP run; time_s: wall time of the whole design
};

/// Throws InputError for bad parameters (n outside 1..kMaxOrder, non-positive or non-finite ϱ1,
/// ϱ2, Δ, ϱ1 ≤ ϱ2Δ²) and NumericalError (naming the reasons) if no solve gives a certified design
/// whose P the homogeneous norm accepts, or the time limit is exceeded.
LmiDesign design_lmi(int n, double rho1, double rho2, double Delta, const LmiOptions& options = {});

/// Eigen check of (LMI_imp_Rn) for given X, Y in the original variables (double eigenvalues:
/// meaningful only while X is well-conditioned): "X", "Upsilon", "Schur" and their scales.
std::map<std::string, double> lmi_margins(const Matrix& X, const Vector& Y, double rho1,
                                          double rho2);

Design to_design(const LmiDesign& d);

}  // namespace dhosmc
