// Designs from a specification: the ILF law of Theorem 1 for the chain of order n (or a linear
// plant ẋ = Ax + bu through its Brunovsky form z = T x) that brings every x₀ of a box to the
// origin within T (the settling bound V(x₀)/ρ of dV/dt ≤ −ρ) with the a-priori control bound
// |u| ≤ √(K P⁻¹ Kᵀ) ≤ U (design/plant_transform.hpp, ilf_control_bound), and, under measurement
// noise |w| ≤ w_sup, Theorem 3's certified ultimate bound (certify(), certified_ultimate_bound).
//
// Max of V over the box. V(x) ≤ c ⇔ Q(c, x) ≤ 0 (Q of eq. (Q) is strictly decreasing in V when
// PG_r + G_rP ≻ 0), and {Q(c, ·) ≤ 0} = D_r(c){ξ : ξᵀPξ ≤ 1} is an ellipsoid: V's sublevel sets
// are convex, V is quasi-convex, so its maximum over a box is attained at a vertex. For a plant
// the box is in x and V is evaluated at z = T x: {x : V(Tx) ≤ c} = T⁻¹{V ≤ c} is an ellipsoid
// too, so the maximum over the x-box is at one of its vertices (the z-image of the box is a
// parallelotope, not a box: its vertices are the images T v of the x-box's vertices). It is
// computed at the 2ⁿ vertices and checked on a grid of the box (grid_max ≤ the vertex maximum),
// and the vertex maximizer's residual Q(V, Tx) is recorded.
//
// Decay rate ρ. Homogeneous (closed form, design_homogeneous(n, ρ)): dV/dt = −ρ, the settling
// bound is max V/ρ (max V changes little with ρ), the control bound grows with ρ: ∝ ρⁿ for
// ρ ≫ 1 (the chain's time scaling x_i(t) = ρ^{i−1}ξ_i(ρt), u = ρⁿv) and to a positive limit as
// ρ → 0 (the construction's "+1" margins; docs/design.md). LMI (design_lmi with ϱ1 = 2ρ,
// ϱ2 = ρ/Δ², so that ϱ1 − ϱ2Δ² = ρ for |d| ≤ Δ): the control bound is an LMI of the SDP
// (LmiOptions::control_bound).
//
// The search (no monotonicity assumed): a scan of ρ over a logarithmic grid (the LMI's with the
// points ρ0·2^j of a doubling search from its first guess ρ0), then bisection on the grid
// interval where "meets every specification" changes; before that point (from the preferred
// end) every interval where the preferred end's own bound (T for effort, U for speed) changes is
// bisected on it and its crossing taken if it meets all; when no grid point meets all, the
// smallest ρ meeting T and the largest meeting U are each located by bisection and kept if they
// meet all. A feasible ρ is missed only if a bound crosses its limit twice within one grid step
// (a factor 10^{1/4} for the closed form, at most 2 for the LMI).
#pragma once

#include <optional>
#include <string>

#include "dhosmc/design/certificate.hpp"
#include "dhosmc/design/design.hpp"
#include "dhosmc/design/lmi_design.hpp"
#include "dhosmc/model/chain.hpp"
#include "dhosmc/model/chain_form.hpp"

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
  Vector lo, hi;      ///< the box of initial states, lo_i < hi_i (in x for a plant)
  double Delta = 0;   ///< |d| ≤ Δ (LMI only; 0: none given)
  /// A linear plant ẋ = Ax + bu (both empty: the chain of order n). The design is made for its
  /// Brunovsky form z = T x (chain_form); u = (v − aᵀz)/β, so U bounds
  /// (√(K P⁻¹ Kᵀ) + max{|aᵀz| : V(z) ≤ V_max})/|β| (V does not increase along the nominal loop).
  Matrix A;
  Vector b;
  /// Measurement noise sup_t |w(t)| ≤ w_sup (Euclidean, in x): the chosen design then carries
  /// Theorem 3's certificate for the delayed HOSMC with this chi (certify() with its defaults,
  /// what `dhosmc certify FILE --chi chi --w-sup w_sup` computes) and its ultimate bound.
  std::optional<double> w_sup;
  double chi = 1.1;
  /// With w_sup: limsup |x(t)| ≤ ultimate (the certified bound, in x) is a specification too.
  std::optional<double> ultimate;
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
/// grid finds a V above the vertex maximum by more than 1e-9 relative. With T (n×n, non-empty)
/// the box is in x and V is taken at z = T x (vertex in x).
BoxMaximum box_maximum(const Matrix& P, const Vector& lo, const Vector& hi, long grid_budget,
                       const Matrix& T = Matrix());

/// Theorem 3 under the noise of a specification, for the chosen design.
struct SpecNoise {
  double w_sup = 0;    ///< in x
  double w_sup_z = 0;  ///< in z = T x: ‖T‖₂ w_sup (= w_sup for the chain)
  /// A plant's cancellation aᵀ T y of the measured y = x + w adds the matched d = −aᵀ T w:
  /// |d| ≤ |Tᵀa| w_sup, which must not exceed the certificate's Δ (0 for the chain).
  double d_from_noise = 0;
  Certificate certificate;
  UltimateBound bound;  ///< in z (certified_ultimate_bound at w_sup_z)
  double ultimate_x = 0;  ///< limsup |x| ≤ max{|T⁻¹z| : V(z) ≤ bound.V} (= bound.x for the chain)
  bool certified = false;  ///< certificate.gains && d_from_noise ≤ Δ && ultimate_x finite
  std::string why;         ///< when not certified
};

struct SpecDesign {
  Design design;
  double rho = 0;            ///< decay rate: dV/dt ≤ −ρ
  BoxMaximum vmax;           ///< of this design's V over the box
  double settle_bound = 0;   ///< vmax.V/ρ ≤ T
  double control_bound = 0;  ///< the bound on |u| recomputed from K, P (and the plant), ≤ U
  double v_bound = 0;  ///< √(K P⁻¹ Kᵀ): the chain's |v| (= control_bound for the chain)
  std::optional<ChainForm> plant;  ///< z = T x, with A, b
  double plant_residual = 0;       ///< chain_form_residual
  double u_plant = 0;              ///< max{|aᵀz| : V(z) ≤ V_max}/|β|
  std::optional<SpecNoise> noise;  ///< with w_sup
  /// "settle", "control", "ultimate" joined by "+" (e.g. "settle+control"), or "none": the
  /// specifications met within 1 % (a spec binds when relaxing it would allow a design that
  /// this one is not).
  std::string binding;
  /// Smallest ρ found meeting T and largest meeting U (each to the bisection's width); 0 when
  /// none, or not searched (the LMI locates the end it does not prefer only when needed).
  double rho_settle = 0;
  double rho_control = 0;
  int designs = 0;  ///< designs computed by the search
};

/// Throws InputError for a malformed specification (naming "--order", "--u-max", "--settle",
/// "--x0-box", "--delta", "--w-sup", "--chi", "--ultimate", plant.A / plant.b), NumericalError
/// ("infeasible: …" with the violated bound and by how much) when no ρ meets both, or when the
/// chosen design fails its checks.
SpecDesign design_spec(const Specification& spec, const SpecOptions& options = {});

}  // namespace dhosmc
