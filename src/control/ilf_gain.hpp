// Internal: the check of the ILF controllers' gain K (Hosmc, DelayedHosmc).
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

}  // namespace dhosmc::detail
