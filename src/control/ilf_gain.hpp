// Internal: the checks of the ILF controllers' gain K and saturation (Hosmc, DelayedHosmc).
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

/// u_max > 0 (inf allowed: no saturation).
inline double checked_u_max(double u_max) {
  if (!(u_max > 0.0)) raise_error(InputError("u_max must be > 0"));
  return u_max;
}

}  // namespace dhosmc::detail
