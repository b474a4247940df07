// Uses the installed dhosmc: the paper's design, its norm, one controller step and an LMI
// design (CSDP through the static library's exported dependencies). Prints one line.
#include <cstdio>

#include "dhosmc/control/hosmc.hpp"
#include "dhosmc/design/homogeneous_design.hpp"
#include "dhosmc/design/lmi_design.hpp"
#include "dhosmc/model/homogeneous_norm.hpp"

int main() {
  const dhosmc::HomogeneousDesign d = dhosmc::design_homogeneous(3, 2.0);
  const dhosmc::HomogeneousNorm V(d.P);
  const dhosmc::Vector y = dhosmc::Vector::Unit(3, 0);
  dhosmc::Hosmc c(dhosmc::HosmcParams{.gains = {d.K, d.P}});
  const double u = c.step(0.0, y).u;
  const dhosmc::LmiDesign l = dhosmc::design_lmi(3, 1.0, 0.5, 1.0);
  std::printf("K1 %.1f V %.9f u %.6g lmi %s\n", d.K[0], V(y), u, l.solver.status.c_str());
  return d.K.size() == 3 && V(y) > 1.979 && V(y) < 1.980 && l.K.size() == 3 ? 0 : 1;
}
