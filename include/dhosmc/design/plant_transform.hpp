// A single-input linear plant ẋ = A x + b u in Brunovsky (controller) coordinates z = T x:
//   ż = A_chain z + e_n (aᵀ z + β u),
// A_chain the shift matrix of eq. (LS) (model/chain_form.hpp). The chain's input is v = aᵀ z + β u,
// so a chain controller's v is applied as u = (v − aᵀ z)/β. T comes from SLICOT's orthogonal
// controllability staircase (AB01MD: Zᵀ A Z upper Hessenberg, Zᵀ b = τ e_1) followed by the
// triangular step from Hessenberg to Brunovsky form (the rows t₁ H^k of the flat output t₁).
#pragma once

#include <Eigen/Core>

#include "dhosmc/model/chain_form.hpp"

namespace dhosmc {

/// Largest accepted 2-norm condition number of T (a larger one amplifies the rounding of the
/// measured x in z = T x beyond what the controller's margins absorb).
inline constexpr double kMaxChainFormCondition = 1e8;
/// Largest accepted relative residual of the verification (chain_form_residual).
inline constexpr double kMaxChainFormResidual = 1e-10;

/// Throws InputError naming plant.A / plant.b unless A is n×n with 1 ≤ n ≤ kMaxOrder, b has n
/// entries and all are finite.
void check_linear_plant(const Matrix& A, const Vector& b);

/// SLICOT AB01MD's orthogonal controllability staircase: Zᵀ A Z = H upper Hessenberg (its leading
/// ncont×ncont block the controllable part, the trailing block the uncontrollable one), Zᵀ b =
/// τ e_1. ncont uses AB01MD's default tolerance n·eps·max(‖A‖, ‖b‖) on H's subdiagonal.
struct Staircase {
  Matrix H, Z;
  double tau = 0;
  int ncont = 0;
};
Staircase controllability_staircase(const Matrix& A, const Vector& b);  // checks as above

/// The Brunovsky form of (A, b). Normalization: β = ‖b‖₂ > 0 (z₁ is the flat output scaled so);
/// when (A, b) already is in that form (the first n−1 rows of A are those of the shift matrix and
/// b = β e_n, bit for bit) the result is T = T⁻¹ = I, a = the last row of A and β = b_n exactly
/// (β may then be negative), so such a plant drives the chain's controller bit for bit.
/// Throws InputError naming plant.A / plant.b: not square, sizes differ, n > kMaxOrder,
/// non-finite entries, an uncontrollable pair (with the controllable dimension AB01MD finds),
/// cond(T) above cond_limit (with both numbers), or a verification residual above
/// kMaxChainFormResidual (T A T⁻¹ = A_chain + e_n aᵀ, T b = β e_n, T T⁻¹ = I; see below).
ChainForm chain_form(const Matrix& A, const Vector& b, double cond_limit = kMaxChainFormCondition);

/// The verification's relative residual, the largest of
///   ‖T A − (A_chain + e_n aᵀ) T‖_F / (‖T‖_F (‖A‖_F + ‖A_chain + e_n aᵀ‖_F)),
///   ‖T b − β e_n‖₂ / (‖T‖_F ‖b‖₂),   ‖T T⁻¹ − I‖_F / (√n cond_T).
/// Sizes must match (InputError otherwise).
double chain_form_residual(const ChainForm& form, const Matrix& A, const Vector& b);

/// Matched/mismatched split (bᵀ-projection in chain coordinates) of a disturbance δ_x entering the
/// plant as ẋ += δ_x: T δ_x = e_n m + δ_chain with e_nᵀ δ_chain = 0. m is the matched part (it
/// acts like β·d, i.e. d = m/β), δ_chain the mismatched part Theorem 3 bounds.
struct DisturbanceSplit {
  double matched = 0;
  Vector mismatched;
};
/// InputError unless delta_x has the plant's order n.
DisturbanceSplit split_disturbance(const ChainForm& form, const Eigen::Ref<const Vector>& delta_x);

}  // namespace dhosmc
