// Compiled by the ctest `fixed.compile_no_exceptions` with -fno-exceptions -fno-rtti -Wall
// -Wextra -Werror (tests/fixed/CMakeLists.txt): the fixed-size templates, instantiated for float
// and double, need neither exceptions nor RTTI and compile warning-free.
#include "dhosmc/fixed/delayed_hosmc.hpp"
#include "dhosmc/fixed/differentiator.hpp"
#include "dhosmc/fixed/homogeneous_norm.hpp"

namespace dhosmc::fixed {
template class HomogeneousNorm<float, 3>;
template class HomogeneousNorm<double, 3>;
template class HomogeneousNorm<float, 20>;
template class HomogeneousNorm<double, 1>;
template class Hosmc<float, 3>;
template class Hosmc<double, 3>;
template class DelayedHosmc<float, 3, 21>;
template class DelayedHosmc<double, 3, 21>;
template class DelayedHosmc<float, 12, 1>;
template class LevantDifferentiator<float, 2>;
template class LevantDifferentiator<double, 5>;
}  // namespace dhosmc::fixed

// One use of each, so that the calls are compiled too.
float use_all() {
  using namespace dhosmc::fixed;
  DelayedHosmc<float, 3, 21>::Config c;
  c.step = 5e-3f;
  c.P = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  DelayedHosmc<float, 3, 21> d;
  if (d.init(c) != Status::kOk) return -1.0f;
  const float y[3] = {0.1f, 0.2f, 0.3f};
  LevantDifferentiator<double, 5> l;
  (void)l.init({.L = 1.0, .step = 1e-3});
  l.update(1.0);
  return d.step(0.0, y).u + static_cast<float>(l.estimate()[0]);
}
