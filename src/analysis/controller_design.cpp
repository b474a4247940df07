#include "dhosmc/analysis/controller_design.hpp"

#include "dhosmc/design/certificate.hpp"

namespace dhosmc {

void use_design(ControllerSpec& spec, const Design& d, const std::string& path) {
  spec.K = d.K;
  spec.P = d.P;
  spec.design = {path, d.kind, d.T, d.rho, d.rho1, d.rho2, d.Delta};
}

Design controller_design(const ControllerSpec& cs, int n) {
  Design d;
  d.n = n;
  d.K = cs.K;
  d.P = cs.P;
  if (!cs.design.kind.empty()) {
    d.kind = cs.design.kind;
    d.T = cs.design.T;
    d.rho = cs.design.rho;
    d.rho1 = cs.design.rho1;
    d.rho2 = cs.design.rho2;
    d.Delta = cs.design.Delta;
    return d;
  }
  d.kind = "inline";
  const double rate = decay_rate(d);
  if (rate > 0) d.rho = rate;
  return d;
}

}  // namespace dhosmc
