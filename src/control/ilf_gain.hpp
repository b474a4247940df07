// Internal: the gain K of the ILF controllers (Hosmc, DelayedHosmc): its check, and the control
// u = K_h y it gives in the chosen discretization.
#pragma once

#include <string>

#include "dhosmc/control/hosmc.hpp"
#include "dhosmc/error.hpp"

namespace dhosmc::detail {

inline StateVector checked_gain(const Vector& K, int n) {
  if (K.size() != n)
    raise_error(InputError("K has " + std::to_string(K.size()) + " entries, expected " +
                           std::to_string(n) + " (the order of P)"));
  if (!K.allFinite()) raise_error(InputError("K has a non-finite entry"));
  return K;
}

// u = K_h y in the chosen discretization, K_h = K D_r(λ⁻¹) (λ = V_c or Ψ).
inline double feedback(const StateVector& K, double lambda, IlfDiscretization disc, double h,
                       const Eigen::Ref<const Vector>& y) {
  return disc == IlfDiscretization::kSemiImplicit ? semi_implicit_feedback(K, lambda, h, y)
                                                  : ilf_feedback(K, lambda, y);
}

/// u clamped to [−u_max, u_max]; NaN stays NaN (a lost measurement is still reported).
inline double saturate(double u, double u_max) {
  return u > u_max ? u_max : (u < -u_max ? -u_max : u);
}

/// u_max > 0 (inf allowed: no saturation).
inline double checked_u_max(double u_max) {
  if (!(u_max > 0.0)) raise_error(InputError("u_max must be > 0"));
  return u_max;
}

}  // namespace dhosmc::detail
