#include "dhosmc/design/design.hpp"

namespace dhosmc {

Design to_design(const HomogeneousDesign& h) {
  Design d;
  d.kind = "homogeneous";
  d.n = h.n;
  d.K = h.K;
  d.P = h.P;
  d.X = h.X;
  d.Y = h.X * h.K;  // Y = K X (X symmetric)
  d.rho = h.rho;
  return d;
}

}  // namespace dhosmc
