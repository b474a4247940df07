// Designs from a specification: the ILF law of Theorem 1 for the chain of order n that brings
// every x₀ of a box to the origin within T (the settling bound V(x₀)/ρ of dV/dt ≤ −ρ) with the
// a-priori control bound |u| ≤ √(K P⁻¹ Kᵀ) ≤ U (design/plant_transform.hpp, ilf_control_bound).
//
// Max of V over the box. V(x) ≤ c ⇔ Q(c, x) ≤ 0 (Q of eq. (Q) is strictly decreasing in V when
// PG_r + G_rP ≻ 0), and {Q(c, ·) ≤ 0} = D_r(c){ξ : ξᵀPξ ≤ 1} is an ellipsoid: V's sublevel sets
// are convex, V is quasi-convex, so its maximum over a box is attained at a vertex. It is
// computed at the 2ⁿ vertices and checked on a grid of the box (grid_max ≤ the vertex maximum),
// and the vertex maximizer's residual Q(V, x) is recorded.
//
// Decay rate ρ. Homogeneous (closed form, design_homogeneous(n, ρ)): dV/dt = −ρ, the settling
// bound is max V/ρ (max V changes little with ρ), the control bound grows with ρ: ∝ ρⁿ for
// ρ ≫ 1 (the chain's time scaling x_i(t) = ρ^{i−1}ξ_i(ρt), u = ρⁿv) and to a positive limit as
// ρ → 0 (the construction's "+1" margins; docs/design.md). LMI (design_lmi with ϱ1 = 2ρ,
// ϱ2 = ρ/Δ², so that ϱ1 − ϱ2Δ² = ρ for |d| ≤ Δ): the control bound is an LMI of the SDP
// (LmiOptions::control_bound).
#pragma once

#include <string>

#include "dhosmc/design/design.hpp"
#include "dhosmc/design/lmi_design.hpp"
#include "dhosmc/model/chain.hpp"

namespace dhosmc {

/// Largest order design_spec accepts.
inline constexpr int kMaxSpecOrder = 12;

enum class SpecMethod { kHomogeneous, kLmi };
/// Which end of the feasible range of ρ: kEffort (default) the smallest ρ whose settling bound
/// meets T (least gains and control); kSpeed the largest ρ whose control bound meets U (fastest).
enum class SpecPreference { kEffort, kSpeed };

struct Specification {
  int n = 0;
  double u_max = 0;   ///< U > 0
  double settle = 0;  ///< T > 0
  Vector lo, hi;      ///< the box of initial states, lo_i < hi_i
  double Delta = 0;   ///< |d| ≤ Δ (LMI only; 0: none given)
};

struct SpecOptions {
  SpecMethod method = SpecMethod::kHomogeneous;
  SpecPreference prefer = SpecPreference::kEffort;
  long grid_budget = 20000;  ///< points of the verification grid of max V over the box
  LmiOptions lmi;            ///< for kLmi (control_bound is set from the specification)
};

/// max V over the box (at a vertex) and its verification.
struct BoxMaximum {
  double V = 0;          ///< max over the 2ⁿ vertices
  Vector vertex;         ///< the maximizing vertex
  double residual = 0;   ///< |Q(V, vertex)|
  double grid_max = 0;   ///< max over the grid (≤ V up to rounding)
  long grid_points = 0;  ///< size of that grid (m per axis, mⁿ ≤ the budget, m ≥ 2)
};
/// Throws InputError unless lo, hi have P's order and lo < hi (finite); NumericalError when the
/// grid finds a V above the vertex maximum by more than 1e-9 relative.
BoxMaximum box_maximum(const Matrix& P, const Vector& lo, const Vector& hi, long grid_budget);

struct SpecDesign {
  Design design;
  double rho = 0;            ///< decay rate: dV/dt ≤ −ρ
  BoxMaximum vmax;           ///< of this design's V over the box
  double settle_bound = 0;   ///< vmax.V/ρ ≤ T
  double control_bound = 0;  ///< √(K P⁻¹ Kᵀ) recomputed from K, P, ≤ U
  /// "settle", "control" or "settle+control": the specifications met within 1 % (a spec
  /// binds when relaxing it would allow a design that this one is not).
  std::string binding;
  double rho_settle = 0;   ///< smallest ρ found meeting T (the end kEffort takes)
  double rho_control = 0;  ///< largest ρ found meeting U (kSpeed; 0 if not searched)
  int designs = 0;         ///< designs computed by the search
};

/// Throws InputError for a malformed specification (naming "--order", "--u-max", "--settle",
/// "--x0-box", "--delta"), NumericalError ("infeasible: …" with the violated bound and by how
/// much) when no ρ meets both, or when the chosen design fails its checks.
SpecDesign design_spec(const Specification& spec, const SpecOptions& options = {});

}  // namespace dhosmc
