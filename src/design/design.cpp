#include "dhosmc/design/design.hpp"

#include <cstdio>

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

std::string format_g6(double v) {
  char s[32];
  std::snprintf(s, sizeof s, "%.6g", v);
  return s;
}

}  // namespace dhosmc
