// Internal: the data of HomogeneousNorm's batch evaluation (the lockstep simulator's): a job of
// the batch, and the a-priori bracket each solve starts from.
#pragma once

namespace dhosmc {
class HomogeneousNorm;
}  // namespace dhosmc

namespace dhosmc::detail {

/// ½ ln λmin(P), ½ ln(n λmax(P)) and the weights 1/r_i: the a-priori bracket of V.
struct AprioriData {
  double half_log_lmin, half_log_nlmax;
  const double* inv_weight;
  bool check_rounding;  // P so ill-conditioned that q's rounding in double may spoil a root
};

/// One evaluation of a batch: *V = norm->evaluate(y, guess), y of size norm->order().
struct NormJob {
  const HomogeneousNorm* norm = nullptr;
  const double* y = nullptr;
  double guess = 0.0;
  double* V = nullptr;
};

}  // namespace dhosmc::detail
