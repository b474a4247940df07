// A single-input linear plant ẋ = A x + b u in Brunovsky (controller) coordinates z = T x:
//   ż = A_chain z + e_n (aᵀ z + β u),
// A_chain the shift matrix of eq. (LS). The chain's input is v = aᵀ z + β u, so a controller
// designed for the chain drives the plant through u = (v − aᵀ z)/β. Plain data: computed (and
// verified) by design/plant_transform.hpp, used by the simulator and the generated controllers.
#pragma once

#include "dhosmc/model/chain.hpp"

namespace dhosmc {

struct ChainForm {
  Matrix T, T_inv;      ///< n×n, z = T x
  Vector a;             ///< n: the last row of T A T⁻¹
  double beta = 1.0;    ///< T b = β e_n
  double cond_T = 1.0;  ///< 2-norm condition number of T
};

}  // namespace dhosmc
