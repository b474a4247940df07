// Uses the installed dhosmc::core alone (Eigen, nothing else linked): the paper's K, P, the norm
// and one step of the delayed HOSMC — what a controller board links. Prints one line.
#include <cstdio>

#include "dhosmc/control/delayed_hosmc.hpp"
#include "dhosmc/model/homogeneous_norm.hpp"

int main() {
  dhosmc::Matrix P(3, 3);  // Section 6's K and P as printed in the paper
  P << 60.2035, 14.0373, 1.1637, 14.0373, 3.4227, 0.3023, 1.1637, 0.3023, 0.0302;
  dhosmc::Vector K(3);
  K << -310.4, -91.7333, -12.0;
  const dhosmc::HomogeneousNorm V(P);
  const dhosmc::Vector y = dhosmc::Vector::Unit(3, 0);
  dhosmc::DelayedHosmc c(
      dhosmc::DelayedHosmcParams{.gains = {K, P}, .chi = 1.1, .eta = 0.1, .step = 5e-3});
  const double u = c.step(0.0, y).u;
  std::printf("core: V %.9f u %.6g\n", V(y), u);
  return V(y) > 0.0 && u < 0.0 ? 0 : 1;
}
