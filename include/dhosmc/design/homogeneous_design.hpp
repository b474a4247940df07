// The closed-form homogeneous proportional design (homogeneity degree μ = −1) of Polyakov's HCS
// toolbox for the chain of integrators of eq. (LS). It is the origin of the gains and P printed in
// Section 6 (docs/paper-facts.md §1); it does NOT solve (LMI_imp_Rn) in general.
//
// With G = ρ G_r it builds X ≻ 0, X G_r + G_r X ≻ 0 and K such that
//   (A + bK + ρ G_r) X + X (A + bK + ρ G_r)ᵀ = 0,
// hence the ILF controller u = K D_r(V⁻¹) x gives dV/dt = −ρ exactly (no d, w, δ), and x reaches
// the origin at t = V(x₀)/ρ.
#pragma once

#include "dhosmc/model/chain.hpp"

namespace dhosmc {

struct HomogeneousDesign {
  int n = 0;
  double rho = 0.0;  ///< time-tuning parameter ρ > 0: dV/dt = −ρ
  Vector K;          ///< gain row (length n): u = K D_r(V⁻¹) y
  Matrix P;          ///< P = X⁻¹, the ILF matrix of eq. (Q)
  Matrix X;          ///< X ≻ 0 with (A + bK + ρG_r)X + X(A + bK + ρG_r)ᵀ = 0
};

/// Throws InputError unless 1 ≤ n ≤ kMaxOrder and ρ is finite and > 0; NumericalError if the
/// construction loses positive definiteness in floating point (not observed for n ≤ kMaxOrder).
HomogeneousDesign design_homogeneous(int n, double rho);

}  // namespace dhosmc
